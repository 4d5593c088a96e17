"""What the env costs over bare SUMO, and a digest of everything it returns (docs/performance.md).

    python experiments/probes/env_cost.py [--episodes 30] [--repeats 3] [--digest]
    python experiments/probes/env_cost.py --play 60   # under a profiler: py-spy record ... -- python ...

The bench's env / bare-loop ratio (sfdpo_sumo/bench.py: the bare loop replays the commands the env
episode sent SUMO), timed in CPU seconds of this process rather than wall seconds, so another
process on the cores inflates it less (the bench's `ratio_cpu`); libsumo runs SUMO in this process,
so its time is counted. It swaps the bench's clock rather than reading the bench's own CPU times so
that it runs on commits from before `ratio_cpu` too. Prints, per repeat, the env's and the bare
loop's microseconds per decision and their difference (the env's own overhead). To compare two
states of the code, run it on both, alternately (for instance from a `git worktree` of the older
commit, with `PYTHONPATH` set to it: a script's own folder leads the import path, so the older
commit's package is the one imported. Not so for `python -m sfdpo_sumo ...`, which puts the current
folder first: run it from inside the older commit's folder).

--play N plays N random-action crossing episodes and times nothing: the env's hot loop alone, for
a profiler to sample.

--digest instead prints a SHA-256 of everything the env returns (observations, rewards,
terminations, truncations, infos), its junction records, episode metrics and deadlock events, over
random-action episodes of every bundled network, with and without the safety shield: a change that
promises the same results must leave it as it is.
"""

from __future__ import annotations

import argparse
import hashlib
import time
from typing import Any

import numpy as np

import sfdpo_sumo.bench as bench
from sfdpo_sumo import make_env
from sfdpo_sumo.policies import RandomPolicy, run_episode

SHIELD = {"safety_shield": True, "conflict_zones": True, "shield_inside_foes": True}
DIGEST_SCENARIOS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("crossing", {}),
    ("grid", {}),
    ("crossing-allav", {}),
    ("tjunction", {}),
    ("crossing", SHIELD),
    ("corridor", {}),
)
DIGEST_EPISODES = 3  # per network and setting


def overhead(episodes: int) -> tuple[float, float]:
    """(env, bare loop) CPU microseconds per decision over `episodes` crossing episodes."""
    env = make_env("crossing", seed=0)
    policy = RandomPolicy(0)
    bench._env_episode(env, 0, policy)  # numba compiles (or loads its cache) here, untimed
    bench._recording_kernel(env).stop_recording()
    env_s = raw_s = 0.0
    decisions = 0
    clock = bench.time.perf_counter
    bench.time.perf_counter = time.process_time  # CPU time of this process
    try:
        for episode in range(episodes):
            played = bench._env_episode(env, episode, policy)  # (wall s (here CPU s), sim s, vehicles, agents, ...)
            recording = bench._recording_kernel(env).stop_recording()
            env_s, decisions = env_s + played[0], decisions + len(played[3])
            raw_s += bench._raw_episode(env, episode, recording)[0]
    finally:
        bench.time.perf_counter = clock
        env.close()
    return 1e6 * env_s / decisions, 1e6 * raw_s / decisions


def digest(episodes: int = DIGEST_EPISODES) -> str:
    sha = hashlib.sha256()

    def feed(value: Any) -> None:
        sha.update(np.ascontiguousarray(value).tobytes() if isinstance(value, np.ndarray) else repr(value).encode())

    def feed_agents(*dicts: dict) -> None:
        for agent in sorted(dicts[0]):
            feed(agent)
            for values in dicts:
                value = values.get(agent)
                feed(sorted((k, str(v)) for k, v in value.items()) if isinstance(value, dict) else value)

    for scenario, options in DIGEST_SCENARIOS:
        env = make_env(scenario, seed=0, **options)
        policy = RandomPolicy(0)
        for seed in range(episodes):
            observations, infos = env.reset(seed=seed)
            feed_agents(observations, infos)
            while env.agents:
                observations, rewards, terminations, truncations, infos = env.step(
                    policy.act({a: observations[a] for a in env.agents})
                )
                feed_agents(observations, rewards, terminations, truncations, infos)
            feed(env.junction_records())
            feed(env.episode_metrics())
            feed([(e.junction, e.start, e.vehicles, e.end) for e in env.deadlocks.events])
        env.close()
    return sha.hexdigest()


def play(episodes: int) -> None:
    env = make_env("crossing", seed=0)
    policy = RandomPolicy(0)
    try:
        for seed in range(episodes):
            run_episode(env, policy, seed)
    finally:
        env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=30, help="crossing episodes per repeat")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--digest", action="store_true", help="print the digest of the env's results instead")
    parser.add_argument("--play", type=int, default=0, metavar="N", help="play N episodes, timing nothing")
    args = parser.parse_args()
    if args.digest:
        print(digest())
        return
    if args.play:
        play(args.play)
        return
    for repeat in range(args.repeats):
        env_us, raw_us = overhead(args.episodes)
        print(
            f"repeat {repeat}: env {env_us:.0f} us per decision, bare loop {raw_us:.0f}, "
            f"overhead {env_us - raw_us:.0f}, ratio {env_us / raw_us:.3f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
