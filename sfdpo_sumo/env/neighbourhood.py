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
    agent_distance: np.ndarray  # [A, A] distances between agents


def heading_vectors(angle_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit heading (x, y) from SUMO's angle (0 = north, clockwise)."""
    radians = np.deg2rad(angle_deg)
    return np.sin(radians), np.cos(radians)


def neighbourhood(state: VehicleState, view: TrafficView, agent_rows: np.ndarray, k: int, radius: float,
                  conflicts: np.ndarray) -> Neighbourhood:
    hx, hy = heading_vectors(state.angle)
    vx, vy = state.speed * hx, state.speed * hy
    dx = state.x[None, :] - state.x[agent_rows, None]  # [A, N]
    dy = state.y[None, :] - state.y[agent_rows, None]
    distance = np.hypot(dx, dy)
    distance[np.arange(len(agent_rows)), agent_rows] = np.inf  # not one's own neighbour
    distance[distance > radius] = np.inf
    n = len(state)
    k_eff = min(k, max(n - 1, 0))
    if k_eff > 0:
        nearest = np.argpartition(distance, k_eff - 1, axis=1)[:, :k_eff]
        order = np.take_along_axis(distance, nearest, axis=1).argsort(axis=1)
        nearest = np.take_along_axis(nearest, order, axis=1)
    else:
        nearest = np.zeros((len(agent_rows), 0), dtype=np.int64)
    pad = k - k_eff
    index = np.pad(nearest, ((0, 0), (0, pad)), constant_values=0)
    dist = np.take_along_axis(distance, index, axis=1)
    present = np.isfinite(dist)
    present[:, k_eff:] = False
    index = np.where(present, index, -1)
    safe = np.maximum(index, 0)

    ex, ey = hx[agent_rows, None], hy[agent_rows, None]
    px, py = np.take_along_axis(dx, safe, axis=1), np.take_along_axis(dy, safe, axis=1)
    forward = px * ex + py * ey
    left = -px * ey + py * ex
    ux, uy = vx[safe] - vx[agent_rows, None], vy[safe] - vy[agent_rows, None]
    rel_forward = ux * ex + uy * ey
    rel_left = -ux * ey + uy * ex
    relative_angle = np.deg2rad(state.angle[safe] - state.angle[agent_rows, None])

    ego_move = view.next_movement[agent_rows, None]
    other_move = view.next_movement[safe]
    same_junction = (view.next_junction[agent_rows, None] == view.next_junction[safe]) & (ego_move >= 0)
    conflict = present & same_junction & conflicts[np.maximum(ego_move, 0), np.maximum(other_move, 0)] & (other_move >= 0)
    same_lane = (view.road_code[agent_rows, None] == view.road_code[safe]) & (
        state.lane_index[agent_rows, None] == state.lane_index[safe])
    relevant = present & (conflict | (same_lane & (forward > 0)))
    yields = present & (conflict | (same_lane & (forward < 0)))

    safe_dist = np.where(present, dist, 1.0)
    closing = -(px * ux + py * uy) / np.maximum(safe_dist, 1e-6)
    gap = np.maximum(safe_dist - VEHICLE_LENGTH, 0.0)
    ttc = np.where(relevant & (closing > 0.1), gap / np.maximum(closing, 0.1), np.inf)

    ax, ay = state.x[agent_rows], state.y[agent_rows]
    agent_distance = np.hypot(ax[:, None] - ax[None, :], ay[:, None] - ay[None, :])
    return Neighbourhood(index, present, dist, forward, left, rel_forward, rel_left,
                         np.cos(relative_angle), np.sin(relative_angle), conflict, relevant, yields, ttc,
                         agent_distance)
