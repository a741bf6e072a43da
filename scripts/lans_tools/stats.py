"""Statistics over seeds: mean, standard deviation, a seeded bootstrap interval, the interquartile mean,
an exact permutation test and an interval for a ratio of standard deviations."""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy import stats as scipy_stats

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


PERMUTATION_EXACT_LIMIT = 200_000  # splits enumerated at most (10 seeds a side: 184,756)
PERMUTATION_RESAMPLES = 100_000     # random splits beyond it


def permutation_p(xs, ys, exact_limit=PERMUTATION_EXACT_LIMIT, resamples=PERMUTATION_RESAMPLES,
                  seed=BOOTSTRAP_SEED) -> float:
    """Two-sided permutation test of mean(xs) - mean(ys): the fraction of the ways to split the pooled
    values into groups of len(xs) and len(ys) whose difference of means is at least as far from 0 as the
    observed one. Every split is enumerated while there are at most `exact_limit` of them (C(n + m, n):
    20 for three seeds a side); beyond that, `resamples` random splits (numpy's default_rng(seed)) give
    (1 + extreme) / (1 + resamples), the usual Monte-Carlo p that never reaches 0. Either way the same
    values give the same p."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    n, m = len(xs), len(ys)
    if n == 0 or m == 0:
        raise ValueError(f"permutation_p: both groups need a value (got {n} and {m})")
    pooled = np.concatenate([xs, ys])
    total = pooled.sum()
    observed = abs(xs.mean() - ys.mean())
    # Splits that tie the observed difference count as extreme; the tolerance absorbs the rounding of
    # the sums, not any real difference (it scales with the largest value).
    tol = 1e-9 * max(1.0, float(np.abs(pooled).max()))
    if math.comb(n + m, n) > exact_limit:
        rng = np.random.default_rng(seed)
        a = np.array([pooled[rng.permutation(n + m)[:n]].sum() for _ in range(resamples)])
        extreme = int(np.sum(np.abs(a / n - (total - a) / m) >= observed - tol))
        return (1 + extreme) / (1 + resamples)
    extreme = splits = 0
    for idx in itertools.combinations(range(n + m), n):
        a = pooled[list(idx)].sum()
        splits += 1
        extreme += abs(a / n - (total - a) / m) >= observed - tol
    return extreme / splits


def permutation_p_floor(n: int, m: int) -> float:
    """The smallest p permutation_p can give with n and m values, whatever they are: a complete separation
    of the groups is one split in C(n + m, n), and with n = m its mirror is as extreme. It is 1/3 for two
    seeds a side, 0.1 for three and 0.008 for the paper's five."""
    if n < 1 or m < 1:
        raise ValueError(f"permutation_p_floor: both groups need a value (got {n} and {m})")
    return (2 if n == m else 1) / math.comb(n + m, n)


def std_ratio_ci(xs, ys, level=0.95) -> tuple[float, float, float]:
    """std(xs) / std(ys) (sample standard deviations) and its interval from the F distribution: for
    normally distributed values, (s_x² / s_y²) / (σ_x² / σ_y²) ~ F(n - 1, m - 1), so σ_x / σ_y lies in
    [r / sqrt(F_hi), r / sqrt(F_lo)] with F_lo, F_hi its (1 - level)/2 and (1 + level)/2 quantiles.
    NaN for fewer than two values on a side or a zero std(ys). With three values a side F(2, 2)'s
    quantiles are 1/39 and 39, so the interval is [r / 6.24, 6.24 r]."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    if len(xs) < 2 or len(ys) < 2:
        return math.nan, math.nan, math.nan
    sx, sy = float(np.std(xs, ddof=1)), float(np.std(ys, ddof=1))
    if sy == 0.0:
        return math.nan, math.nan, math.nan
    r = sx / sy
    lo_q, hi_q = scipy_stats.f.ppf([(1 - level) / 2, (1 + level) / 2], len(xs) - 1, len(ys) - 1)
    return r, r / math.sqrt(hi_q), r / math.sqrt(lo_q)
