"""Performance yardsticks (docs/performance.md), measured in one run so ratios are comparable.

- raw_s_per_sim_s: wall seconds per simulated second of a bare libsumo loop that steps the same
  simulation and reads the same per-vehicle variables at each decision. "The same simulation"
  literally: a RecordingKernel around the env's kernel records every command the episode sent SUMO
  (AV modes, accelerations, lane changes, removals) and the bare loop replays them, so SUMO does
  identical work in both runs. The recorder lives here, not in the kernel's hot path.
- env_s_per_sim_s: the same for the environment stepping with random actions.
- ratio: env / raw, over the same seeds, runs interleaved so machine noise hits both alike.
- ratio_cpu: the same in CPU seconds of this process (libsumo runs SUMO in it, so SUMO's work
  counts): what other processes on the cores do changes it far less than the wall-time ratio.
- growth: environment cost per decision with about 10, 50 and 200 vehicles in the network.
- growth_agents: the same with about 10, 50 and 200 agents (AVs) in the network.
- train_agent_steps_per_s_1w / _2w: sampling throughput of the training workers (IPPO policy,
  batched inference, one SUMO per process) with 1 and 2 worker processes.
- sumo_bound_agent_steps_per_s: what the bare loop above delivers, in agent-decisions per second
  (the agents the env episodes had at each decision, over the bare loop's wall time), times
  TRAIN_WORKERS: the most a training run with that many workers could get out of SUMO. Measured by
  replaying the same recorded episodes right before and right after the training run below
  (sumo_bound_before_after: each alone; bound_replay_vehicles_mean: the vehicles those replays read,
  vehicles_mean when they are faithful).
- train_e2e_agent_steps_per_s: a real SFDPO training run with TRAIN_WORKERS workers, every phase
  included (sampling, updates, validation, checkpoints, progress rows), its agent-steps over its
  wall time from the end of the first iteration (which also starts the workers) to the end;
  train_time_split: where that time went (progress.csv's sample_s, update_s, validate_s, the rest).
- train_efficiency: train_e2e_agent_steps_per_s / sumo_bound_agent_steps_per_s.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.policies import RandomPolicy
from sfdpo_sumo.sim.kernel import StepEvents, SumoKernel

if TYPE_CHECKING:
    from sfdpo_sumo.env.driving_env import SumoDrivingEnv
    from sfdpo_sumo.train.worker_tasks import RolloutPool

# Growth runs on a 5 x 5 two-lane grid from netgenerate (the crossing saturates near 80 vehicles and
# SUMO's insertion backlog then dominates) with generated demand of 1500 HV/h x these multipliers,
# which give about 10, 50 and 200 vehicles on average over the run.
GROWTH_DEMAND_SCALES = (0.3, 1.6, 7.5)
GROWTH_VEHICLES_PER_HOUR = 1500.0
# Growth in agents, on the same grid with little HV demand: AVs per episode that give about 10, 50
# and 200 agents in the network on average. SUMO drives them (av_control="sumo"): under random
# actions they crash within seconds (a 1000-AV episode kept 110 at a time, 421 collisions), so
# many agents at once cannot be had that way; the env still reads, observes and computes the
# reward features of every agent at every decision, and leaves out only the actuation commands.
GROWTH_AV_COUNTS = (25, 130, 460)
GROWTH_AGENTS_DEMAND_SCALE = 0.1
# The end-to-end training run: SFDPO, the workers of `make train`, 10 iterations: two validations
# (every 5 iterations by default), one beside an update and the last after it, within the timed
# iterations. Half of that (4 timed iterations) read 2662 to 3524 agent-steps/s on one commit in
# one sitting.
TRAIN_WORKERS = 2
TRAIN_E2E_STEPS = 20_000


Recording = list[list[tuple]]  # per advance, the commands sent to SUMO before it: (method name, *arguments)


class RecordingKernel:
    """A SumoKernel that also records every command the env sends SUMO (AV modes, accelerations,
    lane changes, removals), grouped by the advance they precede, for `bare_loop` to replay. Only
    the bench uses it: `env.kernel = RecordingKernel(env.kernel)`. The rest goes to the kernel."""

    def __init__(self, kernel: SumoKernel) -> None:
        self.kernel = kernel
        self._recording: Recording | None = None
        self._commands: list[tuple] = []

    def __getattr__(self, name: str) -> Any:
        return getattr(self.kernel, name)

    def start_recording(self) -> None:
        self._recording, self._commands = [], []

    def stop_recording(self) -> Recording:
        recording, self._recording = self._recording or [], None
        return recording

    def _record(self, *command: Any) -> None:
        if self._recording is not None:
            self._commands.append(command)

    def advance(self, n_steps: int) -> StepEvents:
        if self._recording is not None:
            self._recording.append(self._commands)
            self._commands = []
        return self.kernel.advance(n_steps)

    def take_control(self, vehicle_ids: Any) -> None:
        self._record("take_control", list(vehicle_ids))
        self.kernel.take_control(vehicle_ids)

    def apply(self, vehicle_ids: Any, accelerations: np.ndarray, target_lanes: np.ndarray, duration: float) -> None:
        self._record("apply", list(vehicle_ids), accelerations.copy(), target_lanes.copy(), duration)
        self.kernel.apply(vehicle_ids, accelerations, target_lanes, duration)

    def remove(self, vehicle_ids: Any) -> None:
        self._record("remove", list(vehicle_ids))
        self.kernel.remove(vehicle_ids)


def bare_loop(kernel: SumoKernel, recording: Recording, steps_per_decision: int) -> list[int]:
    """The yardstick for the environment's overhead: replay the same SUMO commands a recorded
    episode sent (so SUMO computes exactly the same traffic), step, and read the same subscribed
    variables at each decision; nothing else. Returns the vehicles read per decision."""
    sumo = kernel.connection
    subscribe, variables = sumo.vehicle.subscribe, kernel.subscribed_variables
    counts = []
    for commands in recording:
        for name, *arguments in commands:
            getattr(kernel, name)(*arguments)
        for _ in range(steps_per_decision):
            sumo.simulationStep()
            for vehicle_id in sumo.simulation.getDepartedIDList():
                subscribe(vehicle_id, variables)
        counts.append(len(sumo.vehicle.getAllSubscriptionResults()))
    kernel.time = float(sumo.simulation.getTime())
    return counts


def _recording_kernel(env: SumoDrivingEnv) -> RecordingKernel:
    """The env's kernel, wrapped in a recorder on first use."""
    kernel = env.kernel
    if isinstance(kernel, RecordingKernel):
        return kernel
    recorder = RecordingKernel(kernel)
    env.kernel = recorder  # type: ignore[assignment]  # it duck-types the kernel
    return recorder


class Clock:
    """Wall and CPU seconds (of this process) since it was made."""

    def __init__(self) -> None:
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def read(self) -> tuple[float, float]:
        return time.perf_counter() - self.wall, time.process_time() - self.cpu


def _env_episode(
    env: SumoDrivingEnv, seed: int, policy: RandomPolicy
) -> tuple[float, float, list[int], list[int], float]:
    """One episode with random actions, its commands recorded (stop_recording() returns them):
    wall seconds, simulated seconds, vehicles and agents at each decision, CPU seconds."""
    kernel = _recording_kernel(env)
    observations, _ = env.reset(seed=seed)
    kernel.start_recording()
    start_sim, clock = env.kernel.time, Clock()
    vehicles, agents = [], []
    while env.agents:
        agents.append(len(env.agents))
        observations, *_ = env.step(policy.act({a: observations[a] for a in env.agents}))
        vehicles.append(len(env.step_state.vehicles))
    wall, cpu = clock.read()
    return wall, env.kernel.time - start_sim, vehicles, agents, cpu


def _raw_episode(env: SumoDrivingEnv, seed: int, recording: Recording) -> tuple[float, float, list[int], float]:
    """The bare loop's replay of a recorded episode: wall seconds, simulated seconds, vehicles read
    at each decision, CPU seconds."""
    kernel = _recording_kernel(env)
    env.reset(seed=seed)  # same demand, AV schedule and state at the first decision
    start_sim, clock = env.kernel.time, Clock()
    counts = bare_loop(kernel.kernel, recording, env.settings.steps_per_decision)
    wall, cpu = clock.read()
    return wall, env.kernel.time - start_sim, counts, cpu


def run_bench(
    scenario: str, episodes: int = 5, seed: int = 0, growth_seconds: float = 150.0, **options: Any
) -> dict[str, Any]:
    from sfdpo_sumo import make_env

    env = make_env(scenario, seed=seed, **options)
    if env.settings.av_penetration is not None:
        env.close()
        raise UserError(
            "bench replays the env's commands between decisions, and av_penetration turns vehicles into AVs "
            "within a decision's steps, which the replay does not repeat; bench the scenario with av_count "
            "(--set av_count=N)"
        )
    policy = RandomPolicy(seed)
    # One untimed episode first: numba compiles the per-step code on first use (once per machine
    # and source state, then cached), which is no part of a step's cost.
    _env_episode(env, seed, policy)
    _recording_kernel(env).stop_recording()
    try:
        measured = _env_against_replay(env, episodes, seed, policy)
    finally:
        env.close()
    raw_wall, raw_sim, raw_cpu, env_wall, env_sim, env_cpu = measured.times
    vehicles, agents, replayed, recordings = measured.vehicles, measured.agents, measured.replayed, measured.recordings
    # What the bare loop delivers, counted in the decisions the env episodes' agents took.
    raw_agent_decisions_per_s = sum(agents) / raw_wall
    grid = str(_growth_network())
    result: dict[str, Any] = {
        "scenario": scenario,
        "episodes": episodes,
        "decision_interval": env.settings.decision_interval,
        "raw_s_per_sim_s": raw_wall / raw_sim,
        "env_s_per_sim_s": env_wall / env_sim,
        "ratio": (env_wall / env_sim) / (raw_wall / raw_sim),
        "ratio_cpu": (env_cpu / env_sim) / (raw_cpu / raw_sim),
        "vehicles_mean": float(np.mean(vehicles)),
        "agents_mean": float(np.mean(agents)),
        # The replay reproduces the episode's traffic: same vehicle count at every decision.
        "replay_vehicles_mean": float(np.mean(replayed)),
        "raw_agent_decisions_per_s": raw_agent_decisions_per_s,
        "growth_scenario": "netgenerate 5x5 grid",
        "growth": _growth(grid, seed, growth_seconds, {**options, "vehicles_per_hour": GROWTH_VEHICLES_PER_HOUR}),
        "growth_agents": _growth_agents(
            grid, seed, growth_seconds, {**options, "vehicles_per_hour": GROWTH_VEHICLES_PER_HOUR}
        ),
    }
    result.update(_training_figures(scenario, seed, options, recordings, agents))
    return result


@dataclass
class _Measured:
    """The env's episodes and their replays on the bare loop: (raw wall, raw sim, raw cpu, env wall,
    env sim, env cpu) seconds, vehicles and agents per decision, vehicles per replayed decision."""

    times: tuple[float, float, float, float, float, float]
    vehicles: list[int]
    agents: list[int]
    replayed: list[int]
    recordings: list[Recording]  # replayed again around the training run, for its bound


def _env_against_replay(env: Any, episodes: int, seed: int, policy: RandomPolicy) -> _Measured:
    """Each episode through the env, then its recorded commands replayed on the bare loop."""
    raw_wall = raw_sim = raw_cpu = env_wall = env_sim = env_cpu = 0.0
    vehicles: list[int] = []
    agents: list[int] = []
    replayed: list[int] = []
    recordings: list[Recording] = []
    for episode in range(episodes):
        wall, sim, v, a, cpu = _env_episode(env, seed + episode, policy)
        recording = _recording_kernel(env).stop_recording()
        recordings.append(recording)
        env_wall, env_sim, env_cpu = env_wall + wall, env_sim + sim, env_cpu + cpu
        vehicles += v
        agents += a
        wall, sim, counts, cpu = _raw_episode(env, seed + episode, recording)
        replayed += counts
        raw_wall, raw_sim, raw_cpu = raw_wall + wall, raw_sim + sim, raw_cpu + cpu
    return _Measured((raw_wall, raw_sim, raw_cpu, env_wall, env_sim, env_cpu), vehicles, agents, replayed, recordings)


def _training_figures(
    scenario: str, seed: int, options: dict, recordings: list[Recording], agents: list[int]
) -> dict[str, Any]:
    """Sampling throughput with 1 and 2 workers (and Ray's), and a short training run end to end
    against the bound of the bare loop."""
    result: dict[str, Any] = {}
    for workers in (1, 2):
        result[f"train_agent_steps_per_s_{workers}w"] = _sampling_throughput(scenario, workers, options)
    result["train_speedup_2w"] = result["train_agent_steps_per_s_2w"] / result["train_agent_steps_per_s_1w"]
    try:  # the Ray backend side by side, where Ray is installed
        import ray  # noqa: F401

        result["train_agent_steps_per_s_2w_ray"] = _sampling_throughput(scenario, 2, options, backend="ray")
    except ImportError:
        result["train_agent_steps_per_s_2w_ray"] = None
    # Last: the training run sets this process's torch threads and logging as a run does. Its bound
    # is the bare loop replayed right before and right after it: this machine's speed drifts by a
    # third within minutes, and a bound from the bench's first minute made the efficiency follow it.
    before, replayed_before = _bare_replays(scenario, seed, options, recordings)
    result.update(_train_end_to_end(scenario, options, TRAIN_WORKERS, TRAIN_E2E_STEPS))
    after, replayed_after = _bare_replays(scenario, seed, options, recordings)
    result["sumo_bound_agent_steps_per_s"] = TRAIN_WORKERS * 2 * sum(agents) / (before + after)
    result["sumo_bound_before_after"] = [TRAIN_WORKERS * sum(agents) / wall for wall in (before, after)]
    result["bound_replay_vehicles_mean"] = float(np.mean(replayed_before + replayed_after))
    result["train_efficiency"] = result["train_e2e_agent_steps_per_s"] / result["sumo_bound_agent_steps_per_s"]
    return result


def _bare_replays(scenario: str, seed: int, options: dict, recordings: list[Recording]) -> tuple[float, list[int]]:
    """The bare loop's replay of the recorded episodes on a fresh env: its wall seconds in all, and
    the vehicles it read at each decision (the same as the env's when the replay is faithful)."""
    from sfdpo_sumo import make_env

    env = make_env(scenario, seed=seed, **options)
    wall, counts = 0.0, []
    try:
        for episode, recording in enumerate(recordings):
            played = _raw_episode(env, seed + episode, recording)
            wall += played[0]
            counts += played[2]
    finally:
        env.close()
    return wall, counts


def _growth_network() -> Path:
    from sfdpo_sumo.cache import cache_folder
    from sfdpo_sumo.network_build import generated_grid

    return generated_grid(cache_folder() / "bench")


def _growth(scenario: str, seed: int, seconds: float, options: dict) -> list[dict[str, float]]:
    from sfdpo_sumo import make_env

    rows = []
    for scale in GROWTH_DEMAND_SCALES:
        # AVs keep arriving over the whole span, so the episode lasts until the horizon.
        env = make_env(
            scenario,
            seed=seed,
            demand_scale=scale,
            horizon=seconds,
            av_depart_window=(0.0, 0.8 * seconds),
            max_time_in_network=seconds,
            **{
                k: v
                for k, v in options.items()
                if k not in ("demand_scale", "horizon", "av_depart_window", "max_time_in_network")
            },
        )
        policy = RandomPolicy(seed)
        try:
            wall, sim, vehicles, _, _ = _env_episode(env, seed, policy)
        finally:
            env.close()
        decisions = len(vehicles)
        rows.append(
            {
                "demand_scale": scale,
                "vehicles_mean": float(np.mean(vehicles)),
                "s_per_decision": wall / decisions,
                "us_per_vehicle_decision": wall / max(sum(vehicles), 1) * 1e6,
            }
        )
    return rows


def _growth_agents(scenario: str, seed: int, seconds: float, options: dict) -> list[dict[str, float]]:
    """Environment cost per decision with about 10, 50 and 200 agents (GROWTH_AV_COUNTS)."""
    from sfdpo_sumo import make_env

    fixed = ("demand_scale", "horizon", "av_depart_window", "max_time_in_network", "av_count", "av_control")
    rows = []
    for av_count in GROWTH_AV_COUNTS:
        env = make_env(
            scenario,
            seed=seed,
            demand_scale=GROWTH_AGENTS_DEMAND_SCALE,
            av_count=av_count,
            av_control="sumo",
            horizon=seconds,
            av_depart_window=(0.0, 0.8 * seconds),
            max_time_in_network=seconds,
            **{k: v for k, v in options.items() if k not in fixed},
        )
        try:
            wall, _, vehicles, agents, _ = _env_episode(env, seed, RandomPolicy(seed))
        finally:
            env.close()
        rows.append(
            {
                "av_count": av_count,
                "agents_mean": float(np.mean(agents)),
                "vehicles_mean": float(np.mean(vehicles)),
                "s_per_decision": wall / len(agents),
                "us_per_agent_decision": wall / max(sum(agents), 1) * 1e6,
            }
        )
    return rows


def _train_end_to_end(scenario: str, options: dict, workers: int, steps: int) -> dict[str, Any]:
    """A real SFDPO training run (the trainer's defaults, `steps` env steps): its throughput from the
    end of the first iteration on, and where that time went by progress.csv's split."""
    import csv
    import tempfile

    from sfdpo_sumo.train.trainer import TrainConfig, train

    with tempfile.TemporaryDirectory(prefix="sfdpo-bench-") as folder:
        config = TrainConfig(
            scenario=scenario,
            algo="sfdpo",
            steps=steps,
            workers=workers,
            out=folder,
            preset="bare",  # the learner alone, as the bench's figures have always been measured
            env_options=dict(options),
        )
        train(config, progress=False)
        with (Path(folder) / "progress.csv").open(newline="") as handle:
            rows = list(csv.DictReader(handle))
    if len(rows) < 2:
        raise RuntimeError(f"the bench's training run took {len(rows)} iteration(s); it needs two or more")
    timed = rows[1:]  # the first iteration also spawns the workers and starts SUMO
    wall = float(rows[-1]["wall_s"]) - float(rows[0]["wall_s"])
    split = {key: sum(float(r[key]) for r in timed) for key in ("sample_s", "update_s", "validate_s")}
    split["other_s"] = wall - sum(split.values())
    return {
        "train_e2e_agent_steps_per_s": (int(rows[-1]["agent_steps"]) - int(rows[0]["agent_steps"])) / wall,
        "train_e2e_iterations": len(timed),
        "train_first_iteration_s": float(rows[0]["wall_s"]),
        "train_time_split": {key: value / wall for key, value in split.items()},
    }


def _sampling_throughput(
    scenario: str, workers: int, options: dict, env_steps: int = 6000, backend: str = "local"
) -> float:
    """Agent-steps per second of the rollout workers, after they have started (spawn not counted)."""
    from sfdpo_sumo import make_env
    from sfdpo_sumo.algos import make_algorithm
    from sfdpo_sumo.scenario import FEATURES, N_OBJECTIVE
    from sfdpo_sumo.train.worker_tasks import Task, WorkerSpec
    from sfdpo_sumo.train.workers import make_pool

    obs_dim = make_env(scenario, **options).obs_size
    spec = WorkerSpec(scenario, options, "ippo", {}, obs_dim, len(FEATURES), N_OBJECTIVE)
    actor = make_algorithm("ippo", obs_dim, len(FEATURES), N_OBJECTIVE, seed=0).actor_state_dict()
    pool: RolloutPool = make_pool(spec, workers, backend)
    try:
        pool.collect([Task(actor, 50, 10 * w, w) for w in range(workers)])  # warm up: imports, first load
        start = time.perf_counter()
        episodes, _ = pool.collect([Task(actor, env_steps // workers, 1000 + 100 * w, w) for w in range(workers)])
        wall = time.perf_counter() - start
    finally:
        pool.close()
    return sum(e.agent_steps for e in episodes) / wall
