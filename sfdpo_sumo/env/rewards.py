"""The agents' reward features per decision (env/features.py computes them) and the costs the
settings add: time in the network, and running a red light.

The reward of an agent is its persona's weights . features; the learners read the features too
(SFDPO's successor features). A new reward feature: env/features.py (and scenario FEATURES); a new
cost on an existing feature: `RewardFeatures.add_costs` here.
"""

from __future__ import annotations

import numpy as np

from sfdpo_sumo.env.features import PROGRESS_SCALE, driving_features, terminal_features
from sfdpo_sumo.env.neighbourhood import Neighbourhood
from sfdpo_sumo.env.traffic import ENDED, StepState, Traffic
from sfdpo_sumo.scenario import FEATURES, Settings
from sfdpo_sumo.scenario.road_model import RoadNetwork

GOAL = FEATURES.index("goal")
PROGRESS = FEATURES.index("progress")
SAFETY = FEATURES.index("safety")


class RewardFeatures:
    def __init__(self, settings: Settings, network: RoadNetwork) -> None:
        self.settings = s = settings
        # Features of a step driven alone at the speed limit (SFDPO's ideal), without and with the
        # goal reached: the ideal trip reaches its goal whenever the real one does.
        free_progress = (
            max(network.edge_speed.values()) * s.decision_interval / PROGRESS_SCALE - s.time_cost * s.decision_interval
        )
        self.free_flow = np.zeros((2, len(FEATURES)))
        self.free_flow[:, PROGRESS] = free_progress
        self.free_flow[1, GOAL] = 1.0

    def terminal(
        self, agents: list[str], outcome: dict[str, str], now: StepState, traffic: Traffic
    ) -> dict[str, np.ndarray]:
        """Features of the agents whose trip ended in this step by arrival or collision."""
        view, rows = now.view, now.rows
        ended = [a for a in agents if outcome.get(a) in ENDED]
        if not ended:
            return {}
        progress = []
        for agent in ended:
            slot = traffic.slot_of[agent]
            if agent in rows:
                progress.append(view.progress[rows[agent]])
            elif outcome[agent] == "arrived":  # it drove the rest of its route
                length = traffic.plans.length[traffic.plan[slot]]
                progress.append(max(length - np.nan_to_num(traffic.memory.route_pos[slot]), 0.0))
            else:  # crashed on insertion and already removed
                progress.append(0.0)
        arrived = np.array([outcome[a] == "arrived" for a in ended])
        features = terminal_features(np.array(progress), arrived, ~arrived, self.settings.collision_penalty)
        return dict(zip(ended, features))

    def driving(
        self, agents: list[str], rows: np.ndarray, now: StepState, near: Neighbourhood, decel: float
    ) -> dict[str, np.ndarray]:
        """Features of the agents (at `rows` of the read, neighbourhood `near`) still driving."""
        s, state, view = self.settings, now.vehicles, now.view
        b = driving_features(
            rows,
            view.progress,
            state.accel,
            view.previous_accel,
            state.speed,
            decel,
            near,
            s.ttc_threshold,
            s.decision_interval,
        )
        return dict(zip(agents, b))

    def add_costs(self, features: dict[str, np.ndarray], now: StepState) -> None:
        """In place: each second in the network costs time_cost of progress, standing ones included;
        entering a junction against red costs red_light_cost of safety, shield or not."""
        s = self.settings
        if s.time_cost:
            for agent_features in features.values():
                agent_features[PROGRESS] -= s.time_cost * s.decision_interval
        if s.red_light_cost and now.view.ran_red.size:
            for row in now.view.ran_red.tolist():
                agent = now.vehicles.ids[row]
                if agent in features:
                    features[agent][SAFETY] -= s.red_light_cost
