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


def difference_ci(xs, ys, level=0.95, resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED) -> tuple[float, float, float]:
    """mean(xs) - mean(ys) and its percentile bootstrap interval: each group's seeds are resampled with
    replacement on their own (a stratified bootstrap, as rliable does), `resamples` times."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    rng = np.random.default_rng(seed)
    dx = xs[rng.integers(0, len(xs), size=(resamples, len(xs)))].mean(axis=1)
    dy = ys[rng.integers(0, len(ys), size=(resamples, len(ys)))].mean(axis=1)
    lo, hi = np.quantile(dx - dy, [(1 - level) / 2, (1 + level) / 2])
    return float(xs.mean() - ys.mean()), float(lo), float(hi)


def probability_of_improvement(xs, ys) -> float:
    """P(X > Y) over all pairs of a run of X and a run of Y, ties counting one half: the Mann-Whitney U
    statistic divided by n m (rliable's probability of improvement for one task)."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    greater = (xs[:, None] > ys[None, :]).sum()
    ties = (xs[:, None] == ys[None, :]).sum()
    return float((greater + 0.5 * ties) / (len(xs) * len(ys)))


def probability_of_improvement_ci(xs, ys, level=0.95, resamples=BOOTSTRAP_RESAMPLES,
                                  seed=BOOTSTRAP_SEED) -> tuple[float, float]:
    """Percentile bootstrap interval of probability_of_improvement, resampling each group's seeds on their
    own (rliable's stratified bootstrap). With three seeds a side it can take only a few values."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    rng = np.random.default_rng(seed)
    bx = xs[rng.integers(0, len(xs), size=(resamples, len(xs)))]
    by = ys[rng.integers(0, len(ys), size=(resamples, len(ys)))]
    greater = (bx[:, :, None] > by[:, None, :]).sum(axis=(1, 2))
    ties = (bx[:, :, None] == by[:, None, :]).sum(axis=(1, 2))
    pois = (greater + 0.5 * ties) / (len(xs) * len(ys))
    lo, hi = np.quantile(pois, [(1 - level) / 2, (1 + level) / 2])
    return float(lo), float(hi)
