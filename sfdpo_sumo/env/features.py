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


def driving_features(progress_m: np.ndarray, accel: np.ndarray, previous_accel: np.ndarray, decel: float,
                     near: Neighbourhood, neighbour_speed: np.ndarray, neighbour_accel: np.ndarray,
                     ego_speed: np.ndarray, ttc_threshold: float, dt: float) -> np.ndarray:
    """Features of agents still driving after the step (no collision, no arrival)."""
    b = np.zeros((len(progress_m), len(FEATURES)))
    b[:, INDEX["progress"]] = progress_m / PROGRESS_SCALE
    jerk = (accel - previous_accel) / dt
    b[:, INDEX["comfort"]] = -COMFORT_RATE * dt * ((accel / decel) ** 2 + 0.5 * (jerk / decel) ** 2)
    min_ttc = near.ttc.min(axis=1, initial=np.inf)
    b[:, INDEX["safety"]] = -TTC_RATE * dt * np.clip(1.0 - min_ttc / ttc_threshold, 0.0, 1.0)
    braking = np.clip((-neighbour_accel - HARD_BRAKING) / BRAKING_SCALE, 0.0, 1.0) * near.yields_to_ego
    b[:, INDEX["courtesy"]] = -COURTESY_RATE * dt * braking.max(axis=1, initial=0.0)
    count = near.present.sum(axis=1)
    mean_speed = (neighbour_speed * near.present).sum(axis=1) / np.maximum(count, 1)
    b[:, INDEX["harmony"]] = np.where(count > 0, -HARMONY_RATE * dt * np.abs(ego_speed - mean_speed) / 20.0, 0.0)
    return b


def terminal_features(progress_m: np.ndarray, arrived: np.ndarray, collided: np.ndarray) -> np.ndarray:
    """Features of agents whose trip ended in this step."""
    b = np.zeros((len(progress_m), len(FEATURES)))
    b[:, INDEX["progress"]] = progress_m / PROGRESS_SCALE
    b[:, INDEX["goal"]] = arrived.astype(float)
    b[:, INDEX["safety"]] = -COLLISION_PENALTY * collided.astype(float)
    return b
