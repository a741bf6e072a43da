"""Reads a sweep file (TOML) and turns it into cells, one lans-train run directory each.

A sweep file::

    name = "point_mass"                 # optional: job name (default: the file's stem)
    root = "runs/point_mass"            # run directories go to ROOT/<task>/<method>/seed-<k>
    methods = ["lans", "gru_sac"]       # lans | gru_sac | dae | gauss
    seeds = [1, 2]
    renewal = "gamma"                   # optional: lans-train --renewal for every task

    [budget]
    rollouts = 60                       # lans-train --rollouts
    grad_steps = 50                     # optional: lans-train --grad-steps

    [set]                               # optional: lans-train --set key=value for every task
    eval_every = 250

    [tasks."point-mass"]                # one table per task (may be empty)
    renewal = "gamma"                   # optional: overrides the global renewal
    [tasks."point-mass".set]            # optional: overrides the global [set] for this task
    lans_c = 0.5

    phases = [["lans"], ["gru_sac"]]    # optional: run the cells in these groups of methods, phase by phase;
                                        # within a phase seed by seed, then task, then method (every method
                                        # in exactly one phase). Without it: task, method, seed.
    results = "results/point_mass"     # optional: finished cells are copied to RESULTS/runs/<cell> and
                                        # RESULTS/status.md lists every cell; a cell finished there under
                                        # the same configuration counts as done (see cellrun)

    [evaluate]                          # optional: lans-train evaluate on each finished cell
    omegas = [0.39, 0.3, 0.2, 0.1, 0.05]
    sync = true
    episodes = 16

    [diagnose]                          # optional: lans-train diagnose on each finished cell
    what = "curvature"                  # curvature | prop2 | both
    observations = 1000

    [slurm]                             # optional: settings of --backend slurm
    time = "04:00:00"                   # sbatch --time of one array task
    cpus_per_task = 2
    max_parallel = 4                    # the M of --array=0-N%M
    grace = 120                         # seconds before the time limit to checkpoint and requeue
    partition = "cpu"                   # optional
    sbatch = ["--mem=4G"]               # optional: further #SBATCH lines

Relative roots are taken from the current directory (as lans-train's --out is).
"""

from __future__ import annotations

import dataclasses
import pathlib
import re
import tomllib

from . import schema

# The program's own lists (lans-train --config-schema): the choices of its `env` and `method` keys.
KNOWN_TASKS = schema.choices("env")
KNOWN_METHODS = schema.choices("method")
# Keys lans-train treats as flags of their own; a sweep names them elsewhere.
RESERVED_SET_KEYS = {"env": "the [tasks] table", "method": "methods", "seed": "seeds",
                     "renewal": "renewal", "rollouts": "[budget] rollouts",
                     "grad_steps_per_rollout": "[budget] grad_steps"}
DIAGNOSE_WHAT = ("curvature", "prop2", "both")


class SweepError(ValueError):
    """A sweep file that cannot be used; the message names the file, the key and the value."""


@dataclasses.dataclass(frozen=True)
class Cell:
    """One run directory of a sweep and the lans-train arguments that make it."""
    task: str
    method: str
    seed: int
    dir: pathlib.Path
    train_args: tuple[str, ...]
    result_dir: pathlib.Path | None = None  # RESULTS/runs/<cell>, when the sweep has `results`

    @property
    def name(self) -> str:
        """`task/method/seed-k`, the cell's path below the root."""
        return f"{self.task}/{self.method}/seed-{self.seed}"


@dataclasses.dataclass(frozen=True)
class Evaluate:
    """The [evaluate] table: arguments of `lans-train evaluate`."""
    omegas: tuple[float, ...]
    sync: bool
    episodes: int

    def args(self, run_dir: pathlib.Path) -> list[str]:
        """lans-train arguments evaluating `run_dir`."""
        out = ["evaluate", "--run", str(run_dir), "--episodes", str(self.episodes)]
        if self.omegas:
            out += ["--omega", ",".join(_num(w) for w in self.omegas)]
        if self.sync:
            out.append("--sync")
        return out


@dataclasses.dataclass(frozen=True)
class Diagnose:
    """The [diagnose] table: arguments of `lans-train diagnose`."""
    what: str
    observations: int

    def args(self, run_dir: pathlib.Path) -> list[str]:
        """lans-train arguments diagnosing `run_dir`."""
        return ["diagnose", "--run", str(run_dir), "--what", self.what,
                "--observations", str(self.observations)]


@dataclasses.dataclass(frozen=True)
class SlurmSettings:
    """The [slurm] table."""
    time: str = "04:00:00"
    cpus_per_task: int = 2
    max_parallel: int = 4
    grace: int = 120
    partition: str | None = None
    sbatch: tuple[str, ...] = ()


@dataclasses.dataclass(frozen=True)
class Sweep:
    """A validated sweep file."""
    path: pathlib.Path
    name: str
    root: pathlib.Path
    cells: tuple[Cell, ...]
    evaluate: Evaluate | None
    diagnose: Diagnose | None
    slurm: SlurmSettings
    results: pathlib.Path | None = None
    phases: tuple[tuple[str, ...], ...] | None = None  # the file's `phases`, when it has them


def _num(x) -> str:
    """A TOML number as lans-train reads it (shortest round-trip form)."""
    return repr(x) if isinstance(x, float) else str(x)


class _Reader:
    """Type-checked access to one table of the file, naming the file and the dotted key on error."""

    def __init__(self, path: pathlib.Path, table: dict, prefix: str = ""):
        self.path, self.table, self.prefix = path, table, prefix

    def fail(self, key: str, problem: str):
        raise SweepError(f"{self.path}: `{self.prefix}{key}` {problem}")

    def check_keys(self, allowed):
        for key in self.table:
            if key not in allowed:
                self.fail(key, f"is not a known key here; known: {', '.join(allowed)}")

    def get(self, key, kind, required=False, default=None):
        if key not in self.table:
            if required:
                self.fail(key, "is required")
            return default
        value = self.table[key]
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if isinstance(value, bool) and bool not in kinds:
            self.fail(key, f"= {value!r} must be a {_kind_names(kinds)}")
        if not isinstance(value, kinds):
            self.fail(key, f"= {value!r} must be a {_kind_names(kinds)}")
        return value

    def sub(self, key, required=False):
        value = self.get(key, dict, required=required)
        return None if value is None else _Reader(self.path, value, f"{self.prefix}{key}.")


def _kind_names(kinds) -> str:
    names = {str: "string", int: "integer", float: "number", bool: "boolean", list: "list", dict: "table"}
    return " or ".join(names.get(k, k.__name__) for k in kinds)


def _set_args(reader: _Reader | None) -> list[str]:
    """`--set key=value` arguments of a [set] table."""
    if reader is None:
        return []
    out = []
    for key, value in reader.table.items():
        if key in RESERVED_SET_KEYS:
            reader.fail(key, f"cannot be set here; use {RESERVED_SET_KEYS[key]}")
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", key):
            reader.fail(key, "is not a lans-train hyperparameter name")
        reader.get(key, (int, float, str))
        # Refused here, before any cell runs, as lans-train would refuse it in every cell.
        why = schema.problem(key, value)
        if why:
            reader.fail(key, why)
        out += ["--set", f"{key}={_num(value)}"]
    return out


def _renewal(reader: _Reader, default):
    value = reader.get("renewal", str, default=default)
    if value is not None and not value.strip():
        reader.fail("renewal", "must not be empty")
    return value


def load(path, root_override=None) -> Sweep:
    """Reads and validates the sweep file `path`; `root_override` replaces its `root`."""
    path = pathlib.Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as e:
        raise SweepError(f"{path}: cannot be read ({e.strerror})") from None
    except tomllib.TOMLDecodeError as e:
        raise SweepError(f"{path}: is not valid TOML ({e})") from None
    top = _Reader(path, data)
    top.check_keys(["name", "root", "methods", "seeds", "renewal", "phases", "results", "budget", "set",
                    "tasks", "evaluate", "diagnose", "slurm"])
    name = top.get("name", str, default=path.stem)
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        top.fail("name", f"= {name!r} may only hold letters, digits, '_', '.' and '-'")
    root = root_override if root_override is not None else top.get("root", str, required=True)
    root = pathlib.Path(root)

    methods = top.get("methods", list, required=True)
    if not methods:
        top.fail("methods", "must name at least one method")
    for m in methods:
        if m not in KNOWN_METHODS:
            top.fail("methods", f"holds {m!r}, not a method; known: {', '.join(KNOWN_METHODS)}")
    if len(set(methods)) != len(methods):
        top.fail("methods", f"= {methods!r} names a method twice")
    seeds = top.get("seeds", list, required=True)
    if not seeds:
        top.fail("seeds", "must hold at least one seed")
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            top.fail("seeds", f"holds {s!r}; seeds are non-negative integers")
    if len(set(seeds)) != len(seeds):
        top.fail("seeds", f"= {seeds!r} names a seed twice")

    phases = _phases(top, methods)
    results = top.get("results", str)
    if results is not None and not results.strip():
        top.fail("results", "must not be empty")
    results = pathlib.Path(results) if results is not None else None

    budget = top.sub("budget", required=True)
    budget.check_keys(["rollouts", "grad_steps"])
    rollouts = budget.get("rollouts", int, required=True)
    if rollouts < 1:
        budget.fail("rollouts", f"= {rollouts} must be at least 1")
    grad_steps = budget.get("grad_steps", int)
    if grad_steps is not None and grad_steps < 0:
        budget.fail("grad_steps", f"= {grad_steps} must not be negative")

    global_renewal = _renewal(top, None)
    global_set = _set_args(top.sub("set"))
    tasks = top.sub("tasks", required=True)
    if not tasks.table:
        tasks.fail("", "must hold at least one task table, e.g. [tasks.\"point-mass\"]")

    per_task = {}
    for task in tasks.table:
        if task not in KNOWN_TASKS:
            tasks.fail(task, f"is not a task; known: {', '.join(KNOWN_TASKS)}")
        t = tasks.sub(task)
        t.check_keys(["renewal", "set"])
        per_task[task] = (_renewal(t, global_renewal), global_set + _set_args(t.sub("set")))

    def cell(task, method, seed):
        renewal, task_set = per_task[task]
        name = pathlib.Path(task) / method / f"seed-{seed}"
        run_dir = root / name
        args = ["--env", task, "--method", method, "--seed", str(seed), "--out", str(run_dir),
                "--rollouts", str(rollouts)]
        if grad_steps is not None:
            args += ["--grad-steps", str(grad_steps)]
        if renewal is not None:
            args += ["--renewal", renewal]
        args += task_set + ["--quiet"]
        return Cell(task, method, seed, run_dir, tuple(args), results / "runs" / name if results else None)

    if phases is None:
        cells = [cell(t, m, s) for t in per_task for m in methods for s in seeds]
    else:
        cells = [cell(t, m, s) for phase in phases for s in seeds for t in per_task for m in phase]

    return Sweep(path, name, root, tuple(cells), _evaluate(top.sub("evaluate")),
                 _diagnose(top.sub("diagnose")), _slurm(top.sub("slurm")), results,
                 tuple(tuple(p) for p in phases) if phases is not None else None)


def _phases(top: _Reader, methods: list[str]) -> list[list[str]] | None:
    """The `phases` list: groups of the file's methods, each method in exactly one."""
    phases = top.get("phases", list)
    if phases is None:
        return None
    seen = []
    for phase in phases:
        if not isinstance(phase, list) or not phase:
            top.fail("phases", f"holds {phase!r}; each phase is a non-empty list of methods")
        for m in phase:
            if m not in methods:
                top.fail("phases", f"holds {m!r}, which `methods` does not list")
            if m in seen:
                top.fail("phases", f"names {m!r} twice")
            seen.append(m)
    missing = [m for m in methods if m not in seen]
    if missing:
        top.fail("phases", f"leaves out {', '.join(map(repr, missing))}; every method runs in one phase")
    return phases


def _evaluate(r: _Reader | None) -> Evaluate | None:
    if r is None:
        return None
    r.check_keys(["omegas", "sync", "episodes"])
    omegas = r.get("omegas", list, default=[])
    for w in omegas:
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not 0 < w <= 1:
            r.fail("omegas", f"holds {w!r}; each omega is a number in (0, 1]")
    sync = r.get("sync", bool, default=False)
    if not omegas and not sync:
        r.fail("omegas", "is empty and sync is false: nothing to evaluate")
    episodes = r.get("episodes", int, default=16)
    if episodes < 1:
        r.fail("episodes", f"= {episodes} must be at least 1")
    return Evaluate(tuple(omegas), sync, episodes)


def _diagnose(r: _Reader | None) -> Diagnose | None:
    if r is None:
        return None
    r.check_keys(["what", "observations"])
    what = r.get("what", str, default="curvature")
    if what not in DIAGNOSE_WHAT:
        r.fail("what", f"= {what!r} is unknown; known: {', '.join(DIAGNOSE_WHAT)}")
    observations = r.get("observations", int, default=1000)
    if observations < 1:
        r.fail("observations", f"= {observations} must be at least 1")
    return Diagnose(what, observations)


def _slurm(r: _Reader | None) -> SlurmSettings:
    if r is None:
        return SlurmSettings()
    r.check_keys(["time", "cpus_per_task", "max_parallel", "grace", "partition", "sbatch"])
    d = SlurmSettings()
    time = r.get("time", str, default=d.time)
    if not re.fullmatch(r"(\d+-)?\d+(:\d\d){0,2}", time):
        r.fail("time", f"= {time!r} is not a Slurm time (e.g. \"04:00:00\", \"1-00:00:00\", \"30\")")
    ints = {}
    for key, low in (("cpus_per_task", 1), ("max_parallel", 1), ("grace", 0)):
        ints[key] = r.get(key, int, default=getattr(d, key))
        if ints[key] < low:
            r.fail(key, f"= {ints[key]} must be at least {low}")
    partition = r.get("partition", str)
    extra = r.get("sbatch", list, default=[])
    for line in extra:
        if not isinstance(line, str) or not line.startswith("--") or "\n" in line:
            r.fail("sbatch", f"holds {line!r}; each entry is one sbatch option such as \"--mem=4G\"")
    return SlurmSettings(time, ints["cpus_per_task"], ints["max_parallel"], ints["grace"], partition,
                         tuple(extra))
