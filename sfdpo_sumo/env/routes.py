"""Route plans: where along its route each vehicle meets its junctions.

A plan is computed once per distinct route (vehicles share them) and stored as padded arrays, so
"which junction is next, how far to its entry and exit" is a few array lookups per vehicle in the
compiled pass of env/traffic.py (`_derive`).
Positions are metres along the route from the start of its first edge.

`crossing_where[plan, k]` (entry, exit: metres) and `crossing_what[plan, k]` (movement, junction,
direction, lanes that lead into the movement) describe the k-th junction of a plan; the row after
the last crossing is a sentinel (inf, inf | -1, -1, -1, 0), so "the next crossing" is two lookups
with no test for the end.
"""

from __future__ import annotations

import numpy as np

from sfdpo_sumo.scenario.road_model import RoadNetwork

ENTRY, EXIT = range(2)  # columns of crossing_where
MOVEMENT, JUNCTION, DIRECTION, LANES = range(4)  # columns of crossing_what


class RoutePlans:
    def __init__(self, network: RoadNetwork, max_crossings: int = 8) -> None:
        self.network = network
        self._index: dict[tuple[str, ...], int] = {}
        self.max_crossings = max_crossings
        self.entry = np.zeros((0, max_crossings))
        self.exit = np.zeros((0, max_crossings))
        self.movement = np.zeros((0, max_crossings), dtype=np.int64)
        self.length = np.zeros(0)
        self.n_crossings = np.zeros(0, dtype=np.int64)
        self.crossing_where = np.zeros((0, max_crossings + 1, 2))
        self.crossing_what = np.zeros((0, max_crossings + 1, 4), dtype=np.int64)

    def plan_of(self, edges: tuple[str, ...]) -> int:
        index = self._index.get(edges)
        if index is None:
            index = self._add(edges)
        return index

    def _add(self, edges: tuple[str, ...]) -> int:
        k_max = self.max_crossings
        entry = np.full(k_max, np.inf)
        exit_ = np.full(k_max, np.inf)
        movement = np.full(k_max, -1, dtype=np.int64)
        s = 0.0
        k = 0
        for here, there in zip(edges[:-1], edges[1:]):
            s += self.network.edge_length.get(here, 0.0)
            step = self.network.movement(here, there)
            if step is None:
                continue  # SUMO would not route this; the vehicle's own route check reports it
            if k < k_max:  # routes through more junctions than k_max see only their first ones
                entry[k], exit_[k], movement[k] = s, s + step.internal_length, step.index
                k += 1
            s += step.internal_length
        s += self.network.edge_length.get(edges[-1], 0.0)
        self.entry = np.vstack([self.entry, entry])
        self.exit = np.vstack([self.exit, exit_])
        self.movement = np.vstack([self.movement, movement])
        self.length = np.append(self.length, s)
        self.n_crossings = np.append(self.n_crossings, k)
        where = np.full((k_max + 1, 2), np.inf)
        what = np.tile(np.array([-1, -1, -1, 0], dtype=np.int64), (k_max + 1, 1))
        for i in range(k):
            m = self.network.movements[movement[i]]
            where[i] = entry[i], exit_[i]
            what[i] = m.index, m.junction, m.direction, m.from_lanes
        self.crossing_where = np.concatenate([self.crossing_where, where[None]])
        self.crossing_what = np.concatenate([self.crossing_what, what[None]])
        self._index[edges] = len(self.length) - 1
        return len(self.length) - 1
