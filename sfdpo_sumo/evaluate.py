"""Run a policy for N episodes and write DIR/episodes.csv and DIR/vehicles.csv.

Episode k uses traffic seed `seed + k`, so two evaluations with the same seed see the same traffic.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

import numpy as np
from tqdm import tqdm

from sfdpo_sumo.metrics.csv_export import CsvAppender


class Policy(Protocol):
    av_control: str

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]: ...


SUMMARY_KEYS = ("success_rate", "disparity_ratio", "deadlocks", "collisions", "timeouts",
                "mean_travel_time_av", "mean_travel_time_hv", "throughput_veh_h")


def evaluate(policy: Policy, policy_name: str, scenario: str, episodes: int, seed: int, out: Path | None,
             progress: bool = True, **options: Any) -> list[dict]:
    from sfdpo_sumo import make_env

    env = make_env(scenario, seed=seed, av_control=policy.av_control, **options)
    episode_csv = CsvAppender(out / "episodes.csv") if out else None
    vehicle_csv = CsvAppender(out / "vehicles.csv") if out else None
    if out:
        for path in (out / "episodes.csv", out / "vehicles.csv"):
            path.unlink(missing_ok=True)  # an evaluation folder holds one evaluation
    rows = []
    try:
        for episode in tqdm(range(episodes), desc=f"evaluate {policy_name}", unit="episode", disable=not progress):
            observations, _ = env.reset(seed=seed + episode)
            if hasattr(policy, "begin_episode"):
                policy.begin_episode(seed + episode)
            while env.agents:
                observations, *_ = env.step(policy.act({a: observations[a] for a in env.agents}))
            row = {"episode": episode, "seed": seed + episode, "policy": policy_name,
                   "scenario": env.scenario.name, **env.episode_metrics()}
            rows.append(row)
            if out:
                episode_csv.append([row])
                vehicle_csv.append({"episode": episode, **record} for record in env.vehicle_records())
    finally:
        env.close()
    return rows


def summary_table(rows: list[dict]) -> str:
    lines = [f"{'metric':<22}{'mean':>10}{'std':>10}"]
    for key in SUMMARY_KEYS:
        values = np.array([r[key] for r in rows], dtype=float)
        values = values[np.isfinite(values)]
        mean = f"{values.mean():.3f}" if values.size else "n/a"
        std = f"{values.std():.3f}" if values.size else "n/a"
        lines.append(f"{key:<22}{mean:>10}{std:>10}")
    return "\n".join(lines)
