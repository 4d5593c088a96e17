"""Observations: one flat float32 vector per agent, every entry scaled into [-1, 1].

Layout (names in EGO_FIELDS / NEIGHBOUR_FIELDS): ego state, then K neighbour blocks (nearest
first, zero-padded, with a `present` mask entry), then the agent's persona weights / MAX_WEIGHT.
One compiled pass per step writes every agent's row (see neighbourhood.py for why compiled), each
field at its index constant (EGO_<NAME>, NB_<NAME>), derived from the tables by name.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sfdpo_sumo.env.neighbourhood import Neighbourhood
from sfdpo_sumo.env.traffic import TrafficView
from sfdpo_sumo.scenario import MAX_WEIGHT
from sfdpo_sumo.sim.kernel import VehicleState
from sfdpo_sumo.sim.sumo_codes import YELLOW

SPEED_SCALE = 20.0  # m/s
ACCEL_SCALE = 5.0  # m/s^2
JUNCTION_DISTANCE_SCALE = 100.0  # m
TTC_OBSERVED = 10.0  # s; longer times to collision read as 1 (no threat)
TIME_SCALE = 10.0  # s; times to reach a junction, saturating at 1
SIGNAL_HORIZON = 30.0  # s; a light's next switch further off than this reads as none coming
# The junction's safety margins read through tanh(x / scale), steepest where the decision flips (a PET
# of 0 s, a stopping margin of 0 m): +-0.5 s of PET reads as +-0.24, where x / TIME_SCALE gave +-0.05.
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
    "signal_switch_soon",
    "signal_stop",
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
NEIGHBOUR = {name: i for i, name in enumerate(NEIGHBOUR_FIELDS)}  # within a neighbour's block
NEIGHBOURS_START = len(EGO_FIELDS)

# Where the compiled writer puts each field: looked up in the tables by name, as module-level ints
# (numba compiles them in as constants). tests/test_kernels.py checks that they name every field once.
EGO_SPEED = EGO["speed"]
EGO_ACCEL = EGO["accel"]
EGO_LANE = EGO["lane"]
EGO_DIST_TO_ENTRY = EGO["dist_to_entry"]
EGO_DIST_TO_EXIT = EGO["dist_to_exit"]
EGO_IN_JUNCTION = EGO["in_junction"]
EGO_DIST_TO_GOAL = EGO["dist_to_goal"]
EGO_TURN_LEFT = EGO["turn_left"]
EGO_TURN_STRAIGHT = EGO["turn_straight"]
EGO_TURN_RIGHT = EGO["turn_right"]
EGO_CAN_CHANGE_LEFT = EGO["can_change_left"]
EGO_CAN_CHANGE_RIGHT = EGO["can_change_right"]
EGO_TIME_IN_NETWORK = EGO["time_in_network"]
EGO_LEADER_GAP = EGO["leader_gap"]
EGO_LEADER_CLOSING_SPEED = EGO["leader_closing_speed"]
EGO_MIN_TTC = EGO["min_ttc"]
EGO_SIGNAL_DISTANCE = EGO["signal_distance"]
EGO_SIGNAL_SWITCH_SOON = EGO["signal_switch_soon"]
EGO_SIGNAL_STOP = EGO["signal_stop"]
EGO_TIME_TO_ENTRY = EGO["time_to_entry"]
EGO_CONFLICT_TIME_TO_ENTRY = EGO["conflict_time_to_entry"]
EGO_CONFLICT_IN_JUNCTION = EGO["conflict_in_junction"]
EGO_YIELD_TIME_TO_ENTRY = EGO["yield_time_to_entry"]
EGO_YIELD_IN_JUNCTION = EGO["yield_in_junction"]
EGO_CONFLICT_PET = EGO["conflict_pet"]
EGO_YIELD_PET = EGO["yield_pet"]
EGO_CONFLICT_GO_PET = EGO["conflict_go_pet"]
EGO_YIELD_GO_PET = EGO["yield_go_pet"]
EGO_STOP_MARGIN = EGO["stop_margin"]
NB_FORWARD = NEIGHBOUR["forward"]
NB_LEFT = NEIGHBOUR["left"]
NB_REL_FORWARD_SPEED = NEIGHBOUR["rel_forward_speed"]
NB_REL_LEFT_SPEED = NEIGHBOUR["rel_left_speed"]
NB_HEADING_COS = NEIGHBOUR["heading_cos"]
NB_HEADING_SIN = NEIGHBOUR["heading_sin"]
NB_IS_AV = NEIGHBOUR["is_av"]
NB_DIST_TO_ENTRY = NEIGHBOUR["dist_to_entry"]
NB_CONFLICT = NEIGHBOUR["conflict"]
NB_HAS_RIGHT_OF_WAY = NEIGHBOUR["has_right_of_way"]
NB_PET = NEIGHBOUR["pet"]
NB_PRESENT = NEIGHBOUR["present"]
# The turn at the next junction is one-hot over three consecutive fields, indexed by direction.
assert (EGO_TURN_LEFT + 1, EGO_TURN_LEFT + 2) == (EGO_TURN_STRAIGHT, EGO_TURN_RIGHT)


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
    time_limit: np.ndarray,
    depart: np.ndarray,
    plan: np.ndarray,
    plan_length: np.ndarray,
    decel: float,
) -> np.ndarray:
    """time_limit [A]: how long each agent may spend in the network (s); depart and plan: per traffic
    slot (Traffic's), plan_length per route plan. The ego's time in the network (as a fraction of its
    limit) and its route's length come from these in the compiled pass, which indexes them itself:
    after a SUMO step each numpy call costs several times its warm cost (env/junction_statistics.py)."""
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    # Flat arrays, not the view and neighbourhood whole: numba unboxes a tuple argument's arrays
    # slower, and the 49 arrays of both cost 2.5 us a call more than the 41 used (measured).
    # fmt: off
    return _observations(
        rows, state.speed, state.accel, state.lane_index,
        view.lane_mask, view.direction, view.dist_to_entry, view.dist_to_exit, view.in_junction,
        view.dist_to_goal, view.signal_state, view.signal_distance, view.signal_switch, view.is_av,
        near.rows, near.present, near.forward, near.left, near.rel_forward_speed, near.rel_left_speed,
        near.heading_cos, near.heading_sin, near.conflict, near.has_right_of_way, near.pet, near.ttc,
        near.conflict_time, near.conflict_inside, near.conflict_pet, near.yield_time, near.yield_inside,
        near.yield_pet, near.conflict_go_pet, near.yield_go_pet,
        near.leader_gap, near.leader_closing, near.leader_ttc,
        np.ascontiguousarray(weights, dtype=np.float64), float(max(max_lanes - 1, 1)), float(radius),
        float(max_time), float(state.time), view.slot, np.asarray(time_limit, dtype=np.float64),
        depart, plan, plan_length, float(decel),
    )
    # fmt: on


@njit(cache=True)
def _clip(value):
    # NaN stays NaN, as with np.clip: a NaN in an observation is a bug to see, not to hide.
    return 1.0 if value > 1.0 else (-1.0 if value < -1.0 else value)


@njit(cache=True)
def _pet(value):
    return math.tanh(value / PET_TANH_SCALE)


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
    signal_switch,
    is_av,
    neighbour_rows,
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
    time,
    vehicle_slot,
    time_limit,
    depart,
    plan,
    plan_length,
    decel,
):
    a, k = neighbour_rows.shape
    n_ego, n_neighbour = len(EGO_FIELDS), len(NEIGHBOUR_FIELDS)
    width = n_ego + k * n_neighbour + weights.shape[1]
    obs = np.zeros((a, width), np.float32)
    row = np.empty(width)
    for i in range(a):
        r = rows[i]
        lane, mask = lane_index[r], lane_mask[r]
        row[:] = 0.0
        row[EGO_SPEED] = speed[r] / SPEED_SCALE
        row[EGO_ACCEL] = accel[r] / ACCEL_SCALE
        row[EGO_LANE] = lane / top_lane
        row[EGO_DIST_TO_ENTRY] = dist_to_entry[r] / JUNCTION_DISTANCE_SCALE
        row[EGO_DIST_TO_EXIT] = dist_to_exit[r] / JUNCTION_DISTANCE_SCALE
        row[EGO_IN_JUNCTION] = in_junction[r]
        ego_slot = vehicle_slot[r]  # its traffic slot
        row[EGO_DIST_TO_GOAL] = dist_to_goal[r] / max(plan_length[plan[ego_slot]], 1.0)
        if 0 <= direction[r] <= 2:  # left, straight, right
            row[EGO_TURN_LEFT + direction[r]] = 1.0
        row[EGO_CAN_CHANGE_LEFT] = (mask >> (lane + 1)) & 1
        row[EGO_CAN_CHANGE_RIGHT] = lane > 0 and ((mask >> max(lane - 1, 0)) & 1) == 1
        row[EGO_TIME_IN_NETWORK] = (time - depart[ego_slot]) / time_limit[i] / max_time
        # The car ahead on ego's route (SUMO's leader) and the most urgent conflict, spelled out: with
        # safe-speed checks off, following and yielding are the policy's job, and these make them learnable.
        min_ttc = min(TTC_OBSERVED, leader_ttc[i])
        for slot in range(k):
            min_ttc = min(min_ttc, ttc[i, slot])
        # Linear, not tanh: a tanh at 10 m hid standing queues 30 m ahead, which an AV at
        # 14 m/s needs to see (rear-ends rose from 2 to 26 in 100 episodes; experiments/README.md).
        row[EGO_LEADER_GAP] = leader_gap[i] / radius if leader_gap[i] < np.inf else 1.0
        row[EGO_LEADER_CLOSING_SPEED] = leader_closing[i] / SPEED_SCALE
        row[EGO_MIN_TTC] = min_ttc / TTC_OBSERVED
        row[EGO_SIGNAL_DISTANCE] = signal_distance[r] / JUNCTION_DISTANCE_SCALE  # inf (no light ahead) clips to 1
        # How soon the light next turns between go and stop: 1 now, 0 in SIGNAL_HORIZON s or more (or
        # no light); and whether it says stop now (red, or an amber the AV must stop for if it can).
        row[EGO_SIGNAL_SWITCH_SOON] = max(1.0 - signal_switch[r] / SIGNAL_HORIZON, 0.0)
        row[EGO_SIGNAL_STOP] = signal_state[r] >= YELLOW
        # Gap acceptance: when ego reaches its junction, and when the soonest conflicting vehicle does.
        row[EGO_TIME_TO_ENTRY] = (0.0 if in_junction[r] else dist_to_entry[r] / max(speed[r], 1.0)) / TIME_SCALE
        row[EGO_CONFLICT_TIME_TO_ENTRY] = conflict_time[i] / TIME_SCALE
        row[EGO_CONFLICT_IN_JUNCTION] = conflict_inside[i]
        # ... and of those ego must give way to: HVs there do not stop for it.
        row[EGO_YIELD_TIME_TO_ENTRY] = yield_time[i] / TIME_SCALE
        row[EGO_YIELD_IN_JUNCTION] = yield_inside[i]
        # Predicted post-encroachment times (negative: ego and the other would meet in the junction).
        row[EGO_CONFLICT_PET] = _pet(conflict_pet[i])
        row[EGO_YIELD_PET] = _pet(yield_pet[i])
        row[EGO_CONFLICT_GO_PET] = _pet(conflict_go_pet[i])
        row[EGO_YIELD_GO_PET] = _pet(yield_go_pet[i])
        # How far before the junction ego could stop at its comfortable decel (negative: it cannot).
        stopping = speed[r] * speed[r] / (2.0 * decel)
        margin = 0.0 if in_junction[r] else dist_to_entry[r] - stopping
        row[EGO_STOP_MARGIN] = math.tanh(margin / MARGIN_TANH_SCALE)
        for slot in range(k):  # absent neighbours stay all zeros
            if present[i, slot]:
                j, base = neighbour_rows[i, slot], n_ego + slot * n_neighbour
                row[base + NB_FORWARD] = forward[i, slot] / radius
                row[base + NB_LEFT] = left[i, slot] / radius
                row[base + NB_REL_FORWARD_SPEED] = rel_forward_speed[i, slot] / SPEED_SCALE
                row[base + NB_REL_LEFT_SPEED] = rel_left_speed[i, slot] / SPEED_SCALE
                row[base + NB_HEADING_COS] = heading_cos[i, slot]
                row[base + NB_HEADING_SIN] = heading_sin[i, slot]
                row[base + NB_IS_AV] = is_av[j]
                row[base + NB_DIST_TO_ENTRY] = min(dist_to_entry[j] / JUNCTION_DISTANCE_SCALE, 1.0)  # inf: none ahead
                row[base + NB_CONFLICT] = conflict[i, slot]
                row[base + NB_HAS_RIGHT_OF_WAY] = has_right_of_way[i, slot]
                row[base + NB_PET] = _pet(pet[i, slot])  # inf (no conflict) reads 1
                row[base + NB_PRESENT] = 1.0
        for f in range(weights.shape[1]):
            row[n_ego + k * n_neighbour + f] = weights[i, f] / MAX_WEIGHT
        # Distances beyond 100 m (and inf, "no junction ahead") saturate at 1 with the rest of the box.
        for f in range(width):
            obs[i, f] = _clip(row[f])
    return obs
