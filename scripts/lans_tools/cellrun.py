"""What one cell still needs, and running one of its lans-train steps with logs in the cell directory.

A cell's steps are `train` (until done), then `evaluate` (if the sweep has [evaluate] and
robustness.csv is missing) and `diagnose` (if it has [diagnose] and diagnostics.txt is missing).
Whether training is done, and whether a train step resumes the cell's checkpoint, is what `lans-train
status --json` says of the cell's directory (`train_status`): the library's own rerun plan. For a
lans-train older than `status`, or a directory it refuses, the files decide as before (metrics.csv's
last row, checkpoint/state.bin).

Logs: each step appends its stdout and stderr to `<cell>/lans-train.stdout.log` and
`<cell>/lans-train.stderr.log`, after a `==== <time> <step>: <command>` line. lans-train refuses to
start a fresh run in a non-empty directory, so a step that starts a cell from scratch writes its logs to
`ROOT/.lans-sweep/staging/<cell>.{stdout,stderr}.log` first and moves them into the cell when it ends
(or, if it was killed, when the next step of that cell starts). A cell directory without
checkpoint/state.bin holds a run that died before its first checkpoint; its config.txt, metrics.csv
and partial checkpoint/ are removed so that lans-train starts it again (nothing of it could be
resumed).

A failed step (an exit status other than 0 and 75) leaves `ROOT/.lans-sweep/failed/<cell>.<step>.txt`
naming the step, the status and the log; a later successful run of that step removes it.

Committed results (a sweep with `results`): once a cell has all its steps, its config.txt, metrics.csv,
robustness.csv, diagnostics.txt and diagnostics.json are copied to RESULTS/runs/<cell> (`collect`),
which is committed.
A cell whose copy there is *finished* (training done, and the evaluation and diagnosis the sweep asks
for present with the sweep's omegas, episodes and observations) and whose config.txt agrees with every
setting the sweep file gives (env, method, seed, rollouts, gradient steps, renewal, each [set] key)
needs no step, wherever its run directory is: a new machine with only the repository does not redo it.
A copy whose config.txt disagrees is a *conflict*: `check_committed` names the cell, the key and both
values, and the sweep refuses to run until the copy is moved away or the file is fixed.
"""

from __future__ import annotations

import datetime
import json
import os
import pathlib
import shutil
import shlex
import signal
import subprocess

from . import rundir
from .sweepfile import Cell, Sweep

STOPPED = 75  # lans-train's exit status after SIGTERM/SIGINT: checkpointed, resume later
STORAGE = 74  # lans-train's exit status for a storage failure (full disk, I/O error): fix it, then rerun
LOG_NAMES = ("lans-train.stdout.log", "lans-train.stderr.log")
# What a run that died before its first checkpoint may leave (lans-train's own temporaries too).
DISPOSABLE = {"config.txt", "metrics.csv", "config.txt.tmp", "metrics.csv.tmp", "checkpoint", *LOG_NAMES}
RESULT_FILES = ("config.txt", "metrics.csv", "robustness.csv", "diagnostics.txt", "diagnostics.json")
# lans-train flags and the config.txt keys they set.
FLAG_KEYS = {"--env": "env", "--method": "method", "--seed": "seed", "--rollouts": "rollouts",
             "--grad-steps": "grad_steps_per_rollout", "--renewal": "renewal"}
DIAGNOSTICS_HEAD = rundir.DIAGNOSTICS_HEAD
STATE = pathlib.Path("checkpoint") / "state.bin"  # present once a run has a checkpoint to resume
STATUS_FORMAT, STATUS_VERSION = "lans-status", 1  # what `lans-train status --json` prints


def train_status(lans_train: str | None, directory: pathlib.Path) -> dict | None:
    """What `lans-train status --run DIRECTORY --json` prints: the state (done / partial / restart /
    fresh), the rollouts, the checkpoint's counters; or, for a directory it refuses, its `error` and
    `exit_status`. None without a lans-train, for a directory that does not exist yet, and for a
    lans-train older than `status` (such as the pinned binary of a study started before it), which
    prints no such object: the caller then reads the files itself."""
    if not lans_train or not directory.is_dir():
        return None
    try:
        done = subprocess.run([lans_train, "status", "--run", str(directory), "--json"], capture_output=True,
                              text=True, stdin=subprocess.DEVNULL, timeout=120)
        data = json.loads(done.stdout)
    except (OSError, subprocess.TimeoutExpired, json.JSONDecodeError):
        return None
    if not isinstance(data, dict) or (data.get("format"), data.get("version")) != (STATUS_FORMAT, STATUS_VERSION):
        return None
    return data


def train_done(cell: Cell, run: rundir.RunDir | None = None, lans_train: str | None = None) -> bool:
    """Whether the cell's training is finished: lans-train status's `done` (its checkpoint holds every
    rollout, no gradient step pending) where lans-train answers; else metrics.csv's last row at
    config.txt's rollouts (rundir.inspect), the rule for a lans-train older than `status` and for
    committed copies, which have no checkpoint."""
    status = train_status(lans_train, cell.dir)
    if status is not None and "state" in status:
        return status["state"] == "done"
    # A study's pinned lans-train may predate `status`, and it must go on finishing its cells.
    return (run or rundir.inspect(cell.dir)).state == rundir.DONE


def resumes(cell: Cell, lans_train: str | None = None) -> bool:
    """Whether a train step of `cell` resumes a checkpoint (lans-train status: partial or done) rather
    than start from scratch. Where lans-train cannot say (older than `status`, or a directory it refuses
    for the sweep's own logs beside no checkpoint), a checkpoint is what lans-train resumes: state.bin."""
    status = train_status(lans_train, cell.dir)
    if status is not None and "state" in status:
        return status["state"] in ("partial", "done")
    # lans-train refuses a directory holding the sweep's logs beside no checkpoint, and a pinned older
    # binary has no `status`: lans-train's plan resumes exactly when checkpoint/state.bin is there.
    return (cell.dir / STATE).exists()


def state_dir(sweep: Sweep) -> pathlib.Path:
    """ROOT/.lans-sweep: the sweep's own bookkeeping (failure records, staged logs, Slurm files)."""
    return sweep.root / ".lans-sweep"


def failure_file(sweep: Sweep, cell: Cell, step: str) -> pathlib.Path:
    """Where a failed `step` of `cell` is recorded."""
    return state_dir(sweep) / "failed" / f"{cell.name}.{step}.txt"


def staged_logs(sweep: Sweep, cell: Cell) -> list[pathlib.Path]:
    """The staging paths of the cell's two logs."""
    base = state_dir(sweep) / "staging" / cell.name
    return [base.with_name(f"{base.name}.{n.split('.')[1]}.log") for n in LOG_NAMES]


def expected_config(cell: Cell) -> dict[str, str]:
    """The config.txt values the sweep file fixes for `cell` (from its lans-train arguments)."""
    out, args, i = {}, cell.train_args, 0
    while i < len(args):
        if args[i] in FLAG_KEYS and i + 1 < len(args):
            out[FLAG_KEYS[args[i]]] = args[i + 1]
        elif args[i] == "--set" and i + 1 < len(args):
            key, _, value = args[i + 1].partition("=")
            out[key] = value
        i += 2 if args[i] in FLAG_KEYS or args[i] == "--set" else 1
    return out


def same_value(a: str, b: str) -> bool:
    """Equal as numbers when both are numbers (config.txt writes 0.1 as 0.10000000000000001), else as text."""
    try:
        return float(a) == float(b)
    except ValueError:
        return a.strip() == b.strip()


def config_conflicts(cell: Cell, config: dict[str, str]) -> list[str]:
    """`key = value` disagreements between a config.txt and what the sweep file gives for `cell`."""
    return [f"{k} = {config[k] if k in config else '(absent)'} where the sweep file gives {v}"
            for k, v in expected_config(cell).items() if k not in config or not same_value(config[k], v)]


def _robustness_matches(sweep: Sweep, path: pathlib.Path) -> bool:
    try:
        rows = rundir.read_robustness(path)
    except (rundir.RunDirError, OSError, UnicodeDecodeError):
        return False
    got = {(r["kind"], r["omega"]) for r in rows}
    want = {("omega", float(w)) for w in sweep.evaluate.omegas} | ({("sync", 1.0)} if sweep.evaluate.sync else set())
    return want <= got and all(int(r["episodes"]) == sweep.evaluate.episodes for r in rows)


def _diagnostics_match(sweep: Sweep, run_dir: pathlib.Path) -> bool:
    if not (run_dir / "diagnostics.txt").exists():
        return False
    try:
        diagnosis = rundir.read_diagnostics(run_dir)
    except (rundir.RunDirError, OSError, UnicodeDecodeError):
        return False
    if diagnosis is None or diagnosis["observations"] != sweep.diagnose.observations:
        return False
    return diagnosis["curvature"] is not None or sweep.diagnose.what == "prop2"


def committed_state(sweep: Sweep, cell: Cell) -> tuple[str, str]:
    """("", "") without a committed copy, else ("finished" | "incomplete" | "conflict", why)."""
    if cell.result_dir is None or not (cell.result_dir / "config.txt").exists():
        return "", ""
    run = rundir.inspect(cell.result_dir)
    if run.config is None:
        return "conflict", f"{cell.result_dir}: {run.problem}"
    conflicts = config_conflicts(cell, run.config)
    if conflicts:
        return "conflict", f"{cell.result_dir / 'config.txt'}: " + "; ".join(conflicts)
    if run.state != rundir.DONE:
        return "incomplete", f"{cell.result_dir}: {run.problem or run.state}"
    if sweep.evaluate and not _robustness_matches(sweep, cell.result_dir / "robustness.csv"):
        return "incomplete", f"{cell.result_dir}: robustness.csv is missing or lacks the sweep's omegas/episodes"
    if sweep.diagnose and not _diagnostics_match(sweep, cell.result_dir):
        return "incomplete", f"{cell.result_dir}: diagnostics.txt is missing or not the sweep's diagnosis"
    return "finished", str(cell.result_dir)


def check_committed(sweep: Sweep) -> list[str]:
    """The conflicts among the committed copies (empty when there are none)."""
    return [f"{cell.name}: {why}" for cell in sweep.cells
            for state, why in [committed_state(sweep, cell)] if state == "conflict"]


def refuse_conflicts(sweep: Sweep, stream) -> bool:
    """Prints the committed cells that disagree with the sweep file and returns True if there are any."""
    conflicts = check_committed(sweep)
    if conflicts:
        print(f"lans-sweep: {len(conflicts)} committed cell(s) of {sweep.results} disagree with {sweep.path}; "
              "move them away or fix the sweep file:", file=stream)
        for c in conflicts:
            print(f"  {c}", file=stream)
    return bool(conflicts)


def collect(sweep: Sweep, cell: Cell) -> bool:
    """Copies a complete cell's results into RESULTS/runs/<cell>; returns whether it copied anything.

    diagnostics.txt names the run directory it was measured in; the copy names the cell instead, so that
    a copy does not depend on the machine it was made on.
    """
    if cell.result_dir is None or not (cell.dir / "config.txt").exists() or pending_steps(sweep, cell, local=True):
        return False
    if committed_state(sweep, cell)[0] == "finished" and all(
            not (cell.dir / f).exists() or _same_copy(cell, f) for f in RESULT_FILES):
        return False
    cell.result_dir.mkdir(parents=True, exist_ok=True)
    for name in RESULT_FILES:
        src = cell.dir / name
        if not src.exists():
            continue
        text = src.read_text()
        if name == "diagnostics.txt":
            text = DIAGNOSTICS_HEAD.sub(lambda m: f"diagnostics of {cell.name}, {m.group(2)} observations", text, 1)
        tmp = cell.result_dir / (name + ".tmp")
        tmp.write_text(text)
        os.replace(tmp, cell.result_dir / name)
    return True


def _same_copy(cell: Cell, name: str) -> bool:
    dst = cell.result_dir / name
    if not dst.exists():
        return False
    src = (cell.dir / name).read_text()
    if name == "diagnostics.txt":
        src = DIAGNOSTICS_HEAD.sub(lambda m: f"diagnostics of {cell.name}, {m.group(2)} observations", src, 1)
    return src == dst.read_text()


def pending_steps(sweep: Sweep, cell: Cell, run: rundir.RunDir | None = None, local: bool = False,
                  lans_train: str | None = None) -> list[str]:
    """The steps `cell` still needs, in order: train, evaluate, diagnose. None when its committed copy is
    finished (unless `local`: then only the run directory counts). With `lans_train`, whether training
    is done is its `status` (train_done)."""
    if not local and committed_state(sweep, cell)[0] == "finished":
        return []
    steps = [] if train_done(cell, run, lans_train) else ["train"]
    if sweep.evaluate and (steps or not (cell.dir / "robustness.csv").exists()):
        steps.append("evaluate")
    if sweep.diagnose and (steps or not (cell.dir / "diagnostics.txt").exists()):
        steps.append("diagnose")
    return steps


def step_args(sweep: Sweep, cell: Cell, step: str) -> list[str]:
    """lans-train's arguments (without the program) for one step of a cell."""
    if step == "train":
        return list(cell.train_args)
    if step == "evaluate":
        return sweep.evaluate.args(cell.dir)
    return sweep.diagnose.args(cell.dir)


def merge_staged_logs(sweep: Sweep, cell: Cell) -> None:
    """Appends staged logs of `cell` to the logs in its directory, once that directory exists."""
    if not (cell.dir / "config.txt").exists():
        return
    for staged, name in zip(staged_logs(sweep, cell), LOG_NAMES):
        if staged.exists():
            with open(cell.dir / name, "ab") as out:
                out.write(staged.read_bytes())
            staged.unlink()


def clear_unresumable(sweep: Sweep, cell: Cell) -> None:
    """Removes what a run that died before its first checkpoint left, keeping its logs (staged)."""
    if not cell.dir.is_dir() or (cell.dir / STATE).exists():
        return
    names = {p.name for p in cell.dir.iterdir()}
    if not names <= DISPOSABLE:
        raise RuntimeError(f"{cell.dir} has no checkpoint/state.bin but holds {', '.join(sorted(names - DISPOSABLE))}; "
                           "lans-train cannot resume or restart it: move it away")
    for staged, name in zip(staged_logs(sweep, cell), LOG_NAMES):
        if name in names:
            staged.parent.mkdir(parents=True, exist_ok=True)
            with open(staged, "ab") as out:
                out.write((cell.dir / name).read_bytes())
    for name in names:
        if (cell.dir / name).is_dir():
            shutil.rmtree(cell.dir / name)
        else:
            (cell.dir / name).unlink()


def failure_message(log: pathlib.Path) -> str:
    """The last error lans-train printed to `log` ("lans-train: storage error: write of ... failed: ..."),
    or "" if there is none."""
    try:
        lines = log.read_text(errors="replace").splitlines()
    except OSError:
        return ""
    errors = [l for l in lines if l.startswith("lans-train: ") and "error" in l]
    return errors[-1][len("lans-train: "):] if errors else ""


def describe_failure(status: int, log: pathlib.Path) -> str:
    """"failed with exit status N[ (a storage failure: ...)]": what a failed step's report says."""
    text = f"failed with exit status {status}"
    msg = failure_message(log)
    if status == STORAGE:
        text += " (a storage failure, not retried: fix the storage and rerun the sweep to resume"
        text += f"; {msg})" if msg else ")"
    return text


def record_failure(sweep: Sweep, cell: Cell, step: str, status: int, log: pathlib.Path) -> pathlib.Path:
    """Writes the failure record of `cell` (step, exit status, log and lans-train's message) and returns
    its path."""
    path = failure_file(sweep, cell, step)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = f"step {step}\nexit {status}\nlog {log}\n"
    msg = failure_message(log)
    if msg:
        text += f"message {msg}\n"
    path.write_text(text)
    return path


def read_failures(sweep: Sweep, cell: Cell, steps) -> list[dict[str, str]]:
    """The failure records (step, exit, log) of those of `steps` that failed last time they ran."""
    out = []
    for step in steps:
        path = failure_file(sweep, cell, step)
        if path.exists():
            out.append(dict(line.split(" ", 1) for line in path.read_text().splitlines() if " " in line))
    return out


class StepResult:
    """Outcome of one step: its exit status, the stderr log, whether it was interrupted."""

    def __init__(self, status: int, log: pathlib.Path, interrupted: bool):
        self.status, self.log, self.interrupted = status, log, interrupted


class RunningStep:
    """One lans-train step of a cell, started at construction, with its logs in the cell directory.

    `env` (optional) is added to the child's environment (e.g. OMP_NUM_THREADS for cells side by side).
    `poll()` returns the exit status once it has ended; `stop()` sends it SIGTERM (it checkpoints and
    exits 75); `finish(interrupted)` moves staged logs and records or clears the failure.
    """

    def __init__(self, sweep: Sweep, cell: Cell, step: str, lans_train: str, env: dict | None = None):
        self.sweep, self.cell, self.step = sweep, cell, step
        self.fresh = step == "train" and not resumes(cell, lans_train)
        if self.fresh:
            clear_unresumable(sweep, cell)
        else:
            merge_staged_logs(sweep, cell)
        self.logs = staged_logs(sweep, cell) if self.fresh else [cell.dir / n for n in LOG_NAMES]
        for log in self.logs:
            log.parent.mkdir(parents=True, exist_ok=True)
        argv = [lans_train, *step_args(sweep, cell, step)]
        header = f"==== {datetime.datetime.now().isoformat(timespec='seconds')} {step}: {shlex.join(argv)}\n"
        self.child, self.status = None, None
        with open(self.logs[0], "a") as out, open(self.logs[1], "a") as err:
            out.write(header)
            err.write(header)
            out.flush()
            err.flush()
            try:
                self.child = subprocess.Popen(argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                              env={**os.environ, **env} if env else None)
            except OSError as e:
                err.write(f"lans-sweep: cannot run {argv[0]}: {e.strerror}\n")
                self.status = 127

    def poll(self, timeout: float = 0.0) -> int | None:
        """The exit status, or None while it runs (waiting up to `timeout` seconds)."""
        if self.status is None and self.child is not None:
            try:
                self.status = self.child.wait(timeout=timeout) if timeout > 0 else self.child.poll()
            except subprocess.TimeoutExpired:
                pass
        return self.status

    def stop(self) -> None:
        """SIGTERM to lans-train, if it still runs."""
        if self.child is not None and self.child.poll() is None:
            self.child.send_signal(signal.SIGTERM)

    def finish(self, interrupted: bool) -> StepResult:
        """After the step has ended: logs into the cell, the failure record written or removed."""
        status = self.status
        logs = self.logs
        if self.fresh:
            merge_staged_logs(self.sweep, self.cell)
            if (self.cell.dir / "config.txt").exists():
                logs = [self.cell.dir / n for n in LOG_NAMES]
        if status == 0:
            failure_file(self.sweep, self.cell, self.step).unlink(missing_ok=True)
        elif status != STOPPED and not interrupted:
            record_failure(self.sweep, self.cell, self.step, status, logs[1])
        return StepResult(status, logs[1], interrupted)


def run_step(sweep: Sweep, cell: Cell, step: str, lans_train: str, on_poll=None) -> StepResult:
    """Runs one step of `cell` to its end; `on_poll()` is called about once a second meanwhile.

    SIGTERM received meanwhile is passed on to lans-train (SIGINT from a terminal reaches it
    directly); the step then counts as interrupted whatever its status.
    """
    interrupted, running = [], []

    def forward(signum, _frame):
        interrupted.append(signum)
        if signum == signal.SIGTERM and running:
            running[0].stop()

    old = {s: signal.signal(s, forward) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        running.append(RunningStep(sweep, cell, step, lans_train))
        while running[0].poll(timeout=1.0) is None:
            if on_poll:
                on_poll()
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    return running[0].finish(bool(interrupted))


def format_duration(seconds: float) -> str:
    """`1h02m`, `3m05s`, `12s`."""
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


def environ_path(name: str) -> str | None:
    """An environment variable, or None when it is unset or empty."""
    return os.environ.get(name) or None
