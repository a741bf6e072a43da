"""Reads one lans-train run directory and decides whether it is finished.

A run is *done* when the last row of metrics.csv has `rollouts` equal to config.txt's `rollouts`
(lans-train evaluates after the last rollout). It is *partial* when checkpoint/ or metrics.csv
exists but it is not done, and *not started* when neither exists. A directory whose config.txt is
missing (lans-train could not resume it) or whose config.txt or metrics.csv cannot be parsed is
*corrupt*; `RunDir.problem` says why. This reads committed copies too, which hold no checkpoint; the
sweep asks `lans-train status` about the run directories it trains in (cellrun.train_status).

metrics.csv's columns are the schema's `metrics_columns` (`lans-train --config-schema`, schema.py), and
the diagnostics are diagnostics.json's numbers when the directory has one (read_diagnostics).
"""

from __future__ import annotations

import collections
import csv
import dataclasses
import json
import math
import pathlib
import re

from . import schema

# lans-train's metrics.csv header, from the schema the program prints; every lans-train so far, the
# pinned binary of a running study included, writes these columns.
METRICS_COLUMNS = schema.metrics_columns()
ROBUSTNESS_COLUMNS = ("kind", "omega", "mean", "std", "stderr", "episodes")
# What lans-train diagnose writes beside diagnostics.txt (lans::run::diagnostics_format, version).
DIAGNOSTICS_FORMAT, DIAGNOSTICS_VERSION = "lans-diagnostics", 1
# The text's lines, read only for a directory without diagnostics.json: diagnosed by a lans-train older
# than diagnostics.json (results/ holds many such committed copies, and a study may run a pinned older
# binary). Six significant digits, where the JSON has every digit.
DIAGNOSTICS_HEAD = re.compile(r"^diagnostics of (.*), (\d+) observations")
CURVATURE_RE = re.compile(
    r"^curvature \(Sec\. 5\.3\): mean \|\|Hessian of tanh\(mu\) w\.r\.t\. the (\w+)\|\|_F = (\S+) "
    r"\(std (\S+), stderr (\S+), h = (\S+)\)\s*$", re.M)

DONE, PARTIAL, NOT_STARTED, CORRUPT = "done", "partial", "not started", "corrupt"


class RunDirError(ValueError):
    """A file of a run directory that cannot be parsed; the message names the file and the line."""


def read_config(path: pathlib.Path) -> dict[str, str]:
    """config.txt as a dict of its `key = value` lines."""
    out = {}
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        key, eq, value = line.partition("=")
        if not eq or not key.strip():
            raise RunDirError(f"{path}:{n}: expected `key = value`, got {line!r}")
        out[key.strip()] = value.strip()
    for key in ("env", "method", "seed", "rollouts"):
        if key not in out:
            raise RunDirError(f"{path}: has no `{key}` line")
    try:
        int(out["rollouts"])
        int(out["seed"])
    except ValueError:
        raise RunDirError(f"{path}: rollouts = {out['rollouts']!r} or seed = {out['seed']!r} "
                          "is not an integer") from None
    return out


def read_metrics(path: pathlib.Path) -> list[dict[str, float]]:
    """metrics.csv as a list of rows (column -> number); the header must be lans-train's."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or tuple(rows[0]) != METRICS_COLUMNS:
        raise RunDirError(f"{path}: header is {rows[0] if rows else 'missing'}, expected "
                          f"{','.join(METRICS_COLUMNS)}")
    out = []
    for n, row in enumerate(rows[1:], 2):
        if len(row) != len(METRICS_COLUMNS):
            raise RunDirError(f"{path}:{n}: {len(row)} fields, expected {len(METRICS_COLUMNS)}")
        try:
            out.append({c: float(v) for c, v in zip(METRICS_COLUMNS, row)})
        except ValueError:
            raise RunDirError(f"{path}:{n}: a field is not a number: {','.join(row)}") from None
    return out


def _json_diagnostics(path: pathlib.Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise RunDirError(f"{path}: is not JSON ({e})") from None
    if not isinstance(data, dict) or data.get("format") != DIAGNOSTICS_FORMAT:
        raise RunDirError(f"{path}: format is {data.get('format') if isinstance(data, dict) else data!r}, "
                          f"expected {DIAGNOSTICS_FORMAT!r}")
    if data.get("version") != DIAGNOSTICS_VERSION:
        raise RunDirError(f"{path}: version {data.get('version')!r}; these tools read version {DIAGNOSTICS_VERSION}")
    if not isinstance(data.get("observations"), int):
        raise RunDirError(f"{path}: observations = {data.get('observations')!r} is not an integer")
    curvature = data.get("curvature")
    if curvature is not None and not isinstance(curvature, dict):
        raise RunDirError(f"{path}: curvature = {curvature!r} is neither an object nor null")
    if curvature is not None:
        values = {}
        for key in ("mean", "std", "stderr", "h"):
            v = curvature.get(key, "absent")
            if v is None:  # lans-train writes a non-finite number as null
                v = math.nan
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                raise RunDirError(f"{path}: curvature.{key} = {v!r} is not a number")
            values[key] = float(v)
        curvature = {"coords": curvature.get("coords"), **values}
    return {"source": path.name, "observations": data["observations"], "curvature": curvature,
            "prop2": data.get("prop2")}


def _text_diagnostics(path: pathlib.Path) -> dict:
    text = path.read_text()
    head = DIAGNOSTICS_HEAD.match(text)
    m = CURVATURE_RE.search(text)
    curvature = None
    if m is not None:
        try:
            mean, std, se, h = (float(m.group(i)) for i in range(2, 6))
        except ValueError:
            raise RunDirError(f"{path}: curvature line has a field that is not a number") from None
        curvature = {"coords": m.group(1), "mean": mean, "std": std, "stderr": se, "h": h}
    return {"source": path.name, "observations": int(head.group(2)) if head else None, "curvature": curvature,
            "prop2": None}


def read_diagnostics(run_dir) -> dict | None:
    """The diagnosis of `run_dir` (lans-train diagnose): observations (None for a text without its
    first line), curvature (coords, mean, std, stderr, h; None when not asked for), prop2
    (diagnostics.json's object; None when not asked for, or from text) and source (the file read).
    From diagnostics.json when the directory has one; else, for a directory diagnosed before lans-train
    wrote it, parsed from diagnostics.txt. None without either; RunDirError naming the file when the one
    read is malformed."""
    run_dir = pathlib.Path(run_dir)
    if (run_dir / "diagnostics.json").exists():
        return _json_diagnostics(run_dir / "diagnostics.json")
    if (run_dir / "diagnostics.txt").exists():
        return _text_diagnostics(run_dir / "diagnostics.txt")
    return None


def read_curvature(path: pathlib.Path) -> dict[str, float] | None:
    """The curvature (coords, mean, std, stderr, h) of the diagnosis whose diagnostics.txt is `path`:
    read_diagnostics of its directory. None if it has none."""
    d = read_diagnostics(pathlib.Path(path).parent)
    return d["curvature"] if d else None


def read_robustness(path: pathlib.Path) -> list[dict]:
    """robustness.csv rows: kind ('omega' or 'sync'), omega, mean, std, stderr, episodes."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or tuple(rows[0]) != ROBUSTNESS_COLUMNS:
        raise RunDirError(f"{path}: header is {rows[0] if rows else 'missing'}, expected "
                          f"{','.join(ROBUSTNESS_COLUMNS)}")
    out = []
    for n, row in enumerate(rows[1:], 2):
        if len(row) != len(ROBUSTNESS_COLUMNS) or row[0] not in ("omega", "sync"):
            raise RunDirError(f"{path}:{n}: expected kind (omega|sync) and 5 numbers, got {','.join(row)}")
        try:
            values = [float(v) for v in row[1:]]
        except ValueError:
            raise RunDirError(f"{path}:{n}: a field is not a number: {','.join(row)}") from None
        out.append(dict(zip(ROBUSTNESS_COLUMNS, [row[0]] + values)))
    return out


@dataclasses.dataclass
class RunDir:
    """What a run directory holds; `state` is done / partial / not started / corrupt."""
    path: pathlib.Path
    state: str
    problem: str = ""
    config: dict[str, str] | None = None
    metrics: list[dict[str, float]] | None = None

    @property
    def last(self) -> dict[str, float] | None:
        """The last metrics row, if any."""
        return self.metrics[-1] if self.metrics else None

    def config_without_seed(self) -> tuple:
        """The configuration minus the seed: runs that differ only in it belong together."""
        return tuple(sorted((k, v) for k, v in (self.config or {}).items() if k != "seed"))


def inspect(path) -> RunDir:
    """Reads the run directory `path` and decides its state."""
    path = pathlib.Path(path)
    conf, csv_path, ckpt = path / "config.txt", path / "metrics.csv", path / "checkpoint" / "state.bin"
    if not (ckpt.exists() or csv_path.exists() or conf.exists()):
        return RunDir(path, NOT_STARTED)
    if not conf.exists():
        return RunDir(path, CORRUPT, "config.txt is missing")
    try:
        config = read_config(conf)
    except (RunDirError, OSError, UnicodeDecodeError) as e:
        return RunDir(path, CORRUPT, f"config.txt: {e}")
    if not csv_path.exists():
        state = PARTIAL if ckpt.exists() else CORRUPT
        return RunDir(path, state, "metrics.csv is missing", config)
    try:
        metrics = read_metrics(csv_path)
    except (RunDirError, OSError, UnicodeDecodeError) as e:
        return RunDir(path, CORRUPT, str(e), config)
    if metrics and not all(math.isfinite(metrics[-1][c]) or c.startswith("eval_return")
                           for c in METRICS_COLUMNS):
        return RunDir(path, CORRUPT, f"{csv_path}: last row holds a non-finite counter", config, metrics)
    target = int(config["rollouts"])
    if metrics and int(metrics[-1]["rollouts"]) == target:
        return RunDir(path, DONE, "", config, metrics)
    reached = int(metrics[-1]["rollouts"]) if metrics else 0
    return RunDir(path, PARTIAL, f"last evaluation at rollout {reached} of {target}", config, metrics)


def best_row(metrics: list[dict[str, float]]) -> dict[str, float]:
    """The row with the largest evaluation return after the untrained one (the first on ties)."""
    rows = metrics[1:] or metrics
    return max(rows, key=lambda r: r["eval_return_mean"])


# How many of a run's last evaluations stand for its final return: one evaluation averages 16 episodes
# of one policy snapshot and moves by more than the methods differ; at lans-train's eval_every of 1,024
# gradient steps, five are the last 5,120 gradient steps of a 96-rollout run.
LAST_K = 5


def last_evaluations(metrics: list[dict[str, float]], k: int = LAST_K) -> list[dict[str, float]]:
    """The last k rows after the untrained one (all of them when there are fewer; none without any)."""
    return metrics[1:][-k:]


def last_k_mean(metrics: list[dict[str, float]], k: int = LAST_K) -> float:
    """The mean evaluation return of last_evaluations(metrics, k); NaN without an evaluation after the
    untrained one."""
    rows = last_evaluations(metrics, k)
    return math.fsum(r["eval_return_mean"] for r in rows) / len(rows) if rows else math.nan


def eval_episodes(run: RunDir) -> int:
    """config.txt's eval_episodes, the episodes each evaluation averages; RunDirError unless a positive
    integer."""
    value = (run.config or {}).get("eval_episodes")
    try:
        episodes = int(value)
    except (TypeError, ValueError):
        episodes = 0
    if episodes < 1:
        raise RunDirError(f"{run.path / 'config.txt'}: eval_episodes = {value!r} is not a positive integer "
                          "(the episodes each evaluation averages)")
    return episodes


def regularized_beta(x: float, a: float, b: float) -> float:
    """The regularized incomplete beta function I_x(a, b), by the continued fraction of Numerical
    Recipes (6.4) evaluated with the modified Lentz method, in whichever of x and 1 − x it converges
    fast for; accurate to about 1e-14 for the a, b of Student's t and F at a handful of seeds."""
    if not 0.0 <= x <= 1.0:
        raise ValueError(f"regularized_beta: x = {x} is outside [0, 1]")
    if x == 0.0 or x == 1.0:
        return x
    log_front = (math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x))
    if x > (a + 1) / (a + b + 2):
        return 1.0 - math.exp(log_front) * _beta_fraction(1.0 - x, b, a) / b
    return math.exp(log_front) * _beta_fraction(x, a, b) / a


def _beta_fraction(x: float, a: float, b: float) -> float:
    tiny, eps = 1e-300, 1e-16
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 1000):
        for num in (m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
                    -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + num / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < eps:
            break
    return h


def beta_quantile(p: float, a: float, b: float) -> float:
    """The x in [0, 1] with I_x(a, b) = p: Newton's method on regularized_beta, kept inside a bracket
    that bisection narrows whenever a Newton step would leave it."""
    if not 0.0 <= p <= 1.0:
        raise ValueError(f"beta_quantile: p = {p} is outside [0, 1]")
    if p in (0.0, 1.0):
        return p
    lo, hi = 0.0, 1.0
    x = a / (a + b)
    log_norm = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
    for _ in range(200):
        f = regularized_beta(x, a, b) - p
        if f == 0.0:
            return x
        if f < 0:
            lo = x
        else:
            hi = x
        density = math.exp(log_norm + (a - 1) * math.log(x) + (b - 1) * math.log1p(-x))
        step = f / density if density > 0 and math.isfinite(density) else math.inf
        new = x - step
        if not lo < new < hi:
            new = 0.5 * (lo + hi)
        if abs(new - x) <= 1e-15 * max(x, 1e-300) or hi - lo <= 1e-16 * max(x, 1e-300):
            return new
        x = new
    return x


def t_cdf(t: float, nu: float) -> float:
    """Student's t distribution function for nu > 0 degrees of freedom (nu need not be an integer:
    Welch–Satterthwaite's are not), from the incomplete beta function."""
    if nu <= 0 or math.isnan(t):
        return math.nan
    if math.isinf(t):
        return 1.0 if t > 0 else 0.0
    tail = 0.5 * regularized_beta(nu / (nu + t * t), nu / 2, 0.5)
    return 1.0 - tail if t > 0 else tail


def t_quantile(p: float, nu: float) -> float:
    """Student's t quantile at probability p for nu > 0 degrees of freedom. One, two and four degrees
    of freedom have closed forms (Hill 1970); any other nu inverts the incomplete beta function, to
    about 1e-12. A series around the normal quantile (Cornish–Fisher) is not enough at a few seeds:
    at 95% two-sided it gives 11.30 for one degree of freedom (exactly 12.71) and 4.27 for two (4.30)."""
    if not 0.0 < p < 1.0:
        raise ValueError(f"t_quantile: p = {p} is outside (0, 1)")
    if not nu > 0:
        raise ValueError(f"t_quantile: nu = {nu} degrees of freedom")
    if p == 0.5:
        return 0.0
    if p < 0.5:
        return -t_quantile(1.0 - p, nu)
    if nu == 1:
        return math.tan(math.pi * (p - 0.5))
    if nu == 2:
        return (2 * p - 1) / math.sqrt(2 * p * (1 - p))
    if nu == 4:
        alpha = 4 * p * (1 - p)
        q = math.cos(math.acos(math.sqrt(alpha)) / 3) / math.sqrt(alpha)
        return 2 * math.sqrt(q - 1)
    # P(T > t) = I_z(nu/2, 1/2) / 2 with z = nu / (nu + t²).
    z = beta_quantile(2 * (1 - p), nu / 2, 0.5)
    return math.sqrt(nu * (1 - z) / z)


def left_untrained(run: RunDir, alpha: float = 0.05) -> bool:
    """Whether one of a run's K evaluations after the untrained one beats the untrained return by more than
    their episodes can explain: Welch's t, (m − m₀) / √((s² + s₀²) / (n − 1)) with n the run's
    eval_episodes and s, s₀ the evaluations' episode spreads (eval_return_std, divisor n), above Student's
    t quantile at 1 − α/K on the Welch–Satterthwaite degrees of freedom. So a run whose policy is no
    better than its untrained one passes with probability at most α (Bonferroni over the K evaluations):
    the run did something its initial policy does not. With one episode an evaluation has no spread to
    test against, and no run counts as having left."""
    metrics = run.metrics or []
    if len(metrics) < 2:
        return False
    n = eval_episodes(run)
    if n < 2:
        return False
    first, later = metrics[0], metrics[1:]
    p = 1 - alpha / len(later)
    for r in later:
        gap = r["eval_return_mean"] - first["eval_return_mean"]
        v, v0 = r["eval_return_std"] ** 2, first["eval_return_std"] ** 2
        if not (math.isfinite(gap) and math.isfinite(v + v0)) or gap <= 0:
            continue
        if v + v0 == 0:
            return True  # every episode of both returned the same: any gain is the policy's
        nu = (n - 1) * (v + v0) ** 2 / (v * v + v0 * v0)
        if gap / math.sqrt((v + v0) / (n - 1)) > t_quantile(p, nu):
            return True
    return False



def find_run_dirs(root) -> list[pathlib.Path]:
    """Every directory below `root` (itself included) holding config.txt or metrics.csv, sorted."""
    root = pathlib.Path(root)
    found = {p.parent for name in ("config.txt", "metrics.csv") for p in root.rglob(name)}
    found |= {p.parent.parent for p in root.rglob("checkpoint/state.bin")}
    return sorted(p for p in found if not any(part.startswith(".") for part in p.relative_to(root).parts))


def split_by_common_config(runs: list[RunDir]) -> tuple[list[RunDir], list[tuple[RunDir, list[str]]]]:
    """Runs that share the configuration (without the seed) most of them have, and the others, each
    with the keys in which it differs from that configuration (ties broken by the sorted configuration)."""
    configs = collections.Counter(r.config_without_seed() for r in runs)
    common = max(sorted(configs), key=lambda c: configs[c])
    ref = dict(common)
    keep, excluded = [], []
    for r in runs:
        if r.config_without_seed() == common:
            keep.append(r)
        else:
            diff = sorted(k for k in (set(ref) | set(r.config)) - {"seed"} if ref.get(k) != r.config.get(k))
            excluded.append((r, diff))
    return keep, excluded
