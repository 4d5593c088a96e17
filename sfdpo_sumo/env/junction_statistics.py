"""Each read's per-junction counts in one compiled pass: the queue statistics of `junction_records`
and the deadlock detector's stuck vehicles. After a SUMO step every numpy call costs several times
what it costs in a loop of its own (the step has evicted Python's working set from the caches), so
the counts and their running totals are made here at once rather than by a dozen array operations."""

from __future__ import annotations

import numpy as np
from numba import njit

from sfdpo_sumo.env.traffic import TrafficView
from sfdpo_sumo.scenario.road_model import RoadNetwork
from sfdpo_sumo.sim.deadlock import DeadlockDetector
from sfdpo_sumo.sim.kernel import VehicleState
from sfdpo_sumo.sim.standoff import StandoffDetector
from sfdpo_sumo.sim.sumo_codes import STANDING_SPEED


@njit(cache=True)
def count_junctions(
    next_junction,
    dist_to_entry,
    in_junction,
    speed,
    standing_for,
    crossed,
    standing_speed,
    standing_time,
    radius,
    interval,
    crossings,
    standing_s,
    max_queue,
):
    """Over the vehicles that still have to cross a junction and are within `radius` m of its entry
    or inside it: adds the junctions left since the last read (crossed) to `crossings`, each
    junction's queue (speed below standing_speed) times the decision `interval` to `standing_s` and
    raises `max_queue` to it, all in place; returns per junction those standing for at least
    standing_time s (the deadlock detector's stuck_per_junction)."""
    n = crossings.size
    queue = np.zeros(n, np.int64)
    stuck = np.zeros(n, np.int64)
    for i in range(next_junction.size):
        junction = next_junction[i]
        if junction >= 0 and (dist_to_entry[i] <= radius or in_junction[i]):
            if speed[i] < standing_speed:
                queue[junction] += 1
            if standing_for[i] >= standing_time:
                stuck[junction] += 1
    for junction in crossed:
        crossings[junction] += 1
    for j in range(n):
        standing_s[j] += queue[j] * interval
        max_queue[j] = max(max_queue[j], queue[j])
    return stuck


class JunctionTally:
    """Per junction over an episode: vehicles that crossed it, vehicle-seconds standing near it, its
    longest queue; with the deadlock detector's events, the episode's junctions.csv rows."""

    def __init__(self, network: RoadNetwork, deadlocks: DeadlockDetector, interval: float) -> None:
        self.network, self.deadlocks, self.interval = network, deadlocks, float(interval)
        n = len(network.junction_ids)
        self.standoffs = StandoffDetector(
            network.conflicts, network.must_yield, n, deadlocks.standing_time, deadlocks.radius
        )
        self.crossings = np.zeros(n, dtype=np.int64)
        self.standing_s = np.zeros(n)
        self.max_queue = np.zeros(n, dtype=np.int64)

    def reset(self, time: float) -> None:
        self.crossings[:] = 0
        self.standing_s[:] = 0.0
        self.max_queue[:] = 0
        self.deadlocks.reset(time)
        self.standoffs.reset()

    def count(self, state: VehicleState, view: TrafficView) -> None:
        """This read's crossings and queues, and the deadlock detector's update, in one pass."""
        standing_for = view.standing_for  # a wait at red is not counted (env/traffic.py)
        stuck = count_junctions(
            view.next_junction,
            view.dist_to_entry,
            view.in_junction,
            state.speed,
            standing_for,
            view.crossed_junctions,
            STANDING_SPEED,
            float(self.deadlocks.standing_time),
            float(self.deadlocks.radius),  # the settings' deadlock_radius: the queues' too
            self.interval,
            self.crossings,
            self.standing_s,
            self.max_queue,
        )
        self.deadlocks.update(
            state.time,
            state.ids,
            view.next_junction,
            view.dist_to_entry,
            view.in_junction,
            standing_for,
            view.crossed_junctions,
            stuck_per_junction=stuck,
        )
        self.standoffs.update(
            state.time,
            state.ids,
            view.next_junction,
            view.next_movement,
            view.dist_to_entry,
            view.in_junction,
            standing_for,
            stuck,
            state.speed,
            state.road,
            state.lane_index,
            state.lane_pos,
            view.is_av,
        )

    def records(self, time: float) -> list[dict]:
        """Per junction of this episode: throughput, mean delay standing near it, longest queue, deadlocks."""
        hours = max(time, 1e-9) / 3600.0
        n = len(self.network.junction_ids)
        deadlocks = np.bincount([e.junction for e in self.deadlocks.events], minlength=n)
        standoffs = np.bincount([e.junction for e in self.standoffs.events], minlength=n)
        return [
            {
                "junction": junction_id,
                "signalised": any(m.signal >= 0 for m in self.network.movements if m.junction == j),
                "crossings": int(self.crossings[j]),
                "throughput_veh_h": self.crossings[j] / hours,
                "mean_delay_s": self.standing_s[j] / max(self.crossings[j], 1),
                "max_queue": int(self.max_queue[j]),
                "deadlocks": int(deadlocks[j]),
                "standoffs": int(standoffs[j]),
            }
            for j, junction_id in enumerate(self.network.junction_ids)
        ]
