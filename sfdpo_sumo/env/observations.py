"""Observations: one flat float32 vector per agent, every entry scaled into [-1, 1].

Layout (names in EGO_FIELDS / NEIGHBOUR_FIELDS): ego state, then K neighbour blocks (nearest
first, zero-padded, with a `present` mask entry), then the agent's persona weights / MAX_WEIGHT.
"""

from __future__ import annotations

import numpy as np

from sfdpo_sumo.env.neighbourhood import Neighbourhood
from sfdpo_sumo.env.traffic import TrafficView
from sfdpo_sumo.scenario import MAX_WEIGHT
from sfdpo_sumo.sim.kernel import VehicleState

SPEED_SCALE = 20.0  # m/s
ACCEL_SCALE = 5.0  # m/s^2
JUNCTION_DISTANCE_SCALE = 100.0  # m

EGO_FIELDS = ("speed", "accel", "lane", "dist_to_entry", "dist_to_exit", "in_junction", "dist_to_goal",
              "turn_left", "turn_straight", "turn_right", "can_change_left", "can_change_right",
              "time_in_network")
NEIGHBOUR_FIELDS = ("forward", "left", "rel_forward_speed", "rel_left_speed", "heading_cos", "heading_sin",
                    "is_av", "dist_to_entry", "conflict", "present")
EGO = {name: i for i, name in enumerate(EGO_FIELDS)}
NEIGHBOURS_START = len(EGO_FIELDS)


def observation_size(k: int, n_features: int) -> int:
    return len(EGO_FIELDS) + k * len(NEIGHBOUR_FIELDS) + n_features


def build_observations(state: VehicleState, view: TrafficView, rows: np.ndarray, near: Neighbourhood,
                       weights: np.ndarray, max_lanes: int, radius: float, max_time: float,
                       time_in_network: np.ndarray, route_length: np.ndarray) -> np.ndarray:
    a = len(rows)
    lane = state.lane_index[rows]
    mask = view.lane_mask[rows]
    direction = view.direction[rows]
    ego = np.stack([  # in EGO_FIELDS order
        state.speed[rows] / SPEED_SCALE,
        state.accel[rows] / ACCEL_SCALE,
        lane / max(max_lanes - 1, 1),
        np.minimum(view.dist_to_entry[rows] / JUNCTION_DISTANCE_SCALE, 1.0),
        np.minimum(view.dist_to_exit[rows] / JUNCTION_DISTANCE_SCALE, 1.0),
        view.in_junction[rows],
        view.dist_to_goal[rows] / np.maximum(route_length, 1.0),
        direction == 0,
        direction == 1,
        direction == 2,
        (mask >> (lane + 1)) & 1,
        (lane > 0) & (((mask >> np.maximum(lane - 1, 0)) & 1) == 1),
        time_in_network / max_time,
    ], axis=1)
    safe = np.maximum(near.index, 0)
    blocks = np.stack([
        near.forward / radius,
        near.left / radius,
        near.rel_forward_speed / SPEED_SCALE,
        near.rel_left_speed / SPEED_SCALE,
        near.heading_cos,
        near.heading_sin,
        view.is_av[safe],
        np.minimum(view.dist_to_entry[safe] / JUNCTION_DISTANCE_SCALE, 1.0),
        near.conflict,
        near.present,
    ], axis=-1) * near.present[..., None]
    obs = np.concatenate([ego, blocks.reshape(a, -1), weights / MAX_WEIGHT], axis=1)
    return np.clip(obs, -1.0, 1.0).astype(np.float32)
