"""How often a policy forces its way into priority traffic, and how often that ends in a crash.

    python experiments/probes/forcing.py CHECKPOINT [--episodes 60] [--seed 7000] [--set K=V ...]

A trip *forces* when, at some decision before the junction, the AV could still stop before the line
(stop margin above 2 m), even full acceleration would meet a vehicle it must give way to (go-now
PET below -0.5 s), and it chose to accelerate. Prints the forced and other trips, each with its
crash rate, and the last decisions of the first crashed trips. Uses the env's own observation
fields (sfdpo_sumo/env/observations.py), undoing their tanh.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from sfdpo_sumo import make_env
from sfdpo_sumo.env import observations as layout
from sfdpo_sumo.policies import run_episode
from sfdpo_sumo.train.checkpoint_policy import CheckpointPolicy

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # experiments/: the seed sets
from seed_sets import refuse_test_seeds  # noqa: E402

FIELDS = ("speed", "dist_to_entry", "stop_margin", "yield_go_pet", "in_junction")


def decode(obs: np.ndarray) -> dict[str, float]:
    """Stop margin (m) and go-now PET with priority traffic (s) from an observation row."""
    margin, pet = float(obs[layout.EGO["stop_margin"]]), float(obs[layout.EGO["yield_go_pet"]])
    margin = layout.MARGIN_TANH_SCALE * math.atanh(min(max(margin, -0.999999), 0.999999))
    pet = layout.PET_TANH_SCALE * math.atanh(min(max(pet, -0.999999), 0.999999))
    return {
        "stop_margin": margin,
        "yield_go_pet": pet,
        "in_junction": float(obs[layout.EGO["in_junction"]]),
        "speed": float(obs[layout.EGO["speed"]]) * layout.SPEED_SCALE,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path)
    parser.add_argument("--episodes", type=int, default=60)
    parser.add_argument("--seed", type=int, default=7000)
    parser.add_argument("--set", nargs="*", default=[], help="env options K=V, as for evaluate")
    args = parser.parse_args()
    refuse_test_seeds(args.seed, args.episodes, "forcing.py")
    policy = CheckpointPolicy(args.checkpoint)
    options = {**policy.env_options, **dict(item.split("=", 1) for item in args.set)}
    env = make_env("crossing", seed=args.seed, **options)
    trips: list[tuple[bool, bool, list]] = []  # (forced, crashed, decisions)
    decisions: dict[str, list] = {}

    def record(observations: dict, actions: dict, infos: dict) -> None:
        for agent, obs in observations.items():
            decisions.setdefault(agent, []).append({**decode(obs), "throttle": actions[agent][0]})
        for agent, info in infos.items():
            if "outcome" in info:
                steps = decisions.get(agent, [])
                forced = any(
                    d["stop_margin"] > 2.0 and d["yield_go_pet"] < -0.5 and d["throttle"] > 0 and not d["in_junction"]
                    for d in steps
                )
                trips.append((forced, info["outcome"] == "collision", steps))

    for seed in range(args.seed, args.seed + args.episodes):
        decisions.clear()
        run_episode(env, policy, seed, on_decision=record)
    env.close()
    forced = [t for t in trips if t[0]]
    other = [t for t in trips if not t[0]]
    for name, group in (("forced", forced), ("other", other)):
        crashes = sum(t[1] for t in group)
        print(
            f"{name}: {len(group)} trips ({len(group) / max(len(trips), 1):.1%}), {crashes} crashed "
            f"({crashes / max(len(group), 1):.1%})"
        )
    for _, _, steps in [t for t in trips if t[1]][:3]:
        print("a crashed trip, last decisions:", [{k: round(v, 1) for k, v in d.items()} for d in steps[-4:]])


if __name__ == "__main__":
    main()
