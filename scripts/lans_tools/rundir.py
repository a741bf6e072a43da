"""Reads one lans-train run directory and decides whether it is finished.

A run is *done* when the last row of metrics.csv has `rollouts` equal to config.txt's `rollouts`
(lans-train evaluates after the last rollout). It is *partial* when checkpoint/ or metrics.csv
exists but it is not done, and *not started* when neither exists. A directory whose config.txt is
missing (lans-train could not resume it) or whose config.txt or metrics.csv cannot be parsed is
*corrupt*; `RunDir.problem` says why.
"""

from __future__ import annotations

import collections
import csv
import dataclasses
import math
import pathlib
import re
import statistics

METRICS_COLUMNS = ("env_frames", "learning_frames", "grad_steps", "rollouts", "eval_return_mean",
                   "eval_return_std", "critic_loss", "actor_loss", "alpha", "wall_time_s")
ROBUSTNESS_COLUMNS = ("kind", "omega", "mean", "std", "stderr", "episodes")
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


def read_curvature(path: pathlib.Path) -> dict[str, float] | None:
    """The curvature line of diagnostics.txt (mean, std, stderr, h), or None if it has none."""
    m = CURVATURE_RE.search(path.read_text())
    if m is None:
        return None
    try:
        mean, std, se, h = (float(m.group(i)) for i in range(2, 6))
    except ValueError:
        raise RunDirError(f"{path}: curvature line has a field that is not a number") from None
    return {"coords": m.group(1), "mean": mean, "std": std, "stderr": se, "h": h}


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


def t_quantile(p: float, nu: float) -> float:
    """Student's t quantile at probability p for nu degrees of freedom, by the Cornish–Fisher expansion
    around the normal quantile (Abramowitz & Stegun 26.7.5, four terms). Up to p = 0.998 it is within
    5e-5 of the exact quantile for nu >= 15 (Welch's degrees of freedom with App. B's 16 episodes), 3e-4
    for nu >= 10 and 1e-2 for nu >= 5."""
    x = statistics.NormalDist().inv_cdf(p)
    g1 = (x ** 3 + x) / 4
    g2 = (5 * x ** 5 + 16 * x ** 3 + 3 * x) / 96
    g3 = (3 * x ** 7 + 19 * x ** 5 + 17 * x ** 3 - 15 * x) / 384
    g4 = (79 * x ** 9 + 776 * x ** 7 + 1482 * x ** 5 - 1920 * x ** 3 - 945 * x) / 92160
    return x + g1 / nu + g2 / nu ** 2 + g3 / nu ** 3 + g4 / nu ** 4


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
