"""The multi-agent driving environment: every AV in SUMO is an agent (PettingZoo Parallel API).

One `step` = one decision: apply the agents' actions to the vehicles of the previous read, advance
SUMO `decision_interval` seconds, read every vehicle once (a `StepState`), then compute
observations, reward features, outcomes and metrics for all agents at once in a few numba-compiled
passes (env/traffic.py, env/neighbourhood.py, env/observations.py, env/features.py). Agents appear
when SUMO inserts their AV and leave when it arrives, collides or times out; HVs are never agents.
The AVs are av_count vehicles added per episode (`possible_agents` av_0 .. av_<av_count - 1>, fixed
at construction), or, with av_penetration, that share of the demand's own vehicles, each drawn as
SUMO inserts it (`possible_agents`: the episode's AVs so far).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from sfdpo_sumo.env.actions import action_array, commands
from sfdpo_sumo.env.av_roster import AvRoster
from sfdpo_sumo.env.episode_outputs import EpisodeOutputs
from sfdpo_sumo.env.junction_statistics import JunctionTally
from sfdpo_sumo.env.neighbourhood import Neighbourhood, interaction_groups
from sfdpo_sumo.env.observer import Observer
from sfdpo_sumo.env.rewards import GOAL, RewardFeatures
from sfdpo_sumo.env.shield import SafetyShield, av_lane_change_mode, av_speed_mode
from sfdpo_sumo.env.signals import MovementSignals
from sfdpo_sumo.env.traffic import ENDED, StepState, Traffic
from sfdpo_sumo.scenario import FEATURES, Scenario, load_scenario
from sfdpo_sumo.sim.deadlock import DeadlockDetector
from sfdpo_sumo.sim.kernel import OUTPUT_KINDS, Collision, SumoKernel

Observations = dict[str, np.ndarray]
Infos = dict[str, dict]


class SumoDrivingEnv(EpisodeOutputs, ParallelEnv):
    metadata = {"name": "sfdpo_sumo_driving", "render_modes": []}
    render_mode = None  # no rendering of its own: sumo-gui shows the traffic (backend="traci", gui=True)

    def __init__(
        self,
        scenario: str | Scenario,
        seed: int | None = None,
        backend: str = "libsumo",
        gui: bool = False,
        sumo_outputs: str | None = None,
        collision_outputs: str | None = None,
        sumo_output_kinds: Sequence[str] = OUTPUT_KINDS,
        **options: Any,
    ) -> None:
        """backend: "libsumo" (in-process, fast; one simulation per process, so a second libsumo env
        that starts while another holds it is refused) or "traci" (a SUMO process per env over its own
        labelled connection: slower, but several envs may run side by side). sumo_outputs: a folder for
        SUMO's own files per episode (tripinfo, SSM, fcd, statistic, collisions); collision_outputs: a
        folder for the collision output alone (when sumo_outputs is not given); sumo_output_kinds: which of
        SUMO's files sumo_outputs gets (kernel.OUTPUT_KINDS, all by default). `finish_outputs()` after
        an episode flushes them; with tripinfo, vehicle records use it."""
        self.scenario = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, **options)
        self.settings = self.scenario.settings
        self.network = self.scenario.network
        s = self.settings
        self.kernel = SumoKernel(
            self.scenario.net_file,
            self.scenario.route_files,
            s.step_length,
            backend=backend,
            gui=gui,
            output_dir=sumo_outputs,
            output_kinds=sumo_output_kinds,
            collision_dir=collision_outputs,
            extra_args=["--scale", f"{s.demand_scale}", *_additional_args(self.scenario.additional_files)],
            ssm_ttc=s.ttc_threshold,
            signal_ids=self.network.signal_ids,
            leader_range=s.observation_radius,
            av_speed_mode=av_speed_mode(s),
            av_lane_change_mode=av_lane_change_mode(s),
        )
        self.traffic = Traffic(self.network)
        self.shield = SafetyShield(s)
        self._signals = MovementSignals(self.network, self.scenario.signals.running)
        self.deadlocks = DeadlockDetector(len(self.network.junction_ids), s.deadlock_time, s.deadlock_radius)
        self.junctions = JunctionTally(self.network, self.deadlocks, s.decision_interval)
        self.roster = AvRoster(self.scenario)
        self.rewards = RewardFeatures(s, self.network)
        self.observer = Observer(self.scenario, self.traffic, self.roster, self.shield)
        self.obs_size = self.observer.size
        self._observation_space = spaces.Box(-1.0, 1.0, (self.obs_size,), np.float32)
        self._action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self._next_seed = 0 if seed is None else int(seed)
        # The episode's state, set anew by reset().
        self.episode_seed: int | None = None
        self.agents: list[str] = []
        self._done = True
        self._latest: StepState | None = None  # the latest read: the agents' observations came from it
        self._last_obs: Observations = {}  # each agent's latest observation (repeated on its last step)
        self._collisions: list[Collision] = []
        self._tripinfo: dict[str, dict] | None = None

    # -- PettingZoo API ---------------------------------------------------------------------
    @property
    def possible_agents(self) -> list[str]:
        """With av_count, every AV any episode can have; with av_penetration, this episode's so far."""
        return self.roster.possible_agents

    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_space

    def action_space(self, agent: str) -> spaces.Box:
        return self._action_space

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[Observations, Infos]:
        """Start an episode with traffic seed `seed` (default: the previous episode's seed + 1)."""
        self.episode_seed = self._next_seed if seed is None else int(seed)
        self._next_seed = self.episode_seed + 1
        self.kernel.reset(self.episode_seed, tag=f"seed{self.episode_seed}")
        self._tripinfo = None
        self.observer.accel_max, self.observer.decel = self.kernel.vtype_limits(self.settings.av_type)
        self.traffic.reset()
        self.junctions.reset(self.kernel.time)
        self.roster.reset(self.kernel, self.episode_seed)
        self.agents = []
        self._collisions = []
        self._last_obs = {}
        self.shield.reset()
        self._done = False
        newcomers, latest = self._advance_until_agents()
        assert latest is not None  # an AV is always due within the horizon (Settings.validate)
        self._latest = latest
        observations, infos = self._observe_new(latest, newcomers)
        if not newcomers and self.settings.av_penetration is not None:
            self._finish_episode()  # no vehicle became an AV (av_penetration=0): SUMO alone ran to the horizon
        return observations, infos

    def step(
        self, actions: dict[str, np.ndarray]
    ) -> tuple[Observations, dict[str, float], dict[str, bool], dict[str, bool], Infos]:
        if self._done:
            raise RuntimeError("step() called after the episode ended; call reset() first")
        live = list(self.agents)
        action = action_array(actions, live)
        if self.settings.av_control == "learner" and live:
            self._actuate(self.step_state, live, action)
        newcomers, collisions = self._advance(self.settings.steps_per_decision)
        now = self._read()
        self._latest = now
        acting = live + newcomers  # newcomers too: one inserted in the last step before the horizon ends
        horizon_reached = now.time >= self.scenario.horizon - 1e-9
        outcome = self.traffic.outcomes(acting, now.time, horizon_reached, self.roster.time_limit)
        continuing = [a for a in acting if a not in outcome]
        features, near = self._step_features(live, newcomers, continuing, outcome, now)
        obs_rows = now.rows_of(continuing)
        results = self._results(acting, continuing, outcome, features, self.observer.observe(now, obs_rows, near))
        infos = results[-1]
        for agent, group in interaction_groups(continuing, near, self.settings.neighbour_radius).items():
            infos[agent].update(group)
        self._remove_crashed_and_timed_out(collisions, outcome, now)
        self.agents = [] if horizon_reached else continuing
        if not self.agents:
            self._after_the_last_agent(horizon_reached, results)
        return results

    def _step_features(
        self, live: list[str], newcomers: list[str], continuing: list[str], outcome: dict[str, str], now: StepState
    ) -> tuple[dict[str, np.ndarray], Neighbourhood | None]:
        """Reward features of the agents that acted (newcomers have none yet), and the neighbourhood
        of those that go on. One neighbourhood for every agent still in the network: features and
        observations share it."""
        features = self.rewards.terminal(live + newcomers, outcome, now, self.traffic)
        driving = [a for a in live if a not in features and a in now.rows]
        union = driving + newcomers
        union_rows = now.rows_of(union)
        near_all = self.observer.neighbourhood(now, union_rows)
        if driving:
            assert near_all is not None  # the union holds the driving agents
            near_driving = near_all if not newcomers else near_all.take(np.arange(len(driving)))
            features.update(
                self.rewards.driving(driving, union_rows[: len(driving)], now, near_driving, self.observer.decel)
            )
        self.rewards.add_costs(features, now)
        if continuing == union:  # the usual step: nobody left, so no re-slicing
            return features, near_all
        position = {a: i for i, a in enumerate(union)}
        selection = np.array([position[a] for a in continuing], dtype=np.int64)
        return features, near_all.take(selection) if len(selection) and near_all is not None else None

    def _results(
        self,
        acting: list[str],
        continuing: list[str],
        outcome: dict[str, str],
        features: dict[str, np.ndarray],
        obs_now: np.ndarray,
    ) -> tuple[Observations, dict[str, float], dict[str, bool], dict[str, bool], Infos]:
        """PettingZoo's five dicts for the agents that acted. An agent that left repeats its last
        observation; groups (neighbours, interaction group) are the caller's to add."""
        observations, rewards, terminations, truncations, infos = {}, {}, {}, {}, {}
        for i, agent in enumerate(continuing):
            observations[agent] = obs_now[i]
            self._last_obs[agent] = obs_now[i]
        for agent in outcome:
            if agent not in observations:
                observations[agent] = self._last_obs.get(agent, np.zeros(self.obs_size, np.float32))
        for agent in acting:
            f = features.get(agent, np.zeros(len(FEATURES)))
            w = self.roster.weights[agent]
            rewards[agent] = float(w.dot(f))  # w @ f's value (the same dot), at half its call cost
            terminations[agent] = outcome.get(agent) in ENDED
            truncations[agent] = outcome.get(agent) == "timeout"
            info = self._info(agent, f, self.rewards.free_flow[int(f[GOAL] > 0)])
            info["neighbours"], info["group"] = [], [agent]
            if agent in outcome:
                info["outcome"] = outcome[agent]
            infos[agent] = info
        return observations, rewards, terminations, truncations, infos

    def _info(self, agent: str, features: np.ndarray, free_flow: np.ndarray) -> dict:
        return {
            "features": dict(zip(FEATURES, features.tolist())),
            "feature_vector": features,
            "free_flow": free_flow,
            "weights": self.roster.weights[agent],
            "persona": self.roster.persona[agent],
        }

    def _remove_crashed_and_timed_out(
        self, collisions: list[Collision], outcome: dict[str, str], now: StepState
    ) -> None:
        """Vehicles that crashed leave the traffic (as SUMO's collision.action=remove would do); AVs
        that timed out too. Removal takes effect before the next step."""
        if collisions or outcome:
            gone = {v for c in collisions for v in c[:2]} | {a for a, o in outcome.items() if o == "timeout"}
            self.kernel.remove(sorted(v for v in gone if v in now.rows))

    def _after_the_last_agent(
        self,
        horizon_reached: bool,
        results: tuple[Observations, dict[str, float], dict[str, bool], dict[str, bool], Infos],
    ) -> None:
        """No agent is left: step on to the next AV's insertion (its observation joins this step's
        results), or end the episode."""
        later, latest = ([], None) if horizon_reached else self._advance_until_agents()
        if latest is not None:
            self._latest = latest
        if not later:
            self._finish_episode()
            return
        assert latest is not None  # newcomers come with the read that found them
        observations, rewards, terminations, truncations, infos = results
        new_obs, new_infos = self._observe_new(latest, later)
        observations.update(new_obs)
        infos.update(new_infos)
        for agent in later:
            rewards[agent], terminations[agent], truncations[agent] = 0.0, False, False

    def close(self) -> None:
        self.kernel.close()

    # -- the latest read, for tools and tests ----------------------------------------------
    @property
    def step_state(self) -> StepState:
        """The latest read of the simulation: what the agents' current observations were built from."""
        if self._latest is None:
            raise RuntimeError("no simulation state before reset(); call reset() first")
        return self._latest

    def neighbourhood(self, agents: Sequence[str]) -> Neighbourhood | None:
        """The neighbourhood of these agents (vehicle ids) at the latest read; None for no agents."""
        now = self.step_state
        return self.observer.neighbourhood(now, now.rows_of(agents))

    # -- internals --------------------------------------------------------------------------
    def _advance(self, n_steps: int) -> tuple[list[str], list[Collision]]:
        """Step SUMO; register departures, arrivals and collisions; return the new agents and the
        collisions of these steps."""
        if self.settings.av_penetration is None:
            events = self.kernel.advance(n_steps)
        else:
            assert self.episode_seed is not None
            events = self.kernel.advance(
                n_steps, on_departure=partial(self.roster.draw, self.kernel, self.episode_seed)
            )
        newcomers = self.traffic.record(events, self.kernel, self.roster.pending)
        if newcomers and self.settings.av_control == "learner":
            self.kernel.take_control(newcomers)
        self._collisions.extend(events.collisions)
        return newcomers, events.collisions

    def _advance_until_agents(self) -> tuple[list[str], StepState | None]:
        """Step on while no AV is in the network but some are still to come. Returns the AVs that
        came (and still drive) and the latest read (None if no step was due)."""
        newcomers: list[str] = []
        latest = None
        # av_penetration: AVs may come with any insertion, and an episode always runs to its horizon
        # (AVs or not), so that the traffic of every share is measured over the same time.
        drawing = self.settings.av_penetration is not None
        while not newcomers and (self.roster.pending or drawing) and self.kernel.time < self.scenario.horizon - 1e-9:
            newcomers, collisions = self._advance(self.settings.steps_per_decision)
            latest = self._read()
            if collisions:
                self.kernel.remove(sorted({v for c in collisions for v in c[:2]}))
        newcomers = [a for a in newcomers if self.traffic.outcome[self.traffic.slot_of[a]] == "driving"]
        return newcomers, latest

    def _read(self) -> StepState:
        """Read every vehicle, derive the traffic view, and count this step's junction statistics and
        deadlocks."""
        state = self.kernel.read()
        signals = self._signals.read(self.kernel.signal_states(), state.time) if self.network.signal_ids else None
        view = self.traffic.view(state, signals)
        self.junctions.count(state, view)
        return StepState(state, view, state.rows)

    def _observe_new(self, now: StepState, newcomers: list[str]) -> tuple[Observations, Infos]:
        """First observations of AVs that just entered (they become the agents), with empty features."""
        obs_rows = now.rows_of(newcomers)
        near = self.observer.neighbourhood(now, obs_rows)
        obs_now = self.observer.observe(now, obs_rows, near)
        group_info = interaction_groups(newcomers, near, self.settings.neighbour_radius)
        observations, infos = {}, {}
        zero = np.zeros(len(FEATURES))
        for i, agent in enumerate(newcomers):
            observations[agent] = obs_now[i]
            self._last_obs[agent] = obs_now[i]
            infos[agent] = {**self._info(agent, zero, zero), **group_info[agent]}
        self.agents = list(newcomers)
        return observations, infos

    def _actuate(self, now: StepState, live: list[str], action: np.ndarray) -> None:
        """Send the live agents' actions to their vehicles, as read at `now`."""
        rows = now.rows
        if len(rows) < len(live) or not all(a in rows for a in live):  # rare: an agent left with no step
            present = [i for i, a in enumerate(live) if a in rows]
            live, action = [live[i] for i in present], action[present]
        r = np.fromiter(map(rows.__getitem__, live), dtype=np.int64, count=len(live))
        state, view = now.vehicles, now.view
        acceleration, target_lane = commands(
            action,
            r,
            state.speed,
            view.speed_limit,
            state.lane_index,
            view.lane_mask,
            view.in_junction,
            self.observer.accel_max,
            self.observer.decel,
            float(self.settings.decision_interval),
        )
        if self.settings.shield.enabled:
            self.shield.hold(acceleration, live, r, state, view, self.observer.decel, self.observer.accel_max)
            self.kernel.set_speed_modes(self.shield.speed_mode_changes(live))
        self.kernel.apply(live, acceleration, target_lane, self.settings.decision_interval)

    def _finish_episode(self) -> None:
        self.traffic.finish_episode(self.possible_agents, self.kernel.time)
        self.agents = []
        self._done = True


def _additional_args(files: list[Path]) -> list[str]:
    """SUMO's -a for the scenario's additional files (timed programs for hand-switched lights)."""
    return ["--additional-files", ",".join(str(f) for f in files)] if files else []
