"""The settings of the driving task: one dataclass, two nested blocks, and the flat option names.

Every setting has one option name, the name `--set`, `make_env(**options)`, a scenario.toml and a
run's recorded config all use (`shield_pet=2`). Most are fields of `Settings` of the same name; the
safety shield's and the time limit's live in nested blocks (`settings.shield.pet`), named in
NESTED_OPTIONS. `build_settings` reads options into a validated `Settings`; `Settings.option(name)`
reads one back by its option name.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from sfdpo_sumo.errors import UserError
from sfdpo_sumo.retired import RETIRED_SETTINGS, without_retired


@dataclass
class ShieldSettings:
    """The safety shield between the policy and the vehicle (env/shield.py)."""

    # An AV that can still stop before the junction may not take a decision after which it could not,
    # while even full acceleration would meet a vehicle it must give way to less than `pet` s apart;
    # it brakes for the line instead. Also takes SUMO's red-light braking and safe speed to the leader.
    enabled: bool = False
    pet: float = 1.0  # s
    # Also mind the vehicles already inside the junction, whoever has the right of way (at the line),
    # and let SUMO keep an AV inside from driving into one (speedMode bit 5 off, sim/kernel.py).
    inside_foes: bool = False
    # Read the AVs' decisions together: an AV also gives way to every AV with the right of way whose
    # own (shielded) decision is to speed up, taken to set off now at full acceleration.
    coordination: bool = False
    # SUMO also moves an AV to a lane from which its route goes on (strategic lane changes), as it
    # does for its own drivers; the learner's own requests come first.
    lane_choice: bool = True
    # At a light, a turn that gives way inside the junction (a left-turner's waiting point,
    # RoadNetwork.wait_point) is held by SUMO's right of way (speedMode bit 3) for the traffic it
    # waits for there, as SUMO's drivers enter on a permissive green and wait; the shield holds it at
    # the line only for the rest.
    permissive_turns: bool = False
    # Hold for a red only while the AV could reach the line before the light turns green, even at full
    # acceleration (SUMO's red-light braking stops it should the light stay red), not until a
    # decision reads the green.
    red_timing: bool = False
    # SUMO also changes an AV's lane for speed (laneChangeMode's speed-gain bits), as its own drivers
    # pass a vehicle that stands in a shared lane to turn; the learner's own requests come first.
    speed_gain: bool = False
    # An AV in a lane from which its route does not go on, near the lane's end, with a vehicle beside
    # it in the lane it needs, falls back behind that vehicle (as SUMO's drivers slow for a strategic
    # lane change, which the learner's commanded speed would otherwise override); of two AVs each in
    # the other's lane, the one behind.
    lane_yield: bool = False


@dataclass
class TimeLimitSettings:
    """How long an AV may drive before it times out (Scenario.time_limits, docs/networks.md)."""

    # s, one limit for every AV. None: each route's own, factor x its free-flow travel time (alone, at
    # every speed limit) + margin + the longest red of each light on it.
    fixed: float | None = None
    factor: float = 2.0
    margin: float = 60.0  # s


# Option name -> (block, field) for the settings that live in a nested block.
NESTED_OPTIONS: dict[str, tuple[str, str]] = {
    "safety_shield": ("shield", "enabled"),
    "shield_pet": ("shield", "pet"),
    "shield_inside_foes": ("shield", "inside_foes"),
    "shield_coordination": ("shield", "coordination"),
    "shield_lane_choice": ("shield", "lane_choice"),
    "shield_permissive_turns": ("shield", "permissive_turns"),
    "shield_red_timing": ("shield", "red_timing"),
    "shield_speed_gain": ("shield", "speed_gain"),
    "shield_lane_yield": ("shield", "lane_yield"),
    "max_time_in_network": ("time_limit", "fixed"),
    "time_limit_factor": ("time_limit", "factor"),
    "time_limit_margin": ("time_limit", "margin"),
}
BLOCKS = {"shield": ShieldSettings, "time_limit": TimeLimitSettings}


@dataclass
class Settings:
    """Task settings, read and written by option name (module docstring)."""

    step_length: float = 0.1  # s, SUMO step
    # 1 Hz decisions, as highway-env's default policy frequency: braking from 50 km/h spans ~3 of them.
    decision_interval: float = 1.0  # s between agent decisions
    # s of simulated time per episode. None: until the last AV could have departed and used its whole
    # time limit, av_depart_window's end + the longest AV route's limit (rounded up).
    horizon: float | None = None
    av_count: int = 8  # AVs inserted per episode (not with av_penetration)
    # Share (0-1) of the demand's vehicles that are AVs, instead of av_count's added AVs: each vehicle
    # SUMO inserts within av_depart_window becomes an AV with this probability (env/av_roster.py).
    av_penetration: float | None = None
    # s; av_count's AV departures are drawn uniformly in it; with av_penetration, the vehicles that
    # depart in it are the ones that may be AVs.
    av_depart_window: tuple[float, float] = (0.0, 40.0)
    av_type: str = "av"  # vType id of the AVs in the demand file
    av_routes: tuple[str, ...] = ()  # route ids AVs may take; empty: every route in the demand
    time_limit: TimeLimitSettings = field(default_factory=TimeLimitSettings)
    # s; a light whose static programs hold a phase longer than this (switched by a player) runs them
    # as one timed program with phases this long at most (scenario/signals.py).
    max_phase_duration: float = 90.0
    # Each second in the network costs this much of the progress feature (units of 100 m), so that
    # standing is not free; 0.139 would make progress the delay against free flow at 50 km/h.
    time_cost: float = 0.05
    # The safety feature on a crash (env/features.py). Above 2.5: SFDPO tells a crash's row by
    # safety <= -2.5 (algos/sfdpo.py).
    collision_penalty: float = 5.0
    # Taken from the safety feature each time an AV enters a junction against red. At most 1: SFDPO
    # reads a safety feature at -2.5 or below as a crash.
    red_light_cost: float = 1.0
    shield: ShieldSettings = field(default_factory=ShieldSettings)
    # Take the PETs of the observation (and the shield's) where two paths meet in the junction, their
    # conflict zone (scenario/road_model.py), at each path's own speed limit, not over the whole
    # junction at the present speed.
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

    def option(self, name: str) -> Any:
        """The value of the setting with this option name."""
        if name in NESTED_OPTIONS:
            block, attribute = NESTED_OPTIONS[name]
            return getattr(getattr(self, block), attribute)
        return getattr(self, name)

    def options(self) -> dict[str, Any]:
        """Every setting by option name."""
        return {name: self.option(name) for name in option_names()}

    @property
    def steps_per_decision(self) -> int:
        return int(round(self.decision_interval / self.step_length))

    def validate(self) -> None:
        """Raise UserError, naming the option, for the first value out of its range."""
        for name in POSITIVE:
            value = self.option(name)
            if value is None and name in ("horizon", "max_time_in_network"):
                continue  # from the routes, once they are known (Scenario.time_limits)
            if not _is_number(value) or value <= 0:
                raise UserError(f"option {name}={value!r} must be a positive number")
        for name in NON_NEGATIVE:
            if not _is_number(self.option(name)) or self.option(name) < 0:
                raise UserError(f"option {name}={self.option(name)!r} must be a number >= 0")
        for name in SWITCHES:
            if not isinstance(self.option(name), bool):
                raise UserError(f"option {name}={self.option(name)!r} must be true or false")
        for name in ("av_count", "neighbours"):
            value = self.option(name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise UserError(f"option {name}={value!r} must be a whole number >= 1")
        self._validate_ranges()

    def _validate_ranges(self) -> None:
        factor = self.time_limit.factor
        if not _is_number(factor) or factor < 1:
            raise UserError(f"option time_limit_factor={factor!r} must be a number >= 1")
        if self.red_light_cost > 1:
            raise UserError(f"option red_light_cost={self.red_light_cost!r} must be a number from 0 to 1")
        parts = ("shield_inside_foes", "shield_coordination", "shield_permissive_turns", "shield_red_timing")
        for part in (*parts, "shield_speed_gain", "shield_lane_yield"):
            if self.option(part) and not self.shield.enabled:
                raise UserError(f"option {part}=true is part of the safety shield; set safety_shield=true too")
        if not _is_number(self.collision_penalty) or not self.collision_penalty > 2.5:
            raise UserError(
                f"option collision_penalty={self.collision_penalty!r} must be a number above 2.5 "
                "(SFDPO tells a crash by a safety feature of -2.5 or less)"
            )
        share = self.av_penetration
        if share is not None and (not _is_number(share) or not 0 <= share <= 1):
            raise UserError(f"option av_penetration={share!r} must be a number from 0 to 1")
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


POSITIVE = (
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
NON_NEGATIVE = ("demand_scale", "time_cost", "time_limit_margin", "shield_pet", "red_light_cost")
SWITCHES = (
    "safety_shield",
    "shield_inside_foes",
    "shield_coordination",
    "shield_lane_choice",
    "shield_permissive_turns",
    "shield_red_timing",
    "shield_speed_gain",
    "shield_lane_yield",
    "conflict_zones",
)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def option_names() -> list[str]:
    """Every setting's option name, in the order of Settings' fields (a block's where it stands)."""
    names: list[str] = []
    for f in dataclasses.fields(Settings):
        if f.name in BLOCKS:
            names += [name for name, (block, _) in NESTED_OPTIONS.items() if block == f.name]
        else:
            names.append(f.name)
    return names


# Settings every training run records in its config, whatever their value, so that a later change of
# the default cannot change what its checkpoints see; the value is the one runs had before the
# setting existed, which checkpoints without it are read with (train/config.py, train/checkpoint_policy.py).
PINNED_SETTINGS: dict[str, object] = {
    "safety_shield": False,
    "conflict_zones": False,
    "shield_inside_foes": False,
    "shield_coordination": False,
    "shield_lane_choice": False,
    "shield_pet": 1.0,
    "shield_permissive_turns": False,
    "shield_red_timing": False,
    "shield_speed_gain": False,
    "shield_lane_yield": False,
}


# Named sets of settings a training run starts from (`train --preset`; its --set options go on top).
# "shield": the safety shield as `make train`, the networks table and Table 1's shield rows train
# with it; "bare": the scenario's own settings, the learner alone.
SETTINGS_PRESETS: dict[str, dict[str, object]] = {
    "shield": {
        "safety_shield": True,
        "conflict_zones": True,
        "shield_inside_foes": True,
        "shield_permissive_turns": True,
        "shield_red_timing": True,
        "shield_speed_gain": True,
        "shield_lane_yield": True,
    },
    "bare": {},
}
# The shield's rules that act at traffic lights only: Table 1's crossing (no light) trains without them.
AT_LIGHTS_ONLY = ("shield_permissive_turns", "shield_red_timing")

AV_AMOUNT = ("av_count", "av_penetration")  # the two ways to say how many AVs an episode has


def build_settings(raw: dict[str, Any], options: dict[str, Any]) -> Settings:
    """Validated settings from a scenario.toml's values (`raw`) under the caller's options, both by
    option name. Retired settings are accepted at their one value left and dropped."""
    names = set(option_names())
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
            values[key] = tuple(value) if key in ("av_depart_window", "av_routes") else value
    top: dict[str, Any] = {key: value for key, value in values.items() if key not in NESTED_OPTIONS}
    for block, cls in BLOCKS.items():
        nested = {key: value for key, value in values.items() if NESTED_OPTIONS.get(key, ("",))[0] == block}
        top[block] = cls(**{NESTED_OPTIONS[key][1]: value for key, value in nested.items()})
    settings = Settings(**top)
    settings.validate()
    return settings
