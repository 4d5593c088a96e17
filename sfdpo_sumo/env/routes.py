"""Route plans: where along its route each vehicle meets its junctions.

A plan is computed once per distinct route (vehicles share them) and stored as padded numpy
arrays, so "which junction is next, how far to its entry and exit" is a vectorised lookup per step.
Positions are metres along the route from the start of its first edge.
"""

from __future__ import annotations

import numpy as np

from sfdpo_sumo.scenario.network import RoadNetwork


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
        self._index[edges] = len(self.length) - 1
        return len(self.length) - 1
