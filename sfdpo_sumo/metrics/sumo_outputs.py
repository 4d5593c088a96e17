"""SUMO's own output files read into rows: tripinfo (per-vehicle accounting) and the SSM device
(conflicts with TTC, DRAC and PET). These are the measures traffic engineers already trust."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import cast

import numpy as np

# MSDevice_SSM::EncounterType
SSM_ENCOUNTER_TYPES = {
    0: "no_conflict_ahead",
    1: "following",
    2: "following_follower",
    3: "following_leader",
    4: "adjacent_lanes",
    5: "merging",
    6: "merging_leader",
    7: "merging_follower",
    8: "merging_adjacent",
    9: "crossing",
    10: "crossing_leader",
    11: "crossing_follower",
    12: "ego_entered_conflict_area",
    13: "foe_entered_conflict_area",
    14: "ego_left_conflict_area",
    15: "foe_left_conflict_area",
    16: "both_left_conflict_area",
    17: "following_passed",
    18: "merging_passed",
    111: "collision",
}


def _number(text: str | None) -> float:
    if text is None:
        return math.nan
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan  # SSM writes "NA" where a measure does not apply


def read_tripinfo(path: Path) -> dict[str, dict[str, float]]:
    """vehicle id -> duration, timeLoss, waitingTime, routeLength, arrival (s, m)."""
    trips: dict[str, dict[str, float]] = {}
    for trip in ElementTree.parse(path).getroot().iter("tripinfo"):
        trips[cast(str, trip.get("id"))] = {
            key: _number(trip.get(key))
            for key in ("depart", "arrival", "duration", "timeLoss", "waitingTime", "routeLength")
        }
    return trips


def read_conflicts(
    path: Path,
    kinds: dict[str, str],
    junction_ids: list[str],
    junction_xy: list[tuple[float, float]],
    junction_radius: float = 50.0,
) -> list[dict]:
    """One row per SSM conflict; `junction` is the nearest crossable junction within junction_radius."""
    rows = []
    xy = np.array(junction_xy, dtype=float).reshape(-1, 2)
    for conflict in ElementTree.parse(path).getroot().iter("conflict"):
        ttc = conflict.find("minTTC")
        drac = conflict.find("maxDRAC")
        pet = conflict.find("PET")
        where = next((e for e in (ttc, pet, drac) if e is not None and e.get("position") not in (None, "NA")), None)
        x, y = (
            (float(v) for v in cast(str, where.get("position")).split(","))
            if where is not None
            else (math.nan, math.nan)
        )
        junction = ""
        if where is not None and len(xy):
            distances = np.hypot(xy[:, 0] - x, xy[:, 1] - y)
            if distances.min() <= junction_radius:
                junction = junction_ids[int(distances.argmin())]
        code = (
            ttc.get("type")
            if ttc is not None and ttc.get("type") not in (None, "NA")
            else (pet.get("type") if pet is not None else None)
        )
        ego, foe = cast(str, conflict.get("ego")), cast(str, conflict.get("foe"))
        rows.append(
            {
                "begin": _number(conflict.get("begin")),
                "end": _number(conflict.get("end")),
                "time": _number(ttc.get("time")) if ttc is not None else math.nan,
                "ego": ego,
                "foe": foe,
                "ego_kind": kinds.get(ego, ""),
                "foe_kind": kinds.get(foe, ""),
                "conflict_type": SSM_ENCOUNTER_TYPES.get(int(code), f"type_{code}") if code not in (None, "NA") else "",
                "min_ttc": _number(ttc.get("value")) if ttc is not None else math.nan,
                "pet": _number(pet.get("value")) if pet is not None else math.nan,
                "max_drac": _number(drac.get("value")) if drac is not None else math.nan,
                "x": x,
                "y": y,
                "junction": junction,
            }
        )
    return rows


def write_vtypes(route_files: list[Path], target: Path) -> Path:
    """The demand's vTypes alone (no routes, no flows), so that an fcd file can be replayed:
    sumo-gui -n NET -a vtypes.add.xml --device.fcd-replay.files EPISODE.fcd.xml"""
    root = ElementTree.Element("additional")
    for path in route_files:
        for element in ElementTree.parse(path).getroot():
            if element.tag in ("vType", "vTypeDistribution"):
                root.append(element)
    ElementTree.ElementTree(root).write(target, encoding="unicode")
    return target
