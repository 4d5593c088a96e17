"""What drives the AVs in an episode: the `Policy` interface, `run_episode`, which plays one, and the
reference policies a user would run instead of learning.

- sumo: the AVs are left to SUMO's own car-following, lane-changing and junction model (with its
  right-of-way rules); the environment runs with av_control="sumo" and ignores actions.
- random: uniform actions in the action box.

A trained policy is train/checkpoint_policy.py's `CheckpointPolicy`; the learners' own rollouts
(train/rollout.py) sample actions and record what training needs, so they keep a loop of their own.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv

Observations = dict[str, np.ndarray]
Actions = dict[str, np.ndarray]


class Policy(Protocol):
    av_control: str  # "learner": its actions drive the AVs; "sumo": SUMO's driver model does

    def begin_episode(self, seed: int) -> None:
        """A new episode of traffic seed `seed` starts (a policy's per-episode draws come from it)."""
        ...

    def act(self, observations: Observations) -> Actions: ...


def run_episode(
    env: SumoDrivingEnv,
    policy: Policy,
    seed: int,
    on_decision: Callable[[Observations, Actions, dict[str, dict]], None] | None = None,
) -> None:
    """Play one whole episode of traffic seed `seed`; the env holds its results afterwards
    (episode_metrics, vehicle_records, ...). on_decision(observations, actions, infos): after each
    decision, the observations the policy acted on, its actions and the step's infos."""
    observations, _ = env.reset(seed=seed)
    policy.begin_episode(seed)
    while env.agents:
        acted_on = {a: observations[a] for a in env.agents}
        actions = policy.act(acted_on)
        observations, _, _, _, infos = env.step(actions)
        if on_decision is not None:
            on_decision(acted_on, actions, infos)


class RandomPolicy:
    av_control = "learner"

    def __init__(self, seed: int = 0) -> None:
        self.rng = np.random.default_rng(seed)

    def begin_episode(self, seed: int) -> None:
        """One generator over every episode, seeded once: the same run of episodes gives the same actions."""

    def act(self, observations: Observations) -> Actions:
        return {agent: self.rng.uniform(-1.0, 1.0, size=2).astype(np.float32) for agent in observations}


class SumoPolicy:
    av_control = "sumo"

    def begin_episode(self, seed: int) -> None:
        """SUMO's drivers draw nothing of the policy's."""

    def act(self, observations: Observations) -> Actions:
        return {agent: np.zeros(2, dtype=np.float32) for agent in observations}


REFERENCE_POLICIES = {"sumo": SumoPolicy, "random": RandomPolicy}
