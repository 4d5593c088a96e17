"""How long a vehicle takes to cover a distance: at full acceleration, or at a held pace (the
PETs' arrival and clearance times; env/neighbourhood.py, env/shield.py)."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def time_to_cover(distance, speed, accel, top_speed):
    """s to drive `distance` m from `speed`, accelerating at `accel` up to `top_speed` (then cruising)."""
    if distance <= 0.0:
        return 0.0
    top = max(top_speed, speed, 0.1)
    if accel <= 0.0:
        return distance / max(speed, 0.1)
    ramp_time = (top - speed) / accel
    ramp_distance = speed * ramp_time + 0.5 * accel * ramp_time * ramp_time
    if distance >= ramp_distance:
        return ramp_time + (distance - ramp_distance) / top
    return (math.sqrt(speed * speed + 2.0 * accel * distance) - speed) / accel


@njit(cache=True)
def held_time(distance, before, pace, pace_inside):
    """s to drive `distance` m at a held pace: `pace` over the first `before` m (to the junction's
    entry), `pace_inside` after it."""
    if distance <= 0.0:
        return 0.0
    if distance <= before:
        return distance / pace
    return before / pace + (distance - before) / pace_inside


@njit(cache=True)
def go_time(distance, before, speed, accel, top, top_inside):
    """s to drive `distance` m from `speed` at full acceleration, up to `top` over the first `before` m
    and to `top_inside` after them (entering the junction no faster than that)."""
    if distance <= 0.0:
        return 0.0
    if distance <= before:
        return time_to_cover(distance, speed, accel, top)
    reached = min(math.sqrt(speed * speed + 2.0 * accel * before), max(top, speed))
    return time_to_cover(before, speed, accel, top) + time_to_cover(
        distance - before, min(reached, top_inside), accel, top_inside
    )
