"""sfdpo-sumo: socially friendly autonomous driving, trained on Eclipse SUMO."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from sfdpo_sumo.cache import configure_numba_cache

if TYPE_CHECKING:
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv

configure_numba_cache()  # before anything imports numba
# Idle OpenMP threads sleep instead of spinning: where the cores are shared (an evaluation beside a
# training run, two evaluations side by side) spinning made torch's forward passes about 4 times
# slower. The thread count, and so every result, stays as it was. OpenMP reads it when torch loads.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

__version__ = "0.1.0"


def make_env(scenario: str, seed: int | None = None, **options: Any) -> SumoDrivingEnv:
    """Return the PettingZoo ParallelEnv for a scenario (a name under networks/ or a path), or for a
    mix of them, "crossing+grid+corridor", whose every episode drives one (env/scenario_mix.py).

    Imported lazily so that `import sfdpo_sumo` never starts SUMO or loads libsumo.
    """
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv
    from sfdpo_sumo.env.scenario_mix import ScenarioMix
    from sfdpo_sumo.scenario import scenario_names

    names = scenario_names(str(scenario)) if isinstance(scenario, (str, Path)) else [scenario]
    if len(names) > 1:
        return cast("SumoDrivingEnv", ScenarioMix(names, seed=seed, **options))
    return SumoDrivingEnv(scenario, seed=seed, **options)


__all__ = ["make_env", "__version__"]
