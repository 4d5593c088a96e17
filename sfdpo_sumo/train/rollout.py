"""Play episodes with a policy and lay them out as the learners' flat RolloutBatch.

One call to the policy per decision for all live agents (batched inference): `algorithm.act`, or for
sampled actions its compiled copy (`Algorithm.compiled_sampler`). A row is one agent
at one decision: what it saw and did (obs, context, action, log-prob), what came of it (features,
free-flow features, done), and who it interacted with when it acted (neighbours and group, as
reported with the observation it acted on).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import torch

from sfdpo_sumo.algos import Algorithm, RolloutBatch
from sfdpo_sumo.algos.compiled_policy import CompiledSampler

if TYPE_CHECKING:
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv


class Row(NamedTuple):
    """One agent at one decision, as played."""

    agent: str
    t: int  # the decision's index in the episode
    obs: np.ndarray  # what it saw
    context: np.ndarray  # Algorithm.sample_context's draw for it (CoPO's LCF; empty otherwise)
    action: np.ndarray  # what it did (the unclipped sample)
    logp: float  # the action's log-prob under the acting policy
    features: np.ndarray  # reward features of the step (info["feature_vector"])
    weights: np.ndarray  # its persona weights
    free_flow: np.ndarray  # the features of the step driven alone at the speed limit
    done: bool  # its last step: terminated or truncated
    neighbours: list[str]  # other agents within neighbour_radius when it acted
    group: list[str]  # its interaction group when it acted, itself included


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
    env: SumoDrivingEnv,
    algorithm: Algorithm,
    seed: int,
    rng: np.random.Generator,
    deterministic: bool = False,
    sampler: CompiledSampler | None = None,
) -> EpisodeRollout:
    """One episode. Sampled actions come from `sampler` (`algorithm.compiled_sampler()`, made by the
    caller for the weights it plays, or here for the episode); mean actions from `algorithm.act`."""
    observations, infos = env.reset(seed=seed)
    contexts: dict[str, np.ndarray] = {}
    acting_contexts: dict[str, np.ndarray] = {}  # what the policy sees of each context (Algorithm.acting_context)
    # Mean actions from act, bit for bit as before; sampled ones from a compiled copy of the weights
    # (algos/compiled_policy.py), which stay as they are while the episode plays.
    sample = None if deterministic else sampler or algorithm.compiled_sampler()
    last_info = dict(infos)
    rows: list[Row] = []
    t = 0
    while env.agents:
        agents = list(env.agents)
        new = [a for a in agents if a not in contexts]
        if new:  # CoPO's LCF is drawn once per agent per episode, when it appears
            drawn = algorithm.sample_context(len(new), rng).reshape(len(new), -1).astype(np.float32)
            contexts.update(zip(new, drawn))
            first_obs = np.array([observations[a] for a in new])
            acting_contexts.update(zip(new, algorithm.acting_context(first_obs, drawn, deterministic)))
        # np.array, not np.stack, of rows of one shape: the same array, without np.stack's Python layer
        obs = np.array([observations[a] for a in agents])
        context = np.array([contexts[a] for a in agents])
        acting = np.array([acting_contexts[a] for a in agents])
        if sample is None:
            actions, logp = algorithm.act(obs, context, deterministic=deterministic, acting_context=acting)
        else:
            actions, logp = sample(obs, acting)
        clipped = actions.clip(-1.0, 1.0)  # one call for all agents, not one per agent
        observations, _, terminations, truncations, infos = env.step(dict(zip(agents, clipped)))
        for i, agent in enumerate(agents):
            info = infos[agent]
            rows.append(
                Row(
                    agent=agent,
                    t=t,
                    obs=obs[i],
                    context=context[i],
                    action=actions[i],
                    logp=logp[i],
                    features=info["feature_vector"],
                    weights=info["weights"],
                    free_flow=info["free_flow"],
                    done=terminations[agent] or truncations[agent],
                    neighbours=last_info[agent]["neighbours"],
                    group=last_info[agent]["group"],
                )
            )
        last_info.update(infos)
        t += 1
    return EpisodeRollout(_layout(rows), env.episode_metrics(), env_steps=t)


def _layout(rows: list[Row]) -> dict[str, np.ndarray]:
    """The rows as RolloutBatch's arrays: trajectories contiguous and time-ordered, the agents each
    interacted with as row indices (-1 padded)."""
    agent_order = {agent: i for i, agent in enumerate(dict.fromkeys(r.agent for r in rows))}
    rows.sort(key=lambda r: (agent_order[r.agent], r.t))
    row_of = {(r.agent, r.t): i for i, r in enumerate(rows)}

    def indices(others_of: list[list[str]]) -> np.ndarray:
        lists = [
            [row_of[(other, r.t)] for other in others if (other, r.t) in row_of] for r, others in zip(rows, others_of)
        ]
        width = max((len(x) for x in lists), default=0) or 1
        table = np.full((len(rows), width), -1, dtype=np.int64)
        for i, x in enumerate(lists):
            table[i, : len(x)] = x
        return table

    return {
        "obs": np.stack([r.obs for r in rows]).astype(np.float32),
        "context": np.stack([r.context for r in rows]).astype(np.float32),
        "actions": np.stack([r.action for r in rows]).astype(np.float32),
        "logp": np.array([r.logp for r in rows], dtype=np.float32),
        "features": np.stack([r.features for r in rows]).astype(np.float32),
        "persona_w": np.stack([r.weights for r in rows]).astype(np.float32),
        "free_flow": np.stack([r.free_flow for r in rows]).astype(np.float32),
        "done": np.array([float(r.done) for r in rows], dtype=np.float32),
        "traj_id": np.array([agent_order[r.agent] for r in rows], dtype=np.int64),
        "step_id": np.array([r.t for r in rows], dtype=np.int64),
        "neighbours": indices([r.neighbours for r in rows]),
        "group": indices([r.group for r in rows]),
    }


def to_batch(episodes: list[EpisodeRollout]) -> RolloutBatch:
    parts = [RolloutBatch(**{k: torch.from_numpy(v) for k, v in e.arrays.items()}) for e in episodes]
    return RolloutBatch.concat(parts)
