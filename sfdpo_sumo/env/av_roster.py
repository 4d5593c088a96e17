"""The episode's AVs: which vehicles they are, when they depart, their personas and time limits.

Two ways to have AVs. av_count: that many AVs (av_0 .. av_<n-1>) added to the demand, departing
uniformly within av_depart_window on routes and personas drawn from the episode's seed.
av_penetration: each vehicle of the demand that SUMO inserts within av_depart_window becomes an AV
with that probability, drawn from the episode's seed and the vehicle's id, so the same vehicles
are AVs on the same seed whichever policy drives and whatever else departs.
"""

from __future__ import annotations

import hashlib

import numpy as np

from sfdpo_sumo.scenario import Scenario
from sfdpo_sumo.sim.kernel import SumoKernel


def vehicle_rng(seed: int, vehicle_id: str) -> np.random.Generator:
    """A generator of this vehicle's own in the episode of `seed` (stable across runs and machines,
    unlike Python's hash of a string)."""
    digest = int.from_bytes(hashlib.blake2b(vehicle_id.encode(), digest_size=8).digest(), "little")
    return np.random.default_rng([seed, digest])


class AvRoster:
    """Per AV of the episode: persona weights and name, seconds it may spend in the network; and the
    AVs SUMO has yet to insert (`pending`)."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        s = scenario.settings
        self.weights_of_persona = np.array([p.weights for p in scenario.personas])
        probabilities = np.array([p.probability for p in scenario.personas])
        self.persona_probabilities = probabilities / probabilities.sum()
        # With av_count: every AV that any episode can have, whichever depart. With av_penetration:
        # the episode's AVs so far (reset empties it, each conversion adds one).
        self.possible_agents: list[str] = [] if s.av_penetration is not None else [f"av_{i}" for i in range(s.av_count)]
        # av_penetration: the routes (edges) whose vehicles may become AVs; None, any route.
        self.share_routes = (
            {scenario.routes[r] for r in s.av_routes} if s.av_penetration is not None and s.av_routes else None
        )
        self.weights: dict[str, np.ndarray] = {}
        self.persona: dict[str, str] = {}
        self.time_limit: dict[str, float] = {}
        self.pending: set[str] = set()

    def reset(self, kernel: SumoKernel, seed: int) -> None:
        """A new episode: with av_count, its AVs added to SUMO's demand; with av_penetration, none yet."""
        self.weights, self.persona, self.time_limit = {}, {}, {}
        if self.scenario.settings.av_penetration is None:
            self._schedule(kernel, np.random.default_rng(seed))
        else:
            self.possible_agents = []
        self.pending = set(self.possible_agents)

    def _schedule(self, kernel: SumoKernel, rng: np.random.Generator) -> None:
        s, scenario = self.scenario.settings, self.scenario
        departs = np.sort(rng.uniform(*s.av_depart_window, size=s.av_count))
        routes = scenario.av_routes
        route_choice = rng.integers(len(routes), size=s.av_count)
        personas = rng.choice(len(scenario.personas), size=s.av_count, p=self.persona_probabilities)
        for i, agent in enumerate(self.possible_agents):
            kernel.add_vehicle(agent, routes[route_choice[i]], s.av_type, float(departs[i]))
            self._enrol(agent, int(personas[i]), scenario.time_limits[routes[route_choice[i]]])

    def draw(self, kernel: SumoKernel, seed: int, vehicle_id: str, time: float) -> None:
        """av_penetration: the vehicle SUMO has just inserted becomes an AV with probability
        av_penetration if it departed within av_depart_window (and on av_routes, if given)."""
        s = self.scenario.settings
        low, high = s.av_depart_window
        assert s.av_penetration is not None
        if not low <= time <= high:
            return
        rng = vehicle_rng(seed, vehicle_id)
        if rng.random() >= s.av_penetration:
            return
        route = kernel.route_of(vehicle_id)
        if self.share_routes is not None and route not in self.share_routes:
            return
        kernel.become_av(vehicle_id, s.av_type)
        persona = int(rng.choice(len(self.scenario.personas), p=self.persona_probabilities))
        self._enrol(vehicle_id, persona, self.scenario.time_limit_of(route))
        self.possible_agents.append(vehicle_id)
        self.pending.add(vehicle_id)

    def _enrol(self, agent: str, persona: int, time_limit: float) -> None:
        self.weights[agent] = self.weights_of_persona[persona]
        self.persona[agent] = self.scenario.personas[persona].name
        self.time_limit[agent] = time_limit
