"""The local backend: runs every unfinished cell on this machine, one after the other.

Each lans-train run already uses both cores, so cells run one at a time. A failed step is reported
(cell, exit status, log) and recorded, and the sweep goes on: a failed train skips the cell's other
steps, a failed evaluate or diagnose does not skip the other one; the exit status is then 1. An interrupted step (SIGINT/SIGTERM, or lans-train's
status 75) stops the sweep with status 75: rerun it to resume.
"""

from __future__ import annotations

import sys
import time

from . import cellrun, rundir
from .sweepfile import Sweep


def status_rows(sweep: Sweep) -> list[dict]:
    """One row per cell: name, state (done / partial / not started / corrupt / failed), detail, steps left."""
    rows = []
    for cell in sweep.cells:
        run = rundir.inspect(cell.dir)
        steps = cellrun.pending_steps(sweep, cell, run)
        state, detail = run.state, run.problem
        failures = cellrun.read_failures(sweep, cell, steps)
        if failures:
            state = "failed"
            detail = "; ".join(f"{f.get('step', '?')} exited {f.get('exit', '?')}, log {f.get('log', '?')}"
                               for f in failures)
            if run.state != rundir.NOT_STARTED:
                detail = f"{run.state}; " + detail
        elif run.state == rundir.DONE:
            detail = f"to do: {', '.join(steps)}" if steps else "complete"
        rows.append({"cell": cell.name, "state": state, "detail": detail, "steps": steps, "run": run})
    return rows


class Progress:
    """An overall progress line with an ETA on stderr, counted in rollouts of the training steps."""

    def __init__(self, sweep: Sweep, todo: list, stream=sys.stderr):
        self.stream, self.tty = stream, stream.isatty()
        self.start = time.monotonic()
        self.cells = len(todo)
        self.base = {c.name: self._reached(c) for c, _ in todo}
        self.total = sum(int(c.train_args[c.train_args.index("--rollouts") + 1]) - self.base[c.name]
                         for c, steps in todo if "train" in steps)
        self.finished = 0  # rollouts of cells already left behind
        self.last_line = -1e9

    @staticmethod
    def _reached(cell) -> int:
        run = rundir.inspect(cell.dir)
        return int(run.last["rollouts"]) if run.last else 0

    def show(self, index: int, cell, step: str, final=False, poll=False):
        done = self.finished + self._reached(cell) - self.base[cell.name]
        elapsed = time.monotonic() - self.start
        eta = f"ETA {cellrun.format_duration(elapsed / done * (self.total - done))}" if done > 0 else "ETA ?"
        line = (f"lans-sweep: cell {index + 1}/{self.cells} {cell.name} {step} | rollouts {done}/{self.total} "
                f"| {cellrun.format_duration(elapsed)} elapsed, {eta}")
        if self.tty:
            self.stream.write("\r\033[K" + line + ("\n" if final else ""))
        elif final or time.monotonic() - self.last_line >= 30 or not poll:
            self.stream.write(line + "\n")  # not a terminal: a line per step and every 30 s
            self.last_line = time.monotonic()
        self.stream.flush()

    def cell_done(self, cell):
        self.finished += self._reached(cell) - self.base[cell.name]


def run(sweep: Sweep, lans_train: str, stream=sys.stderr) -> int:
    """Runs every unfinished step of every cell; returns 0, 1 (some step failed) or 75 (interrupted)."""
    todo = [(c, s) for c in sweep.cells if (s := cellrun.pending_steps(sweep, c))]
    if not todo:
        print(f"lans-sweep: all {len(sweep.cells)} cells of {sweep.path} are complete; nothing to do",
              file=stream)
        return 0
    print(f"lans-sweep: {len(todo)} of {len(sweep.cells)} cells of {sweep.path} to run under {sweep.root}",
          file=stream)
    progress = Progress(sweep, todo, stream)
    failures = []
    for index, (cell, steps) in enumerate(todo):
        for step in steps:
            progress.show(index, cell, step)
            try:
                result = cellrun.run_step(sweep, cell, step, lans_train,
                                          on_poll=lambda: progress.show(index, cell, step, poll=True))
            except RuntimeError as e:
                failures.append(f"{cell.name} {step}: {e}")
                print(f"\nlans-sweep: {cell.name}: {e}", file=stream)
                break
            if result.interrupted or result.status == cellrun.STOPPED:
                progress.show(index, cell, step, final=True)
                print(f"lans-sweep: interrupted during {cell.name} {step} (exit {result.status}); "
                      "rerun the same command to resume", file=stream)
                return cellrun.STOPPED
            if result.status != 0:
                msg = f"{cell.name} {step} failed with exit status {result.status}; log {result.log}"
                failures.append(msg)
                print(f"\nlans-sweep: {msg}", file=stream)
                if step == "train":
                    break
        progress.show(index, cell, "done", final=index == len(todo) - 1)
        progress.cell_done(cell)
    if failures:
        print(f"lans-sweep: {len(failures)} cell(s) failed:", file=stream)
        for msg in failures:
            print(f"  {msg}", file=stream)
        return 1
    print(f"lans-sweep: all {len(sweep.cells)} cells complete", file=stream)
    return 0
