"""Who is near whom, computed once per step for all agents at once (numpy, no per-agent loops).

For each agent: its K nearest vehicles within the observation radius, their position and velocity
in the ego frame, whether their path through the junction conflicts with ego's (SUMO foes), which
of them matter for safety (the leader in ego's lane, or a conflicting vehicle), and TTC to those.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sfdpo_sumo.env.traffic import TrafficView
from sfdpo_sumo.sim.kernel import VehicleState

VEHICLE_LENGTH = 5.0  # m, subtracted from centre distances for gaps (SUMO's default passenger car)


@dataclass
class Neighbourhood:
    index: np.ndarray  # [A, K] rows into the VehicleState, -1 padded
    present: np.ndarray  # [A, K] bool
    distance: np.ndarray  # [A, K]
    forward: np.ndarray  # [A, K] m ahead of ego (ego frame)
    left: np.ndarray  # [A, K] m to ego's left
    rel_forward_speed: np.ndarray  # [A, K] m/s, neighbour velocity minus ego's, in ego frame
    rel_left_speed: np.ndarray
    heading_cos: np.ndarray  # [A, K] relative heading
    heading_sin: np.ndarray
    conflict: np.ndarray  # [A, K] paths conflict at the same next junction
    relevant: np.ndarray  # [A, K] ego's leader in its lane, or conflicting
    yields_to_ego: np.ndarray  # [A, K] follower in ego's lane, or conflicting: its braking may be ego's doing
    ttc: np.ndarray  # [A, K] s, inf where not closing or not relevant
    agent_distance: np.ndarray  # [A, A] distances between agents (inf beyond the radius)

    def take(self, selection: np.ndarray) -> "Neighbourhood":
        """The same neighbourhood for a subset of its agents."""
        fields = {name: getattr(self, name)[selection] for name in self.__dataclass_fields__}
        fields["agent_distance"] = self.agent_distance[np.ix_(selection, selection)]
        return Neighbourhood(**fields)


# Columns of the per-vehicle table gathered for neighbours in one fancy-indexing call.
_X, _Y, _VX, _VY, _HX, _HY, _JUNCTION, _MOVEMENT, _ROAD, _LANE = range(10)


def neighbourhood(state: VehicleState, view: TrafficView, agent_rows: np.ndarray, k: int, radius: float,
                  conflicts: np.ndarray) -> Neighbourhood:
    a = len(agent_rows)
    radians = np.deg2rad(state.angle)
    hx, hy = np.sin(radians), np.cos(radians)  # SUMO angle: 0 = north, clockwise
    table = np.stack([state.x, state.y, state.speed * hx, state.speed * hy, hx, hy, view.next_junction,
                      view.next_movement, view.road_code, state.lane_index], axis=1)
    ego = table[agent_rows]  # [A, P]
    dx = table[None, :, _X] - ego[:, None, _X]  # [A, N]
    dy = table[None, :, _Y] - ego[:, None, _Y]
    distance = np.hypot(dx, dy)
    agent_axis = np.arange(a)
    distance[agent_axis, agent_rows] = np.inf  # not one's own neighbour
    distance[distance > radius] = np.inf
    # K nearest, nearest first; fewer vehicles than K leave padded columns.
    k_eff = min(k, len(state) - 1)
    index = np.zeros((a, k), dtype=np.int64)
    if k_eff > 0:
        nearest = np.argsort(distance, axis=1)[:, :k_eff]  # N is small: a full sort beats argpartition
        index[:, :k_eff] = nearest
    rows = agent_axis[:, None]
    dist = distance[rows, index]
    present = np.isfinite(dist)
    dist[~present] = 0.0
    other = table[index]  # [A, K, P]
    e = ego[:, None, :]
    px, py = dx[rows, index], dy[rows, index]
    ex, ey = e[..., _HX], e[..., _HY]
    ux, uy = other[..., _VX] - e[..., _VX], other[..., _VY] - e[..., _VY]
    forward = px * ex + py * ey

    ego_move = e[..., _MOVEMENT].astype(np.int64)
    other_move = other[..., _MOVEMENT].astype(np.int64)
    conflict = (present & (ego_move >= 0) & (other_move >= 0) & (e[..., _JUNCTION] == other[..., _JUNCTION])
                & conflicts[ego_move, other_move])  # -1 indexes a real row; masked by the >= 0 terms
    same_lane = present & (e[..., _ROAD] == other[..., _ROAD]) & (e[..., _LANE] == other[..., _LANE])
    relevant = conflict | (same_lane & (forward > 0))
    yields = conflict | (same_lane & (forward < 0))

    closing = -(px * ux + py * uy) / np.maximum(dist, 1e-6)
    ttc = np.full(dist.shape, np.inf)
    closing_in = relevant & (closing > 0.1)
    ttc[closing_in] = np.maximum(dist[closing_in] - VEHICLE_LENGTH, 0.0) / closing[closing_in]

    agent_distance = distance[:, agent_rows]
    agent_distance[agent_axis, agent_axis] = 0.0
    return Neighbourhood(
        index=np.where(present, index, -1), present=present, distance=dist, forward=forward,
        left=-px * ey + py * ex, rel_forward_speed=ux * ex + uy * ey, rel_left_speed=-ux * ey + uy * ex,
        heading_cos=other[..., _HX] * ex + other[..., _HY] * ey,  # cos of the heading difference
        heading_sin=other[..., _HX] * ey - other[..., _HY] * ex,  # sin of (other - ego), clockwise positive
        conflict=conflict, relevant=relevant, yields_to_ego=yields, ttc=ttc, agent_distance=agent_distance,
    )
