"""The learners: a shared PPO core and three methods (IPPO, CoPO, SFDPO), one small module each."""

from __future__ import annotations

import dataclasses
from typing import Any

from sfdpo_sumo.algos.batch import RolloutBatch
from sfdpo_sumo.algos.copo import CoPO, CoPOConfig
from sfdpo_sumo.algos.ippo import IPPO, IPPOConfig
from sfdpo_sumo.algos.ppo import Algorithm, PPOConfig, config_field_names
from sfdpo_sumo.algos.sfdpo import SFDPO, SFDPOConfig
from sfdpo_sumo.retired import RETIRED_ALGO_CONFIG, without_retired

ALGORITHMS: dict[str, type[Algorithm]] = {"ippo": IPPO, "copo": CoPO, "sfdpo": SFDPO}


def make_algorithm(
    name: str, obs_dim: int, feature_dim: int, n_objective: int, seed: int, **config_overrides: Any
) -> Algorithm:
    """Build a method by name with its default config, updated by config_overrides.

    Raises ValueError for an unknown name (listing the known ones) or an unknown config key, and
    UserError for a retired key at another value than its retired one (sfdpo_sumo/retired.py; at
    that value it is dropped, as runs and checkpoints from before its retirement hold it).
    """
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}; known: {', '.join(sorted(ALGORITHMS))}")
    config_overrides = without_retired(config_overrides, RETIRED_ALGO_CONFIG, f"{name} config")
    cls = ALGORITHMS[name]
    known = config_field_names(cls.config_class)
    for key in config_overrides:
        if key not in known:
            raise ValueError(f"unknown {name} config key {key!r}; known: {', '.join(known)}")
    config = dataclasses.replace(cls.config_class(), **config_overrides)
    return cls(obs_dim, feature_dim, n_objective, seed, config)


__all__ = [
    "ALGORITHMS",
    "make_algorithm",
    "Algorithm",
    "RolloutBatch",
    "PPOConfig",
    "IPPO",
    "IPPOConfig",
    "CoPO",
    "CoPOConfig",
    "SFDPO",
    "SFDPOConfig",
]
