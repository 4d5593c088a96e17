"""The tools around training, without training: the bench's record and replay, compare, a checkpoint
acting as a policy, and the learning-curve figures (the fast tier's share of what the slow tests
reach only through a trained run)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import torch

from sfdpo_sumo import make_env
from sfdpo_sumo.algos import make_algorithm
from sfdpo_sumo.errors import UserError
from sfdpo_sumo.metrics.compare import METRICS, compare
from sfdpo_sumo.metrics.plots import learning_curves
from sfdpo_sumo.policies import RandomPolicy
from sfdpo_sumo.scenario import FEATURES, N_OBJECTIVE
from sfdpo_sumo.train.checkpoint import load_checkpoint, save_checkpoint
from sfdpo_sumo.train.checkpoint_policy import ACTING_THREADS, CheckpointPolicy


def test_bench_replay_reproduces_the_recorded_traffic() -> None:
    from sfdpo_sumo.bench import _bare_replays, _env_episode, _raw_episode

    env = make_env("crossing", seed=0, horizon=60.0, av_depart_window=(0.0, 20.0))
    try:
        wall, sim, vehicles, agents, cpu = _env_episode(env, 3, RandomPolicy(0))
        recording = env.kernel.stop_recording()
        raw_wall, raw_sim, counts, raw_cpu = _raw_episode(env, 3, recording)
    finally:
        env.close()
    assert wall > 0 and sim == pytest.approx(raw_sim) and raw_wall > 0 and cpu > 0 and raw_cpu > 0
    assert len(recording) == len(vehicles) and max(agents) > 0
    assert counts == vehicles  # the same SUMO commands give the same vehicles at every decision
    # The bound's replays around the training run: the same recording on a fresh env
    replay_wall, replayed = _bare_replays(
        "crossing", 3, {"horizon": 60.0, "av_depart_window": (0.0, 20.0)}, [recording]
    )
    assert replay_wall > 0 and replayed == vehicles


def test_bench_growth_in_agents_counts_agents_and_their_decisions(monkeypatch) -> None:
    from sfdpo_sumo import bench

    monkeypatch.setattr(bench, "GROWTH_AV_COUNTS", (4, 12))
    rows = bench._growth_agents(str(bench._growth_network()), 0, 40.0, {"vehicles_per_hour": 600.0})
    assert [r["av_count"] for r in rows] == [4, 12]
    assert 0 < rows[0]["agents_mean"] < rows[1]["agents_mean"] <= 12
    for row in rows:  # the cost per agent-decision is the cost per decision over the agents in it
        assert row["vehicles_mean"] >= row["agents_mean"]
        assert row["us_per_agent_decision"] * 1e-6 * row["agents_mean"] == pytest.approx(row["s_per_decision"])


@pytest.mark.slow
def test_bench_train_end_to_end_splits_the_run_time() -> None:
    from sfdpo_sumo.bench import _train_end_to_end

    result = _train_end_to_end("crossing", {}, workers=2, steps=4000)  # two iterations, validation in the last
    assert result["train_e2e_iterations"] == 1 and result["train_e2e_agent_steps_per_s"] > 0
    split = result["train_time_split"]
    assert split["sample_s"] > 0 and split["update_s"] > 0 and split["validate_s"] > 0
    assert split["other_s"] == pytest.approx(1.0 - split["sample_s"] - split["update_s"] - split["validate_s"])
    assert split["other_s"] > -0.01  # the parts are within the iteration's wall time (rounded to ms)


def _evaluation(folder, policy: str, seeds: list[int], success: list[float]) -> None:
    folder.mkdir()
    rows = {"seed": seeds, "policy": policy, "success_rate": success}
    rows |= {metric: np.arange(len(seeds), dtype=float) for metric in METRICS if metric not in rows}
    pd.DataFrame(rows).to_csv(folder / "episodes.csv", index=False)


def test_compare_takes_the_common_seeds(tmp_path) -> None:
    _evaluation(tmp_path / "a", "ippo", [1, 2, 3], [1.0, 0.5, 0.0])
    _evaluation(tmp_path / "b", "sumo", [2, 3, 4, 5], [0.25, 0.75, 1.0, 1.0])
    csv_path, figure_path = compare([tmp_path / "a", tmp_path / "b"], tmp_path / "out")
    table = pd.read_csv(csv_path)
    assert list(table["policy"]) == ["ippo", "sumo"] and list(table["episodes"]) == [2, 2]  # seeds 2 and 3
    assert table["success_rate_mean"].tolist() == [0.25, 0.5]
    assert {"collisions_mean", "timeouts_mean"} <= set(table.columns)
    assert table["success_rate_std"].tolist() == [0.25, 0.25]
    assert figure_path.stat().st_size > 5000
    with pytest.raises(UserError, match="at least two"):
        compare([tmp_path / "a"], tmp_path / "out")
    _evaluation(tmp_path / "c", "random", [9], [0.0])
    with pytest.raises(UserError, match="share no traffic seed"):
        compare([tmp_path / "a", tmp_path / "c"], tmp_path / "out")


def test_a_checkpoint_acts_with_its_mean_action(tmp_path) -> None:
    env = make_env("crossing", seed=0)
    try:
        observations, _ = env.reset(seed=5)
        obs_size = env.obs_size
    finally:
        env.close()
    algorithm = make_algorithm("copo", obs_size, len(FEATURES), N_OBJECTIVE, seed=1)
    path = tmp_path / "checkpoints" / "latest.pt"
    save_checkpoint(path, {"config": {"algo": "copo"}, "obs_dim": obs_size, "actor": algorithm.actor_state_dict()})
    assert not path.with_suffix(".pt.tmp").exists()
    machine_threads = torch.get_num_threads()
    torch.set_num_threads(1)  # as on a one-core machine: acting still takes the pinned count
    policy = CheckpointPolicy(path, seed=0)
    assert torch.get_num_threads() == ACTING_THREADS
    torch.set_num_threads(machine_threads)
    policy.begin_episode(5)
    first = policy.act(observations)
    policy.begin_episode(5)
    again = policy.act(observations)
    assert set(first) == set(observations) and first
    for agent, action in first.items():
        assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)
        np.testing.assert_array_equal(action, again[agent])  # mean action, contexts from the traffic seed
    assert policy.act({}) == {}
    # Saved before the pinned settings existed: the linear encoding, no shield, no zones, the shield's stop at the line.
    legacy = {
        "gap_encoding": "linear",
        "safety_shield": False,
        "conflict_zones": False,
        "shield_stop_margin": 0.0,
        "shield_inside_foes": False,
        "shield_coordination": False,
        "shield_lane_choice": False,
        "shield_pet": 1.0,
        "shield_permissive_turns": False,
        "shield_red_timing": False,
        "shield_speed_gain": False,
        "shield_lane_yield": False,
    }
    assert policy.env_options == legacy
    save_checkpoint(
        path,
        {
            "config": {"algo": "copo", "env_options": {"gap_encoding": "tanh"}},
            "obs_dim": obs_size,
            "actor": algorithm.actor_state_dict(),
        },
    )
    pinned = CheckpointPolicy(path, seed=0).env_options
    assert pinned == {**legacy, "gap_encoding": "tanh"}
    with pytest.raises(ValueError, match="neighbours setting"):
        policy.act({"av_0": np.zeros(obs_size + 1, np.float32)})
    with pytest.raises(UserError, match="no checkpoint"):
        load_checkpoint(tmp_path / "missing.pt")
    (tmp_path / "bad.pt").write_text("not a checkpoint")
    with pytest.raises(UserError, match="cannot read checkpoint"):
        load_checkpoint(tmp_path / "bad.pt")


def test_learning_curves_draw_the_runs_side_by_side(tmp_path) -> None:
    progress = pd.DataFrame(
        {
            "env_steps": [1000, 2000, 3000],
            "success_rate": [0.1, 0.4, 0.6],
            "disparity_ratio": [3.0, 2.0, 1.5],
            "deadlocks": [1.0, 0.5, 0.0],
            "collisions": [2.0, 1.0, 1.0],
            "policy_loss": [0.1, 0.05, 0.02],
            "entropy": [2.8, 2.6, 2.5],
        }
    )
    progress.to_csv(tmp_path / "a.csv", index=False)
    progress.assign(success_rate=[0.2, 0.3, 0.9]).to_csv(tmp_path / "b.csv", index=False)
    path = learning_curves(tmp_path / "a.csv", tmp_path / "one", title="one run")
    assert path.stat().st_size > 5000 and (tmp_path / "one" / "losses.png").stat().st_size > 5000
    both = learning_curves({"a": tmp_path / "a.csv", "b": tmp_path / "b.csv"}, tmp_path / "two")
    assert both.stat().st_size > 5000


def test_a_new_runs_recorded_settings_load_for_evaluation_and_an_old_runs_are_refused():
    """What a new run records (its preset, the pinned settings, the retired ones at their value left)
    goes through CheckpointPolicy into a scenario; a run from before the retired keys were recorded
    read them at their old values, and is refused in one line."""
    from sfdpo_sumo.scenario import load_scenario
    from sfdpo_sumo.train.trainer import preset_options, recorded_options

    for preset in ("shield", "bare"):
        recorded = recorded_options("crossing", preset_options(preset, {}))
        assert recorded["gap_encoding"] == "tanh" and recorded["shield_stop_margin"] == 0.5
        assert recorded["safety_shield"] is (preset == "shield")
        load_scenario("crossing", **recorded)  # no refusal
    assert preset_options("shield", {"safety_shield": False}) == {"safety_shield": False}
    resumed_old = recorded_options("crossing", {"gap_encoding": "linear"}, resume=True)
    with pytest.raises(UserError, match="gap_encoding='linear' was retired"):
        load_scenario("crossing", **resumed_old)
