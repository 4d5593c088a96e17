"""A scenario: a SUMO network, its demand, and the settings of the driving task.

A scenario folder (`networks/<name>/`) holds one `.net.xml`, one or more `.rou.xml` (vTypes, routes,
HV flows) and an optional `scenario.toml` (simulation, AV and persona settings). Every setting has
a default, and `make_env(..., **options)` overrides any of them by name.
"""

from __future__ import annotations

import math
import tomllib
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sfdpo_sumo.errors import ScenarioError, UserError
from sfdpo_sumo.feature_names import FEATURES
from sfdpo_sumo.scenario.road_model import RoadNetwork
from sfdpo_sumo.scenario.settings import Settings, build_settings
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
    # Route id -> s an AV on it may drive before it times out (max_time_in_network where set).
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
    settings = build_settings(raw, options)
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
    limit = settings.time_limit
    if limit.fixed is not None:
        return float(limit.fixed)
    red = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        movement = network.movement(a, b)
        if movement is not None and movement.signal >= 0:
            light = network.signal_ids[movement.signal]
            red += max((signals.longest_red.get((light, k), 0.0) for k in movement.signal_links), default=0.0)
    free_flow = network.free_flow_time(edges)
    return limit.factor * free_flow + limit.margin + red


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
