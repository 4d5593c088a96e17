"""What the agents see at a read: their neighbourhood (env/neighbourhood.py), shared by the reward
features and the groups, and their observation vectors (env/observations.py)."""

from __future__ import annotations

import numpy as np

from sfdpo_sumo.env.av_roster import AvRoster
from sfdpo_sumo.env.neighbourhood import Neighbourhood, neighbourhood
from sfdpo_sumo.env.observations import build_observations, observation_size
from sfdpo_sumo.env.shield import SafetyShield
from sfdpo_sumo.env.traffic import StepState, Traffic
from sfdpo_sumo.scenario import FEATURES, Scenario


class Observer:
    def __init__(self, scenario: Scenario, traffic: Traffic, roster: AvRoster, shield: SafetyShield) -> None:
        self.settings, self.network = scenario.settings, scenario.network
        self.traffic, self.roster, self.shield = traffic, roster, shield
        self.size = observation_size(self.settings.neighbours, len(FEATURES))
        net = self.network
        # Where two paths meet in the junction, for the PETs (Settings.conflict_zones).
        self.zones = (
            (net.path_length, net.path_speed, net.zone_entry, net.zone_exit) if self.settings.conflict_zones else None
        )
        # SUMO's waiting points inside junctions, for the shield's permissive_turns.
        self.waiting = (
            (net.path_length, net.wait_point, net.waits_inside) if self.settings.shield.permissive_turns else None
        )
        self.accel_max, self.decel = 0.0, 0.0  # the AV vType's, set at each reset (read from SUMO)

    def neighbourhood(self, now: StepState, rows: np.ndarray) -> Neighbourhood | None:
        """The neighbourhood of the vehicles at `rows` of the read; None for no rows."""
        if len(rows) == 0:
            return None
        s, net = self.settings, self.network
        return neighbourhood(
            now.vehicles,
            now.view,
            rows,
            s.neighbours,
            s.observation_radius,
            net.conflicts,
            net.must_yield,
            self.accel_max,
            self.zones,
            self.decel,
            self.waiting,
        )

    def observe(self, now: StepState, rows: np.ndarray, near: Neighbourhood | None) -> np.ndarray:
        """[A, size] observations of the agents at `rows`; the shield keeps what they are held for."""
        s = self.settings
        if len(rows) == 0:
            return np.zeros((0, self.size), np.float32)
        assert near is not None  # a neighbourhood comes with every non-empty set of rows
        ids = [now.vehicles.ids[i] for i in rows]
        weights = np.array([self.roster.weights[a] for a in ids]).reshape(len(rows), len(FEATURES))
        if s.shield.enabled:
            self.shield.remember(ids, near)
        return build_observations(
            now.vehicles,
            now.view,
            rows,
            near,
            weights,
            self.network.max_lanes,
            s.observation_radius,
            1.0,
            # Time in the network as a fraction of the AV's own limit (its route's, Scenario.time_limits).
            np.array([self.roster.time_limit[a] for a in ids]),
            self.traffic.depart,
            self.traffic.plan,
            self.traffic.plans.length,
            self.decel,
        )
