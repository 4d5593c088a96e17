"""How fast rollout workers sample, and what overlapping sampling with the update would buy
(docs/performance.md).

    python experiments/probes/sampling.py worker [--algo sfdpo] [--repeats 3]
    python experiments/probes/sampling.py overlap [--algo sfdpo] [--iterations 6] [--repeats 2]
    python experiments/probes/sampling.py digest

`worker`: one rollout worker's env and algorithm in this process (`build_worker`, `run_task`, as a
training worker runs them), a fresh policy, 4,000 env steps of the crossing: agent-steps per second
of wall time, per repeat, and where a decision's time went (env.step, acting: `act` and the
compiled sampler, reset, the rest), timed in place with perf_counter around each call.

`overlap`: two worker processes and a fresh learner on the crossing, `--iterations` iterations of
the trainer's default 2,000 env steps, timed two ways, alternately: "serial" as the trainer runs
(sample with both workers, then update while they wait) and "overlapped" (the workers sample the
next batch, with the weights from before the update, while the learner updates on this one: every
batch one update stale, as the trainer's `--overlap-sampling` had it from ba46ef0 until it was
retired; commit 58ede15 still has it, and docs/performance.md gives its real runs' times). This
probe overlaps on its own, without the trainer's flag. Prints agent-steps per second of wall time
and the seconds spent in updates.

`digest`: a SHA-256 of every array of 18 fixed-seed rollouts on the crossing (`play_episode`: IPPO,
CoPO and SFDPO, each with fresh weights, traffic seeds 0-2, sampled and mean actions): a change to
acting that promises the same numbers must leave it as it is.
"""

from __future__ import annotations

import argparse
import hashlib
import time
from typing import Any

import numpy as np
import torch

from sfdpo_sumo import make_env
from sfdpo_sumo.algos import Algorithm, make_algorithm
from sfdpo_sumo.scenario import FEATURES, N_OBJECTIVE
from sfdpo_sumo.train.rollout import play_episode, to_batch
from sfdpo_sumo.train.worker_tasks import Task, WorkerSpec, build_worker, run_task
from sfdpo_sumo.train.workers import make_pool

try:
    from sfdpo_sumo.algos.compiled_policy import CompiledSampler
except ImportError:  # an older commit under comparison
    CompiledSampler = None  # type: ignore[assignment,misc]

SCENARIO = "crossing"


def _spec(algo: str) -> WorkerSpec:
    probe = make_env(SCENARIO)
    obs_dim = probe.obs_size
    probe.close()
    return WorkerSpec(SCENARIO, {}, algo, {}, obs_dim, len(FEATURES), N_OBJECTIVE)


def _timed(owner: object, name: str, totals: dict[str, float]) -> None:
    """Replace owner.name by a wrapper that adds each call's wall time to totals[name]."""
    call = getattr(owner, name)

    def timed(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            return call(*args, **kwargs)
        finally:
            totals[name] += time.perf_counter() - start

    setattr(owner, name, timed)


def worker(algo: str, repeats: int) -> None:
    env, algorithm = build_worker(0, _spec(algo))
    actor = algorithm.actor_state_dict()
    run_task(env, algorithm, Task(actor, 200, 10, 0))  # numba's first calls, untimed
    totals: dict[str, float] = dict.fromkeys(("step", "act", "reset", "__call__"), 0.0)
    _timed(env, "step", totals)
    _timed(env, "reset", totals)
    _timed(algorithm, "act", totals)
    if CompiledSampler is not None:  # sampled actions (commits from before it: act alone)
        _timed(CompiledSampler, "__call__", totals)
    for repeat in range(repeats):
        totals.update(dict.fromkeys(totals, 0.0))
        episodes, wall = run_task(env, algorithm, Task(actor, 4000, 1000, 0))
        decisions = sum(e.env_steps for e in episodes)
        parts = {"env.step": totals["step"], "act": totals["act"] + totals["__call__"], "env.reset": totals["reset"]}
        parts["rest"] = wall - sum(parts.values())
        split = ", ".join(f"{name} {1e6 * seconds / decisions:.0f}" for name, seconds in parts.items())
        rate = sum(e.agent_steps for e in episodes) / wall
        per_decision = sum(e.agent_steps for e in episodes) / decisions
        print(
            f"repeat {repeat}: {rate:.0f} agent-steps/s ({per_decision:.2f} agents per decision); "
            f"us per decision: {split}",
            flush=True,
        )
    env.close()


def overlap(algo: str, iterations: int, repeats: int) -> None:
    torch.set_num_threads(1)  # the trainer's learner_threads on 2 cores with 2 workers
    spec = _spec(algo)
    pool = make_pool(spec, 2)

    def tasks(learner: Algorithm, iteration: int) -> list[Task]:
        actor = learner.actor_state_dict()
        return [Task(actor, 1000, 1_000_000 + (iteration * 2 + w) * 1000, iteration * 101 + w) for w in range(2)]

    try:
        for _ in range(repeats):
            for mode in ("serial", "overlapped"):
                learner = make_algorithm(algo, spec.obs_dim, len(FEATURES), N_OBJECTIVE, seed=0)
                pool.collect(tasks(learner, 0))  # the workers' first episodes (numba's first calls), untimed
                agent_steps, update_s, start = 0, 0.0, time.perf_counter()
                if mode == "overlapped":
                    pool.submit(tasks(learner, 0))
                for iteration in range(iterations):
                    if mode == "serial":
                        episodes, _ = pool.collect(tasks(learner, iteration))
                    else:
                        episodes, _ = pool.gather()
                        if iteration + 1 < iterations:
                            pool.submit(tasks(learner, iteration + 1))  # the weights before this update
                    agent_steps += sum(e.agent_steps for e in episodes)
                    update_start = time.perf_counter()
                    learner.update(to_batch(episodes))
                    update_s += time.perf_counter() - update_start
                wall = time.perf_counter() - start
                print(
                    f"{mode:10s} {agent_steps / wall:6.0f} agent-steps/s, updates {update_s:.1f} of {wall:.1f} s",
                    flush=True,
                )
    finally:
        pool.close()


def digest() -> str:
    torch.set_num_threads(1)
    sha = hashlib.sha256()
    env = make_env(SCENARIO)
    try:
        for algo in ("ippo", "copo", "sfdpo"):
            algorithm = make_algorithm(algo, env.obs_size, len(FEATURES), N_OBJECTIVE, seed=0)
            algorithm.generator.manual_seed(5)
            rng = np.random.default_rng(5)
            for seed in range(3):
                for deterministic in (False, True):
                    episode = play_episode(env, algorithm, seed=seed, rng=rng, deterministic=deterministic)
                    for name in sorted(episode.arrays):
                        sha.update(np.ascontiguousarray(episode.arrays[name]).tobytes())
    finally:
        env.close()
    return sha.hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("what", choices=("worker", "overlap", "digest"))
    parser.add_argument("--algo", default="sfdpo", choices=("ippo", "copo", "sfdpo"))
    parser.add_argument("--iterations", type=int, default=6)
    parser.add_argument("--repeats", type=int, default=None, help="default: 3 (worker), 2 (overlap)")
    args = parser.parse_args()
    if args.what == "digest":
        print(digest())
    elif args.what == "worker":
        worker(args.algo, args.repeats or 3)
    else:
        overlap(args.algo, args.iterations, args.repeats or 2)


if __name__ == "__main__":
    main()
