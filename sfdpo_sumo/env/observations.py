"""Observations: one flat float32 vector per agent, every entry scaled into [-1, 1].

Layout (names in EGO_FIELDS / NEIGHBOUR_FIELDS): ego state, then K neighbour blocks (nearest
first, zero-padded, with a `present` mask entry), then the agent's persona weights / MAX_WEIGHT.
One compiled pass per step writes every agent's row (see neighbourhood.py for why compiled).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sfdpo_sumo.env.neighbourhood import Neighbourhood
from sfdpo_sumo.env.traffic import TrafficView
from sfdpo_sumo.scenario import MAX_WEIGHT
from sfdpo_sumo.sim.kernel import RED, YELLOW, VehicleState

SPEED_SCALE = 20.0  # m/s
ACCEL_SCALE = 5.0  # m/s^2
JUNCTION_DISTANCE_SCALE = 100.0  # m
TTC_OBSERVED = 10.0  # s; longer times to collision read as 1 (no threat)
TIME_SCALE = 10.0  # s; times to reach a junction, saturating at 1
GAP_ENCODINGS = ("linear", "tanh")
# The "tanh" encoding's scales: tanh(x / scale) has its steepest slope where the decision flips.
PET_TANH_SCALE = 2.0  # s
MARGIN_TANH_SCALE = 10.0  # m, the stopping margin before the junction

EGO_FIELDS = (
    "speed",
    "accel",
    "lane",
    "dist_to_entry",
    "dist_to_exit",
    "in_junction",
    "dist_to_goal",
    "turn_left",
    "turn_straight",
    "turn_right",
    "can_change_left",
    "can_change_right",
    "time_in_network",
    "leader_gap",
    "leader_closing_speed",
    "min_ttc",
    "signal_distance",
    "signal_yellow",
    "signal_red",
    "time_to_entry",
    "conflict_time_to_entry",
    "conflict_in_junction",
    "yield_time_to_entry",
    "yield_in_junction",
    "conflict_pet",
    "yield_pet",
    "conflict_go_pet",
    "yield_go_pet",
    "stop_margin",
)
NEIGHBOUR_FIELDS = (
    "forward",
    "left",
    "rel_forward_speed",
    "rel_left_speed",
    "heading_cos",
    "heading_sin",
    "is_av",
    "dist_to_entry",
    "conflict",
    "has_right_of_way",
    "pet",
    "present",
)
EGO = {name: i for i, name in enumerate(EGO_FIELDS)}
NEIGHBOURS_START = len(EGO_FIELDS)


def observation_size(k: int, n_features: int) -> int:
    return len(EGO_FIELDS) + k * len(NEIGHBOUR_FIELDS) + n_features


def build_observations(
    state: VehicleState,
    view: TrafficView,
    rows: np.ndarray,
    near: Neighbourhood,
    weights: np.ndarray,
    max_lanes: int,
    radius: float,
    max_time: float,
    time_in_network: np.ndarray,
    route_length: np.ndarray,
    decel: float,
    gap_encoding: str = "linear",
) -> np.ndarray:
    """gap_encoding: "linear" divides the junction's safety margins (PETs, stopping margin) by their
    scales like every other field; "tanh" squashes them with tanh around the threshold that
    decides (a PET of 0 s, a margin of 0 m), so +-0.5 s reads as +-0.24 rather than +-0.05."""
    if gap_encoding not in GAP_ENCODINGS:
        raise ValueError(f"gap_encoding must be one of {GAP_ENCODINGS}, got {gap_encoding!r}")
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    return _observations(
        rows,
        state.speed,
        state.accel,
        state.lane_index,
        view.lane_mask,
        view.direction,
        view.dist_to_entry,
        view.dist_to_exit,
        view.in_junction,
        view.dist_to_goal,
        view.signal_state,
        view.signal_distance,
        view.is_av,
        near.index,
        near.present,
        near.forward,
        near.left,
        near.rel_forward_speed,
        near.rel_left_speed,
        near.heading_cos,
        near.heading_sin,
        near.conflict,
        near.has_right_of_way,
        near.pet,
        near.ttc,
        near.conflict_time,
        near.conflict_inside,
        near.conflict_pet,
        near.yield_time,
        near.yield_inside,
        near.yield_pet,
        near.conflict_go_pet,
        near.yield_go_pet,
        near.leader_gap,
        near.leader_closing,
        near.leader_ttc,
        np.ascontiguousarray(weights, dtype=np.float64),
        float(max(max_lanes - 1, 1)),
        float(radius),
        float(max_time),
        np.asarray(time_in_network, dtype=np.float64),
        np.asarray(route_length, dtype=np.float64),
        float(decel),
        gap_encoding == "tanh",
    )


@njit(cache=True)
def _clip(value):
    # NaN stays NaN, as with np.clip: a NaN in an observation is a bug to see, not to hide.
    return 1.0 if value > 1.0 else (-1.0 if value < -1.0 else value)


@njit(cache=True)
def _pet(value, tanh_gap):
    return math.tanh(value / PET_TANH_SCALE) if tanh_gap else value / TIME_SCALE


@njit(cache=True)
def _observations(
    rows,
    speed,
    accel,
    lane_index,
    lane_mask,
    direction,
    dist_to_entry,
    dist_to_exit,
    in_junction,
    dist_to_goal,
    signal_state,
    signal_distance,
    is_av,
    index,
    present,
    forward,
    left,
    rel_forward_speed,
    rel_left_speed,
    heading_cos,
    heading_sin,
    conflict,
    has_right_of_way,
    pet,
    ttc,
    conflict_time,
    conflict_inside,
    conflict_pet,
    yield_time,
    yield_inside,
    yield_pet,
    conflict_go_pet,
    yield_go_pet,
    leader_gap,
    leader_closing,
    leader_ttc,
    weights,
    top_lane,
    radius,
    max_time,
    time_in_network,
    route_length,
    decel,
    tanh_gap,
):
    a, k = index.shape
    n_ego, n_neighbour = len(EGO_FIELDS), len(NEIGHBOUR_FIELDS)
    width = n_ego + k * n_neighbour + weights.shape[1]
    obs = np.zeros((a, width), np.float32)
    row = np.empty(width)
    for i in range(a):
        r = rows[i]
        lane, mask = lane_index[r], lane_mask[r]
        row[:] = 0.0
        row[0] = speed[r] / SPEED_SCALE  # EGO_FIELDS order from here
        row[1] = accel[r] / ACCEL_SCALE
        row[2] = lane / top_lane
        row[3] = dist_to_entry[r] / JUNCTION_DISTANCE_SCALE
        row[4] = dist_to_exit[r] / JUNCTION_DISTANCE_SCALE
        row[5] = in_junction[r]
        row[6] = dist_to_goal[r] / max(route_length[i], 1.0)
        if 0 <= direction[r] <= 2:  # left, straight, right
            row[7 + direction[r]] = 1.0
        row[10] = (mask >> (lane + 1)) & 1
        row[11] = lane > 0 and ((mask >> max(lane - 1, 0)) & 1) == 1
        row[12] = time_in_network[i] / max_time
        # The car ahead on ego's route (SUMO's leader) and the most urgent conflict, spelled out: with
        # safe-speed checks off, following and yielding are the policy's job, and these make them learnable.
        min_ttc = min(TTC_OBSERVED, leader_ttc[i])
        for slot in range(k):
            min_ttc = min(min_ttc, ttc[i, slot])
        # Linear in either encoding: a tanh at 10 m hid standing queues 30 m ahead, which an AV at
        # 14 m/s needs to see (rear-ends rose from 2 to 26 in 100 episodes; experiments/README.md).
        row[13] = leader_gap[i] / radius if leader_gap[i] < np.inf else 1.0
        row[14] = leader_closing[i] / SPEED_SCALE
        row[15] = min_ttc / TTC_OBSERVED
        row[16] = signal_distance[r] / JUNCTION_DISTANCE_SCALE  # inf (no light ahead) clips to 1
        row[17] = signal_state[r] == YELLOW
        row[18] = signal_state[r] == RED
        # Gap acceptance: when ego reaches its junction, and when the soonest conflicting vehicle does.
        row[19] = (0.0 if in_junction[r] else dist_to_entry[r] / max(speed[r], 1.0)) / TIME_SCALE
        row[20] = conflict_time[i] / TIME_SCALE
        row[21] = conflict_inside[i]
        # ... and of those ego must give way to: HVs there do not stop for it.
        row[22] = yield_time[i] / TIME_SCALE
        row[23] = yield_inside[i]
        # Predicted post-encroachment times (negative: ego and the other would meet in the junction).
        row[24] = _pet(conflict_pet[i], tanh_gap)
        row[25] = _pet(yield_pet[i], tanh_gap)
        row[26] = _pet(conflict_go_pet[i], tanh_gap)
        row[27] = _pet(yield_go_pet[i], tanh_gap)
        # How far before the junction ego could stop at its comfortable decel (negative: it cannot).
        stopping = speed[r] * speed[r] / (2.0 * decel)
        margin = 0.0 if in_junction[r] else dist_to_entry[r] - stopping
        row[28] = math.tanh(margin / MARGIN_TANH_SCALE) if tanh_gap else margin / JUNCTION_DISTANCE_SCALE
        for slot in range(k):  # NEIGHBOUR_FIELDS order; absent neighbours stay all zeros
            if present[i, slot]:
                j, base = index[i, slot], n_ego + slot * n_neighbour
                row[base + 0] = forward[i, slot] / radius
                row[base + 1] = left[i, slot] / radius
                row[base + 2] = rel_forward_speed[i, slot] / SPEED_SCALE
                row[base + 3] = rel_left_speed[i, slot] / SPEED_SCALE
                row[base + 4] = heading_cos[i, slot]
                row[base + 5] = heading_sin[i, slot]
                row[base + 6] = is_av[j]
                row[base + 7] = min(dist_to_entry[j] / JUNCTION_DISTANCE_SCALE, 1.0)  # inf: none ahead
                row[base + 8] = conflict[i, slot]
                row[base + 9] = has_right_of_way[i, slot]
                row[base + 10] = _pet(pet[i, slot], tanh_gap)  # inf (no conflict) reads 1
                row[base + 11] = 1.0
        for f in range(weights.shape[1]):
            row[n_ego + k * n_neighbour + f] = weights[i, f] / MAX_WEIGHT
        # Distances beyond 100 m (and inf, "no junction ahead") saturate at 1 with the rest of the box.
        for f in range(width):
            obs[i, f] = _clip(row[f])
    return obs
