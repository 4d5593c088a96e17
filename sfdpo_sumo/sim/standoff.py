"""Standoff detection (docs/outputs.md, episodes.csv's `standoffs`).

A standoff at a junction: two or more vehicles that still have to cross it, standing (< 0.1 m/s)
near it (within `radius` m of its entry, or inside it) for at least `standing_time` s, not held by
a red or amber light, whose paths conflict there and of which one has to give way to another: the
one with the right of way stands too, so neither goes. Unlike a deadlock it counts while other
traffic crosses the junction (two AVs that wait for each other beside a flowing major road). Each
counts once, from the moment it first holds until none of its vehicles is left standing in it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class StandoffEvent:
    junction: int
    start: float
    vehicles: list[str]
    end: float | None = None


@dataclass
class StandoffDetector:
    """conflicts, must_yield: the road model's movement matrices (RoadNetwork), padded for "none"."""

    conflicts: np.ndarray
    must_yield: np.ndarray
    n_junctions: int
    standing_time: float = 10.0
    radius: float = 30.0
    events: list[StandoffEvent] = field(default_factory=list)

    def reset(self) -> None:
        self.events = []
        self._open: dict[int, StandoffEvent] = {}

    @property
    def count(self) -> int:
        return len(self.events)

    def update(
        self,
        time: float,
        ids: list[str],
        next_junction: np.ndarray,
        next_movement: np.ndarray,
        dist_to_entry: np.ndarray,
        in_junction: np.ndarray,
        standing_for: np.ndarray,
        stuck_per_junction: np.ndarray,
    ) -> None:
        """standing_for: s each vehicle has stood, a wait held by its light not counted (env/traffic.py);
        stuck_per_junction: per junction, the vehicles stuck near it (JunctionTally's count)."""
        if not self._open and max(stuck_per_junction.tolist(), default=0) < 2:
            return  # the usual step: no junction has two vehicles stuck at it
        stuck = (standing_for >= self.standing_time) & ((dist_to_entry <= self.radius) | in_junction)
        active: dict[int, list[int]] = {}
        for junction in np.flatnonzero(stuck_per_junction >= 2).tolist():
            near = np.flatnonzero(stuck & (next_junction == junction))
            members = self._standing_off(next_movement[near])
            if members.size:
                active[junction] = near[members].tolist()
        for junction, rows in active.items():
            if junction not in self._open:
                event = StandoffEvent(junction, time, [ids[i] for i in rows])
                self._open[junction] = event
                self.events.append(event)
        for junction in [j for j in self._open if j not in active]:
            self._open.pop(junction).end = time

    def _standing_off(self, movements: np.ndarray) -> np.ndarray:
        """Indices into `movements` of the vehicles in a pair that conflicts with one giving way to the other."""
        conflict = self.conflicts[np.ix_(movements, movements)]
        yielding = self.must_yield[np.ix_(movements, movements)]
        pairs = conflict & (yielding | yielding.T)
        return np.flatnonzero(pairs.any(axis=1))
