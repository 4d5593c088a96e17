"""Episode metrics from vehicle records: the paper's three, made precise (docs/environment.md, Episode
metrics; every column in docs/outputs.md).

- success_rate: AVs that reached the end of their route without collision / AVs that entered.
- disparity_ratio: highest over lowest AV mean speed (distance driven / time in network). An AV that
  never moved would make it infinite; mean speeds are floored at 0.1 m/s (SUMO's standing
  threshold), so such an episode reads as a large, finite ratio.
- deadlocks: events counted by sim.deadlock.DeadlockDetector; standoffs by sim.standoff.StandoffDetector,
  av_standoffs those of them that hold an AV.
- persona_disparity: the highest over the lowest persona's mean travel-time index (travel time / the
  route's free-flow time) of its arrived AVs: 1.0 when every persona is as fast, whatever the routes.
- av_hv_disparity: the AVs' mean travel-time index over the HVs' on the same movements (from and to
  edge), weighted by the AVs on each: above 1.0 the AVs are slower than the HVs beside them.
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
    records: list[dict],
    deadlocks: int,
    collisions: int,
    sim_time: float,
    shield_interventions: int = 0,
    standoffs: int = 0,
    av_standoffs: int = 0,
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
        "standoffs": int(standoffs),
        "av_standoffs": int(av_standoffs),
        "persona_disparity": persona_disparity(arrived_avs),
        "av_hv_disparity": av_hv_disparity(arrived_avs, [r for r in hvs if r["outcome"] == "arrived"]),
    }


def _index(records: list[dict]) -> list[float]:
    return [r["travel_time_index"] for r in records if np.isfinite(r.get("travel_time_index", np.nan))]


def persona_disparity(arrived_avs: list[dict]) -> float:
    """Highest over lowest persona mean travel-time index (nan: fewer than two personas arrived)."""
    by_persona: dict[str, list[dict]] = {}
    for record in arrived_avs:
        by_persona.setdefault(record.get("persona", ""), []).append(record)
    means = [np.mean(values) for values in map(_index, by_persona.values()) if values]
    return float(max(means) / min(means)) if len(means) >= 2 else float("nan")


def av_hv_disparity(arrived_avs: list[dict], arrived_hvs: list[dict]) -> float:
    """AVs' mean travel-time index over HVs' on the same movements, weighted by AVs (nan: no shared one)."""

    def movement(r: dict) -> tuple:
        return r.get("from_edge"), r.get("to_edge")

    hv_index: dict[tuple, list[float]] = {}
    for record in arrived_hvs:
        hv_index.setdefault(movement(record), []).extend(_index([record]))
    ratios, weights = [], []
    # Sorted: a set of strings iterates in an order that changes from one process to the next
    # (hash randomisation), and the weighted average's last digits with it.
    for key in sorted({movement(r) for r in arrived_avs}, key=str):
        av = _index([r for r in arrived_avs if movement(r) == key])
        if av and hv_index.get(key):
            ratios.append(np.mean(av) / np.mean(hv_index[key]))
            weights.append(len(av))
    return float(np.average(ratios, weights=weights)) if ratios else float("nan")
