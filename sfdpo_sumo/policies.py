"""Reference policies: what a user would run instead of learning.

- sumo: the AVs are left to SUMO's own car-following, lane-changing and junction model (with its
  right-of-way rules); the environment runs with av_control="sumo" and ignores actions.
- random: uniform actions in the action box.
"""

from __future__ import annotations

import numpy as np


class RandomPolicy:
    av_control = "learner"

    def __init__(self, seed: int = 0) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {agent: self.rng.uniform(-1.0, 1.0, size=2).astype(np.float32) for agent in observations}


class SumoPolicy:
    av_control = "sumo"

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {agent: np.zeros(2, dtype=np.float32) for agent in observations}


REFERENCE_POLICIES = {"sumo": SumoPolicy, "random": RandomPolicy}
