"""How the one gradient-norm clip of a PPO update splits between the policy and the critics.

    python experiments/probes/grad_norms.py runs/table1/crossing/ippo-s0/checkpoints/latest.pt

Loads a training checkpoint (the learner's whole state: policy, critics, optimiser), plays one batch
of 2,000 env steps with its policy on its own scenario and settings, runs one update on it as the
run would have, and reports, over the update's minibatch steps, the gradient norms of the policy and
of the critics before the clip and the factor by which the clip (`max_grad_norm`, over both together)
scaled the policy's gradient.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

import sfdpo_sumo.algos.ppo as ppo
from sfdpo_sumo.algos import make_algorithm
from sfdpo_sumo.scenario import FEATURES, N_OBJECTIVE
from sfdpo_sumo.train.checkpoint import load_checkpoint
from sfdpo_sumo.train.rollout import to_batch
from sfdpo_sumo.train.worker_tasks import Task, WorkerSpec, build_worker, run_task


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", help="a run's checkpoints/latest.pt or best.pt")
    parser.add_argument("--seed", type=int, default=3000, help="first traffic seed of the batch")
    args = parser.parse_args()
    torch.set_num_threads(1)
    state = load_checkpoint(args.checkpoint)
    config = state["config"]
    spec = WorkerSpec(
        config["scenario"],
        config["env_options"],
        config["algo"],
        config["algo_config"],
        state["obs_dim"],
        len(FEATURES),
        N_OBJECTIVE,
    )
    env, actor = build_worker(0, spec)
    algo = make_algorithm(config["algo"], state["obs_dim"], len(FEATURES), N_OBJECTIVE, seed=0, **config["algo_config"])
    algo.load_state_dict(state["algorithm"])
    episodes, _ = run_task(env, actor, Task(algo.actor_state_dict(), 2000, args.seed, 1))
    env.close()
    batch = to_batch(episodes)

    policy_ids = {id(p) for p in algo.policy.parameters()}
    steps: list[tuple[float, float, float]] = []  # policy norm, critics' norm, factor on the policy
    clip = torch.nn.utils.clip_grad_norm_

    def observed_clip(params, max_norm, *rest, **options):
        params = list(params)
        grads = [(id(p) in policy_ids, p.grad) for p in params if p.grad is not None]
        policy = float(torch.sqrt(sum((g**2).sum() for own, g in grads if own) or torch.zeros(())))
        critics = float(torch.sqrt(sum((g**2).sum() for own, g in grads if not own) or torch.zeros(())))
        total = clip(params, max_norm, *rest, **options)
        if any(id(p) in policy_ids for p in params):  # the PPO step's clip (SFDPO's Omega has its own)
            steps.append((policy, critics, min(1.0, max_norm / (float(total) + 1e-6))))
        return total

    ppo.nn.utils.clip_grad_norm_ = observed_clip  # only this process's update is observed
    algo.update(batch)
    norms = np.array(steps)
    print(f"{args.checkpoint}: one update on {len(batch.logp)} agent-steps, {len(norms)} minibatch steps")
    for label, column in (("policy gradient norm", 0), ("critics' gradient norm", 1), ("clip factor on the policy", 2)):
        values = norms[:, column]
        low, high = np.percentile(values, [10, 90])
        print(f"{label:28s} median {np.median(values):.3f}  10 % {low:.3f}  90 % {high:.3f}")


if __name__ == "__main__":
    main()
