"""`run_episode` plays one whole episode for any `Policy`: evaluate, replay and the probes use it."""

from __future__ import annotations

from sfdpo_sumo import make_env
from sfdpo_sumo.policies import REFERENCE_POLICIES, RandomPolicy, run_episode


def test_run_episode_plays_every_decision_of_the_episode_and_shows_each_one():
    env = make_env("crossing", av_count=3)
    seen: list[tuple[set, set, set]] = []
    try:
        run_episode(
            env, RandomPolicy(0), 7000, lambda obs, actions, infos: seen.append((set(obs), set(actions), set(infos)))
        )
        assert not env.agents and env.episode_metrics()["n_av"] == 3
    finally:
        env.close()
    assert len(seen) > 5
    assert all(observed == acted for observed, acted, _ in seen)  # an action for every agent observed
    ended = set().union(*(infos for *_, infos in seen))
    assert {f"av_{i}" for i in range(3)} <= ended


def test_the_same_seed_plays_the_same_episode_for_every_reference_policy():
    for name, make in REFERENCE_POLICIES.items():
        metrics = []
        for _ in range(2):
            env = make_env("crossing", av_count=2, av_control=make().av_control)
            try:
                run_episode(env, make(), 7001)
                metrics.append(env.episode_metrics())
            finally:
                env.close()
        assert metrics[0] == metrics[1], name
