"""Results' statistics, one convention for every table (rliable).

A training run is the unit: its score is its mean over the evaluation episodes, and every run of a
table is evaluated on the same traffic seeds, so a difference between two methods is paired by
traffic seed and an episode's own difficulty cancels in it. A row shows the interquartile mean (IQM)
of its runs' scores with a 95 % stratified-bootstrap confidence interval over runs (the training
seeds' variance; the traffic seeds are fixed, rliable's default); a comparison shows the difference
of two rows' IQMs and the probability of improvement (that a run of one beats a run of the other),
each with its interval. "Ahead" means the difference's interval excludes 0. SUMO's driver has no
training seeds: one score, and the interval of a difference against it is the other row's alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from rliable import library, metrics
from scipy import stats

REPS = 2000  # bootstrap resamples
CONFIDENCE = 0.95
SEED = 0  # the bootstrap's own seed: the same runs give the same interval, byte for byte
# rliable's definitions give every point estimate; the resampling is done here, vectorised over the
# REPS resamples: rliable's own bootstrap (arch's, one Python call per resample) took 1.7 s for one
# IQM interval and 7 s for one probability of improvement, and its two-sample form did not repeat
# its draws under a fixed random_state. With one task per table, its stratified bootstrap is this
# one: each row's runs drawn with replacement. tests/test_intervals.py checks the two agree.


@dataclass(frozen=True)
class Interval:
    point: float
    low: float
    high: float

    def excludes_zero(self) -> bool:
        return self.low > 0 or self.high < 0

    def cell(self, scale: float = 1.0, digits: int = 2, signed: bool = False) -> str:
        """'point [low, high]', each times `scale`."""
        sign = "+" if signed else ""
        point, low, high = (scale * v for v in (self.point, self.low, self.high))
        return f"{point:{sign}.{digits}f} [{low:{sign}.{digits}f}, {high:{sign}.{digits}f}]"


def _runs(scores: Sequence[float]) -> np.ndarray:
    """rliable's score matrix: one row per run, one task (the table's regime)."""
    values = np.asarray(scores, dtype=float).reshape(-1, 1)
    if len(values) == 0 or not np.isfinite(values).all():
        raise ValueError(f"an interval needs at least one run and finite scores, got {list(scores)}")
    return values


def _resampled(runs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """[REPS, n]: the n runs drawn with replacement, REPS times."""
    values = runs[:, 0]
    return values[rng.integers(0, len(values), size=(REPS, len(values)))]


def _interval(point: float, resampled: np.ndarray) -> Interval:
    """The point estimate with the percentile interval of its resampled values."""
    tail = 100 * (1 - CONFIDENCE) / 2
    low, high = np.percentile(resampled, [tail, 100 - tail])
    return Interval(float(point), float(low), float(high))


def _iqm_of_rows(samples: np.ndarray) -> np.ndarray:
    """rliable's aggregate_iqm (scipy's 25 % trimmed mean) of each resample."""
    return stats.trim_mean(samples, proportiontocut=0.25, axis=1)


def _improvement_of_rows(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """rliable's probability_of_improvement (the Mann-Whitney U over n m) of each pair of resamples."""
    wins = (x[:, :, None] > y[:, None, :]).mean(axis=(1, 2))
    ties = (x[:, :, None] == y[:, None, :]).mean(axis=(1, 2))
    return wins + 0.5 * ties


def iqm(scores: Sequence[float]) -> Interval:
    """The IQM of the runs' scores and its 95 % stratified-bootstrap interval over runs."""
    runs = _runs(scores)
    rng = np.random.default_rng(SEED)
    return _interval(metrics.aggregate_iqm(runs), _iqm_of_rows(_resampled(runs, rng)))


def difference(x: Sequence[float], y: Sequence[float]) -> Interval:
    """IQM(x) - IQM(y), each row's runs resampled on their own."""
    runs_x, runs_y = _runs(x), _runs(y)
    rng = np.random.default_rng(SEED)
    resampled = _iqm_of_rows(_resampled(runs_x, rng)) - _iqm_of_rows(_resampled(runs_y, rng))
    return _interval(metrics.aggregate_iqm(runs_x) - metrics.aggregate_iqm(runs_y), resampled)


def improvement(x: Sequence[float], y: Sequence[float], higher_is_better: bool = True) -> Interval:
    """P(a run of x scores better than a run of y), ties counting half (rliable's Mann-Whitney form)."""
    sign = 1.0 if higher_is_better else -1.0
    runs_x, runs_y = sign * _runs(x), sign * _runs(y)
    rng = np.random.default_rng(SEED)
    resampled = _improvement_of_rows(_resampled(runs_x, rng), _resampled(runs_y, rng))
    return _interval(metrics.probability_of_improvement(runs_x, runs_y), resampled)


def performance_profile(scores: dict[str, Sequence[float]], thresholds: np.ndarray) -> dict[str, np.ndarray]:
    """The fraction of each row's runs that score above each threshold (rliable's score
    distribution), with its interval: [3, len(thresholds)] per row (the profile, its low, its high)."""
    tail = 100 * (1 - CONFIDENCE) / 2
    profiles = {}
    for name, values in scores.items():
        runs = _runs(values)
        resampled = _resampled(runs, np.random.default_rng(SEED))
        above = (resampled[:, :, None] > thresholds[None, None, :]).mean(axis=1)  # [REPS, thresholds]
        low, high = np.percentile(above, [tail, 100 - tail], axis=0)
        profiles[name] = np.vstack([library.score_distributions(runs, thresholds), low, high])
    return profiles


def over_episodes(values: np.ndarray, rng: np.random.Generator) -> tuple[float, float, float]:
    """The mean of per-episode values (a paired difference, or one run's measure) and its 95 %
    percentile-bootstrap interval over the episodes: the convention where an arm has one run.
    Non-finite values are left out; `rng` is the caller's, so a table's draws follow one seed."""
    values = values[np.isfinite(values)]
    if not values.size:
        return (float("nan"),) * 3
    means = rng.choice(values, (REPS, values.size)).mean(axis=1)
    tail = 100 * (1 - CONFIDENCE) / 2
    return float(values.mean()), float(np.percentile(means, tail)), float(np.percentile(means, 100 - tail))
