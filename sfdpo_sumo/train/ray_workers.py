"""Rollout workers as Ray actors, one SUMO each, behind the local pool's interface (the
RolloutPool protocol of train/worker_tasks.py), so the learner does not know which backend runs.

The scenario's files (network, demand, settings) travel to every actor as bytes: a cluster needs
no shared filesystem. A dead actor is replaced and its episodes dropped, as on the local backend.
Without an address the pool starts a local Ray (no dashboard) and shuts it down on close.
"""

from __future__ import annotations

import logging
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.train.worker_tasks import Task, WorkerSpec, build_worker, run_task

if TYPE_CHECKING:
    from sfdpo_sumo.train.rollout import EpisodeRollout

log = logging.getLogger("sfdpo_sumo.train")
INSTALL_HINT = "--backend ray needs Ray: pip install -e '.[ray]' (or make install-ray)"


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise UserError(INSTALL_HINT) from None
    return ray


def scenario_files(scenario: str, env_options: dict) -> dict[str, bytes]:
    """The files that make the scenario, by their paths in the actor's scenario folder. A
    scenario.toml that names its network and demand ([files], e.g. crossing-allav's
    "../crossing/...") travels as it is, with each file at the path it names, relative to the folder;
    the actor nests its copy deep enough for paths that climb out of it."""
    from sfdpo_sumo.scenario import load_scenario, scenario_names

    if len(scenario_names(scenario)) > 1:
        raise UserError(f"--backend ray trains on one scenario; the mix {scenario!r} trains on local workers")
    loaded = load_scenario(scenario, **env_options)
    settings = loaded.folder / "scenario.toml"
    if loaded.names_its_files:
        named = {"scenario.toml": settings.read_bytes()}
        for path in (loaded.net_file, *loaded.route_files):
            named[os.path.relpath(path, loaded.folder)] = path.read_bytes()
        return named
    files = {f"{loaded.name.removesuffix('.net.xml')}.net.xml": loaded.net_file.read_bytes()}
    for i, route_file in enumerate(loaded.route_files):
        files[f"demand{i}.rou.xml"] = route_file.read_bytes()
    if settings.exists() and loaded.net_file.parent == loaded.folder:
        files["scenario.toml"] = settings.read_bytes()
    return files


class _RolloutActor:
    """Body of the Ray actor (wrapped with ray.remote when the pool starts)."""

    def __init__(self, index: int, spec: WorkerSpec, files: dict[str, bytes]) -> None:
        import dataclasses

        # Named like the scenario, so its name in the results stays the same; below as many folders
        # as the files' paths climb out of it ("../crossing/crossing.net.xml").
        climbs = max(Path(name).parts.count("..") for name in files)
        root = Path(tempfile.mkdtemp(prefix="sfdpo-scenario-"))
        folder = root.joinpath(*["up"] * climbs, Path(spec.scenario).name.removesuffix(".net.xml"))
        folder.mkdir(parents=True)
        for name, content in files.items():
            path = Path(os.path.normpath(folder / name))
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(content)
        spec = dataclasses.replace(spec, scenario=str(folder))
        self.env, self.algorithm = build_worker(index, spec)

    def pid(self) -> int:
        return os.getpid()

    def collect(self, task: Task) -> tuple[list[EpisodeRollout], float]:
        return run_task(self.env, self.algorithm, task)


class RayWorkerPool:
    """A RolloutPool (train/worker_tasks.py) of Ray actors."""

    def __init__(self, spec: WorkerSpec, n_workers: int, address: str | None = None) -> None:
        ray = self._ray = _import_ray()
        self._owns_ray = not ray.is_initialized() and address is None
        if not ray.is_initialized():
            ray.init(
                address=address,
                include_dashboard=False,
                log_to_driver=False,
                ignore_reinit_error=True,
                **({} if address else {"num_cpus": max(n_workers, 1)}),
            )
        self.spec = spec
        self._files = scenario_files(spec.scenario, spec.env_options)
        self._actor_class = ray.remote(num_cpus=1, max_restarts=0)(_RolloutActor)
        self._actors: list = [None] * n_workers
        self._pids: list[int] = [0] * n_workers
        self._futures: dict = {}  # submitted tasks not gathered yet: worker index by Ray future
        self.replaced = 0
        for index in range(n_workers):  # all actors start at once; then each reports its pid
            self._actors[index] = self._actor_class.remote(index, self.spec, self._files)
        for index, pid in enumerate(ray.get([a.pid.remote() for a in self._actors])):
            self._pids[index] = pid
            log.info("worker %d started (pid %d, ray actor)", index, pid)

    @property
    def pids(self) -> list[int]:
        return list(self._pids)

    def _start(self, index: int) -> None:
        actor = self._actor_class.remote(index, self.spec, self._files)
        self._pids[index] = self._ray.get(actor.pid.remote())
        self._actors[index] = actor
        log.info("worker %d started (pid %d, ray actor)", index, self._pids[index])

    def _replace(self, index: int, why: str) -> None:
        log.warning("worker %d (pid %d) %s; replaced, its episodes dropped", index, self._pids[index], why)
        try:
            self._ray.kill(self._actors[index])
        except Exception:  # already gone
            pass
        self.replaced += 1
        self._start(index)

    def collect(self, tasks: list[Task]) -> tuple[list[EpisodeRollout], float]:
        self.submit(tasks)
        return self.gather()

    def submit(self, tasks: list[Task]) -> None:
        assert not self._futures, "gather() the submitted tasks first"
        self._futures = {self._actors[i].collect.remote(task): i for i, task in enumerate(tasks)}

    def gather(self) -> tuple[list[EpisodeRollout], float]:
        ray = self._ray
        futures, self._futures = self._futures, {}
        episodes: list[EpisodeRollout] = []
        wall = 0.0
        for future, index in futures.items():
            try:
                result, seconds = ray.get(future)
                episodes.extend(result)
                wall = max(wall, seconds)
            except (ray.exceptions.RayActorError, ray.exceptions.WorkerCrashedError):
                self._replace(index, "died")
        return episodes, wall

    def close(self) -> None:
        for actor in self._actors:
            try:
                self._ray.kill(actor)
            except Exception:
                pass
        if self._owns_ray:
            self._ray.shutdown()
