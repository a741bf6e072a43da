"""What one cell still needs, and running one of its lans-train steps with logs in the cell directory.

A cell's steps are `train` (until done), then `evaluate` (if the sweep has [evaluate] and
robustness.csv is missing) and `diagnose` (if it has [diagnose] and diagnostics.txt is missing).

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
"""

from __future__ import annotations

import datetime
import os
import pathlib
import shutil
import shlex
import signal
import subprocess

from . import rundir
from .sweepfile import Cell, Sweep

STOPPED = 75  # lans-train's exit status after SIGTERM/SIGINT: checkpointed, resume later
LOG_NAMES = ("lans-train.stdout.log", "lans-train.stderr.log")
DISPOSABLE = {"config.txt", "metrics.csv", "checkpoint", *LOG_NAMES}
STATE = pathlib.Path("checkpoint") / "state.bin"  # present once a run has a checkpoint to resume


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


def pending_steps(sweep: Sweep, cell: Cell, run: rundir.RunDir | None = None) -> list[str]:
    """The steps `cell` still needs, in order: train, evaluate, diagnose."""
    run = run or rundir.inspect(cell.dir)
    steps = [] if run.state == rundir.DONE else ["train"]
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


def record_failure(sweep: Sweep, cell: Cell, step: str, status: int, log: pathlib.Path) -> pathlib.Path:
    """Writes the failure record of `cell` and returns its path."""
    path = failure_file(sweep, cell, step)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"step {step}\nexit {status}\nlog {log}\n")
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


def run_step(sweep: Sweep, cell: Cell, step: str, lans_train: str, on_poll=None) -> StepResult:
    """Runs one step of `cell` to its end; `on_poll()` is called about once a second meanwhile.

    SIGTERM received meanwhile is passed on to lans-train (SIGINT from a terminal reaches it
    directly); the step then counts as interrupted whatever its status.
    """
    fresh = step == "train" and not (cell.dir / STATE).exists()
    if fresh:
        clear_unresumable(sweep, cell)
    else:
        merge_staged_logs(sweep, cell)
    logs = staged_logs(sweep, cell) if fresh else [cell.dir / n for n in LOG_NAMES]
    for log in logs:
        log.parent.mkdir(parents=True, exist_ok=True)
    argv = [lans_train, *step_args(sweep, cell, step)]
    header = f"==== {datetime.datetime.now().isoformat(timespec='seconds')} {step}: {shlex.join(argv)}\n"
    interrupted, child = [], None

    def forward(signum, _frame):
        interrupted.append(signum)
        if signum == signal.SIGTERM and child is not None and child.poll() is None:
            child.send_signal(signal.SIGTERM)

    with open(logs[0], "a") as out, open(logs[1], "a") as err:
        out.write(header)
        err.write(header)
        out.flush()
        err.flush()
        old = {s: signal.signal(s, forward) for s in (signal.SIGTERM, signal.SIGINT)}
        try:
            child = subprocess.Popen(argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL)
            while True:
                try:
                    status = child.wait(timeout=1.0)
                    break
                except subprocess.TimeoutExpired:
                    if on_poll:
                        on_poll()
        except OSError as e:
            err.write(f"lans-sweep: cannot run {argv[0]}: {e.strerror}\n")
            status = 127
        finally:
            for s, h in old.items():
                signal.signal(s, h)
    if fresh:
        merge_staged_logs(sweep, cell)
        if (cell.dir / "config.txt").exists():
            logs = [cell.dir / n for n in LOG_NAMES]
    if status == 0:
        failure_file(sweep, cell, step).unlink(missing_ok=True)
    elif status != STOPPED and not interrupted:
        record_failure(sweep, cell, step, status, logs[1])
    return StepResult(status, logs[1], bool(interrupted))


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
