"""The numba kernels against plain-numpy references on random inputs.

Each reference is written here from the kernel's documented meaning (kinematics, the ego frame,
nearest-first selection, closing speed along the line of sight), not from its loops: the time to
cover a distance comes from bisection on the position function, the ego frame from a rotation
matrix, the K nearest from a stable sort.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from sfdpo_sumo.env.actions import LANE_INTENT, commands
from sfdpo_sumo.env.kinematics import time_to_cover
from sfdpo_sumo.env.neighbourhood import CLOSING_MIN, VEHICLE_LENGTH, neighbourhood

SEEDS = range(6)


# --- the observation's layout -----------------------------------------------------------------


def test_observation_index_constants_name_every_field_once() -> None:
    """The compiled writer's index constants (EGO_*, NB_*) agree with the field-name tables."""
    from sfdpo_sumo.env import observations as layout

    for prefix, fields in (("EGO_", layout.EGO_FIELDS), ("NB_", layout.NEIGHBOUR_FIELDS)):
        constants = {
            name.removeprefix(prefix).lower(): value
            for name, value in vars(layout).items()
            if name.startswith(prefix) and isinstance(value, int)
        }
        assert constants == {field: i for i, field in enumerate(fields)}, prefix


# --- time_to_cover ---------------------------------------------------------------------------


def reference_time_to_cover(distance: np.ndarray, speed: np.ndarray, accel: np.ndarray, top: np.ndarray) -> np.ndarray:
    """Bisection on the distance driven by time t: speed rising at `accel` up to max(top, speed,
    0.1), then held; without acceleration, cruising at max(speed, 0.1)."""
    distance, speed, accel, top = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (distance, speed, accel, top))
    )
    cruise = np.maximum(top, np.maximum(speed, 0.1))
    rate = np.where(accel > 0, accel, 1.0)  # placeholder where there is no ramp

    def driven(t: np.ndarray) -> np.ndarray:
        ramp_end = (cruise - speed) / rate
        ramping = np.minimum(t, ramp_end)
        accelerating = speed * ramping + 0.5 * rate * ramping**2 + cruise * np.maximum(t - ramp_end, 0.0)
        return np.where(accel > 0, accelerating, np.maximum(speed, 0.1) * t)

    low, high = np.zeros_like(distance), np.ones_like(distance)
    while (driven(high) < distance).any():
        high = np.where(driven(high) < distance, 2 * high, high)
    for _ in range(200):
        middle = 0.5 * (low + high)
        short = driven(middle) < distance
        low, high = np.where(short, middle, low), np.where(short, high, middle)
    return np.where(distance <= 0, 0.0, 0.5 * (low + high))


@pytest.mark.parametrize("seed", SEEDS)
def test_time_to_cover_matches_the_kinematics(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 400
    distance = rng.uniform(-5.0, 150.0, n)
    speed = rng.uniform(0.0, 20.0, n)
    speed[rng.random(n) < 0.1] = 0.0  # standing starts
    accel = rng.uniform(-1.0, 4.0, n)  # some without acceleration
    top = rng.uniform(0.0, 20.0, n)  # some below the current speed
    got = np.array([time_to_cover(*args) for args in zip(distance, speed, accel, top)])
    np.testing.assert_allclose(got, reference_time_to_cover(distance, speed, accel, top), rtol=1e-9, atol=1e-9)


# --- neighbourhood ---------------------------------------------------------------------------


def random_traffic(rng: np.random.Generator, n: int, movements: int) -> tuple[SimpleNamespace, SimpleNamespace]:
    """A VehicleState and TrafficView with the fields the neighbourhood reads, in the kernel's dtypes.
    Few roads and lanes, so that vehicles share a lane often; movement -1 is "no junction ahead"."""
    leader = np.where(rng.random(n) < 0.6, rng.integers(0, n, n), -1).astype(np.int64)
    state = SimpleNamespace(
        x=rng.uniform(0.0, 80.0, n),
        y=rng.uniform(0.0, 80.0, n),
        speed=rng.uniform(0.0, 15.0, n) * (rng.random(n) > 0.15),
        angle=rng.uniform(0.0, 360.0, n),
        lane_index=rng.integers(0, 2, n).astype(np.int64),
        leader=leader,
        leader_gap=rng.uniform(-1.0, 60.0, n),
    )
    view = SimpleNamespace(
        road_code=rng.integers(0, 3, n).astype(np.int64),
        next_movement=rng.integers(-1, movements, n).astype(np.int64),
        in_junction=rng.random(n) < 0.2,
        dist_to_entry=rng.uniform(0.0, 80.0, n),
        dist_to_exit=rng.uniform(5.0, 120.0, n),
        speed_limit=rng.uniform(8.0, 15.0, n),
        # Some approach a light: green (with or without priority), amber or red; -1 none.
        signal_state=np.where(rng.random(n) < 0.5, rng.integers(0, 3, n), -1).astype(np.int64),
    )
    view.signal_priority = (view.signal_state == 0) & (rng.random(n) < 0.5)
    view.dist_to_entry[view.in_junction] = 0.0
    # Some wait at their stop line: the only place where the held pace's 1 m/s floor reaches the line
    # sooner than full acceleration from rest would (the shield's coordination takes the earlier).
    at_line = ~view.in_junction & (rng.random(n) < 0.25)
    view.dist_to_entry[at_line] = rng.uniform(0.0, 0.7, at_line.sum())
    state.speed[at_line] = 0.0
    return state, view


def random_movements(rng: np.random.Generator, movements: int) -> tuple[np.ndarray, np.ndarray]:
    """Symmetric foes and who yields among them, padded with a last row and column for "none"."""
    conflicts = np.zeros((movements + 1, movements + 1), dtype=bool)
    upper = np.triu(rng.random((movements, movements)) < 0.5, 1)
    conflicts[:movements, :movements] = upper | upper.T
    must_yield = conflicts & (rng.random(conflicts.shape) < 0.5)
    return conflicts, must_yield


def reference_neighbourhood(
    state: SimpleNamespace,
    view: SimpleNamespace,
    agents: np.ndarray,
    k: int,
    radius: float,
    conflicts: np.ndarray,
    must_yield: np.ndarray,
    accel_max: float,
    zones: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    n, a = len(state.x), len(agents)
    theta = np.radians(state.angle)
    heading = np.stack([np.sin(theta), np.cos(theta)], axis=1)  # x east, y north; SUMO: 0 = north, clockwise
    position = np.stack([state.x, state.y], axis=1)
    velocity = state.speed[:, None] * heading
    pace = np.maximum(state.speed, 1.0)
    arrival = np.where(view.in_junction, 0.0, view.dist_to_entry / pace)
    clearance = view.dist_to_exit / pace
    move = view.next_movement

    def pair_times(ego: int) -> tuple:
        """Per other vehicle: its arrival and clearance, ego's (held speed and go-now), whether the
        two still meet, and its arrival were it to go now; over the junction, or at their conflict zone."""
        top = view.speed_limit[ego]
        if zones is None:
            to_entry = 0.0 if view.in_junction[ego] else view.dist_to_entry[ego]
            go_to = reference_time_to_cover(to_entry, state.speed[ego], accel_max, top)
            go_past = reference_time_to_cover(view.dist_to_exit[ego], state.speed[ego], accel_max, top)
            ones = np.ones(n)
            ego_times = (arrival[ego] * ones, clearance[ego] * ones, go_to * ones, go_past * ones)
            other_go = np.where(
                view.in_junction,
                0.0,
                reference_time_to_cover(view.dist_to_entry, state.speed, accel_max, view.speed_limit),
            )
            return arrival, clearance, *ego_times, np.ones(n, bool), other_go
        length, path_speed, entry, exit_ = zones
        if move[ego] < 0:  # no junction ahead: it meets nobody
            return (*(np.zeros(n),) * 6, np.zeros(n, bool), np.zeros(n))
        driven = np.where(move >= 0, length[move] - view.dist_to_exit, 0.0)
        before = np.maximum(-driven, 0.0)
        inside_pace = np.maximum(np.minimum(state.speed, path_speed[move]), 1.0)

        def held(distance: np.ndarray, v: int | np.ndarray) -> np.ndarray:
            """At the present speed to the entry, then at most the path's speed limit."""
            first = np.minimum(np.maximum(distance, 0.0), before[v])
            return first / pace[v] + np.maximum(distance - first, 0.0) / inside_pace[v]

        def go(distance: float, vehicle: int) -> float:
            """At full acceleration: up to its lane's limit to the entry, then to its path's."""
            v, top, inside = state.speed[vehicle], view.speed_limit[vehicle], path_speed[move[vehicle]]
            if distance <= before[vehicle]:
                return reference_time_to_cover(max(distance, 0.0), v, accel_max, top)
            entry_speed = min(np.sqrt(v * v + 2 * accel_max * before[vehicle]), max(top, v), inside)
            return reference_time_to_cover(before[vehicle], v, accel_max, top) + reference_time_to_cover(
                distance - before[vehicle], entry_speed, accel_max, inside
            )

        ego_to = entry[move[ego], move] - driven[ego]
        ego_past = exit_[move[ego], move] + VEHICLE_LENGTH - driven[ego]
        other_to = entry[move, move[ego]] - driven
        other_past = exit_[move, move[ego]] + VEHICLE_LENGTH - driven
        return (
            held(other_to, others),
            held(other_past, others),
            held(ego_to, ego),
            held(ego_past, ego),
            np.array([go(d, ego) for d in ego_to]),
            np.array([go(d, ego) for d in ego_past]),
            (ego_past > 0) & (other_past > 0),
            np.array([go(d, j) if move[j] >= 0 else np.inf for j, d in enumerate(other_to)]),
        )

    # Held back by a red or amber it can still stop for (at 4.5 m/s^2): not in anyone's way, and no
    # gap of its own to judge.
    held = (view.signal_state >= 1) & ~view.in_junction & (view.dist_to_entry >= state.speed**2 / (2 * 4.5))

    def foes(i: int, j: np.ndarray) -> np.ndarray:
        return (move[i] >= 0) & (move[j] >= 0) & conflicts[move[i], move[j]] & ~held[j] & ~held[i]

    def gives_way(i: int, j: np.ndarray) -> np.ndarray:
        """A priority green gives way to no one; otherwise to a priority green, or by the matrix."""
        return ~view.signal_priority[i] & (view.signal_priority[j] | must_yield[move[i], move[j]])

    per_slot = {
        "rows": np.full((a, k), -1),
        "present": np.zeros((a, k), bool),
        "distance": np.zeros((a, k)),
        "forward": np.zeros((a, k)),
        "left": np.zeros((a, k)),
        "rel_forward_speed": np.zeros((a, k)),
        "rel_left_speed": np.zeros((a, k)),
        "heading_cos": np.zeros((a, k)),
        "heading_sin": np.zeros((a, k)),
        "conflict": np.zeros((a, k), bool),
        "has_right_of_way": np.zeros((a, k), bool),
        "pet": np.full((a, k), np.inf),
        "ahead_in_lane": np.zeros((a, k), bool),
        "relevant": np.zeros((a, k), bool),
        "yields_to_ego": np.zeros((a, k), bool),
        "ttc": np.full((a, k), np.inf),
    }
    per_agent = {
        name: np.full(a, np.inf)
        for name in (
            "conflict_time",
            "conflict_pet",
            "yield_time",
            "yield_pet",
            "conflict_go_pet",
            "yield_go_pet",
            "inside_go_pet",
        )
    }
    per_agent |= {"conflict_inside": np.zeros(a, bool), "yield_inside": np.zeros(a, bool)}
    per_agent |= {"leader_gap": np.full(a, np.inf), "leader_closing": np.zeros(a), "leader_ttc": np.full(a, np.inf)}
    agent_distance, agent_conflict = np.zeros((a, a)), np.zeros((a, a), bool)
    agent_yield_start_pet = np.full((a, a), np.inf)

    others = np.arange(n)
    for i, ego in enumerate(agents):
        times = pair_times(ego)
        other_arrival, other_clearance, ego_arrival, ego_clearance, go_arrival, go_clearance, meet, other_go = times
        encroachment = np.maximum(other_arrival - ego_clearance, ego_arrival - other_clearance)
        go_encroachment = np.maximum(other_arrival - go_clearance, go_arrival - other_clearance)
        # Both going now: the other at the earlier of its held pace and full acceleration.
        start_arrival = np.minimum(other_arrival, other_go)
        start_encroachment = np.maximum(start_arrival - go_clearance, go_arrival - other_clearance)
        d = np.linalg.norm(position - position[ego], axis=1)
        in_range = (others != ego) & (d <= radius)
        # The ego frame: rows are ego's forward axis and its left (90 degrees anticlockwise).
        forward_axis = heading[ego]
        frame = np.array([forward_axis, [-forward_axis[1], forward_axis[0]]])
        nearest = [j for j in np.argsort(d, kind="stable") if in_range[j]][:k]
        for slot, j in enumerate(nearest):
            relative = frame @ (position[j] - position[ego])
            relative_velocity = frame @ (velocity[j] - velocity[ego])
            conflicting = bool(foes(ego, np.array([j]))[0])
            same_lane = view.road_code[j] == view.road_code[ego] and state.lane_index[j] == state.lane_index[ego]
            ahead = same_lane and relative[0] > 0
            closing = -relative @ relative_velocity / d[j]  # how fast the distance shrinks
            row = per_slot
            row["rows"][i, slot], row["present"][i, slot], row["distance"][i, slot] = j, True, d[j]
            row["forward"][i, slot], row["left"][i, slot] = relative
            row["rel_forward_speed"][i, slot], row["rel_left_speed"][i, slot] = relative_velocity
            row["heading_cos"][i, slot], row["heading_sin"][i, slot] = frame @ heading[j]
            row["conflict"][i, slot] = conflicting
            row["has_right_of_way"][i, slot] = conflicting and bool(gives_way(ego, np.array([j]))[0])
            if conflicting and meet[j]:
                row["pet"][i, slot] = encroachment[j]
            row["ahead_in_lane"][i, slot] = ahead
            row["relevant"][i, slot] = conflicting or ahead
            row["yields_to_ego"][i, slot] = conflicting or (same_lane and relative[0] < 0)
            if (conflicting or ahead) and closing > CLOSING_MIN:
                row["ttc"][i, slot] = max(d[j] - VEHICLE_LENGTH, 0.0) / closing
        # Gap acceptance over every conflicting vehicle, however far.
        foe = foes(ego, others) & (others != ego) & meet
        yield_to = foe & gives_way(ego, others)
        for prefix, chosen in (("conflict", foe), ("yield", yield_to)):
            if chosen.any():
                per_agent[f"{prefix}_time"][i] = other_arrival[chosen].min()
                per_agent[f"{prefix}_inside"][i] = view.in_junction[chosen].any()
                per_agent[f"{prefix}_pet"][i] = encroachment[chosen].min()
                per_agent[f"{prefix}_go_pet"][i] = go_encroachment[chosen].min()
        # At ego's priority green, a vehicle standing inside without priority waits for ego.
        waiting = view.signal_priority[ego] & ~view.signal_priority & (state.speed < 0.5)
        if (foe & view.in_junction & ~waiting).any():
            per_agent["inside_go_pet"][i] = go_encroachment[foe & view.in_junction & ~waiting].min()
        leader = state.leader[ego]
        if leader >= 0:
            gap, closing = max(state.leader_gap[ego], 0.0), state.speed[ego] - state.speed[leader]
            per_agent["leader_gap"][i], per_agent["leader_closing"][i] = gap, closing
            if closing > CLOSING_MIN:
                per_agent["leader_ttc"][i] = gap / closing
        agent_distance[i] = np.where(in_range, d, np.inf)[agents]
        agent_distance[i, i] = 0.0
        agent_conflict[i] = foes(ego, agents)
        agent_yield_start_pet[i] = np.where(yield_to, start_encroachment, np.inf)[agents]
    return (
        per_slot
        | per_agent
        | {
            "agent_distance": agent_distance,
            "agent_conflict": agent_conflict,
            "agent_yield_start_pet": agent_yield_start_pet,
            # Without waiting points inside the junction the shield's line PETs are the others.
            "line_yield_go_pet": per_agent["yield_go_pet"],
            "line_inside_go_pet": per_agent["inside_go_pet"],
            "wait_room": np.full(len(agents), np.inf),
        }
    )


def random_zones(rng: np.random.Generator, movements: int, view: SimpleNamespace) -> tuple:
    """Path lengths, speed limits and conflict zones along them (padded), and each vehicle's dist_to_exit made
    consistent with its path: its entry distance plus the path's length before the junction."""
    length = np.zeros(movements + 1)
    length[:movements] = rng.uniform(8.0, 25.0, movements)
    path_speed = np.full(movements + 1, np.inf)
    path_speed[:movements] = rng.uniform(5.0, 15.0, movements)
    entry = rng.uniform(0.0, 0.6, (movements + 1, movements + 1)) * length[:, None]
    exit_ = np.minimum(entry + rng.uniform(1.0, 8.0, entry.shape), length[:, None])
    known = view.next_movement >= 0
    inside = known & view.in_junction
    view.dist_to_exit[inside] = rng.uniform(0.1, 1.0, inside.sum()) * length[view.next_movement[inside]]
    outside = known & ~view.in_junction
    view.dist_to_exit[outside] = view.dist_to_entry[outside] + length[view.next_movement[outside]]
    return length, path_speed, entry, exit_


@pytest.mark.parametrize("use_zones", [False, True], ids=["junction", "zones"])
@pytest.mark.parametrize("seed", SEEDS)
def test_neighbourhood_matches_the_numpy_reference(seed: int, use_zones: bool) -> None:
    rng = np.random.default_rng(seed)
    n, movements, k, radius, accel_max = int(rng.integers(2, 30)), 6, 6, 40.0, 2.6
    state, view = random_traffic(rng, n, movements)
    conflicts, must_yield = random_movements(rng, movements)
    zones = random_zones(rng, movements, view) if use_zones else None
    agents = rng.permutation(n)[: int(rng.integers(1, n + 1))].astype(np.int64)
    near = neighbourhood(state, view, agents, k, radius, conflicts, must_yield, accel_max, zones)
    expected = reference_neighbourhood(state, view, agents, k, radius, conflicts, must_yield, accel_max, zones)
    assert set(expected) == set(near._fields)
    for name, want in expected.items():
        got = getattr(near, name)
        assert got.shape == want.shape, name
        if want.dtype == bool:
            np.testing.assert_array_equal(got, want, err_msg=name)
        else:
            np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9, err_msg=name)


def test_neighbourhood_of_a_simple_scene() -> None:
    """By hand: ego heading east at 10 m/s, one car 20 m ahead in its lane at 4 m/s, one 10 m to its
    left (north) heading north; only the first is closing."""
    state = SimpleNamespace(
        x=np.array([0.0, 20.0, 0.0]),
        y=np.array([0.0, 0.0, 10.0]),
        speed=np.array([10.0, 4.0, 5.0]),
        angle=np.array([90.0, 90.0, 0.0]),
        lane_index=np.zeros(3, np.int64),
        leader=np.full(3, -1, np.int64),
        leader_gap=np.zeros(3),
    )
    view = SimpleNamespace(
        road_code=np.array([0, 0, 1], np.int64),
        next_movement=np.full(3, -1, np.int64),
        in_junction=np.zeros(3, bool),
        dist_to_entry=np.full(3, np.inf),
        dist_to_exit=np.full(3, np.inf),
        speed_limit=np.full(3, 13.9),
        signal_state=np.full(3, -1, np.int64),
        signal_priority=np.zeros(3, bool),
    )
    none = np.zeros((1, 1), bool)
    near = neighbourhood(state, view, np.array([0]), 3, 50.0, none, none, 2.6)
    np.testing.assert_array_equal(near.rows[0], [2, 1, -1])
    np.testing.assert_allclose(near.forward[0, :2], [0.0, 20.0], atol=1e-12)
    np.testing.assert_allclose(near.left[0, :2], [10.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(near.rel_forward_speed[0, :2], [-10.0, -6.0], atol=1e-12)
    np.testing.assert_allclose(near.rel_left_speed[0, :2], [5.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(near.heading_cos[0, :2], [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(near.heading_sin[0, :2], [1.0, 0.0], atol=1e-12)  # heading north: to ego's left
    np.testing.assert_array_equal(near.ahead_in_lane[0], [False, True, False])
    assert near.ttc[0, 1] == pytest.approx((20.0 - VEHICLE_LENGTH) / 6.0) and np.isinf(near.ttc[0, 0])


@pytest.mark.parametrize("other_into_path", [7.0, 15.0], ids=["standing-in-the-zone", "past-the-zone"])
def test_conflict_zones_of_a_simple_scene(other_into_path: float) -> None:
    """By hand: ego 12 m before the junction at 6 m/s; a priority vehicle standing 7 m along its
    20 m path. Their paths meet 8-12 m along ego's and 5-9 m along the other's. Standing in the
    zone, it holds it for (9 + 5 - 7) m at the 1 m/s floor of a standing pace: ego, there in
    20 / 6 s, would meet it. Past the zone (its rear at 10 m), it no longer counts; over the whole
    junction it still would."""
    state = SimpleNamespace(
        x=np.array([0.0, 20.0]),
        y=np.array([0.0, 5.0]),
        speed=np.array([6.0, 0.0]),
        angle=np.array([90.0, 0.0]),
        lane_index=np.zeros(2, np.int64),
        leader=np.full(2, -1, np.int64),
        leader_gap=np.zeros(2),
    )
    view = SimpleNamespace(
        road_code=np.array([0, 1], np.int64),
        next_movement=np.array([0, 1], np.int64),
        in_junction=np.array([False, True]),
        dist_to_entry=np.array([12.0, 0.0]),
        dist_to_exit=np.array([32.0, 20.0 - other_into_path]),
        speed_limit=np.full(2, 13.9),
        signal_state=np.full(2, -1, np.int64),
        signal_priority=np.zeros(2, bool),
    )
    conflicts = np.zeros((3, 3), bool)
    conflicts[0, 1] = conflicts[1, 0] = True
    must_yield = np.zeros((3, 3), bool)
    must_yield[0, 1] = True
    entry, exit_ = np.zeros((3, 3)), np.full((3, 3), 20.0)
    entry[0, 1], exit_[0, 1], entry[1, 0], exit_[1, 0] = 8.0, 12.0, 5.0, 9.0
    zones = (np.array([20.0, 20.0, 0.0]), np.array([10.0, 10.0, np.inf]), entry, exit_)
    near = neighbourhood(state, view, np.array([0]), 2, 50.0, conflicts, must_yield, 2.6, zones)
    whole = neighbourhood(state, view, np.array([0]), 2, 50.0, conflicts, must_yield, 2.6)
    if other_into_path == 7.0:
        ego_arrival, ego_clear, other_clear = 20.0 / 6.0, (12.0 + VEHICLE_LENGTH + 12.0) / 6.0, 9.0 + 5.0 - 7.0
        expected = max(0.0 - ego_clear, ego_arrival - other_clear)
        assert near.yield_pet[0] == pytest.approx(expected) and near.pet[0, 0] == pytest.approx(expected)
        assert near.yield_time[0] == 0.0
    else:
        assert np.isinf(near.yield_pet[0]) and np.isinf(near.yield_go_pet[0]) and np.isinf(near.pet[0, 0])
    # Over the whole junction: in it until its front leaves (at the 1 m/s floor), ego from its entry.
    assert whole.yield_pet[0] == pytest.approx(max(0.0 - 32.0 / 6.0, 12.0 / 6.0 - (20.0 - other_into_path)))


# --- actions.commands ------------------------------------------------------------------------


def reference_commands(
    action: np.ndarray,
    rows: np.ndarray,
    speed: np.ndarray,
    speed_limit: np.ndarray,
    lane_index: np.ndarray,
    lane_mask: np.ndarray,
    in_junction: np.ndarray,
    accel_max: float,
    decel: float,
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    throttle = np.clip(action[:, 0], -1.0, 1.0)
    wanted = np.where(throttle >= 0, throttle * accel_max, throttle * decel)
    # Never past the speed limit within the decision, and never harder than the comfortable deceleration.
    headroom = (speed_limit[rows] - speed[rows]) / dt
    acceleration = np.minimum(wanted, np.maximum(headroom, -decel))
    wish = np.select([action[:, 1] > LANE_INTENT, action[:, 1] < -LANE_INTENT], [1, -1], 0)
    target = lane_index[rows] + wish
    allowed = (lane_mask[rows] & (1 << np.clip(target, 0, 62))) != 0
    granted = (wish != 0) & (target >= 0) & allowed & ~in_junction[rows]
    return acceleration, np.where(granted, target, -1)


@pytest.mark.parametrize("seed", SEEDS)
def test_commands_match_the_numpy_reference(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, dt = 40, float(rng.choice([0.5, 1.0]))
    rows = rng.permutation(n)[: int(rng.integers(1, n + 1))].astype(np.int64)
    action = rng.uniform(-1.5, 1.5, (len(rows), 2))  # outside the Box too
    action[rng.random(len(rows)) < 0.2, 1] = rng.choice([-LANE_INTENT, LANE_INTENT])  # exactly at the threshold
    speed = rng.uniform(0.0, 18.0, n)
    speed_limit = rng.uniform(5.0, 15.0, n)  # some vehicles already faster
    lane_index = rng.integers(0, 4, n).astype(np.int64)
    lane_mask = rng.integers(0, 16, n).astype(np.int64)
    in_junction = rng.random(n) < 0.2
    args = (action, rows, speed, speed_limit, lane_index, lane_mask, in_junction, 2.6, 4.5, dt)
    acceleration, target_lane = commands(*args)
    want_acceleration, want_target = reference_commands(*args)
    np.testing.assert_allclose(acceleration, want_acceleration, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(target_lane, want_target)
    assert target_lane.dtype == np.int64 and acceleration.shape == (len(rows),)
