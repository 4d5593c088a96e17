"""The results' statistics (metrics/intervals.py): rliable's IQM, intervals over runs, the difference
and the probability of improvement, on scores whose answers are known."""

import numpy as np
import pytest

from sfdpo_sumo.metrics import intervals


def test_iqm_trims_the_outer_quarters_and_its_interval_holds_it():
    estimate = intervals.iqm([0.0, 1.0, 2.0, 3.0, 100.0])
    assert estimate.point == pytest.approx(2.0)  # the middle three runs: the outlier does not count
    assert estimate.low <= estimate.point <= estimate.high
    assert estimate.high < 100.0
    # One run (SUMO's driver's single score): the value alone, no spread.
    assert intervals.iqm([0.985]) == intervals.Interval(0.985, 0.985, 0.985)


def test_intervals_are_reproducible():
    runs = [0.97, 0.98, 0.99, 0.985, 0.975]
    assert intervals.iqm(runs) == intervals.iqm(runs)
    assert intervals.difference(runs, runs[::-1]) == intervals.difference(runs, runs[::-1])


def test_a_row_whose_every_run_beats_the_others_is_ahead():
    better = [0.990, 0.995, 0.991, 0.992, 0.998]
    worse = [0.970, 0.980, 0.975, 0.960, 0.985]
    gap = intervals.difference(better, worse)
    assert gap.point > 0 and gap.excludes_zero()
    assert intervals.improvement(better, worse).point == pytest.approx(1.0)
    # Lower is better (collisions): the same runs read the other way round.
    assert intervals.improvement(better, worse, higher_is_better=False).point == pytest.approx(0.0)
    # Overlapping runs are not ahead.
    assert not intervals.difference([0.98, 0.99, 0.97], [0.985, 0.975, 0.99]).excludes_zero()


def test_ties_count_half():
    assert intervals.improvement([1.0, 1.0], [1.0, 1.0]).point == pytest.approx(0.5)


def test_performance_profile_counts_runs_above_each_threshold():
    profile = intervals.performance_profile({"a": [0.90, 0.95, 0.99]}, np.array([0.8, 0.92, 0.99]))["a"]
    np.testing.assert_allclose(profile[0], [1.0, 2 / 3, 0.0])
    assert (profile[1] <= profile[0]).all() and (profile[0] <= profile[2]).all()


def test_no_runs_is_an_error():
    with pytest.raises(ValueError, match="at least one run"):
        intervals.iqm([])


def test_the_resampling_agrees_with_rliables_definitions():
    """The vectorised resampling computes rliable's own aggregates: on the original runs (a resample
    that draws each run once) they give rliable's point estimates."""
    from rliable import metrics

    x = np.array([0.97, 0.98, 0.99, 0.985, 0.975, 0.99])
    y = np.array([0.96, 0.99, 0.97, 0.98, 0.97])
    assert intervals._iqm_of_rows(x[None, :])[0] == pytest.approx(metrics.aggregate_iqm(x.reshape(-1, 1)))
    assert intervals._improvement_of_rows(x[None, :], y[None, :])[0] == pytest.approx(
        metrics.probability_of_improvement(x.reshape(-1, 1), y.reshape(-1, 1))
    )
