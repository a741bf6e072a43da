"""The local backend: runs every unfinished cell on this machine, `parallel` cells at a time.

With `parallel` = 1 each lans-train uses its default two threads; with N > 1 each of the N cells side
by side gets OMP_NUM_THREADS = max(1, cores // N) (lans-train's results do not depend on the thread
count). A cell's steps run one after the other. A failed step is reported (cell, exit status, log) and
recorded, and the sweep goes on: a failed train skips the cell's other steps, a failed evaluate or
diagnose does not skip the other one; the exit status is then 1. An interrupted step (SIGINT/SIGTERM,
or lans-train's status 75) stops the sweep with status 75 once every running cell has checkpointed:
rerun it to resume. With `results`, each cell is copied there when its last step ends and
RESULTS/status.md is rewritten whenever a cell starts or ends.
"""

from __future__ import annotations

import datetime
import os
import signal
import sys
import time

from . import cellrun, rundir
from .sweepfile import Sweep

COMMITTED = "committed"  # state of a cell finished in RESULTS/runs, whatever its run directory holds


def status_rows(sweep: Sweep) -> list[dict]:
    """One row per cell: name, state (committed / done / partial / not started / corrupt / failed /
    conflict), detail, steps left, run directory."""
    rows = []
    for cell in sweep.cells:
        run = rundir.inspect(cell.dir)
        kept, why = cellrun.committed_state(sweep, cell)
        if kept == "finished":
            rows.append({"cell": cell.name, "state": COMMITTED, "detail": f"finished in {why}", "steps": [],
                         "run": rundir.inspect(cell.result_dir), "here": run.state == rundir.DONE})
            continue
        if kept == "conflict":
            rows.append({"cell": cell.name, "state": "conflict", "detail": why, "steps": ["train"], "run": run})
            continue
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
        rows.append({"cell": cell.name, "state": state, "detail": detail, "steps": steps, "run": run,
                     "here": run.state == rundir.DONE})
    return rows


def remaining_estimate(sweep: Sweep, rows: list[dict]) -> str:
    """A sentence on the training time the unfinished cells still need, at the mean train wall time of the
    finished ones, in all and phase by phase (the file's `phases`); "" while no cell is finished. A
    started cell counts for the share of its rollouts still to run. When some finished cells were trained
    under this root and others elsewhere (committed from another machine), the pace is that of the ones
    trained here, since the cells left will run here; the mean of all is given beside it."""
    def wall(r):
        return r["run"].last["wall_time_s"] if r["run"] is not None and r["run"].last else None

    finished = [r for r in rows if r["state"] in (COMMITTED, rundir.DONE) and wall(r) is not None]
    walls = [wall(r) for r in finished]
    if not walls:
        return ""
    here = [wall(r) for r in finished if r.get("here")]
    per_cell = sum(here or walls) / len(here or walls)
    by_cell = {c.name: c for c in sweep.cells}

    def left(r) -> float:
        if r["state"] in (COMMITTED, rundir.DONE):
            return 0.0
        last = r["run"].last if r["run"] is not None else None
        if not last or not r["run"].config:
            return 1.0
        return max(0.0, 1.0 - float(last["rollouts"]) / float(r["run"].config["rollouts"]))

    def part(label: str, methods) -> str:
        mine = [r for r in rows if by_cell[r["cell"]].method in methods]
        cells = sum(1 for r in mine if left(r) > 0)
        return f"{label}: {cells} cells, {sum(left(r) for r in mine) * per_cell / 3600:.1f} cell-hours"

    phases = sweep.phases or ()
    parts = [part("in all", {c.method for c in sweep.cells})]
    parts += [part(f"phase {k} ({', '.join(p)})", set(p)) for k, p in enumerate(phases, 1)]

    def whose(n: int) -> str:
        return f"{n} finished cell's" if n == 1 else f"{n} finished cells'"

    if here and len(here) < len(walls):
        pace = (f"at the mean train wall time of the {len(here)} finished "
                f"{'cell' if len(here) == 1 else 'cells'} trained under this root, "
                f"{cellrun.format_duration(per_cell)} a cell (this machine's pace; all "
                f"{whose(len(walls))} mean: {cellrun.format_duration(sum(walls) / len(walls))})")
    else:
        pace = f"at the {whose(len(walls))} mean train wall time of {cellrun.format_duration(per_cell)} a cell"
    return (f"Left to train (a started cell counting for the rollouts it has left), {pace}: "
            f"{'; '.join(parts)}. Cells run side by side share the machine: N at a time take about "
            "1/N of those hours.")


def write_status(sweep: Sweep, running: dict[str, str] | None = None) -> None:
    """RESULTS/status.md: every cell with its state (done / running / partial / not started / failed),
    the rollouts reached, its final return and its training wall time. `running`: cell -> step."""
    if sweep.results is None:
        return
    running = running or {}
    rows = status_rows(sweep)
    counts = {}
    lines = ["| # | cell | state | rollouts | final return | train wall time |", "|---|---|---|---|---|---|"]
    for k, r in enumerate(rows, 1):
        state = f"running ({running[r['cell']]})" if r["cell"] in running else r["state"]
        if r["state"] == COMMITTED:
            state = "done"
        elif r["state"] == rundir.DONE and not r["steps"]:
            state = "done (not yet copied)"
        kind = state.split(" (")[0]  # "running (train)" counts as running, "not started" stays whole
        counts[kind] = counts.get(kind, 0) + 1
        last = r["run"].last if r["run"] is not None else None
        target = r["run"].config["rollouts"] if r["run"] is not None and r["run"].config else "?"
        reached = f"{int(last['rollouts'])}/{target}" if last else "–"
        final = f"{last['eval_return_mean']:.1f}" if last and state == "done" else "–"
        wall = cellrun.format_duration(last["wall_time_s"]) if last else "–"
        lines.append(f"| {k} | {r['cell']} | {state} | {reached} | {final} | {wall} |")
    summary = ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
    head = [f"# Status of `{sweep.name}` ({sweep.path.name})", "",
            f"Written by lans-sweep at {datetime.datetime.now().isoformat(timespec='seconds')}: "
            f"{len(rows)} cells, {summary}. Cells run in the order below; a cell is done when its results "
            "(config, metrics, robustness, diagnostics) are in `runs/`. Train wall time: metrics.csv's last "
            "`wall_time_s` (the training run, evaluation and diagnosis not included).", ""]
    estimate = remaining_estimate(sweep, rows)
    if estimate:
        head += [estimate, ""]
    sweep.results.mkdir(parents=True, exist_ok=True)
    tmp = sweep.results / "status.md.tmp"
    tmp.write_text("\n".join(head + lines) + "\n")
    os.replace(tmp, sweep.results / "status.md")


def collect_all(sweep: Sweep, stream=sys.stderr) -> int:
    """Copies every complete cell not yet in RESULTS there and rewrites status.md; returns the count."""
    if sweep.results is None:
        return 0
    copied = [c.name for c in sweep.cells if cellrun.collect(sweep, c)]
    for name in copied:
        print(f"lans-sweep: {name} copied to {sweep.results / 'runs' / name}", file=stream)
    write_status(sweep)
    return len(copied)


class Progress:
    """One overall progress line with an ETA on stderr, counted in rollouts of the training steps."""

    def __init__(self, todo: list, stream=sys.stderr):
        self.stream, self.tty = stream, stream.isatty()
        self.start = time.monotonic()
        self.cells = len(todo)
        self.base = {c.name: self._reached(c) for c, _ in todo}
        self.total = sum(int(c.train_args[c.train_args.index("--rollouts") + 1]) - self.base[c.name]
                         for c, steps in todo if "train" in steps)
        self.finished = 0       # rollouts of cells already left behind
        self.cells_done = 0
        self.last_line = -1e9

    @staticmethod
    def _reached(cell) -> int:
        run = rundir.inspect(cell.dir)
        return int(run.last["rollouts"]) if run.last else 0

    def show(self, active: list, final=False, poll=False):
        """`active`: (cell, step) pairs running now."""
        done = self.finished + sum(self._reached(c) - self.base[c.name] for c, _ in active)
        elapsed = time.monotonic() - self.start
        eta = f"ETA {cellrun.format_duration(elapsed / done * (self.total - done))}" if done > 0 else "ETA ?"
        now = ", ".join(f"{c.name} {s}" for c, s in active) or "none"
        line = (f"lans-sweep: {self.cells_done}/{self.cells} cells done, running {now} | rollouts "
                f"{done}/{self.total} | {cellrun.format_duration(elapsed)} elapsed, {eta}")
        if self.tty:
            self.stream.write("\r\033[K" + line + ("\n" if final else ""))
        elif final or time.monotonic() - self.last_line >= 30 or not poll:
            self.stream.write(line + "\n")  # not a terminal: a line per event and every 30 s
            self.last_line = time.monotonic()
        self.stream.flush()

    def cell_done(self, cell):
        self.finished += self._reached(cell) - self.base[cell.name]
        self.cells_done += 1


def threads_per_cell(parallel: int) -> int:
    """Each of `parallel` cells' share of this process's cores (at least one)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 1
    return max(1, cores // parallel)


def run(sweep: Sweep, lans_train: str, parallel: int = 1, stream=sys.stderr) -> int:
    """Runs every unfinished step of every cell, `parallel` cells at a time; returns 0, 1 (some step
    failed), 2 (a committed copy conflicts with the sweep file) or 75 (interrupted)."""
    if cellrun.refuse_conflicts(sweep, stream):
        return 2
    collect_all(sweep, stream)
    todo = [(c, s) for c in sweep.cells if (s := cellrun.pending_steps(sweep, c, lans_train=lans_train))]
    if not todo:
        print(f"lans-sweep: all {len(sweep.cells)} cells of {sweep.path} are complete; nothing to do",
              file=stream)
        return 0
    committed = sum(1 for c in sweep.cells if cellrun.committed_state(sweep, c)[0] == "finished")
    extra = f" ({committed} finished in {sweep.results})" if sweep.results else ""
    side = f", {parallel} at a time with {threads_per_cell(parallel)} thread(s) each" if parallel > 1 else ""
    print(f"lans-sweep: {len(todo)} of {len(sweep.cells)} cells of {sweep.path} to run under {sweep.root}"
          f"{extra}{side}", file=stream)
    env = {"OMP_NUM_THREADS": str(threads_per_cell(parallel))} if parallel > 1 else None
    progress = Progress(todo, stream)
    queue = list(todo)
    active = []  # [cell, remaining steps, RunningStep]
    failures, interrupted = [], []

    def on_signal(signum, _frame):
        interrupted.append(signum)
        if signum == signal.SIGTERM:  # SIGINT from a terminal reaches the children directly
            for _, _, step in active:
                step.stop()

    def start(cell, steps):
        step = cellrun.RunningStep(sweep, cell, steps[0], lans_train, env)
        active.append([cell, steps[1:], step])
        write_status(sweep, {c.name: s.step for c, _, s in active})
        progress.show([(c, s.step) for c, _, s in active])

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        while queue or active:
            while queue and len(active) < parallel and not interrupted:
                cell, steps = queue.pop(0)
                start(cell, steps)
            time.sleep(1.0 if active else 0)
            for entry in list(active):
                cell, rest, step = entry
                if step.poll() is None:
                    continue
                active.remove(entry)
                result = step.finish(bool(interrupted))
                if result.interrupted or result.status == cellrun.STOPPED:
                    interrupted.append(result.status)
                    print(f"\nlans-sweep: interrupted during {cell.name} {step.step} (exit {result.status})",
                          file=stream)
                    continue
                if result.status != 0:
                    msg = f"{cell.name} {step.step} {cellrun.describe_failure(result.status, result.log)}; log {result.log}"
                    failures.append(msg)
                    print(f"\nlans-sweep: {msg}", file=stream)
                    if step.step == "train":
                        rest = []
                if rest and not interrupted:
                    start(cell, rest)
                    continue
                if not rest:
                    progress.cell_done(cell)
                    if cellrun.collect(sweep, cell):
                        print(f"\nlans-sweep: {cell.name} finished; copied to {cell.result_dir}", file=stream)
                    write_status(sweep, {c.name: s.step for c, _, s in active})
            if interrupted and not active:
                break
            progress.show([(c, s.step) for c, _, s in active], poll=True)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    progress.show([], final=True)
    write_status(sweep)
    if interrupted:
        print("lans-sweep: interrupted; every running cell checkpointed: rerun the same command to resume",
              file=stream)
        return cellrun.STOPPED
    if failures:
        print(f"lans-sweep: {len(failures)} cell(s) failed:", file=stream)
        for msg in failures:
            print(f"  {msg}", file=stream)
        return 1
    print(f"lans-sweep: all {len(sweep.cells)} cells complete", file=stream)
    return 0
