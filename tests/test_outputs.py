"""SUMO's own outputs: tripinfo agrees with vehicles.csv, SSM conflicts land in conflicts.csv, every
junction gets its row in junctions.csv."""

from __future__ import annotations

import pandas as pd
import pytest
from conftest import REPO, cli

from sfdpo_sumo.metrics.sumo_outputs import read_tripinfo


def test_evaluation_with_sumo_outputs(tmp_path):
    done = cli(
        "evaluate",
        "--policy",
        "random",
        "--scenario",
        "corridor",
        "--episodes",
        "2",
        "--seed",
        "5",
        "--sumo-outputs",
        "--out",
        str(tmp_path),
    )
    assert done.returncode == 0, done.stderr[-1500:]
    vehicles = pd.read_csv(tmp_path / "vehicles.csv")
    for episode, seed in ((0, 5), (1, 6)):
        files = {
            kind: next((tmp_path / "sumo").glob(f"*seed{seed}.{kind}.xml"))
            for kind in ("tripinfo", "ssm", "fcd", "statistic")
        }
        assert all(path.stat().st_size > 0 for path in files.values())
        trips = read_tripinfo(files["tripinfo"])
        ours = vehicles[vehicles["episode"] == episode].set_index("vehicle_id")
        assert set(ours.index) == set(trips), "every vehicle in vehicles.csv has its tripinfo line and back"
        for vehicle_id, row in ours.iterrows():
            trip = trips[vehicle_id]
            assert abs(row["depart"] - trip["depart"]) <= 0.1 + 1e-6  # within one SUMO step
            assert abs(row["travel_time"] - trip["duration"]) <= 0.1 + 1e-6
            assert abs(row["time_loss"] - trip["timeLoss"]) <= 0.1 + 1e-6
            assert abs(row["waiting_time"] - trip["waitingTime"]) <= 0.1 + 1e-6
            if row["outcome"] == "arrived":
                assert abs(row["arrival"] - trip["arrival"]) <= 0.1 + 1e-6
    conflicts = pd.read_csv(tmp_path / "conflicts.csv")
    assert len(conflicts) > 0 and conflicts["min_ttc"].notna().any()
    assert set(conflicts["ego_kind"].dropna()) <= {"av", "hv"}
    junctions = pd.read_csv(tmp_path / "junctions.csv")
    assert sorted(junctions["junction"].unique()) == ["J1", "J2"]
    assert len(junctions) == 4 and (junctions["crossings"] > 0).all()
    assert junctions["signalised"].all()


def test_fcd_replays_in_sumo_as_the_readme_says(tmp_path):
    import subprocess

    from sfdpo_sumo.sim.backend import sumo_binary

    assert (
        cli(
            "evaluate", "--policy", "sumo", "--episodes", "1", "--seed", "3", "--sumo-outputs", "--out", str(tmp_path)
        ).returncode
        == 0
    )
    fcd = next((tmp_path / "sumo").glob("*.fcd.xml"))
    replayed = tmp_path / "replayed.fcd.xml"
    # The README's sumo-gui command, with sumo (no display here) and an fcd output to look at.
    done = subprocess.run(
        [
            sumo_binary("sumo"),
            "-n",
            "networks/crossing/crossing.net.xml",
            "-a",
            str(tmp_path / "sumo" / "vtypes.add.xml"),
            "--device.fcd-replay.files",
            str(fcd),
            "--step-length",
            "0.1",
            "--end",
            "30",
            "--fcd-output",
            str(replayed),
        ],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert done.returncode == 0, done.stderr
    assert replayed.read_text().count("<vehicle ") > 100


@pytest.mark.slow
def test_an_evaluation_into_an_old_folder_writes_every_column_of_today(tmp_path):
    """Re-evaluating into a folder that holds an evaluation from before a measure existed: the new
    tables carry every column of today, not the old header's."""
    old = tmp_path / "episodes.csv"
    old.write_text("episode,seed,success_rate\n0,5,1.0\n")
    done = cli(
        "evaluate",
        "--policy",
        "sumo",
        "--scenario",
        "crossing",
        "--episodes",
        "1",
        "--seed",
        "5",
        "--out",
        str(tmp_path),
    )
    assert done.returncode == 0, done.stderr[-1500:]
    episodes = pd.read_csv(old)
    assert {"persona_disparity", "av_hv_disparity", "standoffs", "av_standoffs", "red_light_violations"} <= set(
        episodes.columns
    )
    assert len(episodes) == 1
