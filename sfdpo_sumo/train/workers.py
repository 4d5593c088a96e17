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
from multiprocessing.connection import Connection, wait
from multiprocessing.process import BaseProcess
from typing import TYPE_CHECKING, cast

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.train.worker_tasks import RolloutPool, Task, WorkerFailure, WorkerSpec, build_worker, run_task

if TYPE_CHECKING:
    from sfdpo_sumo.train.rollout import EpisodeRollout

log = logging.getLogger("sfdpo_sumo.train")


def make_pool(spec: WorkerSpec, n_workers: int, backend: str = "local", ray_address: str | None = None) -> RolloutPool:
    """A pool of n_workers rollout workers: "local" processes or "ray" actors."""
    if backend == "ray":
        from sfdpo_sumo.train.ray_workers import RayWorkerPool

        return RayWorkerPool(spec, n_workers, ray_address)
    return WorkerPool(spec, n_workers)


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
