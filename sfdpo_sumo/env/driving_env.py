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

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from sfdpo_sumo.env.actions import commands, shield
from sfdpo_sumo.env.features import PROGRESS_SCALE, driving_features, priority_conflict_severity, terminal_features
from sfdpo_sumo.env.junction_statistics import count_junctions
from sfdpo_sumo.env.neighbourhood import Neighbourhood, neighbourhood
from sfdpo_sumo.env.observations import build_observations, observation_size
from sfdpo_sumo.env.signals import MovementSignals
from sfdpo_sumo.env.traffic import Traffic, TrafficView
from sfdpo_sumo.metrics.episode import episode_metrics
from sfdpo_sumo.scenario import FEATURES, Scenario, Settings, load_scenario
from sfdpo_sumo.sim.deadlock import DeadlockDetector
from sfdpo_sumo.sim.kernel import (
    AV_LANE_CHANGE_MODE,
    AV_SPEED_MODE,
    IGNORE_FOES_INSIDE_BIT,
    OUTPUT_KINDS,
    RED_LIGHT_BIT,
    SAFE_SPEED_BIT,
    STANDING_SPEED,
    STRATEGIC_LANE_CHANGE_BIT,
    YELLOW,
    Collision,
    SumoKernel,
    VehicleState,
)

GOAL = FEATURES.index("goal")
PROGRESS = FEATURES.index("progress")
SAFETY = FEATURES.index("safety")
ENDED = ("arrived", "collision")  # outcomes that terminate an agent; "timeout" truncates it

Observations = dict[str, np.ndarray]
Infos = dict[str, dict]


@dataclass
class StepState:
    """One read of the simulation: every vehicle's state, what the traffic bookkeeping derives from
    it, and each vehicle's row in both. The next step's actions apply to these vehicles."""

    vehicles: VehicleState
    view: TrafficView
    rows: dict[str, int]  # vehicle id -> row in vehicles and view

    @property
    def time(self) -> float:
        return self.vehicles.time

    def rows_of(self, vehicle_ids: Sequence[str]) -> np.ndarray:
        return np.array([self.rows[v] for v in vehicle_ids], dtype=np.int64)


class SumoDrivingEnv(ParallelEnv):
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
        # Where two paths meet in the junction, for the PETs (Settings.conflict_zones).
        self._zones = (
            (self.network.path_length, self.network.path_speed, self.network.zone_entry, self.network.zone_exit)
            if s.conflict_zones
            else None
        )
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
            av_lane_change_mode=AV_LANE_CHANGE_MODE
            | (STRATEGIC_LANE_CHANGE_BIT if s.safety_shield and s.shield_lane_choice else 0),
        )
        self.traffic = Traffic(self.network)
        self._signals = MovementSignals(self.network, self.scenario.signals.running)
        self.deadlocks = DeadlockDetector(len(self.network.junction_ids), s.deadlock_time, s.deadlock_radius)
        self._persona_weights = np.array([p.weights for p in self.scenario.personas])
        probabilities = np.array([p.probability for p in self.scenario.personas])
        self._persona_probabilities = probabilities / probabilities.sum()
        # Features of a step driven alone at the speed limit (SFDPO's ideal), without and with the goal
        # reached: the ideal trip reaches its goal whenever the real one does.
        free_progress = (
            max(self.network.edge_speed.values()) * s.decision_interval / PROGRESS_SCALE
            - s.time_cost * s.decision_interval
        )
        self._free_flow = np.zeros((2, len(FEATURES)))
        self._free_flow[:, PROGRESS] = free_progress
        self._free_flow[1, GOAL] = 1.0
        self.obs_size = observation_size(s.neighbours, len(FEATURES))
        self._observation_space = spaces.Box(-1.0, 1.0, (self.obs_size,), np.float32)
        self._action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self._next_seed = 0 if seed is None else int(seed)
        # With av_count: every AV that any episode can have, av_count of them, whichever depart. With
        # av_penetration the AVs are vehicles of the demand, which SUMO's flows draw while the
        # episode runs: the episode's AVs so far (reset empties it, each conversion adds one).
        self.possible_agents: list[str] = [] if s.av_penetration is not None else [f"av_{i}" for i in range(s.av_count)]
        # av_penetration: the routes (edges) whose vehicles may become AVs; None, any route.
        self._share_routes = (
            {self.scenario.routes[r] for r in s.av_routes} if s.av_penetration is not None and s.av_routes else None
        )
        # The episode's state, set anew by reset().
        self.episode_seed: int | None = None
        self.agents: list[str] = []
        self._done = True
        self._latest: StepState | None = None  # the latest read: the agents' observations came from it
        self._pending: set[str] = set()  # AVs scheduled that SUMO has not inserted yet
        self._agent_weights: dict[str, np.ndarray] = {}  # persona weights per AV
        self._time_limit: dict[str, float] = {}  # seconds each AV may spend in the network (its route's)
        self._agent_persona: dict[str, str] = {}
        self._last_obs: Observations = {}  # each agent's latest observation (repeated on its last step)
        self._collisions: list[Collision] = []
        self._tripinfo: dict[str, dict] | None = None
        n_junctions = len(self.network.junction_ids)
        self._junction_crossings = np.zeros(n_junctions, dtype=np.int64)
        self._junction_standing_s = np.zeros(n_junctions)  # vehicle-seconds standing near each junction
        self._junction_max_queue = np.zeros(n_junctions, dtype=np.int64)
        self._accel_max, self._decel = 0.0, 0.0  # the AV vType's, read from SUMO at reset

    # -- PettingZoo API ---------------------------------------------------------------------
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
        self._junction_crossings[:] = 0
        self._junction_standing_s[:] = 0.0
        self._junction_max_queue[:] = 0
        self._accel_max, self._decel = self.kernel.vtype_limits(self.settings.av_type)
        self.traffic.reset()
        self.deadlocks.reset(self.kernel.time)
        if self.settings.av_penetration is None:
            self._schedule_avs(np.random.default_rng(self.episode_seed))
        else:  # the AVs are drawn among the demand's vehicles as SUMO inserts them (_draw_av)
            self.possible_agents = []
            self._agent_weights, self._agent_persona, self._time_limit = {}, {}, {}
        self.agents = []
        self._collisions = []
        self._pending = set(self.possible_agents)
        self._last_obs = {}
        # per agent at its latest observation: the go-now PET the shield holds it for
        self._shield_go_pet: dict[str, float] = {}
        # per agent: the other agents it gives way to, and its go-now PET with each should it go too
        self._shield_start_pet: dict[str, dict[str, float]] = {}
        self.shield_interventions = 0  # decisions the safety shield changed in this episode
        self._shield_charge: dict[str, float] = {}  # shield_cost of the agents whose latest decision it changed
        self._shield_throttle: dict[str, float] = {}  # and the throttle it gave them instead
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
        action = self._action_array(actions, live)
        self._shield_charge, self._shield_throttle = {}, {}  # this decision's, set by _actuate
        if self.settings.av_control == "learner" and live:
            self._actuate(self.step_state, live, action)
        newcomers, collisions = self._advance(self.settings.steps_per_decision)
        now = self._read()
        self._latest = now
        acting = live + newcomers  # newcomers too: one inserted in the last step before the horizon ends
        horizon_reached = now.time >= self.scenario.horizon - 1e-9
        outcome = self._outcomes(acting, now.time, horizon_reached)
        continuing = [a for a in acting if a not in outcome]
        features, near = self._step_features(live, newcomers, continuing, outcome, now)
        obs_rows = now.rows_of(continuing)
        results = self._results(acting, continuing, outcome, features, self._observations(now, obs_rows, near))
        infos = results[-1]
        for agent, group in self._groups(continuing, near).items():
            infos[agent].update(group)
        self._remove_crashed_and_timed_out(collisions, outcome, now)
        self.agents = [] if horizon_reached else continuing
        if not self.agents:
            self._after_the_last_agent(horizon_reached, results)
        return results

    def _outcomes(self, agents: list[str], now: float, horizon_reached: bool) -> dict[str, str]:
        """The agents whose trip ended in this step: arrived, collision (recorded while advancing) or
        timeout (too long in the network, or the horizon), which is recorded here."""
        outcome: dict[str, str] = {}
        for agent in agents:
            slot = self.traffic.slot_of[agent]
            recorded = self.traffic.outcome[slot]
            if recorded in ENDED:
                outcome[agent] = recorded
            elif horizon_reached or now - self.traffic.depart[slot] >= self._time_limit[agent]:
                outcome[agent] = "timeout"
                self.traffic.finish(agent, "timeout", now)
        return outcome

    def _step_features(
        self, live: list[str], newcomers: list[str], continuing: list[str], outcome: dict[str, str], now: StepState
    ) -> tuple[dict[str, np.ndarray], Neighbourhood | None]:
        """Reward features of the agents that acted (newcomers have none yet), and the neighbourhood
        of those that go on. One neighbourhood for every agent still in the network: features and
        observations share it."""
        s = self.settings
        features = self._terminal_features(live + newcomers, outcome, now)
        driving = [a for a in live if a not in features and a in now.rows]
        union = driving + newcomers
        union_rows = now.rows_of(union)
        near_all = self._neighbourhood(now, union_rows)
        if driving:
            assert near_all is not None  # the union holds the driving agents
            near_driving = near_all if not newcomers else near_all.take(np.arange(len(driving)))
            features.update(self._driving_features(driving, union_rows[: len(driving)], now, near_driving))
        if s.time_cost:  # every second in the network costs, standing ones included
            for agent_features in features.values():
                agent_features[PROGRESS] -= s.time_cost * s.decision_interval
        if s.red_light_cost and now.view.ran_red.size:  # entering against red costs, shield or not
            for row in now.view.ran_red.tolist():
                agent = now.vehicles.ids[row]
                if agent in features:
                    features[agent][SAFETY] -= s.red_light_cost
        if s.shield_cost:  # the decision the shield changed costs its agent, crash or not
            for agent, charge in self._shield_charge.items():
                if agent in features:
                    features[agent][SAFETY] -= charge
        if s.timeout_penalty:
            for agent, result in outcome.items():
                if result == "timeout":
                    features.setdefault(agent, np.zeros(len(FEATURES)))[GOAL] = -s.timeout_penalty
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
            w = self._agent_weights[agent]
            rewards[agent] = float(w.dot(f))  # w @ f's value (the same dot), at half its call cost
            terminations[agent] = outcome.get(agent) in ENDED
            truncations[agent] = outcome.get(agent) == "timeout"
            info = {
                "features": dict(zip(FEATURES, f.tolist())),
                "feature_vector": f,
                "free_flow": self._free_flow[int(f[GOAL] > 0)],
                "weights": w,
                "persona": self._agent_persona[agent],
                "neighbours": [],
                "group": [agent],
            }
            if agent in outcome:
                info["outcome"] = outcome[agent]
            if agent in self._shield_throttle:  # the safety shield drove it with this throttle instead
                info["shield_throttle"] = self._shield_throttle[agent]
            infos[agent] = info
        return observations, rewards, terminations, truncations, infos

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
        return self._neighbourhood(now, now.rows_of(agents))

    # -- episode results --------------------------------------------------------------------
    def episode_metrics(self) -> dict[str, float]:
        self._require_episode("episode_metrics()")
        return episode_metrics(
            self.vehicle_records(),
            self.deadlocks.count,
            len(self._collisions_pairs()),
            self.kernel.time,
            self.shield_interventions,
        )

    def _require_episode(self, what: str) -> None:
        if self.episode_seed is None:
            raise RuntimeError(f"{what} before any episode: call reset() and step through an episode first")

    def vehicle_records(self) -> list[dict]:
        """One record per vehicle. After finish_outputs(), travel_time, time_loss, waiting_time,
        route_length and arrival are SUMO's tripinfo values (the same accounting)."""
        records = self.traffic.records(self.kernel.time)
        if self._tripinfo:
            for record in records:
                trip = self._tripinfo.get(record["vehicle_id"])
                if trip is not None:
                    record.update(
                        travel_time=trip["duration"],
                        time_loss=trip["timeLoss"],
                        waiting_time=trip["waitingTime"],
                        route_length=trip["routeLength"],
                    )
                    if record["outcome"] != "arrived" and not np.isnan(record["arrival"]):
                        record["arrival"] = record["depart"] + trip["duration"]  # removal or episode end
                    distance = record["distance"]
                    record["mean_speed"] = distance / trip["duration"] if trip["duration"] > 0 else 0.0
        return records

    def junction_records(self) -> list[dict]:
        """Per junction of this episode: throughput, mean delay standing near it, longest queue, deadlocks."""
        self._require_episode("junction_records()")
        hours = max(self.kernel.time, 1e-9) / 3600.0
        deadlocks = np.bincount([e.junction for e in self.deadlocks.events], minlength=len(self.network.junction_ids))
        return [
            {
                "junction": junction_id,
                "signalised": any(m.signal >= 0 for m in self.network.movements if m.junction == j),
                "crossings": int(self._junction_crossings[j]),
                "throughput_veh_h": self._junction_crossings[j] / hours,
                "mean_delay_s": self._junction_standing_s[j] / max(self._junction_crossings[j], 1),
                "max_queue": int(self._junction_max_queue[j]),
                "deadlocks": int(deadlocks[j]),
            }
            for j, junction_id in enumerate(self.network.junction_ids)
        ]

    def finish_outputs(self) -> dict[str, Path]:
        """Close SUMO so that this episode's output files are complete (the next reset starts it
        again), and read tripinfo, if written, for the vehicle records. Returns the episode's files."""
        from sfdpo_sumo.metrics.sumo_outputs import read_tripinfo

        self._require_episode("finish_outputs()")
        files = self.kernel.output_files(f"seed{self.episode_seed}")
        self.kernel.close()
        if "tripinfo" in files:
            self._tripinfo = read_tripinfo(files["tripinfo"])
        return files

    def vehicle_movements(self) -> dict[str, list[int]]:
        """Each vehicle of this episode: its movements (indices into network.movements) along its route."""
        plans, plan = self.traffic.plans, self.traffic.plan
        return {
            vehicle_id: plans.movement[plan[slot], : plans.n_crossings[plan[slot]]].tolist()
            for vehicle_id, slot in self.traffic.slot_of.items()
        }

    def _collisions_pairs(self) -> set[frozenset]:
        return {frozenset(c[:2]) for c in self._collisions}

    # -- internals --------------------------------------------------------------------------
    def _schedule_avs(self, rng: np.random.Generator) -> None:
        s = self.settings
        departs = np.sort(rng.uniform(*s.av_depart_window, size=s.av_count))
        routes = self.scenario.av_routes
        route_choice = rng.integers(len(routes), size=s.av_count)
        personas = rng.choice(len(self.scenario.personas), size=s.av_count, p=self._persona_probabilities)
        self._agent_weights = {}
        self._agent_persona = {}
        self._time_limit = {a: self.scenario.time_limits[routes[r]] for a, r in zip(self.possible_agents, route_choice)}
        for i, agent in enumerate(self.possible_agents):
            self.kernel.add_vehicle(agent, routes[route_choice[i]], s.av_type, float(departs[i]))
            self._agent_weights[agent] = self._persona_weights[personas[i]]
            self._agent_persona[agent] = self.scenario.personas[personas[i]].name

    def _draw_av(self, vehicle_id: str, time: float) -> None:
        """av_penetration: a vehicle of the demand that SUMO has just inserted within av_depart_window
        becomes an AV with probability av_penetration (AV vType, persona, its route's time limit;
        registered and handed to the learner with the step's other newcomers, as av_count's AVs are).
        The draw is the vehicle's own, from the episode's seed and its id: the same vehicles are AVs
        on the same seed whichever policy drives and whatever else departs."""
        s = self.settings
        low, high = s.av_depart_window
        assert s.av_penetration is not None and self.episode_seed is not None
        if not low <= time <= high:
            return
        rng = vehicle_rng(self.episode_seed, vehicle_id)
        if rng.random() >= s.av_penetration:
            return
        route = self.kernel.route_of(vehicle_id)
        if self._share_routes is not None and route not in self._share_routes:
            return
        self.kernel.become_av(vehicle_id, s.av_type)
        persona = int(rng.choice(len(self.scenario.personas), p=self._persona_probabilities))
        self._agent_weights[vehicle_id] = self._persona_weights[persona]
        self._agent_persona[vehicle_id] = self.scenario.personas[persona].name
        self._time_limit[vehicle_id] = self.scenario.time_limit_of(route)
        self.possible_agents.append(vehicle_id)
        self._pending.add(vehicle_id)

    def _advance(self, n_steps: int) -> tuple[list[str], list[Collision]]:
        """Step SUMO; register departures, arrivals and collisions; return the new agents and the
        collisions of these steps."""
        if self.settings.av_penetration is None:
            events = self.kernel.advance(n_steps)
        else:
            events = self.kernel.advance(n_steps, on_departure=self._draw_av)
        newcomers = []
        for vehicle_id, time in events.departed.items():
            is_av = vehicle_id in self._pending
            self.traffic.register(
                vehicle_id, self.kernel.route_of(vehicle_id), self.kernel.type_of(vehicle_id), is_av, time
            )
            if is_av:
                self._pending.discard(vehicle_id)
                newcomers.append(vehicle_id)
        if newcomers and self.settings.av_control == "learner":
            self.kernel.take_control(newcomers)
        for vehicle_id, time in events.arrived.items():
            if vehicle_id in self.traffic.slot_of:
                self.traffic.finish(vehicle_id, "arrived", time)
        for collider, victim, _, time in events.collisions:
            for vehicle_id in (collider, victim):
                if vehicle_id in self.traffic.slot_of:
                    self.traffic.finish(vehicle_id, "collision", time)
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
        while not newcomers and (self._pending or drawing) and self.kernel.time < self.scenario.horizon - 1e-9:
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
        standing_for = view.standing_for  # a wait at red is not counted (env/traffic.py)
        # Per junction: vehicles that crossed it, and the queue standing within deadlock_radius of it
        # (junction_records), and the vehicles stuck there (the deadlock detector's), in one pass.
        stuck = count_junctions(
            view.next_junction,
            view.dist_to_entry,
            view.in_junction,
            state.speed,
            standing_for,
            view.crossed_junctions,
            STANDING_SPEED,
            float(self.deadlocks.standing_time),
            float(self.deadlocks.radius),  # the settings' deadlock_radius: the queues' too
            float(self.settings.decision_interval),
            self._junction_crossings,
            self._junction_standing_s,
            self._junction_max_queue,
        )
        self.deadlocks.update(
            state.time,
            state.ids,
            view.next_junction,
            view.dist_to_entry,
            view.in_junction,
            standing_for,
            view.crossed_junctions,
            stuck_per_junction=stuck,
        )
        return StepState(state, view, state.rows)

    def _observe_new(self, now: StepState, newcomers: list[str]) -> tuple[Observations, Infos]:
        """First observations of AVs that just entered (they become the agents), with empty features."""
        obs_rows = now.rows_of(newcomers)
        near = self._neighbourhood(now, obs_rows)
        obs_now = self._observations(now, obs_rows, near)
        group_info = self._groups(newcomers, near)
        observations, infos = {}, {}
        zero = np.zeros(len(FEATURES))
        for i, agent in enumerate(newcomers):
            observations[agent] = obs_now[i]
            self._last_obs[agent] = obs_now[i]
            infos[agent] = {
                "features": dict(zip(FEATURES, zero.tolist())),
                "feature_vector": zero,
                "free_flow": zero,
                "weights": self._agent_weights[agent],
                "persona": self._agent_persona[agent],
                **group_info[agent],
            }
        self.agents = list(newcomers)
        return observations, infos

    def _action_array(self, actions: dict[str, np.ndarray], live: list[str]) -> np.ndarray:
        """Actions of the live agents as one array; an agent without an action keeps a zero action."""
        zero = (0.0, 0.0)
        try:
            action = np.array([actions.get(agent, zero) for agent in live], dtype=np.float64).reshape(len(live), 2)
        except (ValueError, TypeError):
            bad = next(a for a in live if np.asarray(actions.get(a, zero)).size != 2)
            raise ValueError(
                f"action for {bad} must have 2 entries (acceleration, lane intent), "
                f"got {np.asarray(actions[bad]).shape}"
            ) from None
        if not all(map(math.isfinite, action.ravel().tolist())):  # no numpy reduction: cheaper after a SUMO step
            bad = live[int(np.flatnonzero(~np.isfinite(action).all(axis=1))[0])]
            raise ValueError(
                f"action for {bad} is not finite ({action[live.index(bad)].tolist()}); the policy produced NaN or inf"
            )
        return action  # clipped to the action space by env.actions.commands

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
            self._accel_max,
            self._decel,
            float(self.settings.decision_interval),
        )
        if self.settings.safety_shield:
            go_pet = np.array([self._shield_go_pet.get(a, np.inf) for a in live])
            # A red or amber light holds an AV that can still stop before it, as a gap too tight does.
            go_pet[(view.signal_state[r] >= YELLOW) & ~view.in_junction[r]] = -np.inf
            # To the line: inside the junction, braking for one vehicle left AVs standing in the
            # paths of others (gridlock, experiments/README.md).
            room = np.where(view.in_junction[r], np.inf, view.dist_to_entry[r])
            held = partial(
                shield,
                rows=r,
                speed=state.speed,
                room=room,
                min_pet=float(self.settings.shield_pet),
                decel=self._decel,
                dt=float(self.settings.decision_interval),
                margin=float(self.settings.shield_stop_margin),
            )
            if self.settings.shield_coordination:
                # Two AVs held at their lines for each other's traffic were released in the same
                # decision and met: each had taken the other, standing, for a car creeping at 1 m/s.
                # So an AV also gives way to each AV with the right of way whose own decision,
                # shielded, is to speed up, as to one setting off now at full acceleration.
                first = acceleration.copy()
                held(first, yield_go_pet=go_pet)
                going = {a for a, accel in zip(live, first) if accel > 0.0}
                for i, agent in enumerate(live):
                    foes = self._shield_start_pet.get(agent, {})
                    go_pet[i] = min([go_pet[i], *(pet for foe, pet in foes.items() if foe in going)])
            requested = acceleration.copy()
            vetoed = held(acceleration, yield_go_pet=go_pet)
            self.shield_interventions += int(vetoed.sum())
            # What each veto costs its agent: the same for every one, or the share of the AV's whole
            # acceleration range it cut (a launch into the gap costs most, a nudge while waiting little).
            cut = (
                (requested - acceleration) / (self._accel_max + self._decel)
                if self.settings.shield_cost_scaled
                else 1.0
            )
            cost = self.settings.shield_cost * np.broadcast_to(cut, requested.shape)
            # A veto may leave the request as it was (an AV at the line already braking hard): only
            # the decisions it changed are charged and recorded.
            changed = np.flatnonzero(vetoed & (acceleration < requested))
            self._shield_charge = {live[i]: float(cost[i]) for i in changed}
            # The throttle (a[0]) the vetoed vehicles drove with instead of their own, for learners
            # that learn from what was done (PPOConfig.learn_shield_actions).
            executed = acceleration / np.where(acceleration >= 0.0, self._accel_max, self._decel)
            self._shield_throttle = {live[i]: float(executed[i]) for i in changed}
        self.kernel.apply(live, acceleration, target_lane, self.settings.decision_interval)

    def _neighbourhood(self, now: StepState, rows: np.ndarray) -> Neighbourhood | None:
        if len(rows) == 0:
            return None
        s = self.settings
        return neighbourhood(
            now.vehicles,
            now.view,
            rows,
            s.neighbours,
            s.observation_radius,
            self.network.conflicts,
            self.network.must_yield,
            self._accel_max,
            self._zones,
            self._decel,
        )

    def _observations(self, now: StepState, rows: np.ndarray, near: Neighbourhood | None) -> np.ndarray:
        s = self.settings
        if len(rows) == 0:
            return np.zeros((0, self.obs_size), np.float32)
        assert near is not None  # a neighbourhood comes with every non-empty set of rows
        state, view = now.vehicles, now.view
        ids = [state.ids[i] for i in rows]
        weights = np.array([self._agent_weights[a] for a in ids]).reshape(len(rows), len(FEATURES))
        if s.safety_shield:
            held_for = np.minimum(near.yield_go_pet, near.inside_go_pet) if s.shield_inside_foes else near.yield_go_pet
            self._shield_go_pet.update(zip(ids, held_for.tolist()))
            if s.shield_coordination:
                for i, agent in enumerate(ids):
                    finite = np.flatnonzero(np.isfinite(near.agent_yield_start_pet[i]))
                    self._shield_start_pet[agent] = {ids[k]: float(near.agent_yield_start_pet[i, k]) for k in finite}
        traffic = self.traffic
        return build_observations(
            state,
            view,
            rows,
            near,
            weights,
            self.network.max_lanes,
            s.observation_radius,
            1.0,
            # Time in the network as a fraction of the AV's own limit (its route's, Scenario.time_limits).
            np.array([self._time_limit[a] for a in ids]),
            traffic.depart,
            traffic.plan,
            traffic.plans.length,
            self._decel,
            s.gap_encoding,
        )

    def _terminal_features(self, agents: list[str], outcome: dict[str, str], now: StepState) -> dict[str, np.ndarray]:
        """Features of agents whose trip ended in this step by arrival or collision."""
        traffic, view, rows = self.traffic, now.view, now.rows
        ended = [a for a in agents if outcome.get(a) in ENDED]
        if not ended:
            return {}
        progress = []
        for agent in ended:
            slot = traffic.slot_of[agent]
            if agent in rows:
                progress.append(view.progress[rows[agent]])
            elif outcome[agent] == "arrived":  # it drove the rest of its route
                length = traffic.plans.length[traffic.plan[slot]]
                progress.append(max(length - np.nan_to_num(traffic.memory.route_pos[slot]), 0.0))
            else:  # crashed on insertion and already removed
                progress.append(0.0)
        arrived = np.array([outcome[a] == "arrived" for a in ended])
        return dict(
            zip(ended, terminal_features(np.array(progress), arrived, ~arrived, self.settings.collision_penalty))
        )

    def _driving_features(
        self, agents: list[str], r: np.ndarray, now: StepState, near: Neighbourhood
    ) -> dict[str, np.ndarray]:
        state, view = now.vehicles, now.view
        s = self.settings
        b = driving_features(
            r,
            view.progress,
            state.accel,
            view.previous_accel,
            state.speed,
            self._decel,
            near,
            s.ttc_threshold,
            s.decision_interval,
        )
        if s.conflict_cost:
            speed = state.speed[r]
            committed = view.in_junction[r] | (view.dist_to_entry[r] < speed * speed / (2.0 * self._decel))
            b[:, SAFETY] -= (
                s.conflict_cost * s.decision_interval * priority_conflict_severity(near.yield_pet, committed)
            )
        return dict(zip(agents, b))

    def _groups(self, agents: list[str], near: Neighbourhood | None) -> dict:
        """Neighbours (other agents within neighbour_radius) and interaction groups (those, plus agents
        whose paths conflict at the same next junction), per agent, including itself in its group."""
        if not agents or near is None:
            return {}
        close = (near.agent_distance <= self.settings.neighbour_radius).tolist()
        conflicting = near.agent_conflict.tolist()
        # Plain lists: with a handful of agents, Python beats numpy's per-call cost here.
        groups = {}
        for i, agent in enumerate(agents):
            near_i, conflict_i = close[i], conflicting[i]
            groups[agent] = {
                "neighbours": [other for j, other in enumerate(agents) if near_i[j] and j != i],
                "group": [other for j, other in enumerate(agents) if near_i[j] or conflict_i[j] or j == i],
            }
        return groups

    def _finish_episode(self) -> None:
        now = self.kernel.time
        for agent in self.possible_agents:
            if agent in self.traffic.slot_of:
                self.traffic.finish(agent, "timeout", now)
        for vehicle_id in self.traffic.ids:  # HVs still on their way when the episode ends
            self.traffic.finish(vehicle_id, "unfinished", now)
        self.agents = []
        self._done = True


def av_speed_mode(settings: Settings) -> int:
    """The AVs' SUMO speedMode: physical bounds only, and with the safety shield SUMO's braking for
    red lights, its safe speed behind the leader (unless shield_safe_speed is off), and with
    shield_inside_foes its care for vehicles already in the junction."""
    mode = AV_SPEED_MODE
    if settings.safety_shield:
        mode |= RED_LIGHT_BIT
        if settings.shield_safe_speed:
            mode |= SAFE_SPEED_BIT
        if settings.shield_inside_foes:
            mode &= ~IGNORE_FOES_INSIDE_BIT
    return mode


def vehicle_rng(seed: int, vehicle_id: str) -> np.random.Generator:
    """A generator of this vehicle's own in the episode of `seed` (stable across runs and machines,
    unlike Python's hash of a string)."""
    digest = int.from_bytes(hashlib.blake2b(vehicle_id.encode(), digest_size=8).digest(), "little")
    return np.random.default_rng([seed, digest])


def _additional_args(files: list[Path]) -> list[str]:
    """SUMO's -a for the scenario's additional files (timed programs for hand-switched lights)."""
    return ["--additional-files", ",".join(str(f) for f in files)] if files else []
