"""`sweep`: evaluate over a grid of settings into sweep.csv and sweep.png; resumable."""

from __future__ import annotations

import math

import pandas as pd
import pytest
from conftest import cli

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.policies import SumoPolicy
from sfdpo_sumo.sweep import METRICS, parse_grid, point_options, point_row, run_sweep


def test_sweep_over_the_av_share_writes_sweep_csv_and_png(tmp_path):
    out = tmp_path / "sweep"
    done = cli(
        "sweep",
        "--scenario",
        "crossing",
        "--policy",
        "sumo",
        "--grid",
        "av_penetration=0,0.5,1",
        "--episodes",
        "2",
        "--seed",
        "1000",
        "--out",
        str(out),
    )
    assert done.returncode == 0, done.stderr[-1500:]
    table = pd.read_csv(out / "sweep.csv")
    assert list(table["av_penetration"]) == [0.0, 0.5, 1.0]
    assert {f"{m}_se" for m in METRICS} <= set(table.columns)
    none, half, every = (table.iloc[i] for i in range(3))
    # No AV at all: SUMO alone ran; the AV figures are empty, the traffic's are there.
    assert none["episodes_with_avs"] == 0 and none["n_av"] == 0
    assert all(math.isnan(none[m]) for m in ("success_rate", "timeouts", "av_collisions", "mean_time_loss_av"))
    assert none["n_hv"] > 10 and none["throughput_veh_h"] > 0 and not math.isnan(none["mean_time_loss_hv"])
    assert half["episodes_with_avs"] == every["episodes_with_avs"] == 2
    assert 0 < half["n_av"] < every["n_av"] and every["n_hv"] < none["n_hv"]
    assert every["success_rate"] >= 0.9  # SUMO's own driver
    # Each point is an evaluation of its own, on the same seeds.
    episodes = pd.read_csv(out / "points" / "av_penetration=0.5" / "episodes.csv")
    assert list(episodes["seed"]) == [1000, 1001]
    assert episodes["n_av"].mean() == pytest.approx(half["n_av"])
    assert not (out / "points" / "av_penetration=0.5" / "sumo").exists()  # SUMO's files read, not kept
    assert (out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _sweep(out, values: list[float], episodes: int = 1):
    axes = [("av_penetration", values)]
    definition = {"policy": "sumo", "scenario": "crossing", "episodes": episodes, "seed": 7, "settings": {}}
    options = {"horizon": 60.0}
    return run_sweep(SumoPolicy, "sumo", "crossing", axes, episodes, 7, out, options, definition, progress=False)


def test_a_second_sweep_skips_the_points_already_in_sweep_csv(tmp_path):
    out = tmp_path / "sweep"
    table, _ = _sweep(out, [0.0, 1.0])
    first = table.read_text()
    # Gone, so that a point run again would show: the second call must not evaluate it.
    (out / "points" / "av_penetration=0.0" / "episodes.csv").unlink()
    _sweep(out, [0.0, 0.5, 1.0])
    rows = pd.read_csv(table)
    assert table.read_text().startswith(first)  # the earlier rows stay as they were
    assert list(rows["av_penetration"]) == [0.0, 1.0, 0.5]  # one new row
    assert not (out / "points" / "av_penetration=0.0" / "episodes.csv").exists()
    assert (out / "points" / "av_penetration=0.5" / "episodes.csv").exists()
    with pytest.raises(UserError, match="holds a sweep with other settings: episodes 1 \\(now 2\\)"):
        _sweep(out, [0.0], episodes=2)


def test_episodes_without_avs_have_no_av_figures_and_standard_errors_need_two_episodes():
    def episode(n_av: int, success: float, timeouts: int) -> dict:
        metrics = {m: 1.0 for m in METRICS if m != "conflicts_below_ttc"}
        return {**metrics, "n_av": n_av, "success_rate": success, "timeouts": timeouts}

    row = point_row([episode(0, math.nan, 0), episode(4, 0.5, 1), episode(2, 1.0, 0)], [3, 1, 2])
    assert row["episodes_with_avs"] == 2
    assert row["success_rate"] == 0.75 and row["success_rate_se"] == pytest.approx(0.25)
    assert row["timeouts"] == 0.5  # over the two episodes with AVs, not 1/3
    assert row["conflicts_below_ttc"] == 2.0 and row["conflicts_below_ttc_se"] == pytest.approx(1 / math.sqrt(3))
    alone = point_row([episode(0, math.nan, 0)], [0])
    assert math.isnan(alone["success_rate"]) and math.isnan(alone["timeouts"]) and math.isnan(alone["n_hv_se"])


def test_bad_grids_are_refused_in_one_line():
    with pytest.raises(UserError, match="unknown setting"):
        parse_grid(["av_share=0,1"], {})
    with pytest.raises(UserError, match="given twice"):
        parse_grid(["demand_scale=1", "demand_scale=2"], {})
    with pytest.raises(UserError, match="given twice"):
        parse_grid(["demand_scale=1,2"], {"demand_scale": 1.5})
    with pytest.raises(UserError, match="KEY=VALUE1,VALUE2"):
        parse_grid(["av_penetration="], {})
    assert parse_grid(["av_penetration=0,0.5", "av_type=av"], {}) == [
        ("av_penetration", [0, 0.5]),
        ("av_type", ["av"]),
    ]
    # A point's AV share replaces a checkpoint's (or --set's) av_count.
    assert point_options({"av_count": 4, "horizon": 60}, {"av_penetration": 0.5}) == {
        "horizon": 60,
        "av_penetration": 0.5,
    }
    done = cli("sweep", "--grid", "av_penetration=0,2", "--out", "/nonexistent/sweep")
    assert done.returncode == 2 and done.stderr.strip() == "error: option av_penetration=2 must be a number from 0 to 1"
