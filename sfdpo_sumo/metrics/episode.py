"""Episode metrics from vehicle records: the paper's three, made precise (docs/environment.md, Episode
metrics; every column in docs/outputs.md).

- success_rate: AVs that reached the end of their route without collision / AVs that entered.
- disparity_ratio: highest over lowest AV mean speed (distance driven / time in network). An AV that
  never moved would make it infinite; mean speeds are floored at 0.1 m/s (SUMO's standing
  threshold), so such an episode reads as a large, finite ratio.
- deadlocks: events counted by sim.deadlock.DeadlockDetector.
"""

from __future__ import annotations

import numpy as np

MIN_MEAN_SPEED = 0.1  # m/s
# The per-episode figures every summary shows (training progress, compare, report), in this order.
HEADLINE_METRICS = (
    "success_rate",
    "disparity_ratio",
    "deadlocks",
    "collisions",
    "timeouts",
    "mean_travel_time_av",
    "mean_travel_time_hv",
)


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values else float("nan")


def episode_metrics(
    records: list[dict], deadlocks: int, collisions: int, sim_time: float, shield_interventions: int = 0
) -> dict[str, float]:
    avs = [r for r in records if r["kind"] == "av"]
    hvs = [r for r in records if r["kind"] == "hv"]
    arrived_avs = [r for r in avs if r["outcome"] == "arrived"]
    speeds = [max(r["mean_speed"], MIN_MEAN_SPEED) for r in avs]
    arrived = [r for r in records if r["outcome"] == "arrived"]
    return {
        "success_rate": len(arrived_avs) / len(avs) if avs else float("nan"),
        "disparity_ratio": max(speeds) / min(speeds) if speeds else float("nan"),
        "deadlocks": int(deadlocks),
        "collisions": int(collisions),
        "av_collisions": sum(r["outcome"] == "collision" for r in avs),
        "timeouts": sum(r["outcome"] == "timeout" for r in avs),
        "n_av": len(avs),
        "n_hv": len(hvs),
        "mean_travel_time_av": _mean([r["travel_time"] for r in arrived_avs]),
        "mean_travel_time_hv": _mean([r["travel_time"] for r in hvs if r["outcome"] == "arrived"]),
        "mean_time_loss_av": _mean([r["time_loss"] for r in arrived_avs]),
        "mean_time_loss_hv": _mean([r["time_loss"] for r in hvs if r["outcome"] == "arrived"]),
        "mean_waiting_time_av": _mean([r["waiting_time"] for r in arrived_avs]),
        "mean_waiting_time_hv": _mean([r["waiting_time"] for r in hvs if r["outcome"] == "arrived"]),
        "mean_speed_av": _mean([r["mean_speed"] for r in avs]),
        "red_light_violations": sum(r.get("red_light_violations", 0) for r in avs),
        "throughput_veh_h": len(arrived) / sim_time * 3600.0 if sim_time > 0 else 0.0,
        "sim_time": float(sim_time),
        "shield_interventions": int(shield_interventions),
    }
