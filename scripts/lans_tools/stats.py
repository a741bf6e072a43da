"""Statistics over seeds: mean, standard deviation, a seeded bootstrap interval, the interquartile mean."""

from __future__ import annotations

import math

import numpy as np

BOOTSTRAP_SEED = 20240917  # fixed: the same runs give the same interval
BOOTSTRAP_RESAMPLES = 10000


def mean(xs) -> float:
    """Arithmetic mean."""
    return float(np.mean(np.asarray(xs, dtype=float)))


def std(xs) -> float:
    """Sample standard deviation (n - 1 in the denominator); NaN for a single value."""
    xs = np.asarray(xs, dtype=float)
    return float(np.std(xs, ddof=1)) if len(xs) > 1 else math.nan


def bootstrap_ci(xs, level=0.95, resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean: resample the seeds with replacement `resamples`
    times (numpy's default_rng(seed)), take the (1 - level)/2 and (1 + level)/2 quantiles (linear
    interpolation) of the resampled means."""
    xs = np.asarray(xs, dtype=float)
    rng = np.random.default_rng(seed)
    means = xs[rng.integers(0, len(xs), size=(resamples, len(xs)))].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - level) / 2, (1 + level) / 2])
    return float(lo), float(hi)


def iqm(xs) -> float:
    """Interquartile mean: the mean after dropping floor(n/4) values at each end of the sorted values
    (scipy's trim_mean(x, 0.25)); with fewer than four seeds it is the mean."""
    xs = np.sort(np.asarray(xs, dtype=float))
    k = len(xs) // 4
    return float(np.mean(xs[k:len(xs) - k]))
