"""Per-vehicle bookkeeping across steps, and the geometry each step derives from one bulk read.

Vehicles get a slot on departure; persistent facts (kind, route plan, departure, outcome, standing
since) live in slot-indexed arrays, so a step's derived quantities are numpy gathers, not loops.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sfdpo_sumo.env.routes import DIRECTION, ENTRY, EXIT, JUNCTION, LANES, MOVEMENT, RoutePlans
from sfdpo_sumo.scenario.network import RoadNetwork
from sfdpo_sumo.sim.kernel import RED, STANDING_SPEED, VehicleState


@dataclass
class TrafficView:
    """Derived per-vehicle quantities for the rows of one VehicleState."""

    slot: np.ndarray
    is_av: np.ndarray
    route_pos: np.ndarray  # m along the route
    dist_to_entry: np.ndarray  # m to the next junction's entry (0 inside it, inf without one)
    dist_to_exit: np.ndarray
    dist_to_goal: np.ndarray
    next_junction: np.ndarray  # junction index, -1 once all are crossed
    next_movement: np.ndarray  # movement index through it, -1 if none
    direction: np.ndarray  # 0 left, 1 straight, 2 right, -1 none
    in_junction: np.ndarray
    lane_mask: np.ndarray  # bitmask of lanes of the current edge from which the route continues
    road_code: np.ndarray  # equal codes = same edge (or internal lane) this step
    speed_limit: np.ndarray  # m/s on the current edge (the network's highest inside junctions)
    standing_for: np.ndarray  # s standing still (< 0.1 m/s)
    progress: np.ndarray  # m along the route since the previous read (0 on the first)
    previous_accel: np.ndarray  # m/s^2 at the previous read
    crossed_junctions: np.ndarray  # junctions some vehicle left since the last step (may repeat)
    signal_distance: np.ndarray  # m to the next traffic light (inf: none ahead)
    signal_state: np.ndarray  # GREEN / YELLOW / RED of the next signal on the route, -1 none
    ran_red: np.ndarray  # rows that entered a junction against red since the previous read


class Traffic:
    def __init__(self, network: RoadNetwork) -> None:
        self.network = network
        self.plans = RoutePlans(network)
        self._edge_lane_mask = {e: (1 << n) - 1 for e, n in network.edge_lanes.items()}
        self._top_speed = max(network.edge_speed.values())
        self._no_rows = np.zeros(0, dtype=np.int64)
        self._road_code: dict[str, int] = {}
        self._road_internal = np.zeros(0, dtype=bool)
        self._road_lanes = np.zeros(0, dtype=np.int64)
        self._road_speed = np.zeros(0)
        self.reset()

    def reset(self) -> None:
        self.slot_of: dict[str, int] = {}
        self.ids: list[str] = []
        self.type_of: list[str] = []
        self.outcome: list[str] = []
        capacity = 64
        self.is_av = np.zeros(capacity, dtype=bool)
        self.plan = np.zeros(capacity, dtype=np.int64)
        self.depart = np.zeros(capacity)
        self.arrival = np.full(capacity, np.nan)
        self.offset = np.full(capacity, np.nan)  # route position at departure (lane pos - odometer)
        self.crossings_done = np.zeros(capacity, dtype=np.int64)
        self.standing_since = np.full(capacity, np.nan)
        self.odometer = np.zeros(capacity)
        self.waiting_time = np.zeros(capacity)
        self.time_loss = np.zeros(capacity)
        self.route_pos = np.full(capacity, np.nan)
        self.accel = np.zeros(capacity)
        self.red_light_violations = np.zeros(capacity, dtype=np.int64)
        self.last_signal = np.full(capacity, -1, dtype=np.int64)  # signal state ahead at the previous read
        self.last_movement = np.full(capacity, -1, dtype=np.int64)

    def _grow(self) -> None:
        for name in ("is_av", "plan", "depart", "arrival", "offset", "crossings_done", "standing_since",
                     "odometer", "waiting_time", "time_loss", "route_pos", "accel", "red_light_violations", "last_signal",
                     "last_movement"):
            array = getattr(self, name)
            filler = {"arrival": np.nan, "offset": np.nan, "standing_since": np.nan, "route_pos": np.nan,
                      "last_signal": -1, "last_movement": -1}.get(name, 0)
            setattr(self, name, np.concatenate([array, np.full_like(array, filler)]))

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
        self.depart[slot] = time
        return slot

    def finish(self, vehicle_id: str, outcome: str, time: float) -> None:
        slot = self.slot_of[vehicle_id]
        if self.outcome[slot] == "driving":
            self.outcome[slot] = outcome
            self.arrival[slot] = time

    def view(self, state: VehicleState, movement_signal: np.ndarray | None = None) -> TrafficView:
        """movement_signal: the signal state (GREEN/YELLOW/RED, -1 none) of every movement now."""
        slot = np.fromiter(map(self.slot_of.__getitem__, state.ids), dtype=np.int64, count=len(state))
        # Roads (edges, or internal lanes of junctions) get a code on first sight; their facts are arrays.
        code_of = self._road_code
        road_code = np.fromiter((code_of[r] if r in code_of else self._new_road(r) for r in state.road),
                                dtype=np.int64, count=len(state))
        in_junction = self._road_internal[road_code]
        edge_mask = self._road_lanes[road_code]
        speed_limit = self._road_speed[road_code]
        # The first read after departure fixes where on its first edge the vehicle started.
        fresh = np.isnan(self.offset[slot])
        if fresh.any():
            self.offset[slot[fresh]] = state.lane_pos[fresh] - state.odometer[fresh]
        route_pos = state.odometer + self.offset[slot]

        plans = self.plans
        plan = self.plan[slot]
        done = (plans.exit[plan] <= route_pos[:, None]).sum(axis=1)  # junctions already crossed
        where = plans.crossing_where[plan, done]  # the next crossing, or the sentinel row
        what = plans.crossing_what[plan, done]
        movement, next_junction, direction = what[:, MOVEMENT], what[:, JUNCTION], what[:, DIRECTION]
        dist_to_entry = np.maximum(where[:, ENTRY] - route_pos, 0.0)  # inf when none is ahead
        dist_to_exit = np.maximum(where[:, EXIT] - route_pos, 0.0)
        safe_movement = np.maximum(movement, 0)
        # Lanes of the current edge that lead on along the route; on the last edge, all of them.
        lane_mask = np.where((movement >= 0) & ~in_junction, what[:, LANES], edge_mask)

        newly_crossed = np.flatnonzero(done > self.crossings_done[slot])
        crossed = np.zeros(0, dtype=np.int64)
        if newly_crossed.size:  # rare: only the steps where some vehicle leaves a junction
            crossed = plans.crossing_what[plan[newly_crossed], done[newly_crossed] - 1, JUNCTION]
            self.crossings_done[slot] = done

        standing = state.speed < STANDING_SPEED
        since = self.standing_since[slot]
        since = np.where(standing, np.where(np.isnan(since), state.time, since), np.nan)
        self.standing_since[slot] = since
        standing_for = np.where(standing, state.time - since, 0.0)

        previous_pos = self.route_pos[slot]
        progress = np.where(np.isnan(previous_pos), 0.0, route_pos - previous_pos)
        previous_accel = self.accel[slot].copy()
        self.route_pos[slot] = route_pos
        self.accel[slot] = state.accel
        self.odometer[slot] = state.odometer
        if movement_signal is None:
            signal_state = np.full(len(state), -1, dtype=np.int64)
            ran_red = self._no_rows
            signal_distance = np.full(len(state), np.inf)
        else:
            signal_state = np.where(movement >= 0, movement_signal[safe_movement], -1)
            # Entered the junction it was approaching (it is inside, or already past it), with the
            # light red at the previous read and still red now.
            was = self.last_movement[slot]
            entered = (was >= 0) & (in_junction | (movement != was))
            ran_red = np.flatnonzero(entered & (self.last_signal[slot] == RED)
                                     & (movement_signal[np.maximum(was, 0)] == RED))
            self.red_light_violations[slot[ran_red]] += 1
            approaching = ~in_junction
            self.last_signal[slot] = np.where(approaching, signal_state, -1)
            self.last_movement[slot] = np.where(approaching, movement, -1)
            signal_distance = np.where(signal_state >= 0, dist_to_entry, np.inf)
        return TrafficView(
            slot=slot, is_av=self.is_av[slot], route_pos=route_pos, dist_to_entry=dist_to_entry,
            dist_to_exit=dist_to_exit, dist_to_goal=np.maximum(plans.length[plan] - route_pos, 0.0),
            next_junction=next_junction, next_movement=movement, direction=direction,
            in_junction=in_junction, lane_mask=lane_mask, road_code=road_code, speed_limit=speed_limit,
            standing_for=standing_for, progress=progress, previous_accel=previous_accel,
            crossed_junctions=crossed, signal_distance=signal_distance, signal_state=signal_state,
            ran_red=ran_red,
        )

    def records(self, now: float) -> list[dict]:
        """One record per vehicle seen this episode (AVs and HVs)."""
        records = []
        for slot, vehicle_id in enumerate(self.ids):
            end = self.arrival[slot] if not np.isnan(self.arrival[slot]) else now
            travel_time = end - self.depart[slot]
            records.append({
                "vehicle_id": vehicle_id,
                "kind": "av" if self.is_av[slot] else "hv",
                "vtype": self.type_of[slot],
                "depart": float(self.depart[slot]),
                "arrival": float(self.arrival[slot]),
                "travel_time": float(travel_time),
                "route_length": float(self.plans.length[self.plan[slot]]),
                "distance": float(self.odometer[slot]),
                "mean_speed": float(self.odometer[slot] / travel_time) if travel_time > 0 else 0.0,
                "time_loss": float(self.time_loss[slot]),
                "waiting_time": float(self.waiting_time[slot]),
                "red_light_violations": int(self.red_light_violations[slot]),
                "outcome": self.outcome[slot],
            })
        return records
