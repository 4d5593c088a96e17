"""The training loop, the same for all three methods: sample with the workers, update, log, save.

A run folder holds config.json (settings and package versions), progress.csv (one row per
iteration, appended and flushed) and TensorBoard event files with the same scalars
(metrics/tensorboard_log.py), train.log, checkpoints/latest.pt and best.pt (atomic), and plots/.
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
import csv
import dataclasses
import json
import logging
import os
import platform
import signal
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import torch
from tqdm import tqdm

from sfdpo_sumo.algos import ALGORITHMS, make_algorithm
from sfdpo_sumo.errors import UserError
from sfdpo_sumo.metrics.csv_export import CsvAppender
from sfdpo_sumo.metrics.episode import HEADLINE_METRICS
from sfdpo_sumo.metrics.plots import learning_curves
from sfdpo_sumo.metrics.tensorboard_log import TensorBoardLog
from sfdpo_sumo.options import check, option
from sfdpo_sumo.retired import RETIRED_SETTINGS, RETIRED_TRAIN_CONFIG, UNRECORDED, without_retired
from sfdpo_sumo.scenario import (
    FEATURES,
    N_OBJECTIVE,
    PINNED_SETTINGS,
    SETTINGS_PRESETS,
    load_scenario,
    scenario_names,
)
from sfdpo_sumo.train.checkpoint import load_checkpoint, save_checkpoint
from sfdpo_sumo.train.rollout import to_batch
from sfdpo_sumo.train.worker_tasks import Task, WorkerSpec
from sfdpo_sumo.train.workers import make_pool

if TYPE_CHECKING:
    from sfdpo_sumo.train.rollout import EpisodeRollout

log = logging.getLogger("sfdpo_sumo.train")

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


def _versions() -> dict[str, str]:
    versions = {"python": platform.python_version()}
    for package in ("sfdpo-sumo", "torch", "numpy", "eclipse-sumo", "libsumo", "sumolib", "pettingzoo", "gymnasium"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = "not installed"
    return versions


def _setup_logging(out: Path) -> None:
    logger = logging.getLogger("sfdpo_sumo")
    logger.setLevel(logging.INFO)
    logger.handlers = [h for h in logger.handlers if not isinstance(h, logging.FileHandler)]
    handler = logging.FileHandler(out / "train.log")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    logger.addHandler(handler)


def _trim_progress(path: Path, last_iteration: int) -> None:
    """Drop rows written after the checkpoint we resume from."""
    if not path.exists():
        return
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        return
    header, body = rows[0], rows[1:]
    column = header.index("iteration")
    kept = [r for r in body if r and int(r[column]) <= last_iteration]
    with path.open("w", newline="") as handle:
        csv.writer(handle).writerows([header, *kept])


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
    config.validate()
    out = config.run_folder()
    config = dataclasses.replace(config, out=str(out))
    latest, best = out / "checkpoints" / "latest.pt", out / "checkpoints" / "best.pt"
    if resume:
        if not latest.exists():
            raise UserError(f"--resume: no checkpoint at {latest}; start a run there without --resume")
        state = load_checkpoint(latest)
        # A run from before a setting's retirement still holds it (sfdpo_sumo/retired.py).
        # Runs from before presets hold every setting they had in env_options: "bare" reads them as they are.
        recorded = {"preset": "bare", **state["config"]}
        recorded["env_options"] = {**UNRECORDED, **recorded.get("env_options", {})}
        saved = TrainConfig(**without_retired(recorded, RETIRED_TRAIN_CONFIG, f"--resume: {latest}"))
        if (saved.algo, saved.scenario) != (config.algo, config.scenario):
            raise UserError(
                f"--resume: {out} holds a {saved.algo} run on {saved.scenario}; "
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
    elif (out / "progress.csv").exists():
        raise UserError(f"{out} already holds a run; add --resume to continue it, or choose another --out")
    else:  # the run records the preset's settings with its own, so what it trained with is in its config
        config = dataclasses.replace(config, env_options=preset_options(config.preset, config.env_options))
    config = dataclasses.replace(config, env_options=recorded_options(config.scenario, config.env_options, resume))
    out.mkdir(parents=True, exist_ok=True)
    _setup_logging(out)
    (out / "config.json").write_text(
        json.dumps({"config": dataclasses.asdict(config), "versions": _versions()}, indent=2) + "\n"
    )

    # SIGINT must reach us as KeyboardInterrupt (save, then exit), even when started from a shell
    # that set it to "ignore" for background jobs.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    torch.manual_seed(config.seed)
    torch.set_num_threads(learner_threads(config.workers))
    # The obs size depends on the scenario's settings; one env (no SUMO start) tells it.
    from sfdpo_sumo import make_env

    probe = make_env(config.scenario, **config.env_options)
    obs_dim = probe.obs_size
    spec = WorkerSpec(
        config.scenario, config.env_options, config.algo, config.algo_config, obs_dim, len(FEATURES), N_OBJECTIVE
    )
    try:
        algorithm = make_algorithm(
            config.algo, obs_dim, len(FEATURES), N_OBJECTIVE, seed=config.seed, **config.algo_config
        )
    except ValueError as error:
        raise UserError(str(error)) from None

    iteration, env_steps, agent_steps, wall_before, best_success = 0, 0, 0, 0.0, -1.0
    if resume:
        algorithm.load_state_dict(state["algorithm"])
        iteration, env_steps, agent_steps = state["iteration"], state["env_steps"], state["agent_steps"]
        wall_before, best_success = state["wall_s"], state["best_success"]
        _trim_progress(out / "progress.csv", iteration)
        log.info("resumed at iteration %d, %d env steps", iteration, env_steps)
    progress_csv = CsvAppender(out / "progress.csv")

    def snapshot() -> dict[str, Any]:
        """Everything a checkpoint holds, as it is now (copied: the learner goes on updating)."""
        return copy.deepcopy(
            {
                "config": dataclasses.asdict(config),
                "algorithm": algorithm.state_dict(),
                "actor": algorithm.actor_state_dict(),
                "obs_dim": obs_dim,
                "iteration": iteration,
                "env_steps": env_steps,
                "agent_steps": agent_steps,
                "wall_s": wall_before + time.perf_counter() - start,
                "best_success": best_success,
            }
        )

    def checkpoint(path: Path, state: dict[str, Any] | None = None) -> None:
        save_checkpoint(path, state if state is not None else snapshot())

    start = time.perf_counter()
    pool = make_pool(spec, config.workers, config.backend, config.ray_address)
    bar = tqdm(
        total=config.steps,
        initial=min(env_steps, config.steps),
        unit="step",
        desc=f"train {config.algo}",
        disable=not progress,
        dynamic_ncols=True,
    )
    tensorboard: TensorBoardLog | None = None
    updating = False
    empty_iterations = 0  # in a row: workers that die at once every time have a cause to fix
    try:
        tensorboard = TensorBoardLog(out, resumed_at=env_steps if resume else None)
        share = -(-config.steps_per_iteration // config.workers)

        def sampling_tasks(iteration: int, actor: dict[str, Any]) -> list[Task]:
            return [
                Task(
                    actor,
                    share,
                    TRAIN_SEED_BASE * (config.seed + 1) + (iteration * config.workers + w) * SEEDS_PER_TASK,
                    act_seed=config.seed * 1_000_003 + iteration * 101 + w,
                )
                for w in range(config.workers)
            ]

        while env_steps < config.steps:
            episodes, sample_wall = pool.collect(sampling_tasks(iteration, algorithm.actor_state_dict()))
            if not episodes:
                empty_iterations += 1
                if empty_iterations >= MAX_EMPTY_ITERATIONS:
                    raise UserError(
                        f"every rollout worker died in {empty_iterations} iterations in a row without an "
                        f"episode (their errors are printed above); fix the cause, then add --resume"
                    )
                log.warning("iteration %d: no episode came back; sampling again", iteration)
                continue
            empty_iterations = 0
            new_env_steps = sum(e.env_steps for e in episodes)
            new_agent_steps = sum(e.agent_steps for e in episodes)
            last = env_steps + new_env_steps >= config.steps
            due = bool(config.validation_episodes) and ((iteration + 1) % config.validate_every == 0 or last)
            # A validation due before the end plays the policy that sampled this batch, on the workers,
            # while the learner updates (they would stand idle otherwise); the last one plays the final
            # policy, after its update, so the run ends with the policy it leaves validated.
            overlapped = due and not last
            validated: dict[str, Any] | None = None  # the checkpoint state of the policy validated
            if overlapped:
                validated = snapshot()
                pool.submit(_validation_tasks(validated["actor"], config))
            batch = to_batch(episodes)
            update_start = time.perf_counter()
            updating = True  # Ctrl-C now would leave a half-updated learner: latest.pt keeps the last whole one
            stats = algorithm.update(batch)
            updating = False
            update_s = time.perf_counter() - update_start
            iteration += 1
            env_steps += new_env_steps
            agent_steps += new_agent_steps
            summary = _episode_summary(episodes)
            validation = {f"val_{key}": float("nan") for key in VALIDATION_COLUMNS}
            validation["val_updates"] = float("nan")
            interrupted = False
            validate_s = 0.0  # what the validation added to the iteration's time (its wait beyond the update)
            if due:
                try:
                    validate_start = time.perf_counter()
                    if not overlapped:
                        validated = snapshot()
                        pool.submit(_validation_tasks(validated["actor"], config))
                    assert validated is not None
                    scored = _validation_score(pool.gather()[0], config)
                    if scored:  # none when a worker died: the row says nothing of this validation
                        validation.update(scored, val_updates=validated["iteration"])
                    validate_s = time.perf_counter() - validate_start
                except KeyboardInterrupt:  # the row of this update is still written, then we stop
                    interrupted = True
                score = validation["val_success_rate"]
            else:
                score = summary["success_rate"] if not config.validation_episodes else float("nan")
            row = {
                "iteration": iteration,
                "env_steps": env_steps,
                "agent_steps": agent_steps,
                "wall_s": round(wall_before + time.perf_counter() - start, 2),
                "agent_steps_per_s": new_agent_steps / max(sample_wall, 1e-9),
                "episodes": len(episodes),
                # Where the iteration's time went: the workers' sampling, the learner, validation.
                "sample_s": round(sample_wall, 3),
                "update_s": round(update_s, 3),
                "validate_s": round(validate_s, 3),
                **summary,
                **validation,
                "workers_replaced": pool.replaced,
                **stats,
            }
            progress_csv.append([row])
            tensorboard.write(row, env_steps, progress_csv.columns)
            if interrupted:
                raise KeyboardInterrupt
            if score > best_success:  # NaN (no validation this iteration) never is
                best_success = score
                if validated is None:  # picked on training success (no validation): this update's policy
                    checkpoint(best)
                else:
                    checkpoint(best, {**validated, "best_success": score})
            checkpoint(latest)
            bar.update(min(new_env_steps, config.steps - bar.n))
            bar.set_postfix(agent_steps_s=f"{row['agent_steps_per_s']:.0f}", success=f"{summary['success_rate']:.2f}")
    except KeyboardInterrupt:
        if updating:
            log.info("interrupted in the update of iteration %d; latest.pt keeps the one before", iteration + 1)
        else:
            checkpoint(latest)
            log.info("interrupted at iteration %d; checkpoint saved", iteration)
        raise
    finally:
        if tensorboard is not None:
            tensorboard.close()
        bar.close()
        pool.close()
        if (out / "progress.csv").exists():
            learning_curves(out / "progress.csv", out / "plots", title=f"{config.algo} on {config.scenario}")
    log.info("finished: %d env steps in %d iterations", env_steps, iteration)
    return out
