"""Play episodes with a policy and lay them out as the learners' flat RolloutBatch.

One call to `algorithm.act` per decision for all live agents (batched inference). A row is one agent
at one decision: what it saw and did (obs, context, action, log-prob), what came of it (features,
free-flow features, done), and who it interacted with when it acted (neighbours and group, as
reported with the observation it acted on).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import torch

from sfdpo_sumo.algos import Algorithm, RolloutBatch

if TYPE_CHECKING:
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv


@dataclass
class EpisodeRollout:
    """One episode as numpy arrays (rows grouped by trajectory, in time order) plus its metrics."""

    arrays: dict[str, np.ndarray]
    metrics: dict[str, float]
    env_steps: int
    agent_steps: int = field(init=False)

    def __post_init__(self) -> None:
        self.agent_steps = len(self.arrays["logp"])


def play_episode(
    env: SumoDrivingEnv, algorithm: Algorithm, seed: int, rng: np.random.Generator, deterministic: bool = False
) -> EpisodeRollout:
    observations, infos = env.reset(seed=seed)
    contexts: dict[str, np.ndarray] = {}
    last_info = dict(infos)
    rows: list[
        tuple
    ] = []  # (agent, t, obs, context, action, logp, features, weights, free_flow, done, neighbours, group)
    t = 0
    while env.agents:
        agents = list(env.agents)
        new = [a for a in agents if a not in contexts]
        if new:  # CoPO's LCF is drawn once per agent per episode, when it appears
            contexts.update(zip(new, algorithm.sample_context(len(new), rng)))
        obs = np.stack([observations[a] for a in agents])
        context = np.stack([contexts[a] for a in agents]).reshape(len(agents), -1).astype(np.float32)
        actions, logp = algorithm.act(obs, context, deterministic=deterministic)
        observations, _, terminations, truncations, infos = env.step(
            {a: np.clip(actions[i], -1.0, 1.0) for i, a in enumerate(agents)}
        )
        for i, agent in enumerate(agents):
            info = infos[agent]
            rows.append(
                (
                    agent,
                    t,
                    obs[i],
                    context[i],
                    actions[i],
                    logp[i],
                    info["feature_vector"],
                    info["weights"],
                    info["free_flow"],
                    terminations[agent] or truncations[agent],
                    last_info[agent]["neighbours"],
                    last_info[agent]["group"],
                )
            )
        last_info.update(infos)
        t += 1
    return EpisodeRollout(_layout(rows), env.episode_metrics(), env_steps=t)


def _layout(rows: list[tuple]) -> dict[str, np.ndarray]:
    agent_order = {agent: i for i, agent in enumerate(dict.fromkeys(r[0] for r in rows))}
    rows.sort(key=lambda r: (agent_order[r[0]], r[1]))  # trajectories contiguous, time-ordered
    row_of = {(r[0], r[1]): i for i, r in enumerate(rows)}

    def indices(column: int) -> np.ndarray:
        lists = [[row_of[(other, r[1])] for other in r[column] if (other, r[1]) in row_of] for r in rows]
        width = max((len(x) for x in lists), default=0) or 1
        table = np.full((len(rows), width), -1, dtype=np.int64)
        for i, x in enumerate(lists):
            table[i, : len(x)] = x
        return table

    return {
        "obs": np.stack([r[2] for r in rows]).astype(np.float32),
        "context": np.stack([r[3] for r in rows]).astype(np.float32),
        "actions": np.stack([r[4] for r in rows]).astype(np.float32),
        "logp": np.array([r[5] for r in rows], dtype=np.float32),
        "features": np.stack([r[6] for r in rows]).astype(np.float32),
        "persona_w": np.stack([r[7] for r in rows]).astype(np.float32),
        "free_flow": np.stack([r[8] for r in rows]).astype(np.float32),
        "done": np.array([float(r[9]) for r in rows], dtype=np.float32),
        "traj_id": np.array([agent_order[r[0]] for r in rows], dtype=np.int64),
        "step_id": np.array([r[1] for r in rows], dtype=np.int64),
        "neighbours": indices(10),
        "group": indices(11),
    }


def to_batch(episodes: list[EpisodeRollout]) -> RolloutBatch:
    parts = [RolloutBatch(**{k: torch.from_numpy(v) for k, v in e.arrays.items()}) for e in episodes]
    return RolloutBatch.concat(parts)
