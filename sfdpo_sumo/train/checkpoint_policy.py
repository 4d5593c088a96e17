"""A trained policy, loaded from a checkpoint, acting with its mean action (for evaluation)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from sfdpo_sumo.algos import make_algorithm
from sfdpo_sumo.retired import UNRECORDED
from sfdpo_sumo.scenario import FEATURES, N_OBJECTIVE, PINNED_SETTINGS
from sfdpo_sumo.train.checkpoint import load_checkpoint

# torch threads for acting: the thread count changes a forward pass's last bits, and so an
# episode's course, so it is pinned rather than left at the machine's cores. Two: what every committed
# evaluation was made with (torch's default on the 2-core machine the studies ran on).
ACTING_THREADS = 2


class CheckpointPolicy:
    av_control = "learner"

    def __init__(self, path: Path, seed: int = 0) -> None:
        torch.set_num_threads(ACTING_THREADS)
        state = load_checkpoint(path)
        config = state["config"]
        self.name = config["algo"]
        self.env_options = dict(config.get("env_options", {}))
        # Checkpoints from before a pinned setting existed were trained with its old value.
        for name, legacy in {**PINNED_SETTINGS, **UNRECORDED}.items():
            self.env_options.setdefault(name, legacy)
        self.obs_dim = state["obs_dim"]
        self.algorithm = make_algorithm(
            config["algo"], self.obs_dim, len(FEATURES), N_OBJECTIVE, seed=seed, **config.get("algo_config", {})
        )
        self.algorithm.load_actor_state_dict(state["actor"])
        self.rng = np.random.default_rng(seed)
        self.contexts: dict[str, np.ndarray] = {}

    def begin_episode(self, seed: int) -> None:
        # A fresh context (CoPO's LCF) per agent per episode, drawn reproducibly from the traffic seed.
        self.contexts = {}
        self.rng = np.random.default_rng(seed)

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        agents = list(observations)
        if not agents:
            return {}
        new = [a for a in agents if a not in self.contexts]
        if new:
            self.contexts.update(zip(new, self.algorithm.sample_context(len(new), self.rng)))
        obs = np.stack([observations[a] for a in agents])
        if obs.shape[1] != self.obs_dim:
            raise ValueError(
                f"checkpoint expects observations of size {self.obs_dim}, the scenario gives "
                f"{obs.shape[1]}; use the neighbours setting it was trained with"
            )
        context = np.stack([self.contexts[a] for a in agents]).reshape(len(agents), -1).astype(np.float32)
        actions, _ = self.algorithm.act(obs, context, deterministic=True)
        return {a: np.clip(actions[i], -1.0, 1.0) for i, a in enumerate(agents)}
