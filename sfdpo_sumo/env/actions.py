"""Actions: a policy's normalised (acceleration, lane intent) pairs turned into SUMO commands.

a[0] in [-1, 1] scales to the AV type's max acceleration (positive) or comfortable deceleration
(negative), capped so the AV does not exceed the speed limit within the decision; a[1] above
LANE_INTENT asks for the lane to the left, below -LANE_INTENT for the one to the right, granted only
towards lanes from which the route goes on and never inside a junction.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

LANE_INTENT = 0.5  # |a[1]| above this requests a lane change (left positive)
STOP_LINE_MIN = 0.1  # m: closer to the line than this, braking for it means holding still


@njit(cache=True)
def commands(action, rows, speed, speed_limit, lane_index, lane_mask, in_junction, accel_max, decel, dt):
    """(accelerations in m/s^2, target lane per agent or -1 for none) for the agents at `rows`."""
    a = rows.size
    acceleration = np.empty(a)
    target_lane = np.full(a, -1, np.int64)
    for i in range(a):
        r = rows[i]
        throttle, intent = min(max(action[i, 0], -1.0), 1.0), action[i, 1]  # outside the Box: clipped
        wanted = throttle * (accel_max if throttle >= 0 else decel)
        # Safe-speed checks are off, so SUMO would let an AV speed; the learner may not exceed the limit.
        headroom = (speed_limit[r] - speed[r]) / dt
        acceleration[i] = min(wanted, max(headroom, -decel))
        wish = 1 if intent > LANE_INTENT else (-1 if intent < -LANE_INTENT else 0)
        target = lane_index[r] + wish
        # Only to lanes from which the route goes on: a turn lane change would strand the vehicle.
        if wish != 0 and target >= 0 and ((lane_mask[r] >> target) & 1) == 1 and not in_junction[r]:
            target_lane[i] = target
    return acceleration, target_lane


@njit(cache=True)
def shield(acceleration, rows, speed, room, yield_go_pet, min_pet, decel, dt, margin):
    """Veto, in place, the accelerations that would commit an AV to an unsafe gap; returns which
    (a boolean per agent).

    room[i]: metres agent i may still drive and stop short of the vehicles it must give way to (to
    the junction's entry; inf: no limit, as inside the junction). An AV is committed once it
    can no longer stop within its room at its comfortable decel. A decision that would leave it
    unable to stop `margin` m short of the end of its room at the next decision, while even full
    acceleration would meet that vehicle less than `min_pet` s apart, becomes the constant braking
    that stops it there (SUMO's steps overshoot a stop by a centimetre or so; the margin keeps that
    outside the junction). AVs already committed keep their action: braking then would leave them
    standing in the other's way; one inside the margin, not yet past the line, is still held.
    """
    vetoed = np.zeros(rows.size, np.bool_)
    for i in range(rows.size):
        r = rows[i]
        v, d, a = speed[r], room[i], acceleration[i]
        if not yield_go_pet[i] < min_pet or not math.isfinite(d):
            continue
        if d - v * v / (2.0 * decel) < 0.0:
            continue  # committed already
        aim = max(d - margin, 0.0)
        # Where this decision leaves it: speed and distance after dt at `a` (stopping on the way).
        if a < 0.0 and v + a * dt <= 0.0:
            v_next, travelled = 0.0, v * v / (-2.0 * a)
        else:
            v_next = v + a * dt
            travelled = 0.5 * (v + v_next) * dt
        if aim - travelled - v_next * v_next / (2.0 * decel) >= 0.0:
            continue  # it could still stop short of the aim at the next decision
        stop = -v * v / (2.0 * aim) if aim > STOP_LINE_MIN else -v / dt
        acceleration[i] = max(min(a, stop), -decel)
        vetoed[i] = True
    return vetoed
