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


def action_array(actions: dict[str, np.ndarray], live: list[str]) -> np.ndarray:
    """Actions of the live agents as one array; an agent without an action keeps a zero action."""
    zero = (0.0, 0.0)
    try:
        action = np.array([actions.get(agent, zero) for agent in live], dtype=np.float64).reshape(len(live), 2)
    except (ValueError, TypeError):
        bad = next(a for a in live if np.asarray(actions.get(a, zero)).size != 2)
        raise ValueError(
            f"action for {bad} must have 2 entries (acceleration, lane intent), got {np.asarray(actions[bad]).shape}"
        ) from None
    if not all(map(math.isfinite, action.ravel().tolist())):  # no numpy reduction: cheaper after a SUMO step
        bad = live[int(np.flatnonzero(~np.isfinite(action).all(axis=1))[0])]
        raise ValueError(
            f"action for {bad} is not finite ({action[live.index(bad)].tolist()}); the policy produced NaN or inf"
        )
    return action  # clipped to the action space by env.actions.commands
