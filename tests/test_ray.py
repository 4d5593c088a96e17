"""The Ray backend: the same run folder as the local backend, the same first batch for the same
seed, and a killed Ray worker replaced while training goes on."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
from conftest import REPO


def _train(out, backend: str, steps: int, *extra: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "sfdpo_sumo",
        "train",
        "--algo",
        "ippo",
        "--steps",
        str(steps),
        "--workers",
        "2",
        "--steps-per-iteration",
        "1000",
        "--backend",
        backend,
        "--out",
        str(out),
        "--validation-episodes",
        "2",  # not the default 20: validation is not what this test is about
        *extra,
    ]


@pytest.mark.slow
def test_ray_backend_matches_local_and_survives_a_killed_worker(tmp_path):
    pytest.importorskip("ray", reason="the Ray backend is an optional extra: pip install -e '.[ray]'")
    local, ray_run = tmp_path / "local", tmp_path / "ray"
    assert subprocess.run(_train(local, "local", 1000), cwd=REPO, capture_output=True).returncode == 0
    process = subprocess.Popen(
        _train(ray_run, "ray", 3000), cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    deadline = time.time() + 600  # a guard, not a timing: Ray starts slowly on a loaded machine (300 s was too short)
    while not ((ray_run / "progress.csv").exists() and len(pd.read_csv(ray_run / "progress.csv")) >= 1):
        assert process.poll() is None and time.time() < deadline, (
            process.stderr.read()[-2000:] if process.poll() is not None else "timeout"
        )
        time.sleep(0.5)
    pids = [int(p) for p in re.findall(r"worker \d+ started \(pid (\d+)", (ray_run / "train.log").read_text())]
    os.kill(pids[0], signal.SIGKILL)
    assert process.wait(timeout=600) == 0, process.stderr.read()[-2000:]

    for name in (
        "config.json",
        "progress.csv",
        "checkpoints/latest.pt",
        "checkpoints/best.pt",
        "plots/learning_curves.png",
    ):
        assert (ray_run / name).is_file(), name
    progress = pd.read_csv(ray_run / "progress.csv")
    assert progress["env_steps"].iloc[-1] >= 3000
    assert "replaced" in (ray_run / "train.log").read_text()
    # Same seed, same tasks: the first iteration's batch is the same on both backends.
    first_local, first_ray = pd.read_csv(local / "progress.csv").iloc[0], progress.iloc[0]
    for column in ("env_steps", "agent_steps", "episodes", "success_rate", "collisions", "reward_mean"):
        assert first_local[column] == pytest.approx(first_ray[column], rel=1e-6), column


def test_without_ray_the_backend_says_how_to_install(monkeypatch):
    from sfdpo_sumo.errors import UserError
    from sfdpo_sumo.train import ray_workers

    monkeypatch.setitem(sys.modules, "ray", None)  # as if Ray were not installed
    with pytest.raises(UserError, match=r"pip install -e '\.\[ray\]'"):
        ray_workers._import_ray()
