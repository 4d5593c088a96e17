"""Several scenarios as one environment: each episode drives one of them, drawn from its traffic seed.

`make_env("crossing+grid+corridor")` trains one policy over a mix of networks. The observation means
the same on every network (distances, times and right of way relative to the AV itself; no
network's coordinates), so the spaces of the scenarios must agree, which is checked here. libsumo
runs one simulation per process, so the scenario that drove the last episode closes its SUMO before
another one starts its own.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from sfdpo_sumo.env.driving_env import SumoDrivingEnv
from sfdpo_sumo.errors import UserError

_MIX_STREAM = 0x6D6978  # a stream of its own for the scenario draw, apart from the traffic's


def scenario_of_episode(seed: int, n_scenarios: int) -> int:
    """Which scenario of the mix the episode of traffic seed `seed` drives (the same on every machine)."""
    return int(np.random.default_rng([seed, _MIX_STREAM]).integers(n_scenarios))


class ScenarioMix(ParallelEnv):
    """A PettingZoo ParallelEnv whose episodes each run on one of its scenarios; everything else (agents,
    metrics, records, the latest read) is the current scenario's env's."""

    metadata = {"name": "sfdpo_sumo_scenario_mix", "render_modes": []}
    render_mode = None

    def __init__(self, names: list[str], seed: int | None = None, **options: Any) -> None:
        self.envs = [SumoDrivingEnv(name, seed=seed, **options) for name in names]
        sizes = {env.scenario.name: env.obs_size for env in self.envs}
        if len(set(sizes.values())) > 1:
            raise UserError(
                f"the scenarios of a mix must give observations of one size, got {sizes}; "
                "give them the same `neighbours` setting"
            )
        self.current = self.envs[0]
        self._next_seed = 0 if seed is None else int(seed)

    def __getattr__(self, name: str) -> Any:
        if name in ("envs", "current"):  # not set yet: during construction
            raise AttributeError(name)
        return getattr(self.current, name)

    @property
    def agents(self) -> list[str]:
        return self.current.agents

    @property
    def possible_agents(self) -> list[str]:
        return self.current.possible_agents

    def observation_space(self, agent: str) -> spaces.Box:
        return self.current.observation_space(agent)

    def action_space(self, agent: str) -> spaces.Box:
        return self.current.action_space(agent)

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        seed = self._next_seed if seed is None else int(seed)
        self._next_seed = seed + 1
        chosen = self.envs[scenario_of_episode(seed, len(self.envs))]
        if chosen is not self.current:
            self.current.kernel.close()  # libsumo: one simulation per process
            self.current = chosen
        return chosen.reset(seed=seed, options=options)

    def step(self, actions: dict[str, np.ndarray]) -> tuple[dict, dict, dict, dict, dict]:
        return self.current.step(actions)

    def close(self) -> None:
        for env in self.envs:
            env.close()
