"""The deadlock detector's definition on hand-made arrays (no SUMO needed for the rule itself)."""

import numpy as np

from sfdpo_sumo.sim.deadlock import DeadlockDetector


def _update(detector, time, standing_for, crossed=()):
    n = len(standing_for)
    detector.update(
        time,
        [f"v{i}" for i in range(n)],
        np.zeros(n, dtype=np.int64),
        np.full(n, 5.0),
        np.zeros(n, dtype=bool),
        np.array(standing_for, dtype=float),
        np.array(crossed, dtype=np.int64),
    )


def test_two_vehicles_standing_with_nothing_crossing_count_once_until_resolved():
    detector = DeadlockDetector(n_junctions=1, standing_time=10.0, radius=30.0)
    detector.reset(0.0)
    _update(detector, 9.0, [9.0, 9.0])
    assert detector.count == 0  # not yet standing long enough
    _update(detector, 10.0, [10.0, 10.0])
    _update(detector, 15.0, [15.0, 15.0])
    assert detector.count == 1  # one event, however long it lasts
    _update(detector, 16.0, [0.0, 16.0])  # one moves: resolved
    assert detector.events[0].end == 16.0
    _update(detector, 30.0, [14.0, 30.0])
    assert detector.count == 2  # a new standstill is a new event


def test_one_vehicle_or_recent_crossing_is_no_deadlock():
    detector = DeadlockDetector(n_junctions=1, standing_time=10.0, radius=30.0)
    detector.reset(0.0)
    _update(detector, 12.0, [12.0])
    assert detector.count == 0
    _update(detector, 13.0, [13.0, 13.0], crossed=[0])  # a vehicle just crossed: traffic flows
    _update(detector, 20.0, [20.0, 20.0])
    assert detector.count == 0
    _update(detector, 23.0, [23.0, 23.0])
    assert detector.count == 1
