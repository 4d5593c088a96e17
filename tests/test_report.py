"""report, compare and replay on real evaluations: every picture is drawn and not empty."""

from __future__ import annotations

import os

import matplotlib.image
import pandas as pd
import pytest
from conftest import cli, cli_in_process


def _not_empty(path) -> None:
    assert path.is_file() and path.stat().st_size > 5000, path
    image = matplotlib.image.imread(path)
    assert image.std() > 0.01, f"{path} is blank"


@pytest.mark.slow
def test_report_compare_and_replay(tmp_path):
    sumo, random = tmp_path / "sumo", tmp_path / "random"
    for policy, folder in (("sumo", sumo), ("random", random)):
        done = cli_in_process(
            "evaluate", "--policy", policy, "--episodes", "2", "--seed", "7", "--sumo-outputs", "--out", str(folder)
        )
        assert done.returncode == 0, done.stderr[-1500:]
    run = tmp_path / "run"
    assert (
        cli(
            "train",
            "--algo",
            "ippo",
            "--steps",
            "600",
            "--workers",
            "1",
            "--steps-per-iteration",
            "300",
            "--validation-episodes",
            "2",
            "--out",
            str(run),
        ).returncode
        == 0
    )
    assert (
        cli_in_process(
            "evaluate",
            "--checkpoint",
            str(run / "checkpoints" / "latest.pt"),
            "--episodes",
            "1",
            "--out",
            str(run / "eval-heldout"),
        ).returncode
        == 0
    )

    done = cli_in_process("report", str(random))
    assert done.returncode == 0, done.stderr[-1500:]
    for picture in ("paper_metrics.png", "speed_travel_time.png", "time_space.png", "conflict_map.png"):
        _not_empty(random / "report" / picture)
    markdown = (random / "report" / "report.md").read_text()
    assert "conflict_map.png" in markdown and "| random |" in markdown
    assert "| collisions / episode | timeouts / episode |" in markdown  # apart, in every summary

    done = cli_in_process("report", str(run))
    assert done.returncode == 0, done.stderr[-1500:]
    _not_empty(run / "report" / "learning_curves.png")
    _not_empty(run / "report" / "paper_metrics.png")

    runs = tmp_path / "runs"  # several runs side by side: a folder of run folders
    for name in ("seed0", "seed1"):
        (runs / name).mkdir(parents=True)
        (runs / name / "progress.csv").write_text((run / "progress.csv").read_text())
    assert cli_in_process("report", str(runs)).returncode == 0
    _not_empty(runs / "report" / "learning_curves.png")

    done = cli_in_process("compare", str(sumo), str(random), "--out", str(tmp_path / "compare"))
    assert done.returncode == 0, done.stderr[-1500:]
    table = pd.read_csv(tmp_path / "compare" / "comparison.csv")
    assert list(table["policy"]) == ["sumo", "random"] and (table["episodes"] == 2).all()
    _not_empty(tmp_path / "compare" / "comparison.png")

    done = cli_in_process("replay", "--checkpoint", str(run / "checkpoints" / "latest.pt"), "--seed", "7")
    assert done.returncode == 0 and "success_rate=" in done.stdout, done.stderr[-1500:]
    if not os.environ.get("DISPLAY"):
        done = cli_in_process("replay", "--checkpoint", str(run / "checkpoints" / "latest.pt"), "--gui")
        assert done.returncode == 2 and "no display" in done.stderr


def test_report_of_an_empty_folder_is_one_line(tmp_path):
    done = cli("report", str(tmp_path))
    assert done.returncode == 2 and done.stderr.startswith("error: ") and "Traceback" not in done.stderr
