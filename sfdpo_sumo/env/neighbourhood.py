"""Who is near whom, computed once per step for all agents at once, in one compiled pass.

For each agent: its K nearest vehicles within the observation radius, their position and velocity
in the ego frame, whether their path through the junction conflicts with ego's (SUMO foes), which
of them matter for safety (the leader in ego's lane, or a conflicting vehicle), and TTC to those.

The loops run under numba: with a dozen vehicles, the same work as numpy expressions costs a
microsecond or two per call for each of some fifty calls, more than the arithmetic itself.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from sfdpo_sumo.env.kinematics import go_time, held_time, time_to_cover
from sfdpo_sumo.env.traffic import TrafficView
from sfdpo_sumo.sim.kernel import VehicleState
from sfdpo_sumo.sim.sumo_codes import GREEN, YELLOW

VEHICLE_LENGTH = 5.0  # m, subtracted from centre distances for gaps (SUMO's default passenger car)
CLOSING_MIN = 0.1  # m/s; slower closing is not a threat (TTC stays inf)
WAITING_SPEED = 0.5  # m/s; slower, a vehicle inside the junction is waiting there


class Neighbourhood(NamedTuple):
    """Per agent and neighbour slot; slots past the agent's neighbours are absent (row -1, zeros).

    The compiled pass returns the fields in 7 arrays, one per shape and type, and the fields are
    views of their rows, in the order below: numba boxes every array it hands to Python, at about a
    microsecond apiece, and there are 34 fields. So the order of the fields is that layout's.
    """

    rows: np.ndarray  # [A, K] the neighbours' rows in the VehicleState, -1 padded
    # [A, K] floats:
    distance: np.ndarray  # [A, K]
    forward: np.ndarray  # [A, K] m ahead of ego (ego frame)
    left: np.ndarray  # [A, K] m to ego's left
    rel_forward_speed: np.ndarray  # [A, K] m/s, neighbour velocity minus ego's, in ego frame
    rel_left_speed: np.ndarray
    heading_cos: np.ndarray  # [A, K] relative heading
    heading_sin: np.ndarray
    pet: np.ndarray  # [A, K] s, predicted post-encroachment time with ego at its junction (inf: no conflict)
    ttc: np.ndarray  # [A, K] s, inf where not closing or not relevant
    # [A, K] booleans:
    present: np.ndarray  # [A, K]
    conflict: np.ndarray  # [A, K] paths conflict at the same next junction
    has_right_of_way: np.ndarray  # [A, K] conflicting, and ego must give way to it (SUMO's right of way)
    ahead_in_lane: np.ndarray  # [A, K] in ego's lane (same edge and lane index) and ahead of it
    relevant: np.ndarray  # [A, K] ego's leader in its lane, or conflicting
    yields_to_ego: np.ndarray  # [A, K] follower in ego's lane, or conflicting: its braking may be ego's doing
    # [A, A] floats:
    agent_distance: np.ndarray  # [A, A] distances between agents (inf beyond the radius)
    # [A, A] ego's go-now PET with another agent it must give way to (inf: none), that agent taken to
    # set off now at full acceleration too (the earlier of that and its held pace's arrival): what
    # the shield holds ego for when that agent's own decision is to go (shield_coordination). Its
    # clearance stays the held pace's: one setting off from rest is taken to leave late (cautious).
    agent_yield_start_pet: np.ndarray
    # [A, A] booleans:
    agent_conflict: np.ndarray  # [A, A] agents whose paths conflict at their (same) next junction
    # [A] floats. Over ALL vehicles (not only the K nearest) whose path conflicts with ego's at its
    # next junction: s until the soonest of them reaches the junction (with zones: its zone with ego;
    # 0 if in it), and the tightest predicted post-encroachment time with any of them.
    conflict_time: np.ndarray
    conflict_pet: np.ndarray
    # The same over those of them that ego must give way to:
    yield_time: np.ndarray
    yield_pet: np.ndarray
    # The same two PETs had ego set off now at full acceleration (up to the speed limit) rather than
    # hold its speed: what a gap is worth to a vehicle that stands or creeps at the stop line.
    conflict_go_pet: np.ndarray
    yield_go_pet: np.ndarray
    # The go-now PET over those of them inside the junction now, whichever has the right of way: one
    # that has entered no longer gives way (SUMO's drivers wait for it too). The shield's, not an input.
    inside_go_pet: np.ndarray
    # Ego's leader as SUMO sees it along the route (across the junction, however crowded):
    leader_gap: np.ndarray  # m bumper to bumper, inf: none within the leader range
    leader_closing: np.ndarray  # m/s, ego's speed minus the leader's
    leader_ttc: np.ndarray  # s, inf when not closing
    # The shield's, not inputs: at a light, a movement with a waiting point inside the junction
    # (RoadNetwork.wait_point) gives way there to the traffic it waits for (waits_inside), not at
    # the line. The go-now PETs of yield_go_pet and inside_go_pet without that traffic (the same
    # elsewhere), and m from ego to its waiting point: inf where none is ahead, or the AV is neither
    # at a permissive green nor inside the junction.
    line_yield_go_pet: np.ndarray
    line_inside_go_pet: np.ndarray
    wait_room: np.ndarray
    # [A] booleans: one of the conflicting vehicles is inside the junction now; one of those ego must
    # give way to is.
    conflict_inside: np.ndarray
    yield_inside: np.ndarray

    def take(self, selection: np.ndarray) -> Neighbourhood:
        """The same neighbourhood for a subset of its agents."""
        return Neighbourhood(*(field[selection] for field in self))._replace(
            agent_distance=self.agent_distance[np.ix_(selection, selection)],
            agent_conflict=self.agent_conflict[np.ix_(selection, selection)],
            agent_yield_start_pet=self.agent_yield_start_pet[np.ix_(selection, selection)],
        )


def neighbourhood(
    state: VehicleState,
    view: TrafficView,
    agent_rows: np.ndarray,
    k: int,
    radius: float,
    conflicts: np.ndarray,
    must_yield: np.ndarray,
    accel_max: float,
    zones: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None,
    decel: float = 4.5,
    waiting: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> Neighbourhood:
    """conflicts, must_yield: [M + 1, M + 1] movement foes, and who gives way to whom (RoadNetwork);
    at a traffic light the light decides instead (`_signal_rules`); decel: the braking (m/s^2) that
    tells whether a vehicle can still stop for its red; accel_max: the agents' (AV type's)
    acceleration, for the "go now" PETs; zones: RoadNetwork's
    (path_length, path_speed, zone_entry, zone_exit), so that PETs are taken where two paths meet. None: over the
    whole junction (a vehicle counts as in the way from its entry until its front leaves). waiting:
    RoadNetwork's (path_length, wait_point, waits_inside), for the shield's line_* PETs and wait_room;
    None: no waiting points (the line_* PETs are the others)."""
    waiting_length, wait_point, waits_inside = _NO_WAITING if waiting is None else waiting
    if zones is None:
        path_length, path_speed, zone_entry, zone_exit = _NO_ZONES
    else:
        path_length, path_speed, zone_entry, zone_exit = zones
    index, pair_float, pair_bool, agent_float, agent_conflict, ego_float, ego_bool = _neighbourhood(
        state.x,
        state.y,
        state.speed,
        state.angle,
        state.lane_index,
        view.road_code,
        view.next_movement,
        view.in_junction,
        view.dist_to_entry,
        view.dist_to_exit,
        view.speed_limit,
        state.leader,
        state.leader_gap,
        np.ascontiguousarray(agent_rows, dtype=np.int64),
        int(k),
        float(radius),
        conflicts,
        must_yield,
        float(accel_max),
        view.signal_state,
        view.signal_priority,
        float(decel),
        zones is not None,
        path_length,
        path_speed,
        zone_entry,
        zone_exit,
        waiting is not None,
        waiting_length,
        wait_point,
        waits_inside,
    )
    return Neighbourhood._make((index, *pair_float, *pair_bool, *agent_float, agent_conflict, *ego_float, *ego_bool))


_NO_ZONES = (np.zeros(1), np.ones(1), np.zeros((1, 1)), np.zeros((1, 1)))
_NO_WAITING = (np.zeros(1), np.full(1, np.inf), np.zeros((1, 1), np.bool_))


@njit(cache=True)
def _held_by_light(signal_state, in_junction, dist_to_entry, speed, decel):
    """Vehicles that a red or amber holds short of their junction: they can still stop before it."""
    held = np.zeros(signal_state.size, np.bool_)
    for j in range(signal_state.size):
        if signal_state[j] >= YELLOW and not in_junction[j]:
            held[j] = dist_to_entry[j] >= speed[j] * speed[j] / (2.0 * decel)
    return held


@njit(cache=True)
def _in_conflict(ego_move, other_move, held, conflicts):
    """Paths that cross in the junction (SUMO's foe matrix), unless a light holds one of the two back
    (`held`): a vehicle its red stops is in no one's way, and has no gap to judge itself."""
    return ego_move >= 0 and other_move >= 0 and conflicts[ego_move, other_move] and not held


@njit(cache=True)
def _gives_way(ego_move, other_move, ego_priority, other_priority, must_yield):
    """Ego must give way to the other: at a light, a priority green ("G") gives way to no one and a
    permissive one to a priority green; elsewhere, and between two permissive greens, the
    junction's right-of-way matrix."""
    if ego_priority:
        return False
    return other_priority or must_yield[ego_move, other_move]


@njit(cache=True)
def _neighbourhood(
    x,
    y,
    speed,
    angle,
    lane_index,
    road_code,
    movement,
    in_junction,
    dist_to_entry,
    dist_to_exit,
    speed_limit,
    leader,
    leader_gap,
    agent_rows,
    k,
    radius,
    conflicts,
    must_yield,
    accel_max,
    signal_state,
    signal_priority,
    decel,
    use_zones,
    path_length,
    path_speed,
    zone_entry,
    zone_exit,
    use_waiting,
    waiting_length,
    wait_point,
    waits_inside,
):
    n, a = x.size, agent_rows.size
    # Positions, headings and velocities as complex numbers: rotating into the ego frame is one
    # multiplication by the conjugate ego heading (real part = ahead, imaginary part = to the left).
    heading = np.empty(n, np.complex128)
    position = np.empty(n, np.complex128)
    for j in range(n):
        radians = angle[j] * (math.pi / 180.0)
        heading[j] = complex(math.sin(radians), math.cos(radians))  # SUMO angle: 0 = north, clockwise
        position[j] = complex(x[j], y[j])
    velocity = speed * heading
    # Gap acceptance at constant speeds: when each vehicle reaches its next junction (0 inside it)
    # and when it has left it. The predicted post-encroachment time of two conflicting vehicles is
    # how long one has left the junction before the other arrives: negative, they would meet in it.
    # With conflict zones the same is taken at the stretch where the two paths meet, and the zone
    # is clear once a vehicle's rear has left it: one past it, or short of it, is no longer taken
    # for one in the way. Inside the junction no vehicle goes faster than its path's speed limit
    # (SUMO's turns are slower: a left turn here 9.3 m/s, a right turn 6.5).
    arrival = np.empty(n)
    clearance = np.empty(n)
    pace = np.empty(n)
    pace_inside = np.empty(n)  # the same, on the path through the junction
    before = np.empty(n)  # m to the junction's entry (0 inside it)
    into_path = np.empty(n)  # m driven along the path through the next junction (negative before it)
    for j in range(n):
        pace[j] = max(speed[j], 1.0)
        arrival[j] = 0.0 if in_junction[j] else dist_to_entry[j] / pace[j]
        clearance[j] = dist_to_exit[j] / pace[j]
        known = use_zones and movement[j] >= 0
        into_path[j] = path_length[movement[j]] - dist_to_exit[j] if known else 0.0
        pace_inside[j] = max(min(speed[j], path_speed[movement[j]]), 1.0) if known else pace[j]
        before[j] = max(-into_path[j], 0.0)
    held = _held_by_light(signal_state, in_junction, dist_to_entry, speed, decel)
    pet_with = np.full(n, np.inf)  # ego's PET with each vehicle (this agent's row; inf: no conflict)
    start_with = np.full(n, np.inf)  # its go-now PET with each it gives way to, that one going now too

    index = np.full((a, k), -1, np.int64)
    # The outputs, in Neighbourhood's layout (the order of its fields).
    pair_float = np.zeros((9, a, k))
    pair_bool = np.zeros((6, a, k), np.bool_)
    agent_float = np.full((2, a, a), np.inf)  # agent_distance is set in full below
    agent_conflict = np.zeros((a, a), np.bool_)
    ego_float = np.full((13, a), np.inf)
    ego_bool = np.zeros((2, a), np.bool_)
    dist, forward, left = pair_float[0], pair_float[1], pair_float[2]
    rel_forward, rel_left, heading_cos, heading_sin = pair_float[3], pair_float[4], pair_float[5], pair_float[6]
    pet, ttc = pair_float[7], pair_float[8]
    pet[:] = np.inf
    ttc[:] = np.inf
    present, conflict, has_right_of_way = pair_bool[0], pair_bool[1], pair_bool[2]
    ahead_in_lane, relevant, yields = pair_bool[3], pair_bool[4], pair_bool[5]
    agent_distance, agent_yield_start_pet = agent_float[0], agent_float[1]
    conflict_time, conflict_pet, yield_time, yield_pet = ego_float[0], ego_float[1], ego_float[2], ego_float[3]
    conflict_go_pet, yield_go_pet, inside_go_pet = ego_float[4], ego_float[5], ego_float[6]
    ego_leader_gap, ego_leader_closing, ego_leader_ttc = ego_float[7], ego_float[8], ego_float[9]
    ego_leader_closing[:] = 0.0
    line_yield_go_pet, line_inside_go_pet, wait_room = ego_float[10], ego_float[11], ego_float[12]
    conflict_inside, yield_inside = ego_bool[0], ego_bool[1]
    distance = np.empty(n)
    taken = np.zeros(n, np.bool_)
    for i in range(a):
        ego = agent_rows[i]
        ego_move = movement[ego]
        if leader[ego] >= 0:
            ego_leader_gap[i] = max(leader_gap[ego], 0.0)
            ego_leader_closing[i] = speed[ego] - speed[leader[ego]]
            if ego_leader_closing[i] > CLOSING_MIN:
                ego_leader_ttc[i] = ego_leader_gap[i] / ego_leader_closing[i]
        go_arrival = (
            0.0 if in_junction[ego] else time_to_cover(dist_to_entry[ego], speed[ego], accel_max, speed_limit[ego])
        )
        go_clearance = time_to_cover(dist_to_exit[ego], speed[ego], accel_max, speed_limit[ego])
        # A waiting point ahead at a light: SUMO's drivers enter on a permissive green and wait there,
        # and one inside waits there whatever the light shows meanwhile.
        at_light = signal_state[ego] >= GREEN
        permissive = signal_state[ego] == GREEN and not signal_priority[ego]
        if use_waiting and ego_move >= 0 and at_light and (permissive or in_junction[ego]):
            to_wait = wait_point[ego_move] - (waiting_length[ego_move] - dist_to_exit[ego])
            if to_wait > 0.0:
                wait_room[i] = to_wait
        waits = wait_room[i] < np.inf
        for j in range(n):
            d = abs(position[j] - position[ego])
            distance[j] = d if (j != ego and d <= radius) else np.inf
            taken[j] = False
            pet_with[j] = np.inf
            start_with[j] = np.inf
            # Gap acceptance needs the conflicting traffic however far or crowded out of the K nearest.
            if j != ego and _in_conflict(ego_move, movement[j], held[ego] or held[j], conflicts):
                other_move = movement[j]
                other_arrival, other_clearance = arrival[j], clearance[j]
                other_go_arrival = (
                    0.0 if in_junction[j] else time_to_cover(dist_to_entry[j], speed[j], accel_max, speed_limit[j])
                )
                ego_arrival, ego_clearance = arrival[ego], clearance[ego]
                ego_go_arrival, ego_go_clearance = go_arrival, go_clearance
                if use_zones:
                    to_zone = zone_entry[ego_move, other_move] - into_path[ego]
                    past_zone = zone_exit[ego_move, other_move] + VEHICLE_LENGTH - into_path[ego]
                    other_to_zone = zone_entry[other_move, ego_move] - into_path[j]
                    other_past_zone = zone_exit[other_move, ego_move] + VEHICLE_LENGTH - into_path[j]
                    if past_zone <= 0.0 or other_past_zone <= 0.0:
                        continue  # one of the two is through the zone: they no longer meet
                    other_arrival = held_time(other_to_zone, before[j], pace[j], pace_inside[j])
                    other_clearance = held_time(other_past_zone, before[j], pace[j], pace_inside[j])
                    other_go_arrival = go_time(
                        other_to_zone, before[j], speed[j], accel_max, speed_limit[j], path_speed[other_move]
                    )
                    ego_arrival = held_time(to_zone, before[ego], pace[ego], pace_inside[ego])
                    ego_clearance = held_time(past_zone, before[ego], pace[ego], pace_inside[ego])
                    top, top_inside = speed_limit[ego], path_speed[ego_move]
                    ego_go_arrival = go_time(to_zone, before[ego], speed[ego], accel_max, top, top_inside)
                    ego_go_clearance = go_time(past_zone, before[ego], speed[ego], accel_max, top, top_inside)
                encroachment = max(other_arrival - ego_clearance, ego_arrival - other_clearance)
                go_encroachment = max(other_arrival - ego_go_clearance, ego_go_arrival - other_clearance)
                pet_with[j] = encroachment
                conflict_time[i] = min(conflict_time[i], other_arrival)
                conflict_inside[i] |= in_junction[j]
                conflict_pet[i] = min(conflict_pet[i], encroachment)
                conflict_go_pet[i] = min(conflict_go_pet[i], go_encroachment)
                # At ego's priority green, one waiting inside for ego to pass (a left-turner on its
                # permissive green, standing) is SUMO's to mind (speedMode bit 5), not the shield's: held
                # for it, the AV stood through the whole green, the left-turner waiting in turn for it.
                waiting_for_ego = signal_priority[ego] and not signal_priority[j] and speed[j] < WAITING_SPEED
                at_line = not (waits and waits_inside[ego_move, other_move])
                gives_way = _gives_way(ego_move, other_move, signal_priority[ego], signal_priority[j], must_yield)
                if in_junction[j] and not waiting_for_ego:
                    inside_go_pet[i] = min(inside_go_pet[i], go_encroachment)
                    if at_line:
                        line_inside_go_pet[i] = min(line_inside_go_pet[i], go_encroachment)
                if gives_way:
                    yield_time[i] = min(yield_time[i], other_arrival)
                    yield_inside[i] |= in_junction[j]
                    yield_pet[i] = min(yield_pet[i], encroachment)
                    yield_go_pet[i] = min(yield_go_pet[i], go_encroachment)
                    if at_line:
                        line_yield_go_pet[i] = min(line_yield_go_pet[i], go_encroachment)
                    start_with[j] = max(
                        min(other_arrival, other_go_arrival) - ego_go_clearance, ego_go_arrival - other_clearance
                    )
        for i2 in range(a):
            other = agent_rows[i2]
            agent_distance[i, i2] = 0.0 if i2 == i else distance[other]
            agent_conflict[i, i2] = _in_conflict(ego_move, movement[other], held[ego] or held[other], conflicts)
            agent_yield_start_pet[i, i2] = start_with[other]
        to_ego_frame = heading[ego].conjugate()
        # K nearest, nearest first, by selection (K is small); ties go to the lower row.
        for slot in range(k):
            best, best_distance = -1, np.inf
            for j in range(n):
                if not taken[j] and distance[j] < best_distance:
                    best, best_distance = j, distance[j]
            if best < 0:
                break
            taken[best] = True
            j = best
            index[i, slot] = j
            present[i, slot] = True
            dist[i, slot] = best_distance
            relative = (position[j] - position[ego]) * to_ego_frame
            relative_velocity = (velocity[j] - velocity[ego]) * to_ego_frame
            relative_heading = heading[j] * to_ego_frame
            forward[i, slot], left[i, slot] = relative.real, relative.imag
            rel_forward[i, slot], rel_left[i, slot] = relative_velocity.real, relative_velocity.imag
            heading_cos[i, slot], heading_sin[i, slot] = relative_heading.real, relative_heading.imag
            conflicting = _in_conflict(ego_move, movement[j], held[ego] or held[j], conflicts)
            same_lane = road_code[ego] == road_code[j] and lane_index[ego] == lane_index[j]
            ahead = same_lane and relative.real > 0
            conflict[i, slot] = conflicting
            has_right_of_way[i, slot] = conflicting and _gives_way(
                ego_move, movement[j], signal_priority[ego], signal_priority[j], must_yield
            )
            pet[i, slot] = pet_with[j]
            ahead_in_lane[i, slot] = ahead
            relevant[i, slot] = conflicting or ahead
            yields[i, slot] = conflicting or (same_lane and relative.real < 0)
            # Closing speed along the line of sight, from the relative position and velocity.
            closing = -(relative * relative_velocity.conjugate()).real / max(best_distance, 1e-6)
            if (conflicting or ahead) and closing > CLOSING_MIN:
                ttc[i, slot] = max(best_distance - VEHICLE_LENGTH, 0.0) / closing
    return index, pair_float, pair_bool, agent_float, agent_conflict, ego_float, ego_bool


def interaction_groups(agents: list[str], near: Neighbourhood | None, radius: float) -> dict:
    """Neighbours (other agents within `radius` m) and interaction groups (those, plus agents whose
    paths conflict at the same next junction), per agent, including itself in its group."""
    if not agents or near is None:
        return {}
    close = (near.agent_distance <= radius).tolist()
    conflicting = near.agent_conflict.tolist()
    # Plain lists: with a handful of agents, Python beats numpy's per-call cost here.
    groups = {}
    for i, agent in enumerate(agents):
        near_i, conflict_i = close[i], conflicting[i]
        groups[agent] = {
            "neighbours": [other for j, other in enumerate(agents) if near_i[j] and j != i],
            "group": [other for j, other in enumerate(agents) if near_i[j] or conflict_i[j] or j == i],
        }
    return groups
