"""Per-vehicle bookkeeping across steps, and the geometry each step derives from one bulk read.

Vehicles get a slot on departure; persistent facts (kind, route plan, departure, outcome, standing
since) live in slot-indexed arrays, and one compiled pass over the vehicles (`_derive`) turns a
step's bulk read into route geometry, standing times and signal states.

The compiled pass takes its inputs in small named structures (NamedTuples) and returns the arrays
of a TrafficView. numba types a NamedTuple argument in Python, some microseconds a call, and a plain
tuple in C: so the structures go in as plain tuples and are named again inside the compiled code,
where that costs nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from sfdpo_sumo.env.routes import DIRECTION, ENTRY, EXIT, JUNCTION, LANES, MOVEMENT, RoutePlans
from sfdpo_sumo.scenario.road_model import RoadNetwork
from sfdpo_sumo.sim.kernel import StepEvents, SumoKernel, VehicleState
from sfdpo_sumo.sim.sumo_codes import GREEN, RED, STANDING_SPEED


class TrafficView(NamedTuple):
    """Derived per-vehicle quantities for the rows of one VehicleState.

    The compiled pass returns the per-vehicle fields in 3 arrays, one per type, and the fields are
    views of their rows, in the order below (numba boxes every array it hands to Python, at about a
    microsecond apiece): the order of the fields is that layout's.
    """

    slot: np.ndarray
    road_code: np.ndarray  # equal codes = same edge (or internal lane) this step
    # floats:
    route_pos: np.ndarray  # m along the route
    dist_to_entry: np.ndarray  # m to the next junction's entry (0 inside it, inf without one)
    dist_to_exit: np.ndarray
    dist_to_goal: np.ndarray
    speed_limit: np.ndarray  # m/s on the current edge (the network's highest inside junctions)
    # s standing still (< 0.1 m/s); at a light, counted from when it let the vehicle go: a queue
    # waiting at red is the signal's doing, not a standstill (the deadlock detector's clock)
    standing_for: np.ndarray
    progress: np.ndarray  # m along the route since the previous read (0 on the first)
    previous_accel: np.ndarray  # m/s^2 at the previous read
    signal_distance: np.ndarray  # m to the next traffic light (inf: none ahead)
    signal_switch: np.ndarray  # s until that light next changes between go and stop (inf: none)
    # integers:
    next_junction: np.ndarray  # junction index, -1 once all are crossed
    next_movement: np.ndarray  # movement index through it, -1 if none
    direction: np.ndarray  # 0 left, 1 straight, 2 right, -1 none
    lane_mask: np.ndarray  # bitmask of lanes of the current edge from which the route continues
    signal_state: np.ndarray  # GREEN / YELLOW / RED of the next signal on the route, -1 none
    # booleans:
    is_av: np.ndarray
    in_junction: np.ndarray
    signal_priority: np.ndarray  # that light is a priority green ("G") for its movement now
    # of their own lengths:
    crossed_junctions: np.ndarray  # junctions some vehicle left since the last step (may repeat)
    ran_red: np.ndarray  # rows that entered a junction against red since the previous read


TURNS = ("left", "straight", "right")  # RoadNetwork's movement directions 0, 1, 2
ENDED = ("arrived", "collision")  # outcomes that terminate an agent; "timeout" truncates it


@dataclass
class StepState:
    """One read of the simulation: every vehicle's state, what the traffic bookkeeping derives from
    it, and each vehicle's row in both. The next step's actions apply to these vehicles."""

    vehicles: VehicleState
    view: TrafficView
    rows: dict[str, int]  # vehicle id -> row in vehicles and view

    @property
    def time(self) -> float:
        return self.vehicles.time

    def rows_of(self, vehicle_ids: Sequence[str]) -> np.ndarray:
        return np.array([self.rows[v] for v in vehicle_ids], dtype=np.int64)


class SlotMemory(NamedTuple):
    """What `_derive` keeps of each vehicle (by slot) from earlier reads, updated in place."""

    offset: np.ndarray  # route position at departure (lane pos - odometer); NaN before the first read
    crossings_done: np.ndarray  # junctions of its plan crossed
    standing_since: np.ndarray  # s; NaN while moving
    route_pos: np.ndarray  # m along the route at the previous read
    accel: np.ndarray  # m/s^2 at the previous read
    odometer: np.ndarray
    waiting_time: np.ndarray
    time_loss: np.ndarray
    red_light_violations: np.ndarray
    last_signal: np.ndarray  # signal state ahead at the previous read
    last_movement: np.ndarray  # movement approached at the previous read


# What each of SlotMemory's arrays holds for a slot not used yet, and its dtype.
_MEMORY_INIT: dict[str, tuple[float, type]] = {
    "offset": (np.nan, np.float64),
    "crossings_done": (0, np.int64),
    "standing_since": (np.nan, np.float64),
    "route_pos": (np.nan, np.float64),
    "accel": (0.0, np.float64),
    "odometer": (0.0, np.float64),
    "waiting_time": (0.0, np.float64),
    "time_loss": (0.0, np.float64),
    "red_light_violations": (0, np.int64),
    "last_signal": (-1, np.int64),
    "last_movement": (-1, np.int64),
}


class RoadTable(NamedTuple):
    """Facts of every road (edge or internal lane) seen so far, by road code."""

    internal: np.ndarray  # a junction's internal lane
    lanes: np.ndarray  # bitmask of its lanes
    speed: np.ndarray  # m/s, its speed limit (the network's highest for internal lanes)


class PlanTable(NamedTuple):
    """The route plans' arrays the compiled pass reads (env/routes.py)."""

    length: np.ndarray
    exit: np.ndarray
    crossing_where: np.ndarray
    crossing_what: np.ndarray


class Traffic:
    def __init__(self, network: RoadNetwork) -> None:
        self.network = network
        self.plans = RoutePlans(network)
        self._edge_lane_mask = {e: (1 << n) - 1 for e, n in network.edge_lanes.items()}
        self._top_speed = max(network.edge_speed.values())
        self._no_signals = np.zeros(0, dtype=np.int64)
        self._no_priority = np.zeros(0, dtype=bool)
        self._no_switch = np.zeros(0)
        self._road_code: dict[str, int] = {}
        self._road_internal = np.zeros(0, dtype=bool)
        self._road_lanes = np.zeros(0, dtype=np.int64)
        self._road_speed = np.zeros(0)
        self._free_flow: dict[tuple[str, ...], float] = {}  # route -> its free-flow travel time (s)
        self.reset()

    def reset(self) -> None:
        self.slot_of: dict[str, int] = {}
        self.ids: list[str] = []
        self.type_of: list[str] = []
        self.route_of: list[tuple[str, ...]] = []
        self.outcome: list[str] = []
        capacity = 64
        self.is_av = np.zeros(capacity, dtype=bool)
        self.plan = np.zeros(capacity, dtype=np.int64)
        self.depart = np.zeros(capacity)
        self.arrival = np.full(capacity, np.nan)
        self.memory = SlotMemory(
            **{name: np.full(capacity, fill, dtype) for name, (fill, dtype) in _MEMORY_INIT.items()}
        )

    def _grow(self) -> None:
        for name, filler in (("is_av", 0), ("plan", 0), ("depart", 0), ("arrival", np.nan)):
            array = getattr(self, name)
            setattr(self, name, np.concatenate([array, np.full_like(array, filler)]))
        self.memory = SlotMemory(
            **{
                name: np.concatenate([array, np.full_like(array, _MEMORY_INIT[name][0])])
                for name, array in self.memory._asdict().items()
            }
        )

    def _new_road(self, road: str) -> int:
        code = len(self._road_code)
        self._road_code[road] = code
        self._road_internal = np.append(self._road_internal, road.startswith(":"))
        self._road_lanes = np.append(self._road_lanes, self._edge_lane_mask.get(road, 0))
        self._road_speed = np.append(self._road_speed, self.network.edge_speed.get(road, self._top_speed))
        return code

    def register(self, vehicle_id: str, route: tuple[str, ...], type_id: str, is_av: bool, time: float) -> int:
        slot = len(self.ids)
        if slot >= len(self.is_av):
            self._grow()
        self.slot_of[vehicle_id] = slot
        self.ids.append(vehicle_id)
        self.type_of.append(type_id)
        self.outcome.append("driving")
        self.is_av[slot] = is_av
        self.plan[slot] = self.plans.plan_of(route)
        self.route_of.append(route)
        self.depart[slot] = time
        return slot

    def record(self, events: StepEvents, kernel: SumoKernel, pending_avs: set[str]) -> list[str]:
        """Register the departures, arrivals and collisions of SUMO's last steps; returns the AVs
        that departed (taken out of `pending_avs`)."""
        newcomers = []
        for vehicle_id, time in events.departed.items():
            is_av = vehicle_id in pending_avs
            self.register(vehicle_id, kernel.route_of(vehicle_id), kernel.type_of(vehicle_id), is_av, time)
            if is_av:
                pending_avs.discard(vehicle_id)
                newcomers.append(vehicle_id)
        for vehicle_id, time in events.arrived.items():
            if vehicle_id in self.slot_of:
                self.finish(vehicle_id, "arrived", time)
        for collider, victim, _, time in events.collisions:
            for vehicle_id in (collider, victim):
                if vehicle_id in self.slot_of:
                    self.finish(vehicle_id, "collision", time)
        return newcomers

    def outcomes(
        self, agents: list[str], now: float, horizon_reached: bool, time_limit: dict[str, float]
    ) -> dict[str, str]:
        """The agents whose trip ended in this step: arrived, collision (recorded while advancing) or
        timeout (longer in the network than its time limit, or the horizon), which is recorded here."""
        outcome: dict[str, str] = {}
        for agent in agents:
            slot = self.slot_of[agent]
            recorded = self.outcome[slot]
            if recorded in ENDED:
                outcome[agent] = recorded
            elif horizon_reached or now - self.depart[slot] >= time_limit[agent]:
                outcome[agent] = "timeout"
                self.finish(agent, "timeout", now)
        return outcome

    def finish_episode(self, avs: list[str], now: float) -> None:
        """The episode ends: its AVs still driving time out, its HVs still on their way are unfinished."""
        for agent in avs:
            if agent in self.slot_of:
                self.finish(agent, "timeout", now)
        for vehicle_id in self.ids:
            self.finish(vehicle_id, "unfinished", now)

    def finish(self, vehicle_id: str, outcome: str, time: float) -> None:
        slot = self.slot_of[vehicle_id]
        if self.outcome[slot] == "driving":
            self.outcome[slot] = outcome
            self.arrival[slot] = time

    def view(
        self, state: VehicleState, signals: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    ) -> TrafficView:
        """signals: every movement's light now (env/signals.py MovementSignals.read): its state
        (GREEN/YELLOW/RED, -1 none), whether it is a priority green, s until it switches."""
        n = len(state)
        slot = np.fromiter(map(self.slot_of.__getitem__, state.ids), dtype=np.int64, count=n)
        # Roads (edges, or internal lanes of junctions) get a code on first sight; their facts are arrays.
        code_of = self._road_code
        try:  # map over the dict's own lookup: no Python frame per vehicle
            road_code = np.fromiter(map(code_of.__getitem__, state.road), dtype=np.int64, count=n)
        except KeyError:  # roads seen for the first time (in an episode's first reads): codes in order of sight
            for road in state.road:
                if road not in code_of:
                    self._new_road(road)
            road_code = np.fromiter(map(code_of.__getitem__, state.road), dtype=np.int64, count=n)
        movement_signal, movement_priority, movement_switch = (
            (self._no_signals, self._no_priority, self._no_switch) if signals is None else signals
        )
        plans = self.plans
        floats, integers, booleans, crossed, ran_red = _derive(
            state.time,
            slot,
            road_code,
            state.speed,
            state.accel,
            state.lane_pos,
            state.odometer,
            state.waiting_time,
            state.time_loss,
            self.is_av,
            self.plan,
            (self._road_internal, self._road_lanes, self._road_speed),  # a RoadTable
            (plans.length, plans.exit, plans.crossing_where, plans.crossing_what),  # a PlanTable
            movement_signal,
            movement_priority,
            movement_switch,
            signals is not None,
            tuple(self.memory),
        )
        return TrafficView._make((slot, road_code, *floats, *integers, *booleans, crossed, ran_red))

    def _movement(self, slot: int) -> dict:
        """Where a vehicle came from and went (its route's first and last edges), how it turned at its
        first junction, and its route's free-flow travel time (s; RoadNetwork.free_flow_time)."""
        route = self.route_of[slot]
        first = self.plans.crossing_what[self.plan[slot], 0]
        turn = TURNS[int(first[DIRECTION])] if first[MOVEMENT] >= 0 else ""
        if route not in self._free_flow:
            self._free_flow[route] = self.network.free_flow_time(route)
        return {"from_edge": route[0], "to_edge": route[-1], "turn": turn, "free_flow_time": self._free_flow[route]}

    def records(self, now: float) -> list[dict]:
        """One record per vehicle seen this episode (AVs and HVs)."""
        records = []
        memory = self.memory
        for slot, vehicle_id in enumerate(self.ids):
            end = self.arrival[slot] if not np.isnan(self.arrival[slot]) else now
            travel_time = end - self.depart[slot]
            records.append(
                {
                    "vehicle_id": vehicle_id,
                    "kind": "av" if self.is_av[slot] else "hv",
                    "vtype": self.type_of[slot],
                    "depart": float(self.depart[slot]),
                    "arrival": float(self.arrival[slot]),
                    "travel_time": float(travel_time),
                    "route_length": float(self.plans.length[self.plan[slot]]),
                    "distance": float(memory.odometer[slot]),
                    "mean_speed": float(memory.odometer[slot] / travel_time) if travel_time > 0 else 0.0,
                    "time_loss": float(memory.time_loss[slot]),
                    "waiting_time": float(memory.waiting_time[slot]),
                    "red_light_violations": int(memory.red_light_violations[slot]),
                    "outcome": self.outcome[slot],
                    **self._movement(slot),
                }
            )
        return records


@njit(cache=True)
def _derive(
    time,
    slot,
    road_code,
    speed,
    accel,
    lane_pos,
    odometer,
    waiting_time,
    time_loss,
    is_av_of_slot,
    plan_of_slot,
    road_table,
    plan_table,
    movement_signal,
    movement_priority,
    movement_switch,
    signalised,
    slot_memory,
):
    """One pass over the vehicles: route geometry, standing times and signals, from the bulk read and
    the slot-indexed memory of earlier reads (updated in place)."""
    roads, plans, memory = RoadTable(*road_table), PlanTable(*plan_table), SlotMemory(*slot_memory)
    n = slot.size
    # The outputs, in TrafficView's layout (the order of its fields).
    floats = np.empty((10, n))
    integers = np.empty((5, n), np.int64)
    booleans = np.empty((3, n), np.bool_)
    route_pos, dist_to_entry, dist_to_exit, dist_to_goal = floats[0], floats[1], floats[2], floats[3]
    speed_limit, standing_for, progress, previous_accel = floats[4], floats[5], floats[6], floats[7]
    signal_distance = floats[8]
    signal_distance[:] = np.inf
    signal_switch = floats[9]
    signal_switch[:] = np.inf
    next_junction, movement, direction, lane_mask = integers[0], integers[1], integers[2], integers[3]
    signal_state = integers[4]
    signal_state[:] = -1
    is_av, in_junction, signal_priority = booleans[0], booleans[1], booleans[2]
    signal_priority[:] = False
    crossed = np.empty(n * plans.exit.shape[1], np.int64)  # a vehicle may leave several junctions at once
    ran_red = np.empty(n, np.int64)
    n_crossed = n_red = 0
    for i in range(n):
        s, code, plan = slot[i], road_code[i], plan_of_slot[slot[i]]
        inside = roads.internal[code]
        in_junction[i] = inside
        speed_limit[i] = roads.speed[code]
        if np.isnan(memory.offset[s]):  # the first read after departure: where on its first edge it started
            memory.offset[s] = lane_pos[i] - odometer[i]
        position = odometer[i] + memory.offset[s]
        route_pos[i] = position
        done = 0  # junctions already crossed
        for c in range(plans.exit.shape[1]):
            done += plans.exit[plan, c] <= position
        m = plans.crossing_what[plan, done, MOVEMENT]  # the next crossing, or the sentinel row
        movement[i], next_junction[i], direction[i] = (
            m,
            plans.crossing_what[plan, done, JUNCTION],
            plans.crossing_what[plan, done, DIRECTION],
        )
        dist_to_entry[i] = max(plans.crossing_where[plan, done, ENTRY] - position, 0.0)  # inf when none is ahead
        dist_to_exit[i] = max(plans.crossing_where[plan, done, EXIT] - position, 0.0)
        dist_to_goal[i] = max(plans.length[plan] - position, 0.0)
        # Lanes of the current edge that lead on along the route; on the last edge, all of them.
        lane_mask[i] = plans.crossing_what[plan, done, LANES] if (m >= 0 and not inside) else roads.lanes[code]
        for d in range(memory.crossings_done[s], done):  # rare: only when the vehicle left a junction
            crossed[n_crossed] = plans.crossing_what[plan, d, JUNCTION]
            n_crossed += 1
        memory.crossings_done[s] = done

        if speed[i] < STANDING_SPEED:
            if np.isnan(memory.standing_since[s]):
                memory.standing_since[s] = time
            standing_for[i] = time - memory.standing_since[s]
        else:
            memory.standing_since[s] = np.nan
            standing_for[i] = 0.0
        progress[i] = 0.0 if np.isnan(memory.route_pos[s]) else position - memory.route_pos[s]
        previous_accel[i] = memory.accel[s]
        memory.route_pos[s], memory.accel[s], memory.odometer[s] = position, accel[i], odometer[i]
        memory.waiting_time[s], memory.time_loss[s] = waiting_time[i], time_loss[i]
        if signalised:
            state = movement_signal[m] if m >= 0 else -1
            signal_state[i] = state
            if state >= 0:
                signal_distance[i] = dist_to_entry[i]
                signal_switch[i] = movement_switch[m]
                signal_priority[i] = movement_priority[m]
                if state != GREEN and not inside:  # held by the light: its standstill clock starts at green
                    if not np.isnan(memory.standing_since[s]):
                        memory.standing_since[s] = time
                    standing_for[i] = 0.0
            # Entered the junction it was approaching (it is inside, or already past it), with the
            # light red at the previous read and still red now.
            was = memory.last_movement[s]
            if was >= 0 and (inside or m != was) and memory.last_signal[s] == RED and movement_signal[was] == RED:
                ran_red[n_red] = i
                n_red += 1
                memory.red_light_violations[s] += 1
            memory.last_signal[s] = -1 if inside else state
            memory.last_movement[s] = -1 if inside else m
    for i in range(n):
        is_av[i] = is_av_of_slot[slot[i]]
    return floats, integers, booleans, crossed[:n_crossed].copy(), ran_red[:n_red].copy()
