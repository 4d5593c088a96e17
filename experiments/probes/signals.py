"""Forensics at traffic lights: where and why AVs stand, which red runs happen, what deadlocks hold.

    python experiments/probes/signals.py CHECKPOINT|sumo [--scenario corridor] [--episodes 20]
        [--seed 7000] [--set K=V ...]

For every AV trip on development traffic it follows each decision: the light of the movement the AV
approaches (green / yellow / red), its distance to the line, its speed, and, with the shield, the
go-now PET the shield holds it for. It prints
- each red run: the light at the read before and after the entry, the AV's speed there, the trip's end;
- each timeout: where the AV stood (junction, distance to the line), its light, for how long, and
  whether the shield held it (go-now PET under shield_pet) while its own light was green;
- each deadlock: its junction, members (AV / HV), their lights and distances;
- the share of decisions at a green light on which the shield held an AV.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from sfdpo_sumo import make_env
from sfdpo_sumo.env.driving_env import SumoDrivingEnv
from sfdpo_sumo.policies import SumoPolicy
from sfdpo_sumo.sim.sumo_codes import GREEN, RED, YELLOW
from sfdpo_sumo.train.checkpoint_policy import CheckpointPolicy

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # experiments/: the seed sets
from seed_sets import refuse_test_seeds  # noqa: E402

LIGHT = {GREEN: "green", YELLOW: "yellow", RED: "red", -1: "none"}


def parse_sets(pairs: list[str]) -> dict[str, object]:
    options: dict[str, object] = {}
    for pair in pairs:
        key, value = pair.split("=", 1)
        options[key] = {"true": True, "false": False}.get(value.lower(), value)
        try:
            options[key] = float(value) if "." in value else int(value)
        except ValueError:
            pass
    return options


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy", help="a checkpoint, or 'sumo' for SUMO's driver")
    parser.add_argument("--scenario", default="corridor")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=7000)
    parser.add_argument("--set", nargs="*", default=[], metavar="K=V")
    args = parser.parse_args()
    refuse_test_seeds(args.seed, args.episodes, "signals.py")
    if args.policy == "sumo":
        policy: SumoPolicy | CheckpointPolicy = SumoPolicy()
        options = parse_sets(args.set)
    else:
        policy = CheckpointPolicy(args.policy)
        options = {**policy.env_options, **parse_sets(args.set)}
    env = make_env(args.scenario, seed=args.seed, av_control=policy.av_control, **options)
    forensics = Forensics()
    for episode in range(args.episodes):
        forensics.trace_episode(env, policy, args.seed + episode)
    env.close()
    print(
        f"{args.episodes} episodes, seeds {args.seed}..{args.seed + args.episodes - 1}: "
        f"outcomes {dict(forensics.outcomes)}"
    )
    forensics.report()


class Forensics:
    """What the AVs did at the lights over the episodes traced: red runs (with the AV's state at its
    decision before), timeouts (with its last state), deadlocks and the shield's holds at green."""

    def __init__(self) -> None:
        self.held_at_green = self.decisions_at_green = 0
        self.red_runs: list[dict] = []
        self.timeouts: list[dict] = []
        self.deadlocks: list[dict] = []
        self.outcomes: Counter[str] = Counter()

    def trace_episode(self, env: SumoDrivingEnv, policy: SumoPolicy | CheckpointPolicy, seed: int) -> None:
        observations, _ = env.reset(seed=seed)
        policy.begin_episode(seed)
        last: dict[str, dict] = {}
        while env.agents:
            self._decisions(env, last)
            before = {a: dict(v) for a, v in last.items()}
            observations, _, _, _, infos = env.step(policy.act({a: observations[a] for a in env.agents}))
            after = env.step_state
            for r in after.view.ran_red.tolist():
                vehicle = after.vehicles.ids[r]
                if after.view.is_av[r]:
                    speed = float(after.vehicles.speed[r])
                    self.red_runs.append(
                        {"episode": seed, "av": vehicle, "before": before.get(vehicle), "speed": speed}
                    )
            for agent, info in infos.items():
                if "outcome" in info:
                    self.outcomes[info["outcome"]] += 1
                    if info["outcome"] == "timeout":
                        self.timeouts.append({"episode": seed, "av": agent, **last.get(agent, {})})
        junction_ids = env.network.junction_ids
        for event in env.deadlocks.events:
            self.deadlocks.append(
                {
                    "episode": seed,
                    "junction": junction_ids[event.junction],
                    "start": event.start,
                    "end": event.end,
                    "members": event.vehicles,
                }
            )

    def _decisions(self, env: SumoDrivingEnv, last: dict[str, dict]) -> None:
        """Each deciding AV's state (into `last`), and whether the shield holds it at a green."""
        now, shield_pet = env.step_state, env.settings.shield.pet
        view = now.view
        for agent in env.agents:
            row = now.rows.get(agent)
            if row is None:
                continue
            pet = env.shield.go_pet.get(agent, np.inf)
            light = int(view.signal_state[row])
            if light == GREEN and not view.in_junction[row]:
                self.decisions_at_green += 1
                self.held_at_green += bool(pet < shield_pet and view.dist_to_entry[row] < 60.0)
            last[agent] = {
                "junction": env.network.junction_ids[view.next_junction[row]] if view.next_junction[row] >= 0 else "-",
                "dist": float(view.dist_to_entry[row]),
                "speed": float(now.vehicles.speed[row]),
                "light": LIGHT[light],
                "standing": float(view.standing_for[row]),
                "held": bool(pet < shield_pet),
                "time": now.time,
            }

    def report(self) -> None:
        print(
            f"decisions of AVs approaching a green light: {self.decisions_at_green}, "
            f"shield holding: {self.held_at_green}"
        )
        print(f"\nred runs by AVs: {len(self.red_runs)}")
        for run in self.red_runs[:15]:
            print(f"  seed {run['episode']} {run['av']}: before {run['before']} -> speed {run['speed']:.1f}")
        print(
            f"\ntimeouts: {len(self.timeouts)}; by light: {Counter(t.get('light') for t in self.timeouts)}; "
            f"held by the shield: {sum(t.get('held', False) for t in self.timeouts)}"
        )
        for t in self.timeouts[:15]:
            print(f"  {t}")
        print(f"\ndeadlocks: {len(self.deadlocks)}")
        for d in self.deadlocks[:15]:
            print(f"  {d}")


if __name__ == "__main__":
    main()
