"""Each read's per-junction counts in one compiled pass: the queue statistics of `junction_records`
and the deadlock detector's stuck vehicles. After a SUMO step every numpy call costs several times
what it costs in a loop of its own (the step has evicted Python's working set from the caches), so
the counts and their running totals are made here at once rather than by a dozen array operations."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def count_junctions(
    next_junction,
    dist_to_entry,
    in_junction,
    speed,
    standing_for,
    crossed,
    standing_speed,
    standing_time,
    radius,
    interval,
    crossings,
    standing_s,
    max_queue,
):
    """Over the vehicles that still have to cross a junction and are within `radius` m of its entry
    or inside it: adds the junctions left since the last read (crossed) to `crossings`, each
    junction's queue (speed below standing_speed) times the decision `interval` to `standing_s` and
    raises `max_queue` to it, all in place; returns per junction those standing for at least
    standing_time s (the deadlock detector's stuck_per_junction)."""
    n = crossings.size
    queue = np.zeros(n, np.int64)
    stuck = np.zeros(n, np.int64)
    for i in range(next_junction.size):
        junction = next_junction[i]
        if junction >= 0 and (dist_to_entry[i] <= radius or in_junction[i]):
            if speed[i] < standing_speed:
                queue[junction] += 1
            if standing_for[i] >= standing_time:
                stuck[junction] += 1
    for junction in crossed:
        crossings[junction] += 1
    for j in range(n):
        standing_s[j] += queue[j] * interval
        max_queue[j] = max(max_queue[j], queue[j])
    return stuck
