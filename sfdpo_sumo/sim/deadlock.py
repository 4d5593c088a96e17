"""Deadlock detection (docs/environment.md, Episode metrics: the deadlocks metric).

A deadlock at a junction: two or more vehicles that still have to cross it, all standing
(< 0.1 m/s) near it (within `radius` m of its entry, or inside it) for at least `standing_time`
seconds, while no vehicle has crossed it for `standing_time` seconds. Each such event counts once,
from the moment the condition first holds until it stops holding (it resolves).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit


@dataclass
class DeadlockEvent:
    junction: int
    start: float
    vehicles: list[str]
    end: float | None = None


@dataclass
class DeadlockDetector:
    n_junctions: int
    standing_time: float = 10.0
    radius: float = 30.0
    events: list[DeadlockEvent] = field(default_factory=list)

    def reset(self, time: float) -> None:
        self.events = []
        self._last_crossing = np.full(self.n_junctions, time)
        self._open: dict[int, DeadlockEvent] = {}

    @property
    def count(self) -> int:
        return len(self.events)

    def update(
        self,
        time: float,
        ids: list[str],
        next_junction: np.ndarray,
        dist_to_entry: np.ndarray,
        in_junction: np.ndarray,
        standing_for: np.ndarray,
        crossed: np.ndarray,
        stuck_per_junction: np.ndarray | None = None,
    ) -> None:
        """crossed: junction indices crossed since the last update (a vehicle left them).
        stuck_per_junction: what `count_near_junctions` gives for the stuck vehicles of these arrays,
        where the caller has counted it already (the env, with its junction statistics in one pass:
        env/junction_statistics.py); counted here otherwise."""
        if crossed.size:
            self._last_crossing[crossed] = time
        if stuck_per_junction is None:
            stuck_per_junction = count_near_junctions(
                next_junction,
                dist_to_entry,
                in_junction,
                standing_for >= self.standing_time,
                float(self.radius),
                self.n_junctions,
            )
        if not self._open and max(stuck_per_junction.tolist(), default=0) < 2:
            return  # the usual step: no junction has two vehicles stuck at it, and none is deadlocked
        stuck = standing_for >= self.standing_time
        quiet = time - self._last_crossing >= self.standing_time
        active = (stuck_per_junction >= 2) & quiet
        for junction in np.flatnonzero(active).tolist():
            if junction not in self._open:
                near = (dist_to_entry <= self.radius) | in_junction
                vehicles = [ids[i] for i in np.flatnonzero(stuck & near & (next_junction == junction))]
                event = DeadlockEvent(junction, time, vehicles)
                self._open[junction] = event
                self.events.append(event)
        for junction in [j for j in self._open if not active[j]]:
            self._open.pop(junction).end = time


@njit(cache=True)
def count_near_junctions(next_junction, dist_to_entry, in_junction, selected, radius, n_junctions):
    """Per junction: the selected vehicles that still have to cross it and are within `radius` m of
    its entry, or inside it."""
    counts = np.zeros(n_junctions, np.int64)
    for i in range(next_junction.size):
        junction = next_junction[i]
        if selected[i] and junction >= 0 and (dist_to_entry[i] <= radius or in_junction[i]):
            counts[junction] += 1
    return counts
