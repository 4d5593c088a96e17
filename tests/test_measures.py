"""The fairness measures of episodes.csv on hand-made vehicle records (no SUMO needed for the rule)."""

import math

import pytest


def _trip(persona: str, index: float, kind: str = "av", movement: tuple[str, str] = ("N_in", "S_out")) -> dict:
    return {
        "kind": kind,
        "persona": persona,
        "travel_time_index": index,
        "from_edge": movement[0],
        "to_edge": movement[1],
    }


def test_persona_disparity_is_one_under_equal_treatment_and_the_ratio_of_persona_means_otherwise():
    from sfdpo_sumo.metrics.episode import persona_disparity

    assert persona_disparity([_trip("cautious", 1.2), _trip("normal", 1.2), _trip("assertive", 1.2)]) == 1.0
    unequal = [_trip("cautious", 1.5), _trip("cautious", 2.5), _trip("normal", 1.0), _trip("assertive", 1.6)]
    assert persona_disparity(unequal) == pytest.approx(2.0 / 1.0)
    assert math.isnan(persona_disparity([_trip("normal", 1.3)]))  # one persona: nothing to compare


def test_av_hv_disparity_compares_avs_with_the_hvs_on_their_own_movements():
    from sfdpo_sumo.metrics.episode import av_hv_disparity

    other = ("W_in", "E_out")
    avs = [_trip("normal", 1.2), _trip("normal", 1.2), _trip("normal", 3.0, movement=other)]
    hvs = [_trip("", 1.0, "hv"), _trip("", 1.5, "hv", movement=other), _trip("", 9.0, "hv", movement=("E_in", "W_out"))]
    # (1.2 / 1.0) on the AVs' first movement, twice; (3.0 / 1.5) on the other, once; the HV-only movement not at all
    assert av_hv_disparity(avs, hvs) == pytest.approx((2 * 1.2 + 2.0) / 3)
    assert math.isnan(av_hv_disparity(avs, []))
