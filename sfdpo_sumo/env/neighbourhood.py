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
    ahead_in_lane: np.ndarray  # [A, K] in ego's lane (same edge and lane index) and ahead of it
    relevant: np.ndarray  # [A, K] ego's leader in its lane, or conflicting
    yields_to_ego: np.ndarray  # [A, K] follower in ego's lane, or conflicting: its braking may be ego's doing
    ttc: np.ndarray  # [A, K] s, inf where not closing or not relevant
    agent_distance: np.ndarray  # [A, A] distances between agents (inf beyond the radius)
    # Over ALL vehicles (not only the K nearest) whose path conflicts with ego's at its next junction:
    conflict_time: np.ndarray  # [A] s until the soonest of them reaches the junction (0 if one is in it)
    conflict_inside: np.ndarray  # [A] one of them is inside the junction now

    def take(self, selection: np.ndarray) -> "Neighbourhood":
        """The same neighbourhood for a subset of its agents."""
        fields = {name: getattr(self, name)[selection] for name in self.__dataclass_fields__}
        fields["agent_distance"] = self.agent_distance[np.ix_(selection, selection)]
        return Neighbourhood(**fields)


def neighbourhood(state: VehicleState, view: TrafficView, agent_rows: np.ndarray, k: int, radius: float,
                  conflicts: np.ndarray) -> Neighbourhood:
    # Positions, headings and velocities as complex numbers: rotating into the ego frame is one
    # multiplication by the conjugate ego heading (real part = ahead, imaginary part = to the left).
    a = len(agent_rows)
    radians = np.deg2rad(state.angle)
    heading = np.sin(radians) + 1j * np.cos(radians)  # SUMO angle: 0 = north, clockwise
    position = state.x + 1j * state.y
    velocity = state.speed * heading
    offset = position[None, :] - position[agent_rows, None]  # [A, N]
    distance = np.abs(offset)
    agent_axis = np.arange(a)
    distance[agent_axis, agent_rows] = np.inf  # not one's own neighbour
    distance[distance > radius] = np.inf
    # K nearest, nearest first (N is small: a full sort beats argpartition); padded past N - 1.
    k_eff = min(k, len(state) - 1)
    index = np.zeros((a, k), dtype=np.int64)
    if k_eff > 0:
        index[:, :k_eff] = np.argsort(distance, axis=1)[:, :k_eff]
    rows = agent_axis[:, None]
    dist = distance[rows, index]
    present = np.isfinite(dist)
    dist[~present] = 0.0
    to_ego_frame = np.conj(heading[agent_rows])[:, None]
    relative = offset[rows, index] * to_ego_frame
    relative_velocity = (velocity[index] - velocity[agent_rows, None]) * to_ego_frame
    relative_heading = heading[index] * to_ego_frame
    forward = relative.real

    movement = view.next_movement
    ego_move = movement[agent_rows, None]
    conflict = present & conflicts[ego_move, movement[index]]  # -1 (none ahead) hits the all-False row
    same_lane = present & (view.road_code[agent_rows, None] == view.road_code[index]) & (
        state.lane_index[agent_rows, None] == state.lane_index[index])
    ahead_in_lane = same_lane & (forward > 0)
    relevant = conflict | ahead_in_lane
    yields = conflict | (same_lane & (forward < 0))

    # Closing speed along the line of sight, from the relative position and velocity (ego frame).
    closing = -(relative * np.conj(relative_velocity)).real / np.maximum(dist, 1e-6)
    ttc = np.full(dist.shape, np.inf)
    closing_in = relevant & (closing > 0.1)
    ttc[closing_in] = np.maximum(dist[closing_in] - VEHICLE_LENGTH, 0.0) / closing[closing_in]

    agent_distance = distance[:, agent_rows]
    agent_distance[agent_axis, agent_axis] = 0.0

    # Gap acceptance needs the conflicting traffic however far or crowded out of the K nearest.
    all_conflict = conflicts[ego_move, movement[None, :]]
    all_conflict[agent_axis, agent_rows] = False
    arrival = np.where(view.in_junction, 0.0, view.dist_to_entry / np.maximum(state.speed, 1.0))
    conflict_time = np.where(all_conflict, arrival[None, :], np.inf).min(axis=1, initial=np.inf)
    conflict_inside = (all_conflict & view.in_junction[None, :]).any(axis=1)
    return Neighbourhood(
        index=np.where(present, index, -1), present=present, distance=dist, forward=forward, left=relative.imag,
        rel_forward_speed=relative_velocity.real, rel_left_speed=relative_velocity.imag,
        heading_cos=relative_heading.real, heading_sin=relative_heading.imag,
        conflict=conflict, ahead_in_lane=ahead_in_lane, relevant=relevant, yields_to_ego=yields, ttc=ttc,
        agent_distance=agent_distance, conflict_time=conflict_time, conflict_inside=conflict_inside,
    )
