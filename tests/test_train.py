"""Training from the CLI on real SUMO: all three methods, checkpoints that evaluate, fault tolerance,
SIGINT and SIGKILL + --resume."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from conftest import REPO, cli, cli_in_process

from sfdpo_sumo import make_env
from sfdpo_sumo.algos import make_algorithm
from sfdpo_sumo.scenario import FEATURES, N_OBJECTIVE, PINNED_SETTINGS, SETTINGS_PRESETS, load_scenario
from sfdpo_sumo.scenario.settings import AT_LIGHTS_ONLY
from sfdpo_sumo.train.rollout import play_episode, to_batch


def _train_command(out: Path, algo: str, steps: int, *extra: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "sfdpo_sumo",
        "train",
        "--algo",
        algo,
        "--steps",
        str(steps),
        "--workers",
        "2",
        "--steps-per-iteration",
        "1000",
        "--out",
        str(out),
        # Two validation episodes, not the default 20 (8,000 env steps, more than these runs train):
        # a test that is about validation says its own.
        "--validation-episodes",
        "2",
        *extra,
    ]


def _progress(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / "progress.csv")


def _tensorboard_scalars(folder: Path) -> dict[str, list[tuple[int, float]]]:
    """Every scalar in the folder's event files, as TensorBoard shows them: (step, value) per tag."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    accumulator = EventAccumulator(str(folder), size_guidance={"scalars": 0})  # 0: keep them all
    accumulator.Reload()
    return {tag: [(e.step, e.value) for e in accumulator.Scalars(tag)] for tag in accumulator.Tags()["scalars"]}


def _assert_tensorboard_is_progress(out: Path) -> None:
    """The run folder's event files hold progress.csv's columns, at step env_steps, with its values."""
    assert list(out.glob("events.out.tfevents.*")), "no TensorBoard event file beside progress.csv"
    scalars = _tensorboard_scalars(out)
    progress = _progress(out)
    for column in progress.columns:
        written = progress[column].notna()
        if not written.any():
            continue  # a column with no value (NaN in every row) has nothing to draw
        assert column in scalars, f"{column} missing from the TensorBoard scalars"
        steps, values = zip(*scalars[column])
        assert list(steps) == progress.loc[written, "env_steps"].tolist(), column
        expected = progress.loc[written, column].to_numpy(float)
        np.testing.assert_allclose(values, expected, rtol=1e-5, atol=1e-5, err_msg=column)


def _wait_for_rows(out: Path, rows: int, process: subprocess.Popen, timeout: float = 300) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        assert process.poll() is None, process.stderr.read() if process.stderr else "trainer exited early"
        if (out / "progress.csv").exists() and len(_progress(out)) >= rows:
            return
        time.sleep(0.2)
    raise AssertionError(f"no {rows} progress rows within {timeout} s")


def test_rollout_batch_from_real_episode_is_valid():
    env = make_env("crossing")
    try:
        for name in ("ippo", "copo", "sfdpo"):
            algorithm = make_algorithm(name, env.obs_size, len(FEATURES), N_OBJECTIVE, seed=0)
            episode = play_episode(env, algorithm, seed=7, rng=np.random.default_rng(0))
            batch = to_batch([episode])
            batch.validate(env.obs_size, len(FEATURES), algorithm.context_dim)
            assert episode.agent_steps == len(batch) and episode.metrics["n_av"] > 0
            assert float(batch.done.sum()) == episode.metrics["n_av"]  # every trajectory ends
    finally:
        env.close()


def test_the_acting_context_a_rollout_makes_once_per_agent_holds_for_its_whole_episode():
    """play_episode makes each agent's `acting_context` (SFDPO: Omega's weights) once, when the agent
    appears: every decision of its trajectory would have made the same, and the log-probs the
    rollout recorded are those of the plain acting path (which makes it at every decision)."""
    env = make_env("crossing")
    try:
        for name in ("ippo", "copo", "sfdpo"):
            algorithm = make_algorithm(name, env.obs_size, len(FEATURES), N_OBJECTIVE, seed=0)
            for deterministic in (False, True):
                episode = play_episode(
                    env, algorithm, seed=7, rng=np.random.default_rng(0), deterministic=deterministic
                )
                obs, context, actions = (episode.arrays[k] for k in ("obs", "context", "actions"))
                traj = episode.arrays["traj_id"]
                made = algorithm.acting_context(obs, context, deterministic)
                first_row = np.searchsorted(traj, traj)  # trajectories are contiguous and time-ordered
                np.testing.assert_array_equal(made, made[first_row], err_msg=name)
                if not deterministic:  # (mean actions' log-probs train nothing)
                    plain = algorithm.log_prob(obs, context, actions)
                    np.testing.assert_allclose(episode.arrays["logp"], plain, rtol=1e-5, atol=1e-5, err_msg=name)
    finally:
        env.close()


# A fixed-seed CoPO rollout (sums and absolute sums of its arrays), recorded before the env's state,
# its named layouts and the CLI were refactored (issue 15), again when left turns became one
# movement through both internal pieces (observations, features and groups of left-turners and
# their foes changed), and again when sampled actions moved to the compiled sampler with its own
# noise (algos/compiled_policy.py): the same seed must still give them.
RECORDED_ROLLOUT = {
    "obs": ((141, 107), 2674.8401459862944, 3342.693070878042),
    "context": ((141, 1), -10.607323467731476, 15.62662011384964),
    "actions": ((141, 2), 3.739377503748983, 82.45637576887384),
    "logp": ((141,), -40.29794815182686, 88.66870865225792),
    "features": ((141, 6), -11.691181626360049, 20.932354806936928),
    "persona_w": ((141, 6), 1754.5000007748604, 1754.5000007748604),
    "free_flow": ((141, 6), 13.534899979829788, 13.534899979829788),
    "done": ((141,), 4.0, 4.0),
    "traj_id": ((141,), 232.0, 232.0),
    "step_id": ((141,), 2980.0, 2980.0),
    "neighbours": ((141, 1), 2853.0, 3051.0),
    "group": ((141, 4), 18524.0, 19122.0),
}


def test_a_fixed_seed_rollout_gives_the_recorded_arrays(one_torch_thread):
    env = make_env("crossing", av_count=4, horizon=45.0, av_depart_window=(0.0, 10.0))
    try:
        algorithm = make_algorithm("copo", env.obs_size, len(FEATURES), N_OBJECTIVE, seed=0)
        algorithm.generator.manual_seed(5)
        episode = play_episode(env, algorithm, seed=11, rng=np.random.default_rng(5))
    finally:
        env.close()
    assert set(episode.arrays) == set(RECORDED_ROLLOUT) and episode.env_steps == 44
    for name, (shape, total, magnitude) in RECORDED_ROLLOUT.items():
        values = episode.arrays[name].astype(np.float64)
        assert values.shape == shape, name
        np.testing.assert_allclose([values.sum(), np.abs(values).sum()], [total, magnitude], rtol=1e-6, err_msg=name)
    assert (episode.metrics["n_av"], episode.metrics["n_hv"], episode.metrics["collisions"]) == (4, 8, 1)


def test_learner_threads_share_the_usable_cores_with_the_workers():
    from sfdpo_sumo.train.trainer import learner_threads, usable_cores

    assert 1 <= usable_cores() <= (os.cpu_count() or 1)
    assert learner_threads(2, cores=2) == 1  # never none
    assert learner_threads(2, cores=16) == 5 and learner_threads(1, cores=8) == 4
    assert learner_threads(3) == max(1, usable_cores() // 4)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ippo", "copo", "sfdpo"])
def test_each_method_trains_3000_steps_and_its_checkpoint_evaluates(tmp_path, algo):
    out = tmp_path / algo
    done = subprocess.run(
        _train_command(out, algo, 3000, "--validate-every", "2", "--validation-episodes", "4"),
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    progress = _progress(out)
    assert progress["env_steps"].iloc[-1] >= 3000
    assert progress["env_steps"].is_monotonic_increasing
    assert np.isfinite(progress["policy_loss"]).all()
    # best.pt is the first validated policy with the best validation success; only every 2nd iteration
    # (and the last) validates: before the end, the policy that sampled the iteration (validated
    # while the learner updates), at the end the final policy.
    validated = progress.dropna(subset=["val_success_rate"])
    assert validated["iteration"].tolist() == [i for i in progress["iteration"] if i % 2 == 0 or i == len(progress)]
    assert validated["val_updates"].tolist() == [i - 1 for i in validated["iteration"][:-1]] + [len(progress)]
    best = torch.load(out / "checkpoints" / "best.pt", weights_only=True)
    assert best["iteration"] == validated.loc[validated["val_success_rate"].idxmax(), "val_updates"]
    for name in ("config.json", "checkpoints/latest.pt", "checkpoints/best.pt", "plots/learning_curves.png"):
        assert (out / name).is_file(), name
    _assert_tensorboard_is_progress(out)
    # The run pins the observation encoding it trained with (a later default must not change it).
    settings = load_scenario("crossing").settings
    # ... and the settings of the preset it started from (the CLI's default: the shield).
    expected = {**{name: settings.option(name) for name in PINNED_SETTINGS}, **SETTINGS_PRESETS["shield"]}
    for name, value in expected.items():
        assert best["config"]["env_options"][name] == value, name
    assert best["config"]["preset"] == "shield"
    evaluation = tmp_path / f"{algo}-eval"
    done = cli_in_process(
        "evaluate", "--checkpoint", str(out / "checkpoints" / "latest.pt"), "--episodes", "2", "--out", str(evaluation)
    )
    assert done.returncode == 0, done.stderr
    episodes = pd.read_csv(evaluation / "episodes.csv")
    assert len(episodes) == 2 and set(episodes["policy"]) == {algo}
    assert len(pd.read_csv(evaluation / "vehicles.csv")) > 0


@pytest.mark.slow
def test_a_short_shielded_training_on_the_signalised_corridor_runs_no_red_light(tmp_path):
    """SFDPO trained briefly on the corridor with the shield (as `make train` sets it), then evaluated:
    its AVs stop for every red and every amber they can stop for."""
    out = tmp_path / "corridor"
    shield = ("--set", "safety_shield=true", "conflict_zones=true", "shield_inside_foes=true")
    command = [*_train_command(out, "sfdpo", 2000, *shield), "--scenario", "corridor"]
    done = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    evaluation = tmp_path / "eval"
    done = cli_in_process(
        "evaluate", "--checkpoint", str(out / "checkpoints" / "latest.pt"), "--scenario", "corridor",
        "--episodes", "4", "--seed", "7000", "--out", str(evaluation),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    episodes = pd.read_csv(evaluation / "episodes.csv")
    assert len(episodes) == 4 and episodes["n_av"].sum() == 32
    assert episodes["red_light_violations"].sum() == 0


@pytest.mark.slow
def test_validating_during_the_update_leaves_training_unchanged(tmp_path):
    """The workers validate the policy that sampled a batch while the learner updates on it: the run
    learns exactly what it learns with no validation at all (same losses, same final weights)."""
    runs = {}
    for name, extra in (
        ("validated", ("--validate-every", "1", "--validation-episodes", "4")),
        ("none", ("--validation-episodes", "0")),
    ):
        out = tmp_path / name
        done = subprocess.run(
            _train_command(out, "ippo", 2000, *extra), capture_output=True, text=True, cwd=REPO, timeout=600
        )
        assert done.returncode == 0, done.stderr[-2000:]
        runs[name] = (_progress(out), torch.load(out / "checkpoints" / "latest.pt", weights_only=True))
    (validated, with_validation), (plain, without) = runs["validated"], runs["none"]
    assert validated["val_success_rate"].notna().all() and validated["val_updates"].tolist() == [0, 2]
    for column in ("env_steps", "agent_steps", "policy_loss", "value_loss", "success_rate"):
        assert validated[column].tolist() == plain[column].tolist(), column
    for key, weights in without["actor"]["policy"].items():
        assert torch.equal(weights, with_validation["actor"]["policy"][key]), key


@pytest.mark.slow
def test_a_killed_worker_is_replaced_and_training_goes_on(tmp_path):
    out = tmp_path / "run"
    process = subprocess.Popen(
        _train_command(out, "ippo", 3000), cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    _wait_for_rows(out, 1, process)
    pids = [int(p) for p in re.findall(r"worker \d+ started \(pid (\d+)\)", (out / "train.log").read_text())]
    os.kill(pids[0], signal.SIGKILL)
    assert process.wait(timeout=600) == 0, process.stderr.read()[-2000:]
    assert _progress(out)["env_steps"].iloc[-1] >= 3000
    assert "replaced" in (out / "train.log").read_text()


def test_a_scenario_sumo_cannot_load_stops_training_in_one_line(tmp_path):
    """The workers start SUMO, the trainer does not: their error must reach the user, not loop for ever."""
    scenario = tmp_path / "broken"
    shutil.copytree(REPO / "networks" / "crossing", scenario)
    routes = scenario / "crossing.rou.xml"
    routes.write_text(routes.read_text().replace('sigma="0.3"', 'sigma="fast"', 1))
    result = subprocess.run(
        [*_train_command(tmp_path / "run", "ippo", 200), "--scenario", str(scenario)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode != 0
    last_line = result.stderr.strip().splitlines()[-1]
    assert last_line.startswith("error: rollout worker") and "SUMO cannot load the scenario" in last_line, last_line


@pytest.mark.slow
def test_sigkill_then_resume_continues_without_repeated_rows(tmp_path):
    out = tmp_path / "run"
    process = subprocess.Popen(
        _train_command(out, "sfdpo", 4000), cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    _wait_for_rows(out, 2, process)
    process.kill()
    process.wait(timeout=30)
    done = subprocess.run(
        _train_command(out, "sfdpo", 4000, "--resume"), capture_output=True, text=True, cwd=REPO, timeout=600
    )
    assert done.returncode == 0, done.stderr[-2000:]
    steps = _progress(out)["env_steps"]
    assert steps.iloc[-1] >= 4000
    assert (np.diff(steps.to_numpy()) > 0).all(), "env_steps must strictly increase across the resume"
    assert list(_progress(out)["iteration"]) == list(range(1, len(steps) + 1))
    # The resume appended a second event file; rows dropped from progress.csv are purged from it too.
    assert len(list(out.glob("events.out.tfevents.*"))) == 2
    _assert_tensorboard_is_progress(out)


@pytest.mark.slow
def test_sigint_saves_and_exits_cleanly(tmp_path):
    out = tmp_path / "run"
    process = subprocess.Popen(
        _train_command(out, "ippo", 50000), cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    _wait_for_rows(out, 1, process)
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=120) == 130
    stderr = process.stderr.read()
    assert "Traceback" not in stderr and "--resume" in stderr
    assert (out / "checkpoints" / "latest.pt").is_file()


def test_tensorboard_log_keeps_what_a_resume_keeps(tmp_path):
    """Numbers only, NaN left out, only the given columns; a resume purges the steps after its checkpoint."""
    from sfdpo_sumo.metrics.tensorboard_log import TensorBoardLog

    columns = ["env_steps", "success_rate", "val_success_rate", "name"]
    with TensorBoardLog(tmp_path) as log:
        for steps in (1000, 2000, 3000):  # 3000: written after the checkpoint at 2000, then killed
            row = {"env_steps": steps, "success_rate": steps / 1e4, "val_success_rate": float("nan"), "name": "x"}
            log.write({**row, "not_a_column": 1.0}, steps, columns)
    with TensorBoardLog(tmp_path, resumed_at=2000) as log:
        for steps in (2900, 3900):
            log.write({"env_steps": steps, "success_rate": steps / 1e4, "val_success_rate": 0.5}, steps, columns)
    scalars = _tensorboard_scalars(tmp_path)
    assert set(scalars) == {"env_steps", "success_rate", "val_success_rate"}
    assert [step for step, _ in scalars["success_rate"]] == [1000, 2000, 2900, 3900]
    assert [value for _, value in scalars["env_steps"]] == [1000, 2000, 2900, 3900]
    assert scalars["val_success_rate"] == [(2900, 0.5), (3900, 0.5)]


def test_existing_run_needs_resume(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "progress.csv").write_text("iteration,env_steps\n1,10\n")
    done = cli("train", "--algo", "ippo", "--steps", "10", "--out", str(out))
    assert done.returncode == 2 and "--resume" in done.stderr and "Traceback" not in done.stderr


def test_make_train_and_the_cli_start_from_one_preset_which_table1s_shield_rows_are():
    """`python -m sfdpo_sumo train` and `make train` train with the "shield" preset; Table 1's shield
    rows list exactly its settings but the rules that act at lights only, which its crossings have
    none of (crossing-allav's adding shield_coordination), its bare rows none."""
    import re
    import tomllib

    from sfdpo_sumo.train.trainer import TrainConfig

    assert TrainConfig().preset == "shield"
    assert re.search(r"^PRESET \?= shield$", (REPO / "Makefile").read_text(), flags=re.M)
    shield = {k: v for k, v in SETTINGS_PRESETS["shield"].items() if k not in AT_LIGHTS_ONLY}
    assert not load_scenario("crossing").signals.longest_red  # no light: those rules would not act
    defaults = load_scenario("crossing").settings
    for study, extra in (("config.toml", {}), ("config-allav.toml", {"shield_coordination": True})):
        methods = tomllib.loads((REPO / "experiments" / "table1" / study).read_text())["methods"]
        for name, method in methods.items():
            options = method.get("env_options", {})
            # what the row sets beyond the scenario's defaults
            changed = {k: v for k, v in options.items() if defaults.option(k) != v}
            assert changed == ({**shield, **extra} if name.endswith("-shield") else {}), (study, name)
