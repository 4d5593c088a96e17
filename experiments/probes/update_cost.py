"""What one learner update costs, per method and variant, on one real batch (docs/performance.md).

    python experiments/probes/update_cost.py [--scenario crossing-allav] [--repeats 3]

Plays one batch of 2,000 env steps with a fresh SFDPO policy (one worker's env, no training), then
times one `update` of a fresh learner on it for each variant below, the variants interleaved
`--repeats` times so that machine noise hits them alike, and prints the fastest time of each. Every
variant starts from the same seed, so the variants that promise the same arithmetic (Adam's
`foreach`) are also checked for the same weights after the update, bit for bit. Settings: each
method's tuned config (experiments/table1/configs/<method>.toml).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
import tomllib
from pathlib import Path

import numpy as np
import torch

from sfdpo_sumo import make_env
from sfdpo_sumo.algos import make_algorithm
from sfdpo_sumo.scenario import FEATURES, N_OBJECTIVE
from sfdpo_sumo.train.rollout import to_batch
from sfdpo_sumo.train.worker_tasks import Task, WorkerSpec, build_worker, run_task

CONFIGS = Path(__file__).resolve().parents[1] / "table1" / "configs"

# (label, method, torch threads, Adam foreach, passes: None = the tuned epochs)
VARIANTS = (
    ("sfdpo", "sfdpo", 1, False, None),
    ("sfdpo, Adam foreach", "sfdpo", 1, True, None),
    ("sfdpo, 2 threads", "sfdpo", 2, False, None),
    ("sfdpo, 6 passes", "sfdpo", 1, False, 6),
    ("ippo", "ippo", 1, False, None),
    ("ippo, Adam foreach", "ippo", 1, True, None),
    ("copo", "copo", 1, False, None),
    ("copo, 6 passes", "copo", 1, False, 6),
)


def tuned(method: str) -> dict:
    path = CONFIGS / f"{method}.toml"
    return tomllib.loads(path.read_text())["algo_config"] if path.exists() else {}


def one_update(batch, obs_dim: int, method: str, threads: int, foreach: bool, passes: int | None):
    torch.set_num_threads(threads)
    settings = tuned(method) | ({"epochs": passes} if passes else {})
    algo = make_algorithm(method, obs_dim, len(FEATURES), N_OBJECTIVE, seed=0, **settings)
    for optimizer in algo.optimizers.values():
        for group in optimizer.param_groups:
            group["foreach"] = foreach
    if algo.context_dim != batch.context.shape[1]:  # SFDPO's weights noise; CoPO draws its own LCF angles
        angles = algo.sample_context(len(batch.logp), np.random.default_rng(1))
        batch = dataclasses.replace(batch, context=torch.as_tensor(angles, dtype=torch.float32))
    start = time.perf_counter()
    algo.update(batch)
    seconds = time.perf_counter() - start
    weights = torch.cat([p.detach().flatten() for p in algo.policy.parameters()])
    return seconds, weights


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="crossing-allav")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    probe = make_env(args.scenario)
    obs_dim = probe.obs_size
    probe.close()
    spec = WorkerSpec(args.scenario, {}, "sfdpo", tuned("sfdpo"), obs_dim, len(FEATURES), N_OBJECTIVE)
    env, actor = build_worker(0, spec)
    episodes, _ = run_task(env, actor, Task(actor.actor_state_dict(), 2000, 1000, 1))
    env.close()
    batch = to_batch(episodes)
    print(f"{args.scenario}: one batch of {len(batch.logp)} agent-steps ({len(episodes)} episodes)")
    times: dict[str, list[float]] = {label: [] for label, *_ in VARIANTS}
    weights: dict[str, torch.Tensor] = {}
    for _ in range(args.repeats):
        for label, method, threads, foreach, passes in VARIANTS:
            seconds, weights[label] = one_update(batch, obs_dim, method, threads, foreach, passes)
            times[label].append(seconds)
    print(f"| variant | update (s), fastest of {args.repeats} | against its method's plain update | same weights |")
    print("|---|---|---|---|")
    for label, method, *_ in VARIANTS:
        plain = min(times[method])
        same = "yes" if torch.equal(weights[label], weights[method]) else "no"
        print(f"| {label} | {min(times[label]):.2f} | {min(times[label]) / plain:.2f} | {same} |")


if __name__ == "__main__":
    main()
