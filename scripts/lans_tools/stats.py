"""Statistics over seeds: mean, standard deviation, Student t intervals of a mean and of a difference
(Welch), a seeded bootstrap, the interquartile mean, exact permutation tests of a difference of means
and of a ratio of spreads, and an F interval for a ratio of standard deviations.

The distribution functions are rundir's (the incomplete beta function and what follows from it), so the
report needs numpy but not scipy."""

from __future__ import annotations

import itertools
import math

import numpy as np

from .rundir import beta_quantile, t_quantile

BOOTSTRAP_SEED = 20240917  # fixed: the same runs give the same interval
BOOTSTRAP_RESAMPLES = 10000
# A percentile bootstrap of a mean over n seeds draws from only C(2n - 1, n) distinct resamples. At three
# seeds the resample that draws the smallest seed three times has probability 1/27 > 2.5%, and so has the
# largest: the 95% interval is the range of the seeds, not an interval of the mean. At four it is still
# close to the range; from five seeds on (126 distinct resamples) it is shown, beside the t interval.
BOOTSTRAP_MIN_SEEDS = 5
# The interquartile mean drops floor(n/4) seeds at each end: below four seeds it drops none and is the
# mean, so it is shown from four seeds on.
IQM_MIN_SEEDS = 4


def mean(xs) -> float:
    """Arithmetic mean."""
    return float(np.mean(np.asarray(xs, dtype=float)))


def std(xs) -> float:
    """Sample standard deviation (n - 1 in the denominator); NaN for a single value."""
    xs = np.asarray(xs, dtype=float)
    return float(np.std(xs, ddof=1)) if len(xs) > 1 else math.nan


def t_interval(xs, level=0.95) -> tuple[float, float]:
    """Student's t interval of the mean: mean ± t_{(1 + level)/2, n - 1} s / √n, for normally distributed
    values exact at any n ≥ 2 (at n = 2, one degree of freedom, it is ±12.71 standard errors); NaN for
    one value."""
    xs = np.asarray(xs, dtype=float)
    n = len(xs)
    if n < 2:
        return math.nan, math.nan
    half = t_quantile((1 + level) / 2, n - 1) * float(np.std(xs, ddof=1)) / math.sqrt(n)
    m = float(xs.mean())
    return m - half, m + half


def welch(xs, ys, level=0.95) -> dict:
    """mean(xs) − mean(ys) with Welch's t interval: difference ± t_{(1 + level)/2, ν} SE, with
    SE² = s_x²/n + s_y²/m and the Welch–Satterthwaite degrees of freedom
    ν = SE⁴ / ((s_x²/n)² / (n − 1) + (s_y²/m)² / (m − 1)). `half_width` is t SE: the smallest difference
    of means whose interval, at these spreads, leaves out 0. NaN with fewer than two values a side; with
    no spread at all the interval is the difference itself (and ν is NaN)."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    n, m = len(xs), len(ys)
    diff = float(xs.mean() - ys.mean()) if n and m else math.nan
    out = {"difference": diff, "low": math.nan, "high": math.nan, "df": math.nan, "half_width": math.nan}
    if n < 2 or m < 2:
        return out
    vx, vy = float(np.var(xs, ddof=1)) / n, float(np.var(ys, ddof=1)) / m
    se2 = vx + vy
    if se2 == 0.0:
        return dict(out, low=diff, high=diff, half_width=0.0)
    df = se2 ** 2 / (vx ** 2 / (n - 1) + vy ** 2 / (m - 1))
    half = t_quantile((1 + level) / 2, df) * math.sqrt(se2)
    return dict(out, low=diff - half, high=diff + half, df=df, half_width=half)


def bootstrap_ci(xs, level=0.95, resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean: resample the seeds with replacement `resamples`
    times (numpy's default_rng(seed)), take the (1 - level)/2 and (1 + level)/2 quantiles (linear
    interpolation) of the resampled means. Fewer than two seeds give no interval (nan, nan): a single
    value resampled says nothing of the spread."""
    xs = np.asarray(xs, dtype=float)
    if len(xs) < 2:
        return math.nan, math.nan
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
    replacement on their own (a stratified bootstrap, as rliable does), `resamples` times. With fewer
    than two seeds in a group the interval is (nan, nan): resampling one run is no estimate of its spread."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    if min(len(xs), len(ys)) < 2:
        return float(xs.mean() - ys.mean()), math.nan, math.nan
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
    own (rliable's stratified bootstrap). With three seeds a side it can take only a few values; with
    fewer than two seeds in a group there is no interval (nan, nan)."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    if min(len(xs), len(ys)) < 2:
        return math.nan, math.nan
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


def _split_p(pooled: np.ndarray, n: int, statistic, observed: float, exact_limit: int, resamples: int,
             seed: int) -> float:
    """The fraction of the splits of `pooled` into its first n and the other values (relabelled) whose
    statistic(indices of the first group) is at least `observed`: every split while there are at most
    `exact_limit`, else `resamples` random ones as (1 + extreme) / (1 + resamples). Values within a
    relative 1e-9 of `observed` count as extreme: that absorbs the rounding of sums, not a real gap."""
    total = len(pooled)
    tol = 1e-9 * max(1.0, abs(observed)) if math.isfinite(observed) else 0.0
    if math.comb(total, n) > exact_limit:
        rng = np.random.default_rng(seed)
        extreme = sum(statistic(rng.permutation(total)[:n]) >= observed - tol for _ in range(resamples))
        return (1 + int(extreme)) / (1 + resamples)
    extreme = splits = 0
    for idx in itertools.combinations(range(total), n):
        splits += 1
        extreme += statistic(np.array(idx)) >= observed - tol
    return extreme / splits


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
    # The tolerance scales with the largest value, the size of the sums' rounding.
    scale = max(1.0, float(np.abs(pooled).max()))

    def statistic(idx):
        a = pooled[idx].sum()
        return abs(a / n - (total - a) / m) / scale

    return _split_p(pooled, n, statistic, abs(xs.mean() - ys.mean()) / scale, exact_limit, resamples, seed)


def permutation_p_floor(n: int, m: int) -> float:
    """The smallest p permutation_p can give with n and m values, whatever they are: a complete separation
    of the groups is one split in C(n + m, n), and with n = m its mirror is as extreme. It is 1/3 for two
    seeds a side, 0.1 for three and 0.008 for the paper's five."""
    if n < 1 or m < 1:
        raise ValueError(f"permutation_p_floor: both groups need a value (got {n} and {m})")
    return (2 if n == m else 1) / math.comb(n + m, n)


def spread_permutation_p(xs, ys, exact_limit=PERMUTATION_EXACT_LIMIT, resamples=PERMUTATION_RESAMPLES,
                         seed=BOOTSTRAP_SEED) -> float:
    """Two-sided permutation test of the ratio of spreads, which assumes no distribution: each value is
    replaced by its deviation from its own group's mean (so a difference of means does not pass for a
    difference of spreads), and over every split of the pooled deviations into groups of len(xs) and
    len(ys) the statistic |log(S_a / S_b)|, S² = (sum of the group's squared deviations) / (size − 1),
    is compared with the observed |log(std(xs) / std(ys))|. Deviations from an estimated mean are only
    nearly exchangeable, so the test is approximate, but it does not lean on normal returns as the F
    interval does. With n = m a split and its mirror give the same statistic, so the smallest p is
    permutation_p_floor(n, m): 0.1 for three seeds a side. NaN below two values a side or with no spread
    at all."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    n, m = len(xs), len(ys)
    if n < 2 or m < 2:
        return math.nan
    sq = np.concatenate([xs - xs.mean(), ys - ys.mean()]) ** 2
    total = float(sq.sum())
    if total == 0.0:
        return math.nan

    def statistic(idx):
        a = float(sq[idx].sum())
        b = total - a
        if a <= 0.0 or b <= 0.0:
            return math.inf
        return abs(math.log((a / (n - 1)) / (b / (m - 1))))

    observed = statistic(np.arange(n))
    if not math.isfinite(observed):
        return math.nan
    return _split_p(sq, n, statistic, observed, exact_limit, resamples, seed)


def f_quantile(p: float, d1: float, d2: float) -> float:
    """The F(d1, d2) quantile at p: P(F ≤ x) = I_z(d1/2, d2/2) with z = d1 x / (d1 x + d2)."""
    z = beta_quantile(p, d1 / 2, d2 / 2)
    return d2 * z / (d1 * (1 - z)) if z < 1 else math.inf


def std_ratio_ci(xs, ys, level=0.95) -> tuple[float, float, float]:
    """std(xs) / std(ys) (sample standard deviations) and its interval from the F distribution: for
    normally distributed values, (s_x² / s_y²) / (σ_x² / σ_y²) ~ F(n - 1, m - 1), so σ_x / σ_y lies in
    [r / sqrt(F_hi), r / sqrt(F_lo)] with F_lo, F_hi its (1 - level)/2 and (1 + level)/2 quantiles.
    NaN for fewer than two values on a side or a zero std(ys). With three values a side F(2, 2)'s
    quantiles are 1/39 and 39, so the interval is [r / 6.24, 6.24 r]. Only as good as the normality
    it assumes: spread_permutation_p does without."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    if len(xs) < 2 or len(ys) < 2:
        return math.nan, math.nan, math.nan
    sx, sy = float(np.std(xs, ddof=1)), float(np.std(ys, ddof=1))
    if sy == 0.0:
        return math.nan, math.nan, math.nan
    r = sx / sy
    lo_q = f_quantile((1 - level) / 2, len(xs) - 1, len(ys) - 1)
    hi_q = f_quantile((1 + level) / 2, len(xs) - 1, len(ys) - 1)
    return r, r / math.sqrt(hi_q), r / math.sqrt(lo_q)
