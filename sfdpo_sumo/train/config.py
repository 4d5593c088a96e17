"""A training run's settings (TrainConfig), and the scenario settings it records."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sfdpo_sumo.algos import ALGORITHMS
from sfdpo_sumo.metrics.episode import HEADLINE_METRICS
from sfdpo_sumo.options import check, option
from sfdpo_sumo.retired import RETIRED_SETTINGS, UNRECORDED
from sfdpo_sumo.scenario import PINNED_SETTINGS, SETTINGS_PRESETS, load_scenario, scenario_names

# Training traffic seeds start at 1,000,000 x (seed + 1); evaluation seeds (default 1000 + k) are
# far below, so evaluations run on traffic the policy never trained on; validation seeds are the
# same for every run and checkpoint, between the two.
TRAIN_SEED_BASE = 1_000_000
VALIDATION_SEED_BASE = 500_000
SEEDS_PER_TASK = 1000
# Iterations in a row in which every worker died before sending an episode: then training stops (a
# worker that dies at every start, such as one whose scenario crashes SUMO, is not replaced for ever).
MAX_EMPTY_ITERATIONS = 3
# progress.csv's episode columns: the headline metrics, and how often the safety shield stepped in
EPISODE_COLUMNS = (*HEADLINE_METRICS, "shield_interventions")
VALIDATION_COLUMNS = ("success_rate", "collisions", "disparity_ratio", "timeouts")
BACKENDS = ("local", "ray")


@dataclass
class TrainConfig:
    """A training run's settings; `python -m sfdpo_sumo train` has one option per field (sfdpo_sumo/options.py)."""

    scenario: str = option("crossing", "a name under networks/, a scenario folder, a .sumocfg or a .net.xml")
    algo: str = option("sfdpo", "the method", choices=tuple(sorted(ALGORITHMS)))
    seed: int = option(0, "seeds the learner, action sampling and the training traffic", minimum=0)
    steps: int = option(
        150_000, "env steps in all (decisions of the whole multi-agent system), all workers together", minimum=1
    )
    workers: int = option(2, "rollout worker processes, one SUMO each", minimum=1)
    out: str = option("", "run folder (default runs/<algo>-<scenario>-s<seed>)")
    steps_per_iteration: int = option(2000, "env steps per update, split over the workers", minimum=1)
    preset: str = option(
        "shield",
        "the settings the run starts from, --set going on top: 'shield' (the safety shield, as `make train` and "
        "the networks table) or 'bare' (the learner alone)",
        choices=tuple(SETTINGS_PRESETS),
    )
    env_options: dict[str, Any] = option({}, "override scenario settings (over the preset's)", flag="--set")
    algo_config: dict[str, Any] = option({}, "override the method's config (below)", flag="--algo-set")
    backend: str = option(
        "local", "rollout workers as local processes or as Ray actors (pip install -e '.[ray]')", choices=BACKENDS
    )
    ray_address: str | None = option(None, "join this Ray cluster (default: start a local Ray for the run)")
    validation_episodes: int = option(
        20,
        "episodes (mean actions, fixed validation seeds, split over the workers) that pick best.pt; "
        "0: best training success",
        minimum=0,
    )
    validate_every: int = option(5, "iterations between validations", minimum=1)

    def validate(self) -> None:
        check(self)

    def run_folder(self) -> Path:
        return Path(self.out) if self.out else Path("runs") / f"{self.algo}-{Path(self.scenario).name}-s{self.seed}"


def recorded_options(scenario: str, options: dict[str, Any], resume: bool = False) -> dict[str, Any]:
    """The settings a run records: its own, the settings whose default has changed or may
    (PINNED_SETTINGS), so a later change cannot change what its checkpoints see (a resumed run from
    before one existed had its old value), and the retired settings at their one value left (a
    checkpoint without them is from before they were recorded: retired.UNRECORDED). A mix pins its
    first scenario's settings (the pinned ones are shared options, not the networks')."""
    settings = None if resume else load_scenario(scenario_names(scenario)[0], **options).settings
    pinned = {
        name: options[name] if name in options else settings.option(name) if settings else legacy
        for name, legacy in PINNED_SETTINGS.items()
    }
    retired = {name: RETIRED_SETTINGS[name] for name in UNRECORDED}  # where the run does not say
    return {**retired, **options, **pinned}


def preset_options(preset: str, options: dict[str, Any]) -> dict[str, Any]:
    """A new run's settings: the preset's, under its own. A run that turns the shield off
    (safety_shield=false) takes none of the shield preset's, which are the shield's parts."""
    base = SETTINGS_PRESETS[preset] if options.get("safety_shield", True) else {}
    return {**base, **options}
