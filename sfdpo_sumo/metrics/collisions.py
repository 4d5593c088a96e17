"""SUMO's collision output read into the rows of collisions.csv: who hit whom, where, what kind of
crash, and which of the two had the right of way by the network's own right-of-way matrix.

SUMO writes one `<collision>` per colliding pair (a pair that keeps overlapping is not written
again), stamped with the start of the step in which it was detected. Its types (SUMO 1.28,
MSLane::handleCollisionBetween and the pedestrian checks): `collision` (rear-end on one lane, the
leader is the victim), `frontal` (on an opposite-direction lane while overtaking), `side` (during a
lane change), `junction` (on a junction's internal lane), and `sharedLane`, `crossing`,
`walkingarea`, `junctionPedestrian` (a vehicle hitting a person).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from pathlib import Path
from typing import cast

from sfdpo_sumo.scenario.road_model import RoadNetwork

COLUMNS = (
    "episode",
    "time",
    "collider",
    "victim",
    "collider_kind",
    "victim_kind",
    "type",
    "kind",
    "lane",
    "junction",
    "pos",
    "collider_speed",
    "victim_speed",
    "right_of_way",
)
PEDESTRIAN_TYPES = {"sharedLane", "crossing", "walkingarea", "junctionPedestrian"}


def read_collision_output(path: Path) -> list[dict]:
    """SUMO's `<collision>` elements in file order, attributes as written (strings)."""
    return [dict(element.attrib) for element in ElementTree.parse(path).getroot().iter("collision")]


def read_collisions(
    path: Path,
    network: RoadNetwork,
    av_type: str,
    movements: dict[str, list[int]],
    lanes: dict[str, tuple[list[tuple[float, float]], float]],
) -> list[dict]:
    """One row per SUMO collision (COLUMNS but episode). movements: each vehicle's movements along
    its route (SumoDrivingEnv.vehicle_movements); lanes: lane id -> (shape, width), for telling a
    rear-end on one lane (lane_geometry)."""
    rows = []
    for c in read_collision_output(path):
        lane = c["lane"]
        junction = network.internal_junction.get(lane)
        same_lane = _contact_on_lane(c, lanes.get(lane))
        rows.append(
            {
                "time": float(c["time"]),
                "collider": c["collider"],
                "victim": c["victim"],
                "collider_kind": "av" if c["colliderType"] == av_type else "hv",
                "victim_kind": "av" if c["victimType"] == av_type else "hv",
                "type": c["type"],
                "kind": crash_kind(c["type"], junction is not None, same_lane),
                "lane": lane,
                "junction": network.junction_ids[junction] if junction is not None else "",
                "pos": _number(c.get("pos")),
                "collider_speed": _number(c.get("colliderSpeed")),
                "victim_speed": _number(c.get("victimSpeed")),
                "right_of_way": ""
                if junction is None
                else right_of_way(network, junction, movements.get(c["collider"], []), movements.get(c["victim"], [])),
            }
        )
    return rows


def crash_kind(sumo_type: str, on_internal_lane: bool, same_lane: bool) -> str:
    """junction, rear-end, lane change, head-on, pedestrian, or other (SUMO's type says more)."""
    if sumo_type in PEDESTRIAN_TYPES:
        return "pedestrian"
    if sumo_type == "frontal":
        return "head-on"
    if sumo_type == "side":
        return "lane change"
    if on_internal_lane:
        return "junction"
    if sumo_type == "collision" and same_lane:
        return "rear-end"
    return "other"


def right_of_way(network: RoadNetwork, junction: int, collider: list[int], victim: list[int]) -> str:
    """ "collider" or "victim": the one whose movement through the junction the other's must yield to
    (RoadNetwork.must_yield, SUMO's <request response>); empty when neither or both must yield
    (one movement, no conflict) or a movement is unknown."""
    a, b = _movement_at(network, junction, collider), _movement_at(network, junction, victim)
    if a is None or b is None:
        return ""
    collider_yields, victim_yields = bool(network.must_yield[a, b]), bool(network.must_yield[b, a])
    if collider_yields == victim_yields:
        return ""
    return "victim" if collider_yields else "collider"


def lane_geometry(net_file: Path) -> dict[str, tuple[list[tuple[float, float]], float]]:
    """Lane id -> (shape, width) for every lane, internal ones included (sumolib)."""
    import sumolib

    net = sumolib.net.readNet(str(net_file), withInternal=True)
    return {
        lane.getID(): (lane.getShape(), float(lane.getWidth()))
        for edge in net.getEdges(withInternal=True)
        for lane in edge.getLanes()
    }


def crash_xy(lane_shape: list[tuple[float, float]], pos: float) -> tuple[float, float]:
    """Network coordinates of `pos` metres along a lane."""
    from sumolib.geomhelper import positionAtShapeOffset

    x, y = positionAtShapeOffset(lane_shape, max(pos, 0.0) if math.isfinite(pos) else 0.0)[:2]
    return float(x), float(y)


def _movement_at(network: RoadNetwork, junction: int, movements: list[int]) -> int | None:
    return next((m for m in movements if network.movements[m].junction == junction), None)


def _contact_on_lane(collision: dict, lane: tuple[list[tuple[float, float]], float] | None) -> bool:
    """Whether the collider's front and the victim's back (where a rear-end touches) both lie on the
    lane; without those points (older SUMO) SUMO's own type has to be taken at its word."""
    from sumolib.geomhelper import distancePointToPolygon

    points = [collision.get("colliderFront"), collision.get("victimBack")]
    if lane is None or None in points:
        return True
    shape, width = lane
    return all(
        distancePointToPolygon(tuple(float(v) for v in p.split(",")[:2]), shape) <= width / 2 + 0.1
        for p in cast(list[str], points)
    )


def _number(text: str | None) -> float:
    if text is None:
        return math.nan
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan
