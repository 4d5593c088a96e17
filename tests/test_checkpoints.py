"""Checkpoints are data, not code: read with weights_only=True; a crafted one is refused in one line
and runs nothing; the committed policies load and evaluate."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from conftest import REPO, cli

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.metrics.manifest import committed_policies
from sfdpo_sumo.train.checkpoint import load_checkpoint

COMMITTED = committed_policies(REPO / "experiments" / "results")


class _Trap:
    """Unpickling this calls open(target, "w"): a file appears if the loader runs what it reads."""

    def __init__(self, target: Path) -> None:
        self.target = target

    def __reduce__(self):
        return (open, (str(self.target), "w"))


def _crafted(tmp_path: Path) -> tuple[Path, Path]:
    target = tmp_path / "created-by-the-checkpoint.txt"
    checkpoint = tmp_path / "crafted.pt"
    good = torch.load(COMMITTED[0], map_location="cpu", weights_only=True)
    torch.save({**good, "config": {**good["config"], "algo": _Trap(target)}}, checkpoint)
    assert not target.exists()
    return checkpoint, target


def test_a_crafted_checkpoint_is_refused_and_runs_nothing(tmp_path):
    checkpoint, target = _crafted(tmp_path)
    with pytest.raises(UserError, match="refused checkpoint") as error:
        load_checkpoint(checkpoint)
    assert "io.open" in str(error.value) and "\n" not in str(error.value)
    assert not target.exists()

    done = cli("evaluate", "--checkpoint", str(checkpoint), "--episodes", "1", "--out", str(tmp_path / "eval"))
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: refused checkpoint"), done.stderr
    assert not target.exists()
    assert not (tmp_path / "eval" / "episodes.csv").exists()


def test_a_file_that_is_no_checkpoint_is_one_line(tmp_path):
    path = tmp_path / "notes.pt"
    path.write_text("not a checkpoint")
    with pytest.raises(UserError, match="cannot read checkpoint"):
        load_checkpoint(path)
    torch.save([1, 2, 3], path)
    with pytest.raises(UserError, match="not a checkpoint's dict"):
        load_checkpoint(path)


@pytest.mark.skipif(not COMMITTED, reason="no committed policies in this checkout")
def test_every_committed_policy_loads_as_data():
    for path in COMMITTED:
        state = load_checkpoint(path)
        assert {"config", "actor", "obs_dim"} <= set(state), path
        assert isinstance(state["config"]["algo"], str)


@pytest.mark.skipif(not COMMITTED, reason="no committed policies in this checkout")
def test_a_committed_policy_evaluates(tmp_path):
    sfdpo = next(p for p in COMMITTED if p.parent.parent.name == "sfdpo")
    done = cli("evaluate", "--checkpoint", str(sfdpo), "--episodes", "1", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "episodes.csv").is_file()


@pytest.mark.skipif(not COMMITTED, reason="no committed policies in this checkout")
def test_the_manifest_lists_every_committed_run_with_the_hashes_of_its_files():
    """experiments/results/manifest.csv is what the runners wrote: one row per final policy, and the
    sha256 of each policy and evaluation as they are in the tree."""
    import csv

    from sfdpo_sumo.metrics.manifest import manifest_row

    root = REPO / "experiments" / "results"
    with open(root / "manifest.csv", newline="") as handle:
        listed = {row["run"]: row for row in csv.DictReader(handle)}
    assert set(listed) == {p.parent.relative_to(root).as_posix() for p in COMMITTED}
    for path in COMMITTED:
        row = {k: str(v) for k, v in manifest_row(path, root).items()}
        assert listed[row["run"]] == row, row["run"]


@pytest.mark.skipif(not COMMITTED, reason="no committed policies in this checkout")
def test_no_committed_policy_was_trained_with_a_retired_knob_at_another_value():
    """Every committed policy evaluates with today's code: its settings pass the retired keys' table."""
    from sfdpo_sumo.retired import RETIRED_ALGO_CONFIG, RETIRED_SETTINGS, without_retired

    for path in COMMITTED:
        config = load_checkpoint(path)["config"]
        without_retired(config.get("env_options", {}), RETIRED_SETTINGS, str(path))
        without_retired(config.get("algo_config", {}), RETIRED_ALGO_CONFIG, str(path))
