"""Synthetic lans-train run directories for the tools' tests (fixed seeds, written the way lans-train
writes them), and small independent readers the tests recompute with."""

import csv
import math
import os
import pathlib
import random
import statistics
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE.parents[1]
SWEEP = str(SOURCE / "scripts" / "lans-sweep")
REPORT = str(SOURCE / "scripts" / "lans-report")
COMPARE = str(SOURCE / "scripts" / "lans-compare")
PYTHON = "/usr/bin/python3"
HEADER = ("env_frames,learning_frames,grad_steps,rollouts,eval_return_mean,eval_return_std,critic_loss,"
          "actor_loss,alpha,wall_time_s")


def lans_train() -> str:
    """The lans-train under test (LANS_TRAIN), failing loudly when it is not given."""
    path = os.environ.get("LANS_TRAIN")
    if not path or not os.access(path, os.X_OK):
        raise RuntimeError("LANS_TRAIN must name the lans-train program (ctest passes it)")
    return path


def run(argv, **kw) -> subprocess.CompletedProcess:
    """Runs a tool with Debian's interpreter, capturing text output."""
    return subprocess.run([PYTHON, "-B", *argv], capture_output=True, text=True, timeout=kw.pop("timeout", 120), **kw)


def write_run(d, env="async-hopper", method="lans", seed=1, rollouts=8, evals_every=2, grad_steps=10,
              finished=True, rng_seed=0, extra=None, curvature=None, robustness=None):
    """A run directory: config.txt, metrics.csv (one row per evaluation, the first untrained; the last at
    `rollouts` when finished), checkpoint/state.bin, and optionally diagnostics.txt and robustness.csv.
    Returns the evaluation returns written."""
    d = pathlib.Path(d)
    d.mkdir(parents=True)
    rng = random.Random(rng_seed)
    cfg = {"env": env, "method": method, "seed": seed, "renewal": "gamma", "gamma": "0.98999999999999999",
           "rollouts": rollouts, "grad_steps_per_rollout": grad_steps, "eval_every": grad_steps * evals_every,
           "eval_episodes": 16,
           "lans_c": "0.5"}
    cfg.update(extra or {})
    (d / "config.txt").write_text("".join(f"{k} = {v}\n" for k, v in cfg.items()))
    last = rollouts if finished else rollouts - evals_every
    returns = []
    lines = [HEADER]
    for r in range(0, last + 1, evals_every):
        ret = rng.uniform(-500, 3000)
        returns.append(float(f"{ret:.9g}"))
        lines.append(f"{r * 100},{r * grad_steps * 512},{r * grad_steps},{r},{ret:.9g},{rng.uniform(0, 50):.9g},"
                     f"{rng.uniform(0, 5):.9g},{rng.uniform(-3, 0):.9g},{rng.uniform(0, 1):.9g},{r * 0.5:.3f}")
    (d / "metrics.csv").write_text("\n".join(lines) + "\n")
    (d / "checkpoint").mkdir()
    (d / "checkpoint" / "state.bin").write_bytes(b"synthetic")
    if curvature is not None:
        (d / "diagnostics.txt").write_text(
            f"diagnostics of {d} (rollout {rollouts}, 80 gradient steps), 1000 observations\n"
            f"curvature (Sec. 5.3): mean ||Hessian of tanh(mu) w.r.t. the values||_F = {curvature:.6g} "
            f"(std 0.1, stderr 0.003, h = 0.0185814)\n")
    if robustness is not None:
        rows = ["kind,omega,mean,std,stderr,episodes"]
        for omega, mean in robustness:
            kind = "sync" if omega == 1 else "omega"
            rows.append(f"{kind},{omega},{mean:.9g},{abs(mean) * 0.1:.9g},{abs(mean) * 0.025:.9g},16")
        (d / "robustness.csv").write_text("\n".join(rows) + "\n")
    return returns


def read_csv(path) -> list[dict]:
    """A CSV as a list of dicts (csv module)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def final_return(run_dir) -> float:
    """The eval_return_mean of metrics.csv's last row, read with the csv module."""
    return float(read_csv(pathlib.Path(run_dir) / "metrics.csv")[-1]["eval_return_mean"])


def last_k_mean(run_dir, k=5) -> float:
    """The mean eval_return_mean of the last k metrics.csv rows after the first (the untrained one)."""
    rows = read_csv(pathlib.Path(run_dir) / "metrics.csv")[1:][-k:]
    return sum(float(r["eval_return_mean"]) for r in rows) / len(rows)


def t_cdf(x, nu):
    """Student's t distribution function by Simpson's rule on its density over [0, |x|], with enough
    intervals for the heavy tails of one or two degrees of freedom."""
    c = math.exp(math.lgamma((nu + 1) / 2) - math.lgamma(nu / 2)) / math.sqrt(nu * math.pi)
    a = abs(x)
    m = 2000 * max(1, math.ceil(a / 4))
    h = a / m

    def f(t):
        return c * (1 + t * t / nu) ** (-(nu + 1) / 2)

    half = h / 3 * (f(0) + f(a) + sum((4 if k % 2 else 2) * f(k * h) for k in range(1, m)))
    return 0.5 + half if x >= 0 else 0.5 - half


def t_quantile(p, nu):
    """The t quantile by bisection on t_cdf (another method than the tool's incomplete beta function)."""
    lo, hi = 0.0, 1.0
    while t_cdf(hi, nu) < p:
        lo, hi = hi, hi * 2
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if t_cdf(mid, nu) < p else (lo, mid)
    return 0.5 * (lo + hi)


def welch(xs, ys):
    """(difference, low, high, degrees of freedom) of Welch's 95% interval, with the statistics module
    and t_quantile."""
    vx, vy = statistics.variance(xs) / len(xs), statistics.variance(ys) / len(ys)
    df = (vx + vy) ** 2 / (vx ** 2 / (len(xs) - 1) + vy ** 2 / (len(ys) - 1))
    diff = statistics.fmean(xs) - statistics.fmean(ys)
    half = t_quantile(0.975, df) * math.sqrt(vx + vy)
    return diff, diff - half, diff + half, df


def mask_permutation_p(xs, ys):
    """The exact two-sided permutation p by walking every bit mask of the pooled values with len(xs) bits
    set (another enumeration than the tool's, with fractions instead of floats)."""
    from fractions import Fraction
    pooled = [Fraction(v) for v in list(xs) + list(ys)]
    n, m = len(xs), len(ys)
    observed = abs(sum(pooled[:n]) / n - sum(pooled[n:]) / m)
    extreme = total = 0
    for mask in range(1 << (n + m)):
        if bin(mask).count("1") != n:
            continue
        a = [v for i, v in enumerate(pooled) if mask >> i & 1]
        b = [v for i, v in enumerate(pooled) if not mask >> i & 1]
        total += 1
        extreme += abs(sum(a) / n - sum(b) / m) >= observed
    return extreme / total


def spread_mask_p(xs, ys):
    """The permutation p of the log ratio of spreads by walking every bit mask (another enumeration than
    the tool's): deviations from each group's mean, S² = (sum of squares) / (size − 1) of each side."""
    dev = [x - statistics.fmean(xs) for x in xs] + [y - statistics.fmean(ys) for y in ys]
    n, m = len(xs), len(ys)

    def stat(a, b):
        sa, sb = sum(v * v for v in a) / (n - 1), sum(v * v for v in b) / (m - 1)
        return math.inf if sa == 0 or sb == 0 else abs(math.log(sa / sb))

    observed = stat(dev[:n], dev[n:])
    extreme = total = 0
    for mask in range(1 << (n + m)):
        if bin(mask).count("1") != n:
            continue
        total += 1
        a = [v for i, v in enumerate(dev) if mask >> i & 1]
        b = [v for i, v in enumerate(dev) if not mask >> i & 1]
        extreme += stat(a, b) >= observed * (1 - 1e-12)
    return extreme / total


def left_untrained(run_dir):
    """Whether any evaluation after the first beats the first by Welch's t above its 1 − 0.05/K point (K such
    evaluations, each over config.txt's eval_episodes n; the spreads in metrics.csv have divisor n)."""
    rows = read_csv(pathlib.Path(run_dir) / "metrics.csv")
    config = dict(line.split(" = ", 1) for line in (pathlib.Path(run_dir) / "config.txt").read_text().splitlines())
    n = int(config["eval_episodes"])
    m0, v0 = float(rows[0]["eval_return_mean"]), float(rows[0]["eval_return_std"]) ** 2
    for r in rows[1:]:
        gap, v = float(r["eval_return_mean"]) - m0, float(r["eval_return_std"]) ** 2
        if gap > 0 and (v + v0 == 0 or t_cdf(gap / ((v + v0) / (n - 1)) ** 0.5,
                                             (n - 1) * (v + v0) ** 2 / (v * v + v0 * v0)) > 1 - 0.05 / (len(rows) - 1)):
            return True
    return False


def png_stats(path):
    """(height, width, number of distinct colours, fraction of pixels near each given RGB) of a PNG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import numpy as np
    img = mpimg.imread(str(path))[..., :3]
    flat = (img.reshape(-1, 3) * 255).round().astype(int)
    colours = len(np.unique(flat, axis=0))
    return img.shape[0], img.shape[1], colours, flat


def fraction_near(flat, rgb, tol=40) -> float:
    """Fraction of pixels within `tol` (per channel) of the colour `rgb`."""
    import numpy as np
    return float(np.mean(np.all(np.abs(flat - np.array(rgb)) <= tol, axis=1)))


if __name__ == "__main__":
    sys.exit("synth.py is a helper module of the tools' tests")
