"""Reward features B(o, u) (paper eq. 1), one row per agent per decision.

Objective: progress, comfort, safety, goal. Subjective (social): courtesy, harmony. Each is scaled
so that unit weights give a sensible reward: a whole trip of progress is worth about 3, reaching the
goal 1, and comfort, courtesy and harmony are small per-step costs. The reward is persona_weights . B.

A collision is worth -5 in the safety feature, so that with the personas' safety weights (4 to 8) a
crash costs 20-40, several times a whole trip's progress and goal (about 5): the reward's price of
risk. At -1 it cost about one trip, and trained policies settled at ~10 % collisions (measured on the
crossing, IPPO and SFDPO alike), the rate at which taking the gap paid off.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sfdpo_sumo.env.neighbourhood import Neighbourhood
from sfdpo_sumo.scenario import FEATURES

PROGRESS_SCALE = 100.0  # m of route per unit of progress
COLLISION_PENALTY = 5.0  # safety feature on the step of a collision
# Per-second rates, multiplied by the decision interval, so the decision rate does not change the task.
COMFORT_RATE = 0.04  # per s at full braking
TTC_RATE = 0.1  # per s at TTC 0 (below the threshold, linear in TTC)
COURTESY_RATE = 0.1  # per s while a neighbour that yields to ego brakes at its full decel
HARMONY_RATE = 0.04  # per s at a 20 m/s speed difference to the neighbours' mean
HARD_BRAKING = 0.5  # m/s^2: decelerations milder than this are ordinary driving, not forced
BRAKING_SCALE = 4.5  # m/s^2, a passenger car's comfortable decel
INDEX = {name: i for i, name in enumerate(FEATURES)}
N_FEATURES = len(FEATURES)
PROGRESS, COMFORT, SAFETY, COURTESY, HARMONY = (
    INDEX[f] for f in ("progress", "comfort", "safety", "courtesy", "harmony")
)


def driving_features(
    rows: np.ndarray,
    progress_m: np.ndarray,
    accel: np.ndarray,
    previous_accel: np.ndarray,
    speed: np.ndarray,
    decel: float,
    near: Neighbourhood,
    ttc_threshold: float,
    dt: float,
) -> np.ndarray:
    """Features of agents still driving after the step (no collision, no arrival): the agents at
    `rows` of the read's per-vehicle arrays (progress, accel, previous accel, speed), their
    neighbours at `near.rows`. The compiled pass indexes the arrays itself: after a SUMO step each
    numpy call costs several times its warm cost (env/junction_statistics.py)."""
    return _driving_features(
        rows,
        progress_m,
        accel,
        previous_accel,
        speed,
        float(decel),
        near.rows,
        near.ttc,
        near.leader_ttc,
        near.yields_to_ego,
        near.present,
        float(ttc_threshold),
        float(dt),
    )


@njit(cache=True)
def _driving_features(
    rows,
    progress_m,
    accel,
    previous_accel,
    speed,
    decel,
    neighbour_rows,
    ttc,
    leader_ttc,
    yields_to_ego,
    present,
    ttc_threshold,
    dt,
):
    a, k = ttc.shape
    b = np.zeros((a, N_FEATURES))
    for i in range(a):
        r = rows[i]
        b[i, PROGRESS] = progress_m[r] / PROGRESS_SCALE
        jerk = (accel[r] - previous_accel[r]) / dt
        b[i, COMFORT] = -COMFORT_RATE * dt * ((accel[r] / decel) ** 2 + 0.5 * (jerk / decel) ** 2)
        min_ttc, braking, speed_sum, count = leader_ttc[i], 0.0, 0.0, 0
        for slot in range(k):
            other = max(neighbour_rows[i, slot], 0)  # an empty slot (-1) reads row 0, and uses none of it
            min_ttc = min(min_ttc, ttc[i, slot])
            if yields_to_ego[i, slot]:  # hard braking of a neighbour that gives way to ego
                braking = max(braking, min(max((-accel[other] - HARD_BRAKING) / BRAKING_SCALE, 0.0), 1.0))
            if present[i, slot]:
                speed_sum += speed[other]
                count += 1
        b[i, SAFETY] = -TTC_RATE * dt * min(max(1.0 - min_ttc / ttc_threshold, 0.0), 1.0)
        b[i, COURTESY] = -COURTESY_RATE * dt * braking
        if count > 0:
            b[i, HARMONY] = -HARMONY_RATE * dt * abs(speed[r] - speed_sum / count) / 20.0
    return b


def terminal_features(
    progress_m: np.ndarray, arrived: np.ndarray, collided: np.ndarray, collision_penalty: float = COLLISION_PENALTY
) -> np.ndarray:
    """Features of agents whose trip ended in this step."""
    b = np.zeros((len(progress_m), len(FEATURES)))
    b[:, INDEX["progress"]] = progress_m / PROGRESS_SCALE
    b[:, INDEX["goal"]] = arrived.astype(float)
    b[:, INDEX["safety"]] = -collision_penalty * collided.astype(float)
    return b
