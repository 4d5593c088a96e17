"""Observations: one flat float32 vector per agent, every entry scaled into [-1, 1].

Layout (names in EGO_FIELDS / NEIGHBOUR_FIELDS): ego state, then K neighbour blocks (nearest
first, zero-padded, with a `present` mask entry), then the agent's persona weights / MAX_WEIGHT.
"""

from __future__ import annotations

import numpy as np

from sfdpo_sumo.env.neighbourhood import Neighbourhood
from sfdpo_sumo.env.traffic import TrafficView
from sfdpo_sumo.scenario import MAX_WEIGHT
from sfdpo_sumo.sim.kernel import RED, YELLOW, VehicleState

SPEED_SCALE = 20.0  # m/s
ACCEL_SCALE = 5.0  # m/s^2
JUNCTION_DISTANCE_SCALE = 100.0  # m
TTC_OBSERVED = 10.0  # s; longer times to collision read as 1 (no threat)
TIME_SCALE = 10.0  # s; times to reach a junction, saturating at 1

EGO_FIELDS = ("speed", "accel", "lane", "dist_to_entry", "dist_to_exit", "in_junction", "dist_to_goal",
              "turn_left", "turn_straight", "turn_right", "can_change_left", "can_change_right",
              "time_in_network", "leader_gap", "leader_closing_speed", "min_ttc",
              "signal_distance", "signal_yellow", "signal_red",
              "time_to_entry", "conflict_time_to_entry", "conflict_in_junction")
NEIGHBOUR_FIELDS = ("forward", "left", "rel_forward_speed", "rel_left_speed", "heading_cos", "heading_sin",
                    "is_av", "dist_to_entry", "conflict", "present")
EGO = {name: i for i, name in enumerate(EGO_FIELDS)}
NEIGHBOURS_START = len(EGO_FIELDS)


def observation_size(k: int, n_features: int) -> int:
    return len(EGO_FIELDS) + k * len(NEIGHBOUR_FIELDS) + n_features


def build_observations(state: VehicleState, view: TrafficView, rows: np.ndarray, near: Neighbourhood,
                       weights: np.ndarray, max_lanes: int, radius: float, max_time: float,
                       time_in_network: np.ndarray, route_length: np.ndarray) -> np.ndarray:
    a, k = near.index.shape
    n_ego, n_neighbour = len(EGO_FIELDS), len(NEIGHBOUR_FIELDS)
    obs = np.empty((a, n_ego + k * n_neighbour + weights.shape[1]))
    lane = state.lane_index[rows]
    mask = view.lane_mask[rows]
    direction = view.direction[rows]
    obs[:, 0] = state.speed[rows] / SPEED_SCALE  # EGO_FIELDS order from here
    obs[:, 1] = state.accel[rows] / ACCEL_SCALE
    obs[:, 2] = lane / max(max_lanes - 1, 1)
    obs[:, 3] = view.dist_to_entry[rows] / JUNCTION_DISTANCE_SCALE
    obs[:, 4] = view.dist_to_exit[rows] / JUNCTION_DISTANCE_SCALE
    obs[:, 5] = view.in_junction[rows]
    obs[:, 6] = view.dist_to_goal[rows] / np.maximum(route_length, 1.0)
    obs[:, 7:10] = direction[:, None] == np.arange(3)  # left, straight, right
    obs[:, 10] = (mask >> (lane + 1)) & 1
    obs[:, 11] = (lane > 0) & (((mask >> np.maximum(lane - 1, 0)) & 1) == 1)
    obs[:, 12] = time_in_network / max_time
    # The car ahead in ego's lane and the most urgent conflict, spelled out: with safe-speed checks
    # off, following and yielding are the policy's job, and these make them learnable quickly.
    leader_distance = np.where(near.ahead_in_lane, near.distance, np.inf)  # K >= 1 by Settings.validate
    leader = np.argmin(leader_distance, axis=1)
    gap = leader_distance[np.arange(a), leader]
    has_leader = np.isfinite(gap)
    closing = -near.rel_forward_speed[np.arange(a), leader]
    obs[:, 13] = np.where(has_leader, gap / radius, 1.0)
    obs[:, 14] = np.where(has_leader, closing / SPEED_SCALE, 0.0)
    obs[:, 15] = near.ttc.min(axis=1, initial=TTC_OBSERVED) / TTC_OBSERVED
    signal = view.signal_state[rows]
    obs[:, 16] = view.signal_distance[rows] / JUNCTION_DISTANCE_SCALE  # inf (no light ahead) clips to 1
    obs[:, 17] = signal == YELLOW
    obs[:, 18] = signal == RED
    # Gap acceptance: when ego reaches its junction, and when the soonest conflicting vehicle does.
    obs[:, 19] = np.where(view.in_junction[rows], 0.0,
                          view.dist_to_entry[rows] / np.maximum(state.speed[rows], 1.0)) / TIME_SCALE
    obs[:, 20] = near.conflict_time / TIME_SCALE
    obs[:, 21] = near.conflict_inside

    safe = np.maximum(near.index, 0)
    blocks = np.empty((a, k, n_neighbour))  # NEIGHBOUR_FIELDS order
    blocks[..., 0] = near.forward / radius
    blocks[..., 1] = near.left / radius
    blocks[..., 2] = near.rel_forward_speed / SPEED_SCALE
    blocks[..., 3] = near.rel_left_speed / SPEED_SCALE
    blocks[..., 4] = near.heading_cos
    blocks[..., 5] = near.heading_sin
    blocks[..., 6] = view.is_av[safe]
    blocks[..., 7] = np.minimum(view.dist_to_entry[safe] / JUNCTION_DISTANCE_SCALE, 1.0)  # inf: none ahead
    blocks[..., 8] = near.conflict
    blocks[..., 9] = near.present
    blocks *= near.present[..., None]  # absent neighbours are all zeros
    obs[:, n_ego:n_ego + k * n_neighbour] = blocks.reshape(a, -1)
    obs[:, n_ego + k * n_neighbour:] = weights / MAX_WEIGHT
    # Distances beyond 100 m (and inf, "no junction ahead") saturate at 1 with the rest of the box.
    return np.clip(obs, -1.0, 1.0).astype(np.float32)
