"""Rollout workers: one process and one SUMO each (libsumo runs one simulation per process).

Each iteration the trainer sends every worker the current actor weights, a number of env steps and
a block of traffic seeds; the worker plays whole episodes until it has the steps and sends them
back. A worker that dies is replaced and what it was collecting is dropped; training goes on. A
worker whose scenario SUMO cannot run (a UserError: a broken demand file, say) sends the message back
instead, and the trainer stops with it: replacing that worker would only fail again.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import signal
import time
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from multiprocessing.process import BaseProcess
from typing import TYPE_CHECKING, Any, Protocol, cast

import numpy as np

from sfdpo_sumo.errors import UserError

if TYPE_CHECKING:
    from sfdpo_sumo.algos import Algorithm
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv
    from sfdpo_sumo.train.rollout import EpisodeRollout

log = logging.getLogger("sfdpo_sumo.train")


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


def make_pool(spec: WorkerSpec, n_workers: int, backend: str = "local", ray_address: str | None = None) -> RolloutPool:
    """A pool of n_workers rollout workers: "local" processes or "ray" actors."""
    if backend == "ray":
        from sfdpo_sumo.train.ray_workers import RayWorkerPool

        return RayWorkerPool(spec, n_workers, ray_address)
    return WorkerPool(spec, n_workers)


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


def _worker_main(index: int, spec: WorkerSpec, connection: Connection) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the trainer's to handle
    env = None
    try:
        env, algorithm = build_worker(index, spec)
        while True:
            task: Task | None = connection.recv()
            if task is None:
                break
            connection.send(run_task(env, algorithm, task))
    except UserError as error:
        # A scenario SUMO cannot load fails at the first episode's reset, inside a task; a build error
        # comes before any: either way the answer to the (next) task says why.
        try:
            if env is not None or connection.recv() is not None:
                connection.send(WorkerFailure(str(error)))
        except (EOFError, BrokenPipeError, OSError):
            pass
    except (EOFError, KeyboardInterrupt, BrokenPipeError):
        pass
    finally:
        if env is not None:
            env.close()


class WorkerPool:
    """Local rollout workers (multiprocessing, spawn: no state shared with the trainer)."""

    def __init__(self, spec: WorkerSpec, n_workers: int) -> None:
        self.spec = spec
        self._context = mp.get_context("spawn")
        self._workers: list[tuple[BaseProcess, Connection] | None] = [None] * n_workers
        self._pending: dict[Connection, int] = {}  # submitted tasks not gathered yet: worker index by pipe
        self.replaced = 0
        for index in range(n_workers):
            self._start(index)

    @property
    def pids(self) -> list[int]:
        return [cast(int, w[0].pid) for w in self._workers if w is not None]  # started, so with a pid

    def _start(self, index: int) -> None:
        parent, child = self._context.Pipe()
        process = self._context.Process(
            target=_worker_main, args=(index, self.spec, child), daemon=True, name=f"rollout-worker-{index}"
        )
        process.start()
        child.close()
        self._workers[index] = (process, parent)
        log.info("worker %d started (pid %d)", index, process.pid)

    def _worker(self, index: int) -> tuple[BaseProcess, Connection]:
        worker = self._workers[index]
        assert worker is not None, f"worker {index} was never started"
        return worker

    def _replace(self, index: int, why: str) -> None:
        process, connection = self._worker(index)
        log.warning("worker %d (pid %d) %s; replaced, its episodes dropped", index, process.pid, why)
        connection.close()
        if process.is_alive():
            process.kill()
        process.join(timeout=5)
        self.replaced += 1
        self._start(index)

    def collect(self, tasks: list[Task]) -> tuple[list[EpisodeRollout], float]:
        """Run one task per worker; return the episodes of those that finished and their max wall time."""
        self.submit(tasks)
        return self.gather()

    def submit(self, tasks: list[Task]) -> None:
        assert not self._pending, "gather() the submitted tasks first"
        for index, task in enumerate(tasks):
            process, connection = self._worker(index)
            try:
                connection.send(task)
                self._pending[connection] = index
            except (BrokenPipeError, OSError):
                self._replace(index, "was gone before its task")

    def gather(self) -> tuple[list[EpisodeRollout], float]:
        pending, self._pending = self._pending, {}
        results: dict[int, list[EpisodeRollout]] = {}
        failures: dict[int, str] = {}
        wall = 0.0
        while pending:
            for connection in cast(list[Connection], wait(list(pending), timeout=5.0)):
                index = pending.pop(connection)
                try:
                    answer = connection.recv()
                except (EOFError, OSError, ConnectionResetError):
                    self._replace(index, "died")
                    continue
                if isinstance(answer, WorkerFailure):
                    failures[index] = answer.message
                    continue
                results[index], seconds = answer
                wall = max(wall, seconds)
            for connection, index in list(pending.items()):  # a killed worker may not close its pipe at once
                if not self._worker(index)[0].is_alive():
                    pending.pop(connection)
                    self._replace(index, "died")
        if failures:
            index, message = min(failures.items())
            raise UserError(f"rollout worker {index}: {message}")
        # In worker order, not arrival order: the same seed gives the same batch, row for row.
        episodes = [episode for index in sorted(results) for episode in results[index]]
        return episodes, wall

    def close(self) -> None:
        for worker in self._workers:
            if worker is None:
                continue
            process, connection = worker
            try:
                connection.send(None)
            except (BrokenPipeError, OSError):
                pass
        for worker in self._workers:
            if worker is not None:
                worker[0].join(timeout=10)
                if worker[0].is_alive():
                    worker[0].kill()
