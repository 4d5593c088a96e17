"""Scenarios: a SUMO network plus demand plus task settings, loaded and validated."""

from sfdpo_sumo.feature_names import FEATURES, N_OBJECTIVE
from sfdpo_sumo.scenario.road_model import RoadNetwork
from sfdpo_sumo.scenario.scenario import MAX_WEIGHT, Persona, Scenario, known_scenarios, load_scenario, scenario_names
from sfdpo_sumo.scenario.settings import PINNED_SETTINGS, SETTINGS_PRESETS, Settings

__all__ = [
    "FEATURES",
    "MAX_WEIGHT",
    "N_OBJECTIVE",
    "PINNED_SETTINGS",
    "SETTINGS_PRESETS",
    "Persona",
    "RoadNetwork",
    "Scenario",
    "Settings",
    "known_scenarios",
    "load_scenario",
    "scenario_names",
]
