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


def test_a_standoff_needs_its_right_of_way_holder_to_wait_for_nothing_moving():
    """On the crossing's road model: a vehicle that gives way to another, both standing first at
    their lines, is a standoff only while nothing the one with the right of way must give way to
    moves towards the junction (a left-turner waiting for the oncoming stream, with a minor-road
    vehicle waiting for it, is no standoff); a queue's second vehicle is never a member."""
    import numpy as np

    from sfdpo_sumo.scenario import load_scenario
    from sfdpo_sumo.sim.standoff import StandoffDetector

    network = load_scenario("crossing").network
    conflicts, must_yield = network.conflicts, network.must_yield
    n = len(network.movements)
    triples = [
        (b, a, c)
        for b in range(n)
        for a in range(n)
        for c in range(n)
        if conflicts[b, a] and must_yield[b, a] and conflicts[a, c] and must_yield[a, c] and not must_yield[c, a]
    ]
    assert triples, "the crossing has a vehicle that gives way to one that gives way to a third"
    b, a, c = triples[0]

    def events(foe_distance: float, foe_speed: float, queued: bool, avs: tuple[bool, ...] = (True,) * 4) -> list:
        detector = StandoffDetector(conflicts, must_yield, len(network.junction_ids))
        detector.reset()
        ids = ["b", "a", "c", "behind"]
        movements = np.array([b, a, c, a])
        lanes = ["B_0", "A_0", "C_0", "A_0"]
        positions = np.array([100.0, 100.0, 100.0 - foe_distance, 92.5])
        for second in range(12):
            detector.update(
                float(second),
                ids,
                np.zeros(4, dtype=np.int64),
                movements,
                np.array([0.1, 0.1, foe_distance, 7.6]),
                np.zeros(4, dtype=bool),
                np.array([10.0 + second, 10.0 + second, 0.0, 10.0 + second if queued else 0.0]),
                np.array([3]),
                np.array([0.0, 0.0, foe_speed, 0.0]),
                lanes,
                np.zeros(4, dtype=np.int64),
                positions,
                np.array(avs),
            )
        assert detector.av_count == sum(event.avs > 0 for event in detector.events)
        return detector.events

    standoff = events(foe_distance=200.0, foe_speed=14.0, queued=True)
    assert len(standoff) == 1 and sorted(standoff[0].vehicles) == ["a", "b"]  # "behind" queues
    assert standoff[0].avs == 2
    # Among SUMO's drivers alone (b and a HVs): still a standoff, but none of the AVs' (av_standoffs).
    assert [event.avs for event in events(200.0, 14.0, True, avs=(False, False, True, True))] == [0]
    assert not events(foe_distance=60.0, foe_speed=14.0, queued=True)  # a waits for c
    assert len(events(foe_distance=60.0, foe_speed=0.0, queued=False)) == 1  # c stands: a waits for nothing moving
