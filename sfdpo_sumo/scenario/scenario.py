"""A scenario: a SUMO network, its demand, and the settings of the driving task.

A scenario folder (`networks/<name>/`) holds one `.net.xml`, one or more `.rou.xml` (vTypes, routes,
HV flows) and an optional `scenario.toml` (simulation, AV and persona settings). Every setting has
a default, and `make_env(..., **options)` overrides any of them by name.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sfdpo_sumo.errors import ScenarioError, UserError
from sfdpo_sumo.feature_names import FEATURES
from sfdpo_sumo.retired import RETIRED_SETTINGS, without_retired
from sfdpo_sumo.scenario.network import RoadNetwork
from sfdpo_sumo.scenario.signals import SignalPlan, signal_plan

MAX_WEIGHT = 10.0  # persona weights live in [0, MAX_WEIGHT]; the observation scales them to [0, 1]

# The shipped scenarios: networks/ beside the package in a checkout; in an installed package (a
# wheel), the same folders as package data, sfdpo_sumo/scenarios/ (pyproject.toml maps them).
REPO_NETWORKS = Path(__file__).resolve().parents[2] / "networks"
PACKAGED_NETWORKS = Path(__file__).resolve().parents[1] / "scenarios"
NETWORKS_VARIABLE = "SFDPO_SUMO_NETWORKS"


@dataclass(frozen=True)
class Persona:
    name: str
    probability: float
    weights: tuple[float, ...]  # one per FEATURES entry


# For scenarios without a scenario.toml (and the crossing's own, which spells them out).
DEFAULT_PERSONAS = (
    Persona("cautious", 0.3, (0.8, 2.0, 8.0, 2.0, 1.5, 1.0)),
    Persona("normal", 0.5, (1.0, 1.0, 5.0, 2.0, 1.0, 1.0)),
    Persona("assertive", 0.2, (1.5, 0.5, 4.0, 2.0, 0.5, 0.5)),
)


# Settings every training run records in its config, whatever their value, so that a later change of
# the default cannot change what its checkpoints see; the value is the one runs had before the
# setting existed, which checkpoints without it are read with (train/trainer.py, train/checkpoint_policy.py).
PINNED_SETTINGS: dict[str, object] = {
    "safety_shield": False,
    "conflict_zones": False,
    "shield_inside_foes": False,
    "shield_coordination": False,
    "shield_lane_choice": False,
}


# Named sets of settings a training run starts from (`train --preset`; its --set options go on top).
# "shield": the safety shield (env/shield.py) as `make train`, the networks table and Table 1's shield
# rows train with it; "bare": the scenario's own settings, the learner alone.
SETTINGS_PRESETS: dict[str, dict[str, object]] = {
    "shield": {"safety_shield": True, "conflict_zones": True, "shield_inside_foes": True},
    "bare": {},
}


@dataclass
class Settings:
    """Task settings; the scenario.toml keys have the same names (sections are only for reading)."""

    step_length: float = 0.1  # s, SUMO step
    # 1 Hz decisions, as highway-env's default policy frequency: braking from 50 km/h spans ~3 of them.
    decision_interval: float = 1.0  # s between agent decisions
    # s of simulated time per episode. None (the default): until the last AV could have departed and
    # used its whole time limit, av_depart_window's end + the longest AV route's limit (rounded up).
    horizon: float | None = None
    av_count: int = 8  # AVs inserted per episode (not with av_penetration)
    # Share (0-1) of the demand's vehicles that are AVs, instead of av_count's added AVs: each vehicle
    # SUMO inserts within av_depart_window becomes an AV with this probability, drawn from the
    # episode's seed and its id (env/av_roster.py). None (the default): av_count AVs are added.
    av_penetration: float | None = None
    # s; av_count's AV departures are drawn uniformly in it; with av_penetration, the vehicles that
    # depart in it are the ones that may be AVs.
    av_depart_window: tuple[float, float] = (0.0, 40.0)
    av_type: str = "av"  # vType id of the AVs in the demand file
    av_routes: tuple[str, ...] = ()  # route ids AVs may take; empty: every route in the demand
    # s; an AV still driving after this times out. None (the default): each AV's own limit from its
    # route, time_limit_factor x the route's free-flow travel time (alone, at every speed limit) +
    # time_limit_margin (signals, giving way, queues). A fixed 90 s cut SUMO's own drivers on routes
    # of 1-2 km (SUMO's OSM-derived and real-world nets) at 25-62 % success (docs/networks.md).
    max_time_in_network: float | None = None
    time_limit_factor: float = 2.0
    time_limit_margin: float = 60.0  # s
    # s; a traffic light whose static programs hold a phase longer than this (SUMO's game networks:
    # 1,000-10,000 s, switched by a player) runs them as one timed program with phases this long at
    # most (sfdpo_sumo/scenario/signals.py). Real programs stay as they are.
    max_phase_duration: float = 90.0
    # Each second in the network costs this much of the progress feature (units of 100 m): standing
    # is no longer free. 0.139 would make progress the delay against free flow at 50 km/h. At 0,
    # trained AVs on the minor road froze 20-100 m before the line with gaps of 4-7 s open and timed
    # out; 0.05 cut the timeouts from 0.35 to 0.03 per episode (experiments/README.md).
    time_cost: float = 0.05
    # The safety feature on a crash (sfdpo_sumo/env/features.py). Above 2.5: SFDPO tells a crash's
    # row by safety <= -2.5 (sfdpo_sumo/algos/sfdpo.py).
    collision_penalty: float = 5.0
    # Taken from the safety feature each time an AV enters a junction against red (env/traffic.py
    # counts the runs). At most 1: SFDPO reads a safety feature at -2.5 or below as a crash.
    red_light_cost: float = 1.0
    # A safety shield between the policy and the vehicle (sfdpo_sumo/env/shield.py `shield`): an AV
    # that can still stop before the junction may not take a decision after which it could not,
    # while even full acceleration would meet a vehicle it must give way to less than `shield_pet` s
    # apart (the go-now PET of the observation); it brakes for the line instead. The learner keeps
    # every other choice: when to go through a gap, how fast, lanes, and all it does once committed.
    safety_shield: bool = False
    shield_pet: float = 1.0  # s
    # The shield also minds the vehicles already inside the junction, whoever has the right of way: it
    # holds an AV at the line for one that has entered (its go-now PET under `shield_pet`), and SUMO
    # keeps the AV from driving into one once both are inside (speedMode bit 5 off, sim/kernel.py), as
    # it does for its own drivers; vehicles still approaching stay the learner's. Most crashes left
    # with the shield were such vehicles: a left-turner waiting at its internal stop point, or one
    # that had not given way, struck by an AV counting on its priority (experiments/README.md).
    shield_inside_foes: bool = False
    # The shield reads the AVs' decisions together: an AV also gives way to every AV with the right of
    # way whose own (shielded) decision is to speed up, taken to set off now at full acceleration.
    # Without it, two AVs held at their lines were released in the same decision and met, each having
    # taken the other, standing, for a car creeping at 1 m/s (experiments/README.md). One round: an
    # AV held for one the second pass holds in turn stays held this decision (cautious, not optimal).
    shield_coordination: bool = False
    # With the shield (only), SUMO also moves an AV to a lane from which its route goes on, as it does
    # for its own drivers (strategic lane changes; the learner's own requests come first). Without it, AVs that
    # entered the corridor's middle edge in the lane of the other turn stood at its end (sim/kernel.py).
    shield_lane_choice: bool = True
    # Take the PETs of the observation (and the shield's) where two paths meet in the junction, their
    # conflict zone (scenario/network.py), at each path's own speed limit inside the junction, not
    # over the whole junction at the present speed: a vehicle past that zone, or waiting short of
    # it, is no longer seen as in the way, one standing in it is, for as long as it stands. Over the
    # whole junction (False, the default) every two vehicles inside it on foe paths look alike. Off
    # by default: trained with it, IPPO seed 0 did no better on the development seeds (96.2 % and
    # 0.14 collisions against 97.0 and 0.12; with the shield 97.1 and 0.09 against 97.5 and 0.07;
    # experiments/README.md).
    conflict_zones: bool = False
    neighbours: int = 6  # K nearest vehicles in the observation
    observation_radius: float = 60.0  # m, vehicles farther away are not observed
    neighbour_radius: float = 40.0  # m, CoPO's neighbourhood and SFDPO's interaction groups
    ttc_threshold: float = 3.0  # s, time-to-collision below this counts as unsafe
    deadlock_time: float = 10.0  # s standing before a standstill counts as a deadlock
    deadlock_radius: float = 30.0  # m before a junction's entry that counts as "near it"
    demand_scale: float = 1.0  # multiplies the HV flows (SUMO --scale)
    vehicles_per_hour: float = 1000.0  # HV demand when the scenario has no .rou.xml and it is generated
    demand_seed: int = 0  # seeds the routes of generated demand
    av_control: str = "learner"  # "learner": the actions drive the AVs; "sumo": SUMO's driver model does

    def validate(self) -> None:
        positive = (
            "step_length",
            "decision_interval",
            "horizon",
            "max_time_in_network",
            "observation_radius",
            "neighbour_radius",
            "ttc_threshold",
            "deadlock_time",
            "deadlock_radius",
            "max_phase_duration",
        )
        for name in positive:
            value = getattr(self, name)
            if value is None and name in ("horizon", "max_time_in_network"):
                continue  # from the routes, once they are known (Scenario.time_limits)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise UserError(f"option {name}={value!r} must be a positive number")
        if not isinstance(self.time_limit_factor, (int, float)) or not 1 <= self.time_limit_factor < math.inf:
            raise UserError(f"option time_limit_factor={self.time_limit_factor!r} must be a number >= 1")
        for name in (
            "demand_scale",
            "time_cost",
            "time_limit_margin",
            "shield_pet",
            "red_light_cost",
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise UserError(f"option {name}={value!r} must be a number >= 0")
        for name in (
            "safety_shield",
            "shield_inside_foes",
            "shield_coordination",
            "shield_lane_choice",
            "conflict_zones",
        ):
            if not isinstance(getattr(self, name), bool):
                raise UserError(f"option {name}={getattr(self, name)!r} must be true or false")
        if self.shield_inside_foes and not self.safety_shield:
            raise UserError("option shield_inside_foes=true is part of the safety shield; set safety_shield=true too")
        if self.red_light_cost > 1:
            raise UserError(f"option red_light_cost={self.red_light_cost!r} must be a number from 0 to 1")
        if self.shield_coordination and not self.safety_shield:
            raise UserError("option shield_coordination=true is part of the safety shield; set safety_shield=true too")
        if not isinstance(self.collision_penalty, (int, float)) or not self.collision_penalty > 2.5:
            raise UserError(
                f"option collision_penalty={self.collision_penalty!r} must be a number above 2.5 "
                "(SFDPO tells a crash by a safety feature of -2.5 or less)"
            )
        share = self.av_penetration
        if share is not None and (
            not isinstance(share, (int, float)) or isinstance(share, bool) or not 0 <= share <= 1
        ):
            raise UserError(f"option av_penetration={share!r} must be a number from 0 to 1")
        for name in ("av_count", "neighbours"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise UserError(f"option {name}={value!r} must be a whole number >= 1")
        ratio = self.decision_interval / self.step_length
        if abs(ratio - round(ratio)) > 1e-6:
            raise UserError(
                f"decision_interval={self.decision_interval} must be a multiple of step_length={self.step_length}"
            )
        low, high = self.av_depart_window
        if not 0 <= low <= high < (math.inf if self.horizon is None else self.horizon):
            raise UserError(f"av_depart_window={self.av_depart_window} must lie within [0, horizon={self.horizon})")
        if self.av_control not in ("learner", "sumo"):
            raise UserError(f"option av_control={self.av_control!r} must be 'learner' or 'sumo'")

    @property
    def steps_per_decision(self) -> int:
        return int(round(self.decision_interval / self.step_length))


@dataclass
class Scenario:
    name: str
    folder: Path
    net_file: Path
    route_files: list[Path]
    settings: Settings
    personas: tuple[Persona, ...]
    routes: dict[str, tuple[str, ...]]  # route id -> edges, from the demand files
    network: RoadNetwork = field(repr=False)
    # Route id -> s an AV on it may drive before it times out (settings.max_time_in_network where set).
    time_limits: dict[str, float] = field(default_factory=dict)
    signals: SignalPlan = field(default_factory=SignalPlan)
    # The scenario.toml names the network or demand ([files]) rather than the folder holding them.
    names_its_files: bool = False

    @property
    def additional_files(self) -> list[Path]:
        """Files SUMO loads after the network (-a): timed programs for hand-switched lights."""
        return [self.signals.additional_file] if self.signals.additional_file else []

    @property
    def av_routes(self) -> list[str]:
        return list(self.settings.av_routes) or sorted(self.routes)

    def time_limit_of(self, edges: tuple[str, ...]) -> float:
        """s an AV on these edges may drive before it times out: the limit of time_limits, also for a
        vehicle of the demand whose route has no id there (av_penetration turns those into AVs too)."""
        return route_time_limit(self.settings, self.network, edges, self.signals)

    @property
    def horizon(self) -> float:
        """The episode's length in s: settings.horizon, which load_scenario fills in where unset."""
        assert self.settings.horizon is not None, "load_scenario resolves the horizon"
        return self.settings.horizon


def scenario_roots() -> list[Path]:
    """Where a scenario given by name is looked for, first match wins (docs/networks.md):
    the folders in $SFDPO_SUMO_NETWORKS (separated by os.pathsep), ./networks in the working
    directory, then the shipped scenarios (the checkout's networks/, or the installed package's)."""
    import os

    roots = [Path(p) for p in os.environ.get(NETWORKS_VARIABLE, "").split(os.pathsep) if p]
    roots.append(Path.cwd() / "networks")
    roots.append(REPO_NETWORKS if REPO_NETWORKS.is_dir() else PACKAGED_NETWORKS)
    unique: list[Path] = []
    for root in roots:
        if root.is_dir() and root.resolve() not in unique:
            unique.append(root.resolve())
    return unique


def _is_scenario(folder: Path) -> bool:
    """A folder that holds a network, or whose scenario.toml names one ([files] network)."""
    if not folder.is_dir():
        return False
    if any(p.name.endswith((".net.xml", ".net.xml.gz")) for p in folder.iterdir()):
        return True
    try:
        return "network" in _read_toml(folder / "scenario.toml")
    except ScenarioError:
        return False  # unreadable: not found by name; loading the folder itself says why


MIX_SEPARATOR = "+"


def scenario_names(scenario: str) -> list[str]:
    """The scenarios a name stands for: "a+b+c" is a mix of three, anything else (a path, even one
    with a "+" in it) is one."""
    if MIX_SEPARATOR in scenario and not Path(scenario).exists():
        names = [name.strip() for name in scenario.split(MIX_SEPARATOR)]
        if not all(names):
            raise UserError(f"scenario mix {scenario!r} has an empty name; write it as name+name+...")
        return names
    return [scenario]


def find_scenario(name: str) -> Path | None:
    """The folder of the scenario called `name` in the first root that has one, or None."""
    if not name or Path(name).name != name:  # a name, not a path
        return None
    for root in scenario_roots():
        if _is_scenario(root / name):
            return (root / name).resolve()
    return None


def known_scenarios() -> list[str]:
    """Names of the scenario folders found in scenario_roots()."""
    return sorted({p.name for root in scenario_roots() for p in root.iterdir() if _is_scenario(p)})


def _resolve(name_or_path: str | Path) -> tuple[Path, Path | None, list[Path] | None]:
    """(folder, net file, route files) for a name, folder, .sumocfg or .net.xml; None where the
    folder's own files are to be used. A bare .net.xml brings no demand and no settings."""
    path = Path(name_or_path)
    text = str(name_or_path)
    if path.is_dir():
        return path.resolve(), None, None
    if text.endswith(".net.xml") or text.endswith(".net.xml.gz"):
        if not path.is_file():
            raise ScenarioError(f"no network file at {path}")
        return path.resolve().parent, path.resolve(), []
    if text.endswith(".sumocfg"):
        return _read_sumocfg(path)
    found = find_scenario(text)
    if found is not None:
        return found, None, None
    known = ", ".join(known_scenarios()) or "none found"
    raise ScenarioError(
        f"unknown scenario {text!r}; known scenarios: {known} (or give a scenario folder, a .sumocfg or a .net.xml; "
        f"names are looked up in ${NETWORKS_VARIABLE}, ./networks and the shipped scenarios)"
    )


def _read_sumocfg(path: Path) -> tuple[Path, Path, list[Path]]:
    if not path.is_file():
        raise ScenarioError(f"no SUMO configuration at {path}")
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as error:
        raise ScenarioError(f"cannot read {path}: {error}") from None
    net = root.find(".//net-file")
    net_name = net.get("value") if net is not None else None
    if not net_name:
        raise ScenarioError(f"{path} names no <net-file>; add one in its <input> section")
    base = path.resolve().parent
    routes = root.find(".//route-files")
    route_files = (
        [base / r.strip() for r in routes.get("value", "").split(",") if r.strip()] if routes is not None else []
    )
    for file in [base / net_name, *route_files]:
        if not file.is_file():
            raise ScenarioError(f"{path} refers to {file.name}, which does not exist next to it")
    return base, base / net_name, route_files


def load_scenario(name_or_path: str | Path, **options: Any) -> Scenario:
    """Load and validate a scenario (a name under networks/, a folder, a .sumocfg or a bare .net.xml);
    `options` override settings by name. Missing demand is generated, missing settings default."""
    folder, net_file, route_files = _resolve(name_or_path)
    name = folder.name if net_file is None else Path(net_file).name
    if net_file is None:
        raw = _read_toml(folder / "scenario.toml")
        named = raw.pop("network", None), raw.pop("demand", None)
        net_file, route_files = _folder_files(folder, *named)
    else:  # a .sumocfg or a bare .net.xml: the settings are the defaults and the options
        raw, named = {}, (None, None)
    personas = _personas(raw.pop("personas", None), folder)
    settings = _settings(raw, options)
    network = RoadNetwork(net_file)
    if not route_files:
        from sfdpo_sumo.scenario.demand import generate_demand

        route_files = [
            generate_demand(net_file, network, settings.vehicles_per_hour, settings.demand_seed, settings.av_type)
        ]
    routes = _read_routes(route_files)
    for route_id, edges in routes.items():
        missing = [e for e in edges if not network.has_edge(e)]
        if missing:
            raise ScenarioError(f"route {route_id!r} uses edge {missing[0]!r}, which is not in {net_file.name}")
    scenario = Scenario(name, folder, net_file, route_files, settings, personas, routes, network)
    scenario.names_its_files = named != (None, None)
    for route_id in scenario.av_routes:
        if route_id not in routes:
            raise ScenarioError(f"av_routes names route {route_id!r}, which no demand file of {name} defines")
    scenario.signals = signal_plan(network, settings.max_phase_duration)
    scenario.time_limits = _time_limits(settings, network, routes, scenario.signals)
    if settings.horizon is None:
        longest = max(scenario.time_limits[r] for r in scenario.av_routes)
        settings.horizon = float(math.ceil(settings.av_depart_window[1] + longest))
        settings.validate()
    crossing = [
        r for r in scenario.av_routes if any(network.movement(a, b) for a, b in zip(routes[r][:-1], routes[r][1:]))
    ]
    if not crossing:
        raise ScenarioError(
            f"no AV route of {name} crosses a junction, so the demand leaves no AV to train; "
            "give routes through an intersection (or drop the .rou.xml to generate them)"
        )
    return scenario


def _folder_files(folder: Path, network: Any, demand: Any) -> tuple[Path, list[Path]]:
    """A folder's network and demand files: its own (one .net.xml, its .rou.xml files), or those its
    scenario.toml names in [files] (network = "...", demand = ["...", ...]; paths relative to the
    folder), so that a variant of a scenario reuses its files rather than copying them."""
    nets = sorted([*folder.glob("*.net.xml"), *folder.glob("*.net.xml.gz")])
    own_demand = sorted(folder.glob("*.rou.xml"))
    toml = folder / "scenario.toml"
    if network is None:
        if len(nets) != 1:
            raise ScenarioError(
                f"scenario folder {folder} must hold exactly one .net.xml (or .net.xml.gz), found {len(nets)}"
            )
        net_file = nets[0]
    else:
        if nets:
            raise ScenarioError(f"{toml} names a network and {folder} holds {nets[0].name} too; keep one of them")
        (net_file,) = _named_files(toml, "network", [network])
    if demand is None:
        return net_file, own_demand
    if own_demand:
        raise ScenarioError(f"{toml} names demand files and {folder} holds {own_demand[0].name} too; keep one of them")
    if not isinstance(demand, list):
        raise ScenarioError(f"{toml}: demand must be a list of .rou.xml paths, got {demand!r}")
    return net_file, _named_files(toml, "demand", demand)


def _named_files(toml: Path, key: str, names: list[Any]) -> list[Path]:
    files = []
    for name in names:
        if not isinstance(name, str) or not name:
            raise ScenarioError(f"{toml}: {key} must name files by path (text), got {name!r}")
        path = (toml.parent / name).resolve()
        if not path.is_file():
            raise ScenarioError(f"{toml}: {key} names {name}, which is not a file ({path})")
        files.append(path)
    return files


def _time_limits(
    settings: Settings, network: RoadNetwork, routes: dict[str, tuple[str, ...]], signals: SignalPlan
) -> dict[str, float]:
    """Each route's time limit: the fixed max_time_in_network, or time_limit_factor x its free-flow
    travel time + time_limit_margin + the longest red of every traffic light on it (docs/networks.md)."""
    return {route_id: route_time_limit(settings, network, edges, signals) for route_id, edges in routes.items()}


def route_time_limit(settings: Settings, network: RoadNetwork, edges: tuple[str, ...], signals: SignalPlan) -> float:
    """The time limit (s) of an AV on these edges (see _time_limits)."""
    if settings.max_time_in_network is not None:
        return float(settings.max_time_in_network)
    red = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        movement = network.movement(a, b)
        if movement is not None and movement.signal >= 0:
            light = network.signal_ids[movement.signal]
            red += max((signals.longest_red.get((light, k), 0.0) for k in movement.signal_links), default=0.0)
    free_flow = network.free_flow_time(edges)
    return settings.time_limit_factor * free_flow + settings.time_limit_margin + red


def _read_toml(path: Path) -> dict[str, Any]:
    if not path.exists():
        return {}
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"cannot read {path}: {error}") from None
    flat: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):  # [simulation], [avs], ... are only for human readers
            flat.update(value)
        else:
            flat[key] = value
    return flat


AV_AMOUNT = ("av_count", "av_penetration")  # the two ways to say how many AVs an episode has


def _settings(raw: dict[str, Any], options: dict[str, Any]) -> Settings:
    names = {f.name for f in dataclasses.fields(Settings)}
    values: dict[str, Any] = {}
    for source, given in (("scenario.toml", raw), ("options", options)):
        mapping = without_retired(given, RETIRED_SETTINGS, source)
        # How many AVs: a count or a share, never both from one source. An option's choice replaces
        # the scenario.toml's other one, so `--set av_penetration=0.5` works on the crossing (av_count = 8).
        chosen = [key for key in AV_AMOUNT if mapping.get(key) is not None]
        if len(chosen) == 2:
            raise UserError(
                f"av_count and av_penetration are both set in {source}; give one: av_count adds that many AVs, "
                "av_penetration makes that share of the demand's vehicles AVs"
            )
        for key in chosen:
            values.pop(next(other for other in AV_AMOUNT if other != key), None)
        for key, value in mapping.items():
            if key not in names:
                raise UserError(f"unknown setting {key!r} in {source}; known: {', '.join(sorted(names))}")
            if key in ("av_depart_window", "av_routes"):
                value = tuple(value)
            values[key] = value
    settings = Settings(**values)
    settings.validate()
    return settings


def _personas(raw: Any, folder: Path) -> tuple[Persona, ...]:
    if raw is None:
        return DEFAULT_PERSONAS
    personas = []
    for entry in raw:
        try:
            weights = tuple(float(entry["weights"][name]) for name in FEATURES)
            persona = Persona(str(entry["name"]), float(entry.get("probability", 1.0)), weights)
        except (KeyError, TypeError, ValueError) as error:
            raise ScenarioError(
                f"persona in {folder / 'scenario.toml'} needs a name and weights for {', '.join(FEATURES)} ({error})"
            ) from None
        if any(not 0 <= w <= MAX_WEIGHT for w in weights) or persona.probability <= 0:
            raise ScenarioError(f"persona {persona.name!r}: weights must lie in [0, {MAX_WEIGHT}], probability > 0")
        personas.append(persona)
    if not personas:
        raise ScenarioError(f"{folder / 'scenario.toml'} lists no personas")
    return tuple(personas)


def _read_routes(route_files: list[Path]) -> dict[str, tuple[str, ...]]:
    routes: dict[str, tuple[str, ...]] = {}
    for path in route_files:
        try:
            root = ElementTree.parse(path).getroot()
        except ElementTree.ParseError as error:
            raise ScenarioError(f"cannot read demand {path}: {error}") from None
        for route in root.iter("route"):
            route_id, edges = route.get("id"), route.get("edges")
            if route_id and edges:
                routes[route_id] = tuple(edges.split())
    return routes
