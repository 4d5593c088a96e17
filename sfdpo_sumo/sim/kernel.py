"""The kernel: owns one SUMO simulation (start, reload, stepping, bulk reads, AV actuation).

Nothing else in the package talks to SUMO. Per decision the environment calls `advance` (n SUMO
steps, collecting departures, arrivals and collisions at every step so none is missed) and then
`read` once: a single `getAllSubscriptionResults` call that returns every vehicle's state, turned
into numpy arrays in one pass.

libsumo runs one simulation per process: a second kernel that starts while another holds it is
refused (UserError). With the TraCI backend each kernel opens its own labelled connection to its
own SUMO process, so several run side by side.
"""

from __future__ import annotations

import itertools
import os
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from operator import itemgetter
from pathlib import Path
from typing import Any

import numpy as np

from sfdpo_sumo.errors import ScenarioError, UserError, one_line
from sfdpo_sumo.sim.backend import load_backend, sumo_binary
from sfdpo_sumo.sim.sumo_codes import AV_LANE_CHANGE_MODE, AV_SPEED_MODE

OUTPUT_KINDS = ("tripinfo", "ssm", "fcd", "statistic")  # the files an output_dir gets, besides collisions
Collision = tuple[str, str, str, float]  # (collider, victim, SUMO's collision type, time)

# The kernel whose simulation libsumo runs in this process now, if any (libsumo has one per process).
_libsumo_holder: weakref.ref[SumoKernel] | None = None
_traci_labels = itertools.count()


@dataclass
class StepEvents:
    """What happened during `advance`: every SUMO step's departures, arrivals and collisions."""

    departed: dict[str, float] = field(default_factory=dict)  # id -> departure time
    arrived: dict[str, float] = field(default_factory=dict)  # id -> arrival time
    # SUMO reports a pair at every step it overlaps
    collisions: list[Collision] = field(default_factory=list)


@dataclass
class VehicleState:
    """Every vehicle in the network at one instant, as parallel numpy arrays."""

    time: float
    ids: list[str]
    x: np.ndarray
    y: np.ndarray
    speed: np.ndarray
    accel: np.ndarray
    angle: np.ndarray  # degrees, SUMO convention: 0 = north, clockwise
    lane_index: np.ndarray
    lane_pos: np.ndarray
    odometer: np.ndarray  # distance driven since departure (m)
    waiting_time: np.ndarray  # accumulated time standing (s)
    time_loss: np.ndarray  # SUMO's time loss (s)
    road: list[str]  # edge id, or ":<junction>_..." on a junction's internal lane
    # SUMO's own leader of each AV along its route, across junctions and edges (HVs: none): its row
    # in these arrays (-1: none within the leader range) and the bumper-to-bumper gap to it (m).
    leader: np.ndarray
    leader_gap: np.ndarray
    rows: dict[str, int]  # each vehicle id's row in these arrays

    def __len__(self) -> int:
        return len(self.ids)


class SumoKernel:
    """One SUMO simulation. libsumo by default (in-process; one per process), TraCI for sumo-gui or
    for several simulations in one process (a labelled connection each)."""

    def __init__(
        self,
        net_file: Path,
        route_files: Sequence[Path],
        step_length: float,
        backend: str = "libsumo",
        gui: bool = False,
        output_dir: str | Path | None = None,
        collision_dir: str | Path | None = None,
        extra_args: Sequence[str] = (),
        signal_ids: Sequence[str] = (),
        ssm_ttc: float = 3.0,
        leader_range: float = 100.0,
        av_speed_mode: int = AV_SPEED_MODE,
        av_lane_change_mode: int = AV_LANE_CHANGE_MODE,
        output_kinds: Sequence[str] = OUTPUT_KINDS,
    ) -> None:
        self.net_file = Path(net_file)
        self.route_files = [Path(p) for p in route_files]
        self.step_length = float(step_length)
        self.backend_name = backend
        self.gui = gui
        self.output_dir = Path(output_dir) if output_dir else None
        # SUMO's collision output alone (cheap, unlike fcd) may go elsewhere; an output_dir gets it too.
        self.collision_dir = Path(collision_dir) if collision_dir else self.output_dir
        unknown = set(output_kinds) - set(OUTPUT_KINDS)
        assert not unknown, f"no SUMO output of kind {unknown}; OUTPUT_KINDS has {OUTPUT_KINDS}"
        self.output_kinds = tuple(kind for kind in OUTPUT_KINDS if kind in output_kinds)  # those an output_dir gets
        self.ssm_ttc = ssm_ttc
        self.av_speed_mode = av_speed_mode
        self.av_lane_change_mode = av_lane_change_mode
        self._prefix = f"pid{os.getpid()}_"
        self.extra_args = list(extra_args)
        self._backend = load_backend(backend)  # the module: start, constants, exceptions
        # What commands go to: libsumo itself, or this kernel's own TraCI connection once started.
        self._sumo: Any = self._backend
        self._label = f"sfdpo-{os.getpid()}-{next(_traci_labels)}" if backend == "traci" else None
        c = self._backend.constants
        # Order matters: `read` unpacks in this order.
        self._variables = (
            c.VAR_POSITION,
            c.VAR_SPEED,
            c.VAR_ACCELERATION,
            c.VAR_ANGLE,
            c.VAR_LANE_INDEX,
            c.VAR_LANEPOSITION,
            c.VAR_DISTANCE,
            c.VAR_ACCUMULATED_WAITING_TIME,
            c.VAR_TIMELOSS,
            c.VAR_ROAD_ID,
        )
        # AVs also subscribe to their leader (SUMO follows the route through the junction, which a
        # search among the K nearest in the same lane cannot: leaders crowded out of the K nearest or
        # just across the junction were invisible, and AVs ran into them).
        self._av_variables = (*self._variables, c.VAR_LEADER)
        self._leader_parameters = {c.VAR_LEADER: float(leader_range)}
        self._min_gap: dict[str, float] = {}  # per AV: SUMO's leader gap is measured after it
        self.signal_ids = list(signal_ids)  # traffic lights whose states `signal_states` reads
        self._started = False
        self.time = 0.0

    @property
    def connection(self) -> Any:
        """The SUMO client commands go to (the libsumo module, or this kernel's TraCI connection)."""
        return self._sumo

    @property
    def subscribed_variables(self) -> tuple[int, ...]:
        """The variables every vehicle is subscribed to on departure, in `read`'s order."""
        return self._variables

    # -- life cycle -------------------------------------------------------------------------
    def _output_arguments(self, tag: str) -> list[str]:
        """SUMO's own measures for one episode, each in <output_dir>/<tag>.<kind>.xml: tripinfo (with
        vehicles still driving at the end), the SSM device on every vehicle (TTC, DRAC, PET conflicts),
        fcd trajectories (replayable in sumo-gui) and statistic output."""
        folder = self.output_dir
        assert folder is not None, "SUMO's outputs need an output_dir"
        folder.mkdir(parents=True, exist_ok=True)
        arguments = {
            "tripinfo": [
                "--tripinfo-output",
                str(folder / f"{tag}.tripinfo.xml"),
                "--tripinfo-output.write-unfinished",
                "true",
            ],
            "ssm": [
                "--device.ssm.probability",
                "1",
                "--device.ssm.measures",
                "TTC DRAC PET",
                "--device.ssm.thresholds",
                f"{self.ssm_ttc:g} 3.0 2.0",
                "--device.ssm.file",
                str(folder / f"{tag}.ssm.xml"),
            ],
            "fcd": ["--fcd-output", str(folder / f"{tag}.fcd.xml")],
            "statistic": ["--statistic-output", str(folder / f"{tag}.statistic.xml")],
        }
        return [argument for kind in self.output_kinds for argument in arguments[kind]]

    def output_files(self, tag: str) -> dict[str, Path]:
        """The episode's files by kind: output_kinds with an output_dir, and "collisions"."""
        files: dict[str, Path] = {}
        if self.output_dir is not None:
            files = {kind: self.output_dir / f"{self._prefix}{tag}.{kind}.xml" for kind in self.output_kinds}
        if self.collision_dir is not None:
            files["collisions"] = self.collision_dir / f"{self._prefix}{tag}.collisions.xml"
        return files

    def _arguments(self, seed: int, tag: str | None = None) -> list[str]:
        args = [
            "-n",
            str(self.net_file),
            "-r",
            ",".join(str(p) for p in self.route_files),
            "--step-length",
            f"{self.step_length}",
            "--seed",
            str(int(seed)),
            # Crashes must be seen, not hidden: warn keeps both vehicles and reports the pair.
            "--collision.action",
            "warn",
            "--collision.check-junctions",
            "true",
            # Grid-locked vehicles must stay, or a deadlock is never observed.
            "--time-to-teleport",
            "-1",
            # Accumulated waiting time over the whole trip, as tripinfo's waitingTime counts it.
            "--waiting-time-memory",
            "100000",
            "--no-step-log",
            "true",
            "--no-warnings",
            "true",
            "--duration-log.disable",
            "true",
        ]
        if self.collision_dir is not None and tag is not None:
            # Several processes may share an output folder: SUMO prepends a per-process prefix to
            # every output file name (output_files() knows it).
            self.collision_dir.mkdir(parents=True, exist_ok=True)
            args += [
                "--output-prefix",
                self._prefix,
                "--collision-output",
                str(self.collision_dir / f"{tag}.collisions.xml"),
            ]
            if self.output_dir is not None:
                args += self._output_arguments(tag)
        return args + self.extra_args

    def reset(self, seed: int, tag: str | None = None) -> None:
        """Start SUMO, or reload it in place (cheaper than close + start), with a new seed; with an
        output_dir or collision_dir, SUMO's output files of this episode are named after `tag`. SUMO
        writes them out completely only when it is closed or reloaded."""
        args = self._arguments(seed, tag)
        self._drop_subscriptions()
        try:
            if not self._started:
                self._start([sumo_binary("sumo-gui" if self.gui else "sumo"), *args])
            else:
                self._sumo.load(args)
        except UserError:
            raise
        except self._backend.TraCIException as error:  # libsumo reports bad input files this way
            self._started = False
            raise ScenarioError(f"SUMO cannot load the scenario: {one_line(error)}") from None
        except Exception as error:  # traci raises FatalTraCIError and others
            self._started = False
            raise ScenarioError(f"SUMO cannot load the scenario: {one_line(error)}") from None
        self.time = float(self._sumo.simulation.getTime())

    def _start(self, command: list[str]) -> None:
        global _libsumo_holder
        if self._label is not None:
            self._backend.start(command, label=self._label)
            self._sumo = self._backend.getConnection(self._label)
        else:
            holder = _libsumo_holder() if _libsumo_holder is not None else None
            if holder is not None and holder is not self and holder._started:
                raise UserError(
                    "libsumo runs one simulation per process and another env in this process holds it: "
                    "close() that env first, or make this one with backend='traci' (a SUMO process of its own, slower)"
                )
            self._sumo.start(command)
            _libsumo_holder = weakref.ref(self)
        self._started = True

    def _drop_subscriptions(self) -> None:
        """libsumo keeps subscriptions across load/close; stale ones would fail the next step."""
        self._min_gap.clear()
        if self._started:
            for vehicle_id in list(self._sumo.vehicle.getAllSubscriptionResults()):
                try:
                    self._sumo.vehicle.unsubscribe(vehicle_id)
                except self._backend.TraCIException:
                    pass  # TraCI's results are those of the last step: a vehicle removed since is gone

    def close(self) -> None:
        if self._started:
            if self._label is None:  # a TraCI server's subscriptions end with its connection
                self._drop_subscriptions()
            self._min_gap.clear()
            try:
                self._sumo.close()
            finally:
                self._started = False
                self._sumo = self._backend

    # -- demand -----------------------------------------------------------------------------
    def add_vehicle(self, vehicle_id: str, route_id: str, type_id: str, depart: float) -> None:
        try:
            self._sumo.vehicle.add(
                vehicle_id,
                route_id,
                typeID=type_id,
                depart=f"{depart:.2f}",
                departLane="best",
                departSpeed="max",
            )
        except self._backend.TraCIException as error:
            raise ScenarioError(f"cannot add vehicle {vehicle_id} on route {route_id}: {one_line(error)}") from None

    def route_of(self, vehicle_id: str) -> tuple[str, ...]:
        return tuple(self._sumo.vehicle.getRoute(vehicle_id))

    def type_of(self, vehicle_id: str) -> str:
        return self._sumo.vehicle.getTypeID(vehicle_id)

    def vtype_limits(self, type_id: str) -> tuple[float, float]:
        """(max acceleration, comfortable deceleration) of a vType, in m/s^2."""
        return float(self._sumo.vehicletype.getAccel(type_id)), float(self._sumo.vehicletype.getDecel(type_id))

    def become_av(self, vehicle_id: str, type_id: str) -> None:
        """A vehicle of the demand (inserted with an HV's vType) takes the AV vType, and the AV
        type's speed factor: SUMO keeps the factor it drew for the HV's type otherwise."""
        vehicle = self._sumo.vehicle
        vehicle.setType(vehicle_id, type_id)
        vehicle.setSpeedFactor(vehicle_id, self._sumo.vehicletype.getSpeedFactor(type_id))

    # -- stepping and reading ---------------------------------------------------------------
    def advance(self, n_steps: int, on_departure: Callable[[str, float], None] | None = None) -> StepEvents:
        """Step SUMO n_steps times. on_departure(vehicle id, time) is called for each vehicle right
        after the step that inserted it, before the next one (av_penetration's draw)."""
        sumo = self._sumo
        events = StepEvents()
        subscribe, variables = sumo.vehicle.subscribe, self._variables
        simulation = sumo.simulation
        step, departed_ids, arrived_ids = sumo.simulationStep, simulation.getDepartedIDList, simulation.getArrivedIDList
        colliding = simulation.getCollidingVehiclesNumber
        # SUMO counts time in whole milliseconds, so the clock is kept here rather than asked for.
        start_ms = round(self.time * 1000.0)
        step_ms = round(self.step_length * 1000.0)
        for k in range(1, n_steps + 1):
            step()
            departed, arrived, collided = departed_ids(), arrived_ids(), colliding()
            if not (departed or arrived or collided):
                continue  # most steps: nothing to record, so no clock to compute
            now = (start_ms + k * step_ms) / 1000.0
            for vehicle_id in departed:
                subscribe(vehicle_id, variables)
                events.departed[vehicle_id] = now
                if on_departure is not None:
                    on_departure(vehicle_id, now)
            for vehicle_id in arrived:
                events.arrived[vehicle_id] = now
                self._min_gap.pop(vehicle_id, None)
            if collided:
                for c in simulation.getCollisions():
                    events.collisions.append((c.collider, c.victim, c.type, now))
        self.time = float(simulation.getTime())
        return events

    def read(self) -> VehicleState:
        """All subscribed vehicles' state in one call, converted in a single pass into one contiguous
        array per variable (the compiled per-step code then sees one memory layout, one signature)."""
        results = self._sumo.vehicle.getAllSubscriptionResults()
        ids = list(results)
        position, speed, accel, angle, lane, lane_pos, odo, wait, loss, road_var = self._variables
        values = results.values()
        table = np.array(
            [
                (*v[position], v[speed], v[accel], v[angle], v[lane], v[lane_pos], v[odo], v[wait], v[loss])
                for v in values
            ],
            dtype=np.float64,
        ).reshape(len(ids), 10)
        columns = np.ascontiguousarray(table.T)
        row_of = dict(zip(ids, range(len(ids))))
        # Built as lists and converted once: after a SUMO step each numpy call costs several times
        # its warm cost (env/junction_statistics.py), and np.full is two of them behind a Python frame.
        leader_rows, leader_gaps = [-1] * len(ids), [np.inf] * len(ids)
        if self._min_gap:
            leader_var = self._av_variables[-1]
            for vehicle_id, min_gap in self._min_gap.items():
                i = row_of.get(vehicle_id)
                if i is None:
                    continue
                found = results[vehicle_id].get(leader_var)
                if found and found[0] in row_of:  # ("", -1.0) when there is none within range
                    leader_rows[i] = row_of[found[0]]
                    leader_gaps[i] = found[1] + min_gap
        leader, leader_gap = np.array(leader_rows, np.int64), np.array(leader_gaps, np.float64)
        return VehicleState(
            time=self.time,
            ids=ids,
            x=columns[0],
            y=columns[1],
            speed=columns[2],
            accel=columns[3],
            angle=columns[4],
            lane_index=columns[5].astype(np.int64),
            lane_pos=columns[6],
            odometer=columns[7],
            waiting_time=columns[8],
            time_loss=columns[9],
            road=list(map(itemgetter(road_var), values)),
            leader=leader,
            leader_gap=leader_gap,
            rows=row_of,
        )

    def signal_states(self) -> list[tuple[str, int, float]]:
        """Each traffic light's state string (one char per link), its phase index in the running
        program and the time its phase ends (SUMO's next switch, s), three calls per light."""
        light = self._sumo.trafficlight
        return [
            (light.getRedYellowGreenState(tls_id), light.getPhase(tls_id), light.getNextSwitch(tls_id))
            for tls_id in self.signal_ids
        ]

    # -- actuation --------------------------------------------------------------------------
    def take_control(self, vehicle_ids: Sequence[str]) -> None:
        """Hand these vehicles to the learner: no right-of-way or safe-speed checks, no own lane changes."""
        vehicle, invalid = self._sumo.vehicle, self._backend.constants.INVALID_DOUBLE_VALUE
        for vehicle_id in vehicle_ids:
            vehicle.setSpeedMode(vehicle_id, self.av_speed_mode)
            vehicle.setLaneChangeMode(vehicle_id, self.av_lane_change_mode)
            vehicle.subscribe(vehicle_id, self._av_variables, invalid, invalid, self._leader_parameters)
            self._min_gap[vehicle_id] = vehicle.getMinGap(vehicle_id)

    def apply(
        self, vehicle_ids: Sequence[str], accelerations: np.ndarray, target_lanes: np.ndarray, duration: float
    ) -> None:
        """Hold each acceleration for `duration` s; change lane where target_lanes >= 0.

        SUMO has no bulk setter, so this is the one per-vehicle loop; it takes effect next step.
        """
        vehicle = self._sumo.vehicle
        for vehicle_id, acceleration, lane in zip(vehicle_ids, accelerations.tolist(), target_lanes.tolist()):
            vehicle.setAcceleration(vehicle_id, acceleration, duration)
            if lane >= 0:
                vehicle.changeLane(vehicle_id, lane, duration)

    def set_speed_modes(self, modes: dict[str, int]) -> None:
        """A new speedMode for each of these vehicles (the shield's changes; few per decision)."""
        for vehicle_id, mode in modes.items():
            self._sumo.vehicle.setSpeedMode(vehicle_id, mode)

    def remove(self, vehicle_ids: Sequence[str]) -> None:
        for vehicle_id in vehicle_ids:
            self._min_gap.pop(vehicle_id, None)
            try:
                # Unsubscribe first: libsumo otherwise still updates the removed vehicle's
                # subscription at the next step and fails with "Vehicle ... is not known".
                self._sumo.vehicle.unsubscribe(vehicle_id)
                self._sumo.vehicle.remove(vehicle_id)
            except self._backend.TraCIException:
                pass  # already gone (arrived in the same step)
