"""The training loop, the same for all three methods: sample with the workers, update, validate,
log, save (`Trainer`; `train` runs one in its run folder, train/run_folder.py).

best.pt is the policy that did best in validation: every `validate_every` iterations (and at the
end) the workers play `validation_episodes` episodes with mean actions on a fixed set of validation
traffic seeds, used neither for training nor for evaluation, so checkpoints compete on
the same traffic (the training episodes' own success rate is a noisy, flattering yardstick). A
validation before the end plays the policy that sampled the iteration's batch while the learner
updates on it, so the workers do not stand idle through the update; the last plays the final policy.
`resume=True` continues from checkpoints/latest.pt; rows of progress.csv written after it (a kill
between the row and the checkpoint) are dropped, so no row repeats and none is lost.
"""

from __future__ import annotations

import copy
import dataclasses
import logging
import os
import signal
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import torch
from tqdm import tqdm

from sfdpo_sumo.algos import make_algorithm
from sfdpo_sumo.errors import UserError
from sfdpo_sumo.metrics.csv_export import CsvAppender
from sfdpo_sumo.metrics.plots import learning_curves
from sfdpo_sumo.metrics.tensorboard_log import TensorBoardLog
from sfdpo_sumo.scenario import FEATURES, N_OBJECTIVE
from sfdpo_sumo.train.checkpoint import save_checkpoint
from sfdpo_sumo.train.config import (
    EPISODE_COLUMNS,
    MAX_EMPTY_ITERATIONS,
    SEEDS_PER_TASK,
    TRAIN_SEED_BASE,
    VALIDATION_COLUMNS,
    VALIDATION_SEED_BASE,
    TrainConfig,
    preset_options,
    recorded_options,
)
from sfdpo_sumo.train.rollout import to_batch
from sfdpo_sumo.train.run_folder import RunFolder
from sfdpo_sumo.train.worker_tasks import Task, WorkerSpec
from sfdpo_sumo.train.workers import make_pool

if TYPE_CHECKING:
    from sfdpo_sumo.train.rollout import EpisodeRollout

log = logging.getLogger("sfdpo_sumo.train")

__all__ = ["TrainConfig", "Trainer", "learner_threads", "preset_options", "recorded_options", "train", "usable_cores"]


def usable_cores() -> int:
    """The cores this process may run on (its affinity mask: taskset, a container's cpuset), which
    os.cpu_count() overstates where the process is confined to some of the machine's cores."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # no affinity masks on this platform (macOS, Windows)
        return os.cpu_count() or 1


def learner_threads(workers: int, cores: int | None = None) -> int:
    """torch threads for the learner: its share of the usable cores beside the rollout workers (one
    thread each, workers.build_worker). The learner updates while the workers wait or validate, and other work
    may share the cores: more threads than cores left per process made an update some 70 times
    slower on a busy 2-core machine (OpenMP threads spinning against each other), against ~30 %
    faster when idle. The thread count can change an update's last bits, so a run's results at a
    seed hold on machines that give it the same count."""
    cores = usable_cores() if cores is None else cores
    return max(1, cores // (workers + 1))


def _episode_summary(episodes: list[EpisodeRollout]) -> dict[str, float]:
    summary = {}
    for key in EPISODE_COLUMNS:
        values = np.array([e.metrics[key] for e in episodes], dtype=float)
        values = values[np.isfinite(values)]
        summary[key] = float(values.mean()) if values.size else float("nan")
    return summary


def _validation_tasks(actor: dict, config: TrainConfig) -> list[Task]:
    """Mean actions of `actor` on the fixed validation seeds, split over the workers."""
    # Exactly seeds base .. base + V - 1 whatever the number of workers, so every validation (also
    # after a resume with other --workers) plays the same traffic.
    total, workers = config.validation_episodes, config.workers
    counts = [total // workers + (w < total % workers) for w in range(workers)]
    firsts = np.cumsum([0, *counts[:-1]])
    return [
        Task(actor, 0, VALIDATION_SEED_BASE + int(first), act_seed=w, episodes=count, deterministic=True)
        for w, (first, count) in enumerate(zip(firsts, counts))
        if count > 0
    ]


def _no_validation() -> dict[str, float]:
    """A row's validation entries where none was scored."""
    return {**{f"val_{key}": float("nan") for key in VALIDATION_COLUMNS}, "val_updates": float("nan")}


def _validation_score(episodes: list[EpisodeRollout], config: TrainConfig) -> dict[str, float]:
    """The validation's metrics averaged over its episodes; none if a worker died (a score on less
    traffic is not comparable)."""
    if len(episodes) < config.validation_episodes:
        log.warning(
            "validation came back with %d of %d episodes; not scored", len(episodes), config.validation_episodes
        )
        return {}
    summary = _episode_summary(episodes)
    return {f"val_{key}": summary[key] for key in VALIDATION_COLUMNS}


def train(config: TrainConfig, resume: bool = False, progress: bool = True) -> Path:
    """Train in config's run folder (resuming its latest checkpoint with `resume`); the folder."""
    config.validate()
    folder = RunFolder(config.run_folder())
    config, state = folder.prepare(dataclasses.replace(config, out=str(folder.path)), resume)
    folder.open(config)
    # SIGINT must reach us as KeyboardInterrupt (save, then exit), even when started from a shell
    # that set it to "ignore" for background jobs.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    Trainer(config, folder, state).run(progress)
    return folder.path


class Trainer:
    """One run's learner, workers and logs: set up, then sample, update, validate, log and save per
    iteration until the run's env steps are done."""

    def __init__(self, config: TrainConfig, folder: RunFolder, state: dict[str, Any] | None = None) -> None:
        self.config, self.folder = config, folder
        torch.manual_seed(config.seed)
        torch.set_num_threads(learner_threads(config.workers))
        # The obs size depends on the scenario's settings; one env (no SUMO start) tells it.
        from sfdpo_sumo import make_env

        self.obs_dim = make_env(config.scenario, **config.env_options).obs_size
        try:
            self.algorithm = make_algorithm(
                config.algo, self.obs_dim, len(FEATURES), N_OBJECTIVE, seed=config.seed, **config.algo_config
            )
        except ValueError as error:
            raise UserError(str(error)) from None
        self.iteration, self.env_steps, self.agent_steps = 0, 0, 0
        self.wall_before, self.best_success = 0.0, -1.0
        self.resumed = state is not None
        if state is not None:
            self.algorithm.load_state_dict(state["algorithm"])
            self.iteration, self.env_steps, self.agent_steps = (
                state["iteration"],
                state["env_steps"],
                state["agent_steps"],
            )
            self.wall_before, self.best_success = state["wall_s"], state["best_success"]
            folder.trim_progress(self.iteration)
            log.info("resumed at iteration %d, %d env steps", self.iteration, self.env_steps)
        self.progress_csv = CsvAppender(folder.progress)
        self.start = time.perf_counter()
        self.updating = False  # Ctrl-C in an update would leave a half-updated learner

    def snapshot(self) -> dict[str, Any]:
        """Everything a checkpoint holds, as it is now (copied: the learner goes on updating)."""
        return copy.deepcopy(
            {
                "config": dataclasses.asdict(self.config),
                "algorithm": self.algorithm.state_dict(),
                "actor": self.algorithm.actor_state_dict(),
                "obs_dim": self.obs_dim,
                "iteration": self.iteration,
                "env_steps": self.env_steps,
                "agent_steps": self.agent_steps,
                "wall_s": self.wall_s(),
                "best_success": self.best_success,
            }
        )

    def wall_s(self) -> float:
        return self.wall_before + time.perf_counter() - self.start

    def checkpoint(self, path: Path, state: dict[str, Any] | None = None) -> None:
        save_checkpoint(path, state if state is not None else self.snapshot())

    def run(self, progress: bool = True) -> None:
        config = self.config
        spec = WorkerSpec(
            config.scenario,
            config.env_options,
            config.algo,
            config.algo_config,
            self.obs_dim,
            len(FEATURES),
            N_OBJECTIVE,
        )
        self.pool = make_pool(spec, config.workers, config.backend, config.ray_address)
        bar = tqdm(
            total=config.steps,
            initial=min(self.env_steps, config.steps),
            unit="step",
            desc=f"train {config.algo}",
            disable=not progress,
            dynamic_ncols=True,
        )
        self.tensorboard: TensorBoardLog | None = None
        try:
            self.tensorboard = TensorBoardLog(self.folder.path, resumed_at=self.env_steps if self.resumed else None)
            empty_iterations = 0  # in a row: workers that die at once every time have a cause to fix
            while self.env_steps < config.steps:
                episodes, sample_wall = self.pool.collect(self.sampling_tasks())
                if not episodes:
                    empty_iterations += 1
                    if empty_iterations >= MAX_EMPTY_ITERATIONS:
                        raise UserError(
                            f"every rollout worker died in {empty_iterations} iterations in a row without an "
                            f"episode (their errors are printed above); fix the cause, then add --resume"
                        )
                    log.warning("iteration %d: no episode came back; sampling again", self.iteration)
                    continue
                empty_iterations = 0
                row = self.step(episodes, sample_wall)
                bar.update(min(row["new_env_steps"], config.steps - bar.n))
                bar.set_postfix(agent_steps_s=f"{row['agent_steps_per_s']:.0f}", success=f"{row['success_rate']:.2f}")
        except KeyboardInterrupt:
            if self.updating:
                log.info(
                    "interrupted in the update of iteration %d; latest.pt keeps the one before", self.iteration + 1
                )
            else:
                self.checkpoint(self.folder.latest)
                log.info("interrupted at iteration %d; checkpoint saved", self.iteration)
            raise
        finally:
            if self.tensorboard is not None:
                self.tensorboard.close()
            bar.close()
            self.pool.close()
            if self.folder.progress.exists():
                learning_curves(self.folder.progress, self.folder.plots, title=f"{config.algo} on {config.scenario}")
        log.info("finished: %d env steps in %d iterations", self.env_steps, self.iteration)

    def sampling_tasks(self) -> list[Task]:
        """This iteration's sampling, split over the workers, each with its own traffic and action seeds."""
        config, actor = self.config, self.algorithm.actor_state_dict()
        share = -(-config.steps_per_iteration // config.workers)
        return [
            Task(
                actor,
                share,
                TRAIN_SEED_BASE * (config.seed + 1) + (self.iteration * config.workers + w) * SEEDS_PER_TASK,
                act_seed=config.seed * 1_000_003 + self.iteration * 101 + w,
            )
            for w in range(config.workers)
        ]

    def step(self, episodes: list[EpisodeRollout], sample_wall: float) -> dict[str, Any]:
        """One iteration on a sampled batch: update, validate where due, log its row, save; the row."""
        config = self.config
        new_env_steps = sum(e.env_steps for e in episodes)
        new_agent_steps = sum(e.agent_steps for e in episodes)
        last = self.env_steps + new_env_steps >= config.steps
        due = bool(config.validation_episodes) and ((self.iteration + 1) % config.validate_every == 0 or last)
        # A validation due before the end plays the policy that sampled this batch, on the workers,
        # while the learner updates (they would stand idle otherwise); the last one plays the final
        # policy, after its update, so the run ends with the policy it leaves validated.
        validated = self.snapshot() if due and not last else None  # the checkpoint state of the policy validated
        if validated is not None:
            self.pool.submit(_validation_tasks(validated["actor"], config))
        batch = to_batch(episodes)
        update_start = time.perf_counter()
        self.updating = True  # Ctrl-C now would leave a half-updated learner: latest.pt keeps the last whole one
        stats = self.algorithm.update(batch)
        self.updating = False
        update_s = time.perf_counter() - update_start
        self.iteration += 1
        self.env_steps += new_env_steps
        self.agent_steps += new_agent_steps
        summary = _episode_summary(episodes)
        validation, interrupted, validate_s = self.validate(validated) if due else (_no_validation(), False, 0.0)
        if due:
            score = validation["val_success_rate"]
        else:
            score = summary["success_rate"] if not config.validation_episodes else float("nan")
        row = {
            "iteration": self.iteration,
            "env_steps": self.env_steps,
            "agent_steps": self.agent_steps,
            "wall_s": round(self.wall_s(), 2),
            "agent_steps_per_s": new_agent_steps / max(sample_wall, 1e-9),
            "episodes": len(episodes),
            # Where the iteration's time went: the workers' sampling, the learner, validation.
            "sample_s": round(sample_wall, 3),
            "update_s": round(update_s, 3),
            "validate_s": round(validate_s, 3),
            **summary,
            **validation,
            "workers_replaced": self.pool.replaced,
            **stats,
        }
        self.log(row)
        if interrupted:
            raise KeyboardInterrupt
        self.save(score, validated)
        return {**row, "new_env_steps": new_env_steps}

    def validate(self, validated: dict[str, Any] | None) -> tuple[dict[str, float], bool, float]:
        """The validation's row entries (submitted already where `validated` is given, else of the
        policy now), whether Ctrl-C came meanwhile, and its wait beyond the update (s)."""
        validation = _no_validation()
        start = time.perf_counter()
        try:
            if validated is None:
                validated = self.snapshot()
                self.pool.submit(_validation_tasks(validated["actor"], self.config))
            scored = _validation_score(self.pool.gather()[0], self.config)
            if scored:  # none when a worker died: the row says nothing of this validation
                validation.update(scored, val_updates=validated["iteration"])
        except KeyboardInterrupt:  # the row of this update is still written, then we stop
            return validation, True, 0.0
        return validation, False, time.perf_counter() - start

    def log(self, row: dict[str, Any]) -> None:
        """The iteration's row, to progress.csv and TensorBoard."""
        self.progress_csv.append([row])
        assert self.tensorboard is not None
        self.tensorboard.write(row, self.env_steps, self.progress_csv.columns)

    def save(self, score: float, validated: dict[str, Any] | None) -> None:
        """latest.pt, and best.pt where this iteration's score is the best yet."""
        if score > self.best_success:  # NaN (no validation this iteration) never is
            self.best_success = score
            if validated is None:  # picked on training success (no validation): this update's policy
                self.checkpoint(self.folder.best)
            else:
                self.checkpoint(self.folder.best, {**validated, "best_success": score})
        self.checkpoint(self.folder.latest)
