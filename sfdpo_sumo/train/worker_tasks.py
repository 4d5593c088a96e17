"""What both pools of rollout workers share (train/workers.py: local processes; train/ray_workers.py:
Ray actors): a worker's spec and task, the pool's interface, and how a worker builds its env and
plays a task."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    from sfdpo_sumo.algos import Algorithm
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv
    from sfdpo_sumo.train.rollout import EpisodeRollout


@dataclass
class WorkerSpec:
    """All a worker needs to build its env and algorithm (picklable; sent at spawn)."""

    scenario: str
    env_options: dict[str, Any]
    algo: str
    algo_config: dict[str, Any]
    obs_dim: int
    feature_dim: int
    n_objective: int


@dataclass
class Task:
    actor_state: dict
    env_steps: int
    first_seed: int  # traffic seeds first_seed, first_seed + 1, ... one per episode
    act_seed: int  # seeds action sampling and LCF draws
    episodes: int = 0  # > 0: play exactly this many episodes instead (validation), whatever their steps
    deterministic: bool = False  # mean actions (validation), not samples


@dataclass
class WorkerFailure:
    """What a worker sends instead of episodes when its scenario cannot run: the UserError's message."""

    message: str


class RolloutPool(Protocol):
    """What the trainer (and the bench) use of a pool of rollout workers, whichever backend runs
    them: WorkerPool (local processes) and train.ray_workers.RayWorkerPool (Ray actors)."""

    replaced: int  # workers that died and were replaced

    @property
    def pids(self) -> list[int]:
        """Process ids of the workers, in worker order."""
        ...

    def collect(self, tasks: list[Task]) -> tuple[list[EpisodeRollout], float]:
        """One task per worker; the episodes of the workers that finished, in worker order (not
        arrival order), and the longest wall time of a task."""
        ...

    def submit(self, tasks: list[Task]) -> None:
        """collect's first half: hand the tasks out and return at once (the trainer updates meanwhile)."""
        ...

    def gather(self) -> tuple[list[EpisodeRollout], float]:
        """collect's second half: wait for the submitted tasks; what collect returns."""
        ...

    def close(self) -> None: ...


def build_worker(index: int, spec: WorkerSpec) -> tuple[SumoDrivingEnv, Algorithm]:
    """The env and algorithm of one rollout worker (in its own process)."""
    import torch

    torch.set_num_threads(1)
    from sfdpo_sumo import make_env
    from sfdpo_sumo.algos import make_algorithm

    env = make_env(spec.scenario, **spec.env_options)
    algorithm = make_algorithm(
        spec.algo, spec.obs_dim, spec.feature_dim, spec.n_objective, seed=index, **spec.algo_config
    )
    return env, algorithm


def run_task(env: SumoDrivingEnv, algorithm: Algorithm, task: Task) -> tuple[list[EpisodeRollout], float]:
    """Play whole episodes with the task's weights until it has its env steps (or its episodes)."""
    from sfdpo_sumo.train.rollout import play_episode

    algorithm.load_actor_state_dict(task.actor_state)
    algorithm.generator.manual_seed(task.act_seed)
    rng = np.random.default_rng(task.act_seed)
    sampler = None if task.deterministic else algorithm.compiled_sampler()  # one copy of the task's weights
    episodes: list[EpisodeRollout] = []
    steps, seed = 0, task.first_seed
    start = time.perf_counter()
    while (len(episodes) < task.episodes) if task.episodes > 0 else (steps < task.env_steps):
        episode = play_episode(env, algorithm, seed, rng, deterministic=task.deterministic, sampler=sampler)
        episodes.append(episode)
        steps += episode.env_steps
        seed += 1
    return episodes, time.perf_counter() - start
