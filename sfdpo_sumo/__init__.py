"""sfdpo-sumo: socially friendly autonomous driving, trained on Eclipse SUMO."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sfdpo_sumo.cache import configure_numba_cache

if TYPE_CHECKING:
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv

configure_numba_cache()  # before anything imports numba

__version__ = "0.1.0"


def make_env(scenario: str, seed: int | None = None, **options: Any) -> SumoDrivingEnv:
    """Return the PettingZoo ParallelEnv for a scenario (a name under networks/ or a path).

    Imported lazily so that `import sfdpo_sumo` never starts SUMO or loads libsumo.
    """
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv

    return SumoDrivingEnv(scenario, seed=seed, **options)


__all__ = ["make_env", "__version__"]
