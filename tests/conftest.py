"""Shared helpers: every test here drives real SUMO through libsumo on the small crossing."""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]


def episode_metrics_of(env, policy, seed: int) -> dict:
    """Play one episode with policy(obs_dict) -> action_dict; return the episode metrics."""
    observations, _ = env.reset(seed=seed)
    while env.agents:
        observations, *_ = env.step(policy({a: observations[a] for a in env.agents}))
    return env.episode_metrics()


def cli(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sfdpo_sumo", *args], capture_output=True, text=True, cwd=cwd, timeout=600
    )


def cli_in_process(*args: str) -> subprocess.CompletedProcess:
    """`cli` without a fresh interpreter (whose imports cost about 4 s a call): the same `main`, its
    exit code, stdout and stderr. For commands that start no worker processes (evaluate, report,
    compare, replay) in tests not about the process boundary; a test of an error's one line uses `cli`."""
    from sfdpo_sumo.cli import main

    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr), contextlib.chdir(REPO):
        code = main(list(args))
    return subprocess.CompletedProcess(list(args), code, stdout.getvalue(), stderr.getvalue())


@pytest.fixture
def one_torch_thread():
    """Tiny tensors: a second thread only adds contention (4x slower on a busy 2-core machine)."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture
def crossing_env():
    from sfdpo_sumo import make_env

    env = make_env("crossing", seed=0)
    yield env
    env.close()


def constant(action: tuple[float, float]):
    return lambda observations: {a: np.array(action, dtype=np.float32) for a in observations}


def crossing_copy(tmp_path: Path, name: str) -> Path:
    """A private copy of the shipped crossing's folder, for tests that edit or break its files."""
    import shutil

    folder = tmp_path / name
    shutil.copytree(REPO / "networks" / "crossing", folder)
    return folder
