"""Standoff detection (docs/outputs.md, episodes.csv's `standoffs`).

A standoff at a junction: two or more vehicles that still have to cross it, standing (< 0.1 m/s)
at it (the first of its lane within `radius` m of its entry, or inside it) for at least
`standing_time` s, not held by a red or amber light, whose paths conflict there and of which one
has to give way to another, while the one with the right of way has nothing to give way to itself:
no vehicle it must yield to moves in the junction or towards it (within `foe_radius` m). Neither
then goes. A left-turner waiting for the oncoming stream, with a minor-road vehicle waiting for it,
is no standoff (the stream moves), nor is a queue (only the first of a lane counts). Unlike a
deadlock it counts while other traffic crosses the junction (two AVs that wait for each other beside
a flowing major road). Each counts once, from the moment it first holds until none of its vehicles
is left standing in it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sfdpo_sumo.sim.sumo_codes import STANDING_SPEED


@dataclass
class StandoffEvent:
    junction: int
    start: float
    vehicles: list[str]
    end: float | None = None
    avs: int = 0  # how many of its vehicles are AVs when it first holds


@dataclass
class StandoffDetector:
    """conflicts, must_yield: the road model's movement matrices (RoadNetwork), padded for "none"."""

    conflicts: np.ndarray
    must_yield: np.ndarray
    n_junctions: int
    standing_time: float = 10.0
    radius: float = 30.0  # m before the entry that counts as at the junction
    # m before the entry within which a moving vehicle is one a driver waits for: at 50 km/h about
    # 7 s, longer than the gaps SUMO's drivers refuse.
    foe_radius: float = 100.0
    events: list[StandoffEvent] = field(default_factory=list)

    def reset(self) -> None:
        self.events = []
        self._open: dict[int, StandoffEvent] = {}

    @property
    def count(self) -> int:
        return len(self.events)

    @property
    def av_count(self) -> int:
        """The events that hold an AV: those among SUMO's drivers alone are not the AVs' doing."""
        return sum(event.avs > 0 for event in self.events)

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
        speed: np.ndarray,
        roads: list[str],
        lane_index: np.ndarray,
        lane_pos: np.ndarray,
        is_av: np.ndarray,
    ) -> None:
        """standing_for: s each vehicle has stood, a wait held by its light not counted (env/traffic.py);
        stuck_per_junction: per junction, the vehicles stuck near it (JunctionTally's count); roads,
        lane_index, lane_pos: where each vehicle is (its edge, lane and position on the lane); is_av:
        which vehicles are AVs."""
        if not self._open and max(stuck_per_junction.tolist(), default=0) < 2:
            return  # the usual step: no junction has two vehicles stuck at it
        near = (dist_to_entry <= self.radius) | in_junction
        stuck = (standing_for >= self.standing_time) & near & (in_junction | first_in_lane(roads, lane_index, lane_pos))
        moving = ((dist_to_entry <= self.foe_radius) | in_junction) & (speed >= STANDING_SPEED)
        active: dict[int, list[int]] = {}
        for junction in np.flatnonzero(stuck_per_junction >= 2).tolist():
            candidates = np.flatnonzero(stuck & (next_junction == junction))
            if candidates.size < 2:
                continue
            movers = next_movement[np.flatnonzero(moving & (next_junction == junction))]
            members = self._standing_off(next_movement[candidates], movers)
            if members.size:
                active[junction] = candidates[members].tolist()
        for junction, rows in active.items():
            if junction not in self._open:
                event = StandoffEvent(junction, time, [ids[i] for i in rows], avs=int(is_av[rows].sum()))
                self._open[junction] = event
                self.events.append(event)
        for junction in [j for j in self._open if j not in active]:
            self._open.pop(junction).end = time

    def _standing_off(self, movements: np.ndarray, movers: np.ndarray) -> np.ndarray:
        """Indices into `movements` of the vehicles in a pair that conflicts, one giving way to the
        other, where the one with the right of way gives way to none of the `movers` (the movements
        of the vehicles moving at the junction)."""
        yielding = self.must_yield[np.ix_(movements, movements)]  # [i, j]: i gives way to j
        free = ~self.must_yield[np.ix_(movements, movers)].any(axis=1) if movers.size else np.ones(len(movements), bool)
        pairs = self.conflicts[np.ix_(movements, movements)] & yielding & free[None, :]  # j has the right of way, free
        return np.flatnonzero(pairs.any(axis=1) | pairs.any(axis=0))


def first_in_lane(roads: list[str], lane_index: np.ndarray, lane_pos: np.ndarray) -> np.ndarray:
    """Whether each vehicle is the foremost of its lane: a queue's others wait behind it, not at the
    junction."""
    keys = [f"{road}_{index}" for road, index in zip(roads, lane_index.tolist())]  # only when vehicles stand
    _, lane = np.unique(np.asarray(keys, dtype=object), return_inverse=True)
    front = np.full(lane.max() + 1 if len(lane) else 0, -np.inf)
    np.maximum.at(front, lane, lane_pos)
    return lane_pos >= front[lane]
