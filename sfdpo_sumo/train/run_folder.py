"""A training run's folder: what it holds, and how a run starts or resumes in it.

config.json (settings and package versions), progress.csv (one row per iteration, appended and
flushed), TensorBoard event files, train.log, checkpoints/latest.pt and best.pt (atomic), plots/.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import logging
import platform
from importlib import metadata
from pathlib import Path
from typing import Any

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.retired import RETIRED_TRAIN_CONFIG, UNRECORDED, without_retired
from sfdpo_sumo.train.checkpoint import load_checkpoint
from sfdpo_sumo.train.config import TrainConfig, preset_options, recorded_options

VERSIONED_PACKAGES = ("sfdpo-sumo", "torch", "numpy", "eclipse-sumo", "libsumo", "sumolib", "pettingzoo", "gymnasium")


class RunFolder:
    def __init__(self, path: Path) -> None:
        self.path = path
        self.latest = path / "checkpoints" / "latest.pt"
        self.best = path / "checkpoints" / "best.pt"
        self.progress = path / "progress.csv"
        self.plots = path / "plots"

    def prepare(self, config: TrainConfig, resume: bool) -> tuple[TrainConfig, dict[str, Any] | None]:
        """The run's config, as it will record it, and with `resume` the checkpoint it goes on from:
        a new run takes its preset's settings under its own; a resumed one its saved config, with
        this call's steps, workers and backend."""
        state = None
        if resume:
            if not self.latest.exists():
                raise UserError(f"--resume: no checkpoint at {self.latest}; start a run there without --resume")
            state = load_checkpoint(self.latest)
            # A run from before a setting's retirement still holds it (sfdpo_sumo/retired.py).
            # Runs from before presets hold every setting they had in env_options: "bare" reads them as they are.
            recorded = {"preset": "bare", **state["config"]}
            recorded["env_options"] = {**UNRECORDED, **recorded.get("env_options", {})}
            saved = TrainConfig(**without_retired(recorded, RETIRED_TRAIN_CONFIG, f"--resume: {self.latest}"))
            if (saved.algo, saved.scenario) != (config.algo, config.scenario):
                raise UserError(
                    f"--resume: {self.path} holds a {saved.algo} run on {saved.scenario}; "
                    f"asked for {config.algo} on {config.scenario}"
                )
            config = dataclasses.replace(
                saved,
                steps=config.steps,
                workers=config.workers,
                out=config.out,
                backend=config.backend,
                ray_address=config.ray_address,
            )
        elif self.progress.exists():
            raise UserError(f"{self.path} already holds a run; add --resume to continue it, or choose another --out")
        else:  # the run records the preset's settings with its own, so what it trained with is in its config
            config = dataclasses.replace(config, env_options=preset_options(config.preset, config.env_options))
        options = recorded_options(config.scenario, config.env_options, resume)
        return dataclasses.replace(config, env_options=options), state

    def open(self, config: TrainConfig) -> None:
        """Create the folder, log to its train.log, and write its config.json."""
        self.path.mkdir(parents=True, exist_ok=True)
        logger = logging.getLogger("sfdpo_sumo")
        logger.setLevel(logging.INFO)
        logger.handlers = [h for h in logger.handlers if not isinstance(h, logging.FileHandler)]
        handler = logging.FileHandler(self.path / "train.log")
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
        logger.addHandler(handler)
        recorded = {"config": dataclasses.asdict(config), "versions": versions()}
        (self.path / "config.json").write_text(json.dumps(recorded, indent=2) + "\n")

    def trim_progress(self, last_iteration: int) -> None:
        """Drop the progress rows written after the checkpoint a run resumes from."""
        if not self.progress.exists():
            return
        with self.progress.open(newline="") as handle:
            rows = list(csv.reader(handle))
        if not rows:
            return
        header, body = rows[0], rows[1:]
        column = header.index("iteration")
        kept = [r for r in body if r and int(r[column]) <= last_iteration]
        with self.progress.open("w", newline="") as handle:
            csv.writer(handle).writerows([header, *kept])


def versions() -> dict[str, str]:
    """Python's and the packages' versions, as a run records them."""
    found = {"python": platform.python_version()}
    for package in VERSIONED_PACKAGES:
        try:
            found[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            found[package] = "not installed"
    return found
