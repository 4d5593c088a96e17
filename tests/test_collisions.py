"""collisions.csv against SUMO's own collision-output file: AVs at full throttle on the crossing run into
HVs ahead of them (rear-end) and into crossing traffic, AVs and HVs, inside the junction."""

from __future__ import annotations

import tempfile
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import REPO

from sfdpo_sumo.evaluate import evaluate
from sfdpo_sumo.metrics.collisions import crash_kind
from sfdpo_sumo.metrics.report import build_report

SEED, EPISODES = 3, 2  # traffic seeds 3 and 4: two rear-ends and two junction crashes, AV-AV among them
SETTINGS = {"av_count": 6, "av_depart_window": (0.0, 10.0), "horizon": 35.0}
NET = REPO / "networks" / "crossing" / "crossing.net.xml"


class FullThrottle:
    av_control = "learner"

    def begin_episode(self, seed: int) -> None:
        pass

    def act(self, observations):
        return {a: np.array([1.0, 0.0], np.float32) for a in observations}


@pytest.fixture(scope="module")
def evaluations(tmp_path_factory):
    """The same episodes evaluated twice: with SUMO's files kept, and without (collision files in a
    scratch folder that must be gone afterwards)."""
    kept, plain = tmp_path_factory.mktemp("kept"), tmp_path_factory.mktemp("plain")
    scratch_root = tmp_path_factory.mktemp("tmp")
    evaluate(
        FullThrottle(), "throttle", "crossing", EPISODES, SEED, kept, progress=False, sumo_outputs=True, **SETTINGS
    )
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(tempfile, "tempdir", str(scratch_root))
        evaluate(FullThrottle(), "throttle", "crossing", EPISODES, SEED, plain, progress=False, **SETTINGS)
    return kept, plain, scratch_root


def _read(folder: Path) -> pd.DataFrame:
    return pd.read_csv(folder / "collisions.csv", keep_default_na=False)


def _sumo_file(kept: Path, seed: int, kind: str) -> Path:
    return next((kept / "sumo").glob(f"pid*_seed{seed}.{kind}.xml"))


def _fcd_lanes(path: Path) -> dict[tuple[str, str], str]:
    """(time as SUMO writes it, vehicle) -> lane, from SUMO's fcd output."""
    return {
        (step.get("time"), vehicle.get("id")): vehicle.get("lane")
        for step in ElementTree.parse(path).getroot().iter("timestep")
        for vehicle in step.iter("vehicle")
    }


def test_collisions_csv_rows_are_sumos_collision_output(evaluations):
    kept, plain, scratch_root = evaluations
    table = _read(kept)
    episodes = pd.read_csv(kept / "episodes.csv")
    vehicles = pd.read_csv(kept / "vehicles.csv")
    for episode in range(EPISODES):
        xml = [
            c.attrib
            for c in ElementTree.parse(_sumo_file(kept, SEED + episode, "collisions")).getroot().iter("collision")
        ]
        ours = table[table["episode"] == episode]
        assert len(ours) == len(xml)
        assert list(ours["collider"]) == [c["collider"] for c in xml]
        assert list(ours["victim"]) == [c["victim"] for c in xml]
        assert list(ours["type"]) == [c["type"] for c in xml]
        assert np.allclose(ours["time"], [float(c["time"]) for c in xml])
        # The env removes both vehicles itself (collision.action warn): SUMO still wrote every pair,
        # the same pairs libsumo reported to the env, each vehicle ended with outcome collision...
        assert episodes.loc[episode, "collisions"] == len({frozenset((c["collider"], c["victim"])) for c in xml})
        crashed = vehicles[(vehicles["episode"] == episode)].set_index("vehicle_id")
        last_seen = {vehicle: float(time) for time, vehicle in _fcd_lanes(_sumo_file(kept, SEED + episode, "fcd"))}
        for c in xml:
            for vehicle in (c["collider"], c["victim"]):
                assert crashed.loc[vehicle, "outcome"] == "collision"
                # ...and was gone from the network within one decision (1 s) of the crash.
                assert last_seen[vehicle] <= float(c["time"]) + 1.0 + 1e-6
    # Without --sumo-outputs: the same rows, from a scratch file that is removed afterwards.
    pd.testing.assert_frame_equal(_read(plain), table)
    assert not any(scratch_root.iterdir())
    assert not (plain / "sumo").exists()


def test_crash_kinds_junctions_and_right_of_way(evaluations):
    kept, _, _ = evaluations
    table = _read(kept)
    connections = {c.get("via"): c for c in ElementTree.parse(NET).getroot().iter("connection") if c.get("via")}
    assert {"junction", "rear-end"} <= set(table["kind"])
    assert {("av", "av"), ("av", "hv")} <= set(zip(table["collider_kind"], table["victim_kind"]))
    checked_right_of_way = 0
    for episode, rows in table.groupby("episode"):
        lanes = _fcd_lanes(_sumo_file(kept, SEED + episode, "fcd"))
        for row in rows.itertuples():
            at = f"{row.time:.2f}"
            collider_lane, victim_lane = lanes[(at, row.collider)], lanes[(at, row.victim)]
            assert collider_lane == row.lane  # SUMO places a crash at the collider's front
            if row.lane.startswith(":"):
                assert (row.kind, row.junction, row.type) == ("junction", "C", "junction")
                # Independent of the right-of-way matrix: a priority link ("M") against one that
                # must yield ("m"), as the vehicles' internal lanes at the crash say.
                states = connections.get(collider_lane), connections.get(victim_lane)
                if None not in states and {s.get("state") for s in states} == {"M", "m"}:
                    expected = "collider" if states[0].get("state") == "M" else "victim"
                    assert row.right_of_way == expected
                    checked_right_of_way += 1
            else:
                assert (row.kind, row.junction, row.right_of_way) == ("rear-end", "", "")
                assert row.type == "collision" and victim_lane == row.lane  # both on one lane
    assert checked_right_of_way >= 1


def test_crash_kind_follows_sumos_types():
    assert crash_kind("junction", True, False) == "junction"
    assert crash_kind("collision", False, True) == "rear-end"
    assert crash_kind("collision", False, False) == "other"
    assert crash_kind("side", False, True) == "lane change"
    assert crash_kind("frontal", False, True) == "head-on"
    assert crash_kind("crossing", True, False) == "pedestrian"


def test_report_draws_the_crash_map_and_kinds(evaluations):
    _, plain, _ = evaluations
    markdown = build_report(plain).read_text()
    crash_map = plain / "report" / "crash_map.png"
    assert crash_map.stat().st_size > 5000
    assert "crash_map.png" in markdown
    assert "| collider-victim | junction | rear-end | lane change | all |" in markdown
    table = _read(plain)
    av_hv = table[(table["collider_kind"] == "av") & (table["victim_kind"] == "hv")]
    junction, rear_end = (int((av_hv["kind"] == kind).sum()) for kind in ("junction", "rear-end"))
    assert f"| AV-HV | {junction} | {rear_end} | 0 | {len(av_hv)} |" in markdown
