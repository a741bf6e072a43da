"""lans-report: Table 1, Fig. 2, Fig. 3 and robustness plots from a tree of lans-train run directories.

Rules:
* A run directory is any directory below a ROOT holding config.txt, metrics.csv or checkpoint/state.bin
  (hidden directories such as ROOT/.lans-sweep are skipped). Several ROOTs make one report. With
  --study FILE (a lans-sweep file) the ROOT defaults to the study's RESULTS/runs (else its root), and
  the table gives each group's finished seeds out of those the study plans.
* Only *done* runs (metrics.csv's last row at config.txt's rollouts) enter Table 1 and the figures.
  Incomplete runs are listed in report.md under "Incomplete runs" with their last evaluation;
  corrupt ones (config.txt or metrics.csv unreadable) under "Corrupt run directories"; both also on
  stderr. With --readout, runs in progress (a metrics.csv short of the configured rollouts) are also
  drawn in Fig. 2, dashed, and listed in a readout table (rollouts reached, last evaluation, last-5
  mean and best so far, wall time), labelled "in progress"; they still enter no table.
* Runs are grouped by (task, method). Within a group the configuration (config.txt without the seed)
  that most runs share is the group's; runs with another one are listed as excluded, with the keys
  that differ, and not averaged in.
* Final return of a run: the mean of its last 5 evaluations after the untrained one (metrics.csv's
  last 5 rows after the first; at eval_every 1,024 the last 5,120 gradient steps), which every interval
  and verdict reads, since one evaluation of 16 episodes moves by more than the methods differ; the last
  snapshot (the last row alone) and the best return (the largest evaluation after the untrained one)
  beside it. Table 1 gives over seeds the mean, the sample standard deviation and a 95% Student t
  interval of the mean (n − 1 degrees of freedom; none with one seed); a percentile bootstrap interval
  only from 5 seeds on and the interquartile mean only from 4 (below, the bootstrap is the seeds' range
  and the IQM the mean); the learning frames of the last row, and the paper's value. Its `setting`
  column is the method's own hyperparameter as the runs used it (LANS c, DAE ν, GAUSSNOISE σ), so a
  per-task override (the paper's c = 0.1 on Hopper) shows in the row.
* LANS vs GRU+SAC (comparison.csv, in table1.md): per task with both and for each of the three returns,
  the difference of the means with Welch's t interval (Welch–Satterthwaite degrees of freedom) and its
  half-width (the smallest difference it resolves at the observed spreads), a stratified bootstrap
  interval, the exact two-sided permutation test's p beside the smallest p the seed counts allow, the
  probability of improvement P(LANS > GRU+SAC) (rliable's) with its bootstrap interval; the ratio of the
  standard deviations over seeds with its F interval and a permutation test of the log ratio of spreads.
* Against the paper's ordering (agreement.csv, in table1.md): per task, the last-5 mean's LANS − GRU+SAC
  beside the paper's Table 1 difference: the same or the opposite sign (or a tie in the paper), and
  whether the Welch interval leaves out 0 ("decided"): then the sign these seeds point to, else the seeds
  do not separate the methods; the verdict notes a method that never left the untrained return (below).
* Spread against the paper's (spread.csv, in table1.md): per task of the paper's Table 1, whether the
  method with the smaller standard deviation of the last-5 mean over seeds is the one with the smaller
  parenthesised spread in the paper (its caption's "controlled variance"). The F interval of the ratio
  assumes normal returns; beside it a permutation test of the log ratio of the spreads over every split of
  the seeds' deviations from their method's mean, which does not. Settled only when the F interval leaves
  out 1 and the permutation p is at most 0.05 (docs/paper-readings.md §19).
* LANS against the other regularisers (regularisers.csv, in table1.md): per task, for DAE and GAUSSNOISE,
  the last-5 mean's LANS − X with the intervals and tests above, and how many of X's runs left the
  untrained return, against the paper's claim that they "fail to learn meaningful policies" and trail
  LANS on every task (Sec. 5.2, Table 1's caption). The claim's sign is Table 1's LANS − X where both
  entries are returns a run could have (paper.matchable), else the text's (LANS ahead): on Reacher,
  whose return is never positive, the table's DAE 0.0 and GAUSSNOISE 1.1 are not (docs §16). Decided
  from the Welch interval, as the ordering.
* A run *left the untrained return* when one of its K evaluations after the untrained one (the first
  metrics row) beats it by more than their episodes can explain: Welch's t over the eval_episodes above
  Student's t quantile at 1 − 0.05/K, so that a run no better than its untrained policy passes with
  probability at most 0.05 (rundir.left_untrained; docs/paper-readings.md §21). Fig. 3 flags a task
  where LANS or GRU+SAC has no run that did: its curvature then compares a policy that acts with one
  that does not.
* Fig. 2: a panel per method, every seed a thin line and the mean over seeds a thick one against
  rollouts (learning frames on the top axis, environment frames in the caption), the untrained return
  (mean of the task's first evaluations) as a dotted line, the paper's Table 1 value as a marker at the
  right edge (an arrow with the number where it is off the scale).
* Fig. 3 divides each task's LANS and GRU+SAC curvature (mean over seeds of the diagnosis's mean,
  diagnostics.json's or, for a run diagnosed before it, diagnostics.txt's; error bars the std over
  seeds) by the GRU+SAC mean of the same task.
* overview.png: every task's last-5 means by method in one panel, each normalised as
  (R − R_untrained) / (R_ref − R_untrained): R_untrained is the mean untrained return of the task's
  runs; R_ref is the paper's LANS return at 400M frames (Table 1) where the paper has the task, else the
  best method's mean here. So 0 is the untrained policy and 1 what the paper's LANS reached: every paper
  task is drawn, even one where no method has yet beaten the untrained policy, and the height says how
  far the budget got. Not the paper's best method: its Reacher entries for DAE (0.0) and GAUSSNOISE
  (1.1) are at or above the largest return Reacher allows (its reward, minus distance and control
  cost, is never positive). A task whose R_ref is not above R_untrained is left out, and the caption
  names it. Points are seeds, bars the means.
"""

from __future__ import annotations

import collections
import math
import pathlib
import subprocess
import sys

from . import figures, paper, rundir, stats, tables
from .markdown import fmt, readout_markdown, write_csv, write_table  # noqa: F401  (fmt: lans-compare's)
from .tables import comparison_rows, regulariser_rows, stuck_methods, table_rows
from .verdicts import LEFT

class Collected:
    """Every run directory below a root, sorted into groups and problems."""

    def __init__(self, roots: list[pathlib.Path], planned: dict | None = None, readout: bool = False):
        self.roots = roots
        self.planned = planned or {}  # (task, method) -> seeds the study plans
        self.readout = readout
        self.runs = [self.checked(rundir.inspect(p)) for root in roots for p in rundir.find_run_dirs(root)]
        self.incomplete = [r for r in self.runs if r.state in (rundir.PARTIAL, rundir.NOT_STARTED)]
        self.corrupt = [r for r in self.runs if r.state == rundir.CORRUPT]
        self.excluded = []  # (run, differing keys)
        self.groups = {}    # (task, method) -> [done runs], sorted by seed
        by_key = collections.defaultdict(list)
        for r in self.runs:
            if r.state == rundir.DONE:
                by_key[(r.config["env"], r.config["method"])].append(r)
        for key, runs in sorted(by_key.items(), key=lambda kv: (kv[0][0], figures.method_sort_key(kv[0][1]))):
            keep, excluded = rundir.split_by_common_config(runs)
            self.excluded += excluded
            self.groups[key] = sorted(keep, key=lambda r: int(r.config["seed"]))

    @staticmethod
    def checked(r: rundir.RunDir) -> rundir.RunDir:
        """A done run whose config.txt cannot say how many episodes an evaluation averages is corrupt here:
        whether it left its untrained return depends on that."""
        if r.state == rundir.DONE:
            try:
                rundir.eval_episodes(r)
            except rundir.RunDirError as e:
                return rundir.RunDir(r.path, rundir.CORRUPT, str(e), r.config, r.metrics)
        return r

    def rel(self, r) -> str:
        """A run's path relative to its root (prefixed by the root with several)."""
        for root in self.roots:
            try:
                rel = str(r.path.relative_to(root)) or "."
            except ValueError:
                continue
            return rel if len(self.roots) == 1 else f"{root}/{rel}"
        return str(r.path)

    def tasks(self) -> list[str]:
        return sorted({t for t, _ in self.groups})

    def in_progress(self) -> dict:
        """(task, method) -> partial runs with an evaluation whose configuration is their group's (that
        of its done runs, or, without any, the one most of the partial runs share), sorted by seed."""
        by_key = collections.defaultdict(list)
        for r in self.incomplete:
            if r.state == rundir.PARTIAL and r.metrics and r.config:
                by_key[(r.config["env"], r.config["method"])].append(r)
        out = {}
        for key, runs in by_key.items():
            done = self.groups.get(key)
            if done:
                runs = [r for r in runs if r.config_without_seed() == done[0].config_without_seed()]
            else:
                runs, _ = rundir.split_by_common_config(runs)
            if runs:
                out[key] = sorted(runs, key=lambda r: int(r.config["seed"]))
        return out

    def readout_runs(self) -> dict:
        """(task, method) -> its done runs, then its runs in progress: what --readout draws and lists."""
        partial = self.in_progress()
        keys = sorted(set(self.groups) | set(partial), key=lambda k: (k[0], figures.method_sort_key(k[1])))
        return {k: self.groups.get(k, []) + partial.get(k, []) for k in keys}



def ensure_diagnostics(c: Collected, lans_train: str | None, log) -> list[str]:
    """Runs `lans-train diagnose` on done LANS/GRU+SAC runs without diagnostics.txt (with
    lans_train); returns the problems left (runs without a usable curvature)."""
    problems = []
    for (task, method), runs in c.groups.items():
        if method not in ("lans", "gru_sac"):
            continue
        for r in runs:
            path = r.path / "diagnostics.txt"
            if not path.exists() and lans_train:
                print(f"lans-report: diagnosing {c.rel(r)}", file=log)
                done = subprocess.run([lans_train, "diagnose", "--run", str(r.path), "--what", "curvature"],
                                      capture_output=True, text=True)
                if done.returncode != 0:
                    problems.append(f"{c.rel(r)}: lans-train diagnose failed (exit {done.returncode}): "
                                    f"{done.stderr.strip()[-300:]}")
                    continue
            if not path.exists():
                problems.append(f"{c.rel(r)}: no diagnostics.txt (pass --lans-train to compute it)")
                continue
            try:
                if rundir.read_curvature(path) is None:
                    problems.append(f"{c.rel(r)}: diagnostics.txt has no curvature line")
            except (rundir.RunDirError, OSError) as e:
                problems.append(f"{c.rel(r)}: {e}")
    return problems


def curvature_rows(c: Collected) -> list[dict]:
    """Per task with GRU+SAC curvature: LANS and GRU+SAC mean/std over seeds, divided by GRU+SAC's mean."""
    values = {}
    for (task, method), runs in c.groups.items():
        if method in ("lans", "gru_sac"):
            got = []
            for r in runs:
                p = r.path / "diagnostics.txt"
                try:
                    cv = rundir.read_curvature(p) if p.exists() else None
                except (rundir.RunDirError, OSError):
                    cv = None
                if cv is not None:
                    got.append(cv["mean"])
            if got:
                values[(task, method)] = got
    rows = []
    for (task, method), got in sorted(values.items(), key=lambda kv: (kv[0][0], figures.method_sort_key(kv[0][1]))):
        base = values.get((task, "gru_sac"))
        if not base:
            continue
        norm = stats.mean(base)
        rows.append({"task": task, "method": method, "seeds": len(got), "mean": stats.mean(got),
                     "std": stats.std(got), "normaliser": norm, "normalised_mean": stats.mean(got) / norm,
                     "normalised_std": stats.std(got) / norm})
    return rows


def robustness_groups(c: Collected) -> tuple[dict, list[str]]:
    """task -> method -> [robustness rows of each done run that has robustness.csv]; and problems."""
    out, problems = collections.defaultdict(dict), []
    for (task, method), runs in c.groups.items():
        per_seed = []
        for r in runs:
            p = r.path / "robustness.csv"
            if not p.exists():
                problems.append(f"{c.rel(r)}: no robustness.csv (lans-train evaluate)")
                continue
            try:
                rows = rundir.read_robustness(p)
            except (rundir.RunDirError, OSError) as e:
                problems.append(f"{c.rel(r)}: {e}")
                continue
            per_seed.append(rows)
        if per_seed:
            out[task][method] = per_seed
    return out, problems


def robustness_rows(rob: dict) -> list[dict]:
    """One row per task, method and ω (the synchronous task as kind "sync", ω = 1): the mean over seeds
    of each run's mean return, its std over seeds, and the seeds."""
    rows = []
    for task in sorted(rob):
        for method in sorted(rob[task], key=figures.method_sort_key):
            per_seed = rob[task][method]
            keys = sorted({(r["kind"], r["omega"]) for rows_ in per_seed for r in rows_},
                          key=lambda k: (k[0] == "sync", -k[1]))
            for kind, omega in keys:
                got = [r["mean"] for rows_ in per_seed for r in rows_ if (r["kind"], r["omega"]) == (kind, omega)]
                rows.append({"task": task, "method": method, "kind": kind, "omega": omega, "seeds": len(got),
                             "mean": stats.mean(got), "std": stats.std(got)})
    return rows


def robustness_markdown(rows: list[dict], task: str) -> list[str]:
    """A task's robustness table: a row per method, a column per ω (then the synchronous task)."""
    mine = [r for r in rows if r["task"] == task]
    cols = []
    for r in mine:
        if (r["kind"], r["omega"]) not in cols:
            cols.append((r["kind"], r["omega"]))
    cols.sort(key=lambda k: (k[0] == "sync", -k[1]))
    head = ["ω = " + f"{w:g}" if kind == "omega" else "synchronous" for kind, w in cols]
    lines = ["| method | seeds | " + " | ".join(head) + " |", "|---|---|" + "---|" * len(cols)]
    for method in dict.fromkeys(r["method"] for r in mine):
        cells, seeds = [], set()
        for key in cols:
            r = next((x for x in mine if x["method"] == method and (x["kind"], x["omega"]) == key), None)
            if r is None:
                cells.append("–")
            else:
                seeds.add(r["seeds"])
                cells.append(f"{fmt(r['mean'], 1)} ({fmt(r['std'], 1)})")
        lines.append(f"| {paper.method_label(method)} | {'/'.join(map(str, sorted(seeds)))} | " + " | ".join(cells) + " |")
    return lines


def budget_lines(c: Collected) -> list[str]:
    """One line per group: seeds, rollouts x gradient steps, renewal, learning frames reached."""
    lines = ["| task | method | seeds | rollouts × gradient steps | renewal | learning frames |",
             "|---|---|---|---|---|---|"]
    for (task, method), runs in c.groups.items():
        cf = runs[0].config
        frames = "/".join(sorted({str(int(r.last["learning_frames"])) for r in runs}))
        lines.append(f"| {task} | {method} | {', '.join(r.config['seed'] for r in runs)} | {cf['rollouts']} × "
                     f"{cf.get('grad_steps_per_rollout', '?')} | `{cf.get('renewal', '?')}` | {frames} |")
    return lines


OVERVIEW_REFERENCE_METHOD = "lans"  # the paper's return that sits at 1 in overview.png


def overview_rows(c: Collected, ref: dict | None = None) -> list[dict]:
    """Per task and method: each seed's last-5 mean normalised by the task's untrained mean and its
    reference R_ref (the paper's LANS return where `ref`, paper.table1(), has the task, else the best
    method's mean of the last-5 means here); `reference_from` says which ("paper" or "best_here")."""
    ref = paper.table1() if ref is None else ref
    rows = []
    for task in c.tasks():
        groups = {m: runs for (t, m), runs in c.groups.items() if t == task}
        untrained = stats.mean([r.metrics[0]["eval_return_mean"] for runs in groups.values() for r in runs])
        best = max(stats.mean(tables.last_k_means(runs)) for runs in groups.values())
        if (task, OVERVIEW_REFERENCE_METHOD) in ref:
            reference, source = ref[(task, OVERVIEW_REFERENCE_METHOD)][0], "paper"
        else:
            reference, source = best, "best_here"
        span = reference - untrained
        for method, runs in groups.items():
            for r in runs:
                last5 = rundir.last_k_mean(r.metrics)
                rows.append({"task": task, "method": method, "seed": int(r.config["seed"]), "last5": last5,
                             "final_return": r.last["eval_return_mean"], "untrained": untrained, "best_mean": best,
                             "reference": reference, "reference_from": source,
                             "normalised": (last5 - untrained) / span if span > 0 else math.nan})
    return rows


def overview_caption(rows: list[dict]) -> str:
    """What overview.png's axis means for the references its rows used, and which tasks it leaves out."""
    sources = {r["reference_from"] for r in rows}
    if sources == {"paper"}:
        ref = "the paper's LANS return at 400M learning frames (Table 1)"
    elif sources == {"best_here"}:
        ref = "the best method's mean final return here"
    else:
        ref = ("the paper's LANS return at 400M learning frames (Table 1) on the paper's tasks and the best "
               "method's mean final return here on the others (marked \"1 = best here\" under the task)")
    text = (f"Each point is a seed's final return (the mean of its last {tables.LAST_K} evaluations) normalised per "
            "task as (R − R_untrained) / (R_ref − R_untrained): "
            f"R_untrained is the mean untrained return of the task's runs, R_ref {ref}; bars are the means over "
            "seeds. 0 is the untrained policy, below 0 a final policy worse than it.")
    if "paper" in sources:
        text += (" At 1 a method would have reached the paper's LANS with a fraction of its frames; the height is "
                 "how far this budget got, not an ordering of methods (the tables above give that).")
    left_out = sorted({r["task"] for r in rows if math.isnan(r["normalised"])})
    if left_out:
        text += (" Left out, as R_ref is not above R_untrained there: "
                 + ", ".join(paper.task_label(t) for t in left_out) + ".")
    return text



def fig2_caption(task: str, runs_by_method: dict) -> str:
    """Fig. 2's caption: what the lines are, and the environment frames the runs had reached (they differ
    between runs of a task whose episodes end early)."""
    runs = [r for rs in runs_by_method.values() for r in rs]
    frames = sorted({int(r.last["env_frames"]) for r in runs})
    per_rollout = figures.learning_frames_per_rollout(runs)
    text = ("A panel per method: each thin line a seed, the thick line the mean over the seeds at the evaluations "
            "every one of them reached; the other methods' means in grey; dotted, the untrained return (the mean "
            "of the task's first evaluations); at the right edge, the paper's Table 1 value at 400M learning "
            "frames (an arrow with the number where it is off the scale). x: rollouts")
    if per_rollout:
        text += f" ({per_rollout:,} learning frames each, on the top axis)"
    if len(frames) == 1:
        text += f"; every run's last evaluation is at {frames[0]:,} environment frames."
    else:
        text += (f"; environment frames at each run's last evaluation: {frames[0]:,} to {frames[-1]:,} "
                 "(episodes that end early make them differ).")
    if any(r.state != rundir.DONE for r in runs):
        text += " Dashed: runs in progress (--readout), ending at their last evaluation so far."
    return text


def run(roots, out: pathlib.Path, lans_train: str | None, log=sys.stderr, planned: dict | None = None,
        readout: bool = False) -> int:
    """Writes the whole report; returns 0, or 1 when no ROOT holds a run directory at all. `readout`:
    runs in progress are drawn in Fig. 2 and listed in a readout table."""
    roots = [roots] if isinstance(roots, pathlib.Path) else list(roots)
    root = roots[0] if len(roots) == 1 else " ".join(map(str, roots))
    c = Collected(roots, planned, readout)
    if not c.runs:
        print(f"lans-report: no run directory (config.txt / metrics.csv) below {root}", file=log)
        return 1
    out.mkdir(parents=True, exist_ok=True)
    for r in c.incomplete:
        print(f"lans-report: incomplete, not in Table 1: {c.rel(r)} ({r.problem})", file=log)
    for r in c.corrupt:
        print(f"lans-report: corrupt, not in Table 1: {c.rel(r)} ({r.problem})", file=log)
    for r, diff in c.excluded:
        print(f"lans-report: excluded, configuration differs from its group's in {', '.join(diff)}: {c.rel(r)}",
              file=log)
    md = [f"# lans report: {root}", "",
          f"{len(c.runs)} run directories: {sum(len(v) for v in c.groups.values())} finished runs in "
          f"{len(c.groups)} task/method groups, {len(c.incomplete)} incomplete, {len(c.corrupt)} corrupt, "
          f"{len(c.excluded)} excluded. Only finished runs (the last evaluation at the configured number of "
          "rollouts) enter the tables and the figures"
          + (", but for the runs in progress this readout draws in Fig. 2 and lists below." if readout else "."), ""]
    if c.groups:
        md += ["## Seeds and budgets", ""] + budget_lines(c) + [""]
        md += ["## Table 1", "", "[table1.md](table1.md), [table1.csv](table1.csv)", "",
               write_table(table_rows(c), out, comparison_rows(c), stuck_methods(c), regulariser_rows(c), c.groups)]
    else:
        write_table([], out)
        md += ["No finished run: no table and no figures." if not readout else "No finished run: no table.", ""]
    drawn = c.readout_runs() if readout else c.groups
    if drawn:
        md += ["## Fig. 2: learning curves", ""]
        ref = paper.table1()
        for task in sorted({t for t, _ in drawn}):
            name = f"fig2-{task}.png"
            mine = {m: runs for (t, m), runs in drawn.items() if t == task and runs}
            figures.learning_curves(task, mine, out / name,
                                    {m: ref[(task, m)][0] for m in mine if (task, m) in ref})
            md += [f"![{task}]({name})", "", fig2_caption(task, mine), ""]
    if readout:
        rows = tables.readout_rows(c)
        write_csv(out / "readout.csv", tables.READOUT_COLUMNS, rows)
        md += ["## Readout: runs done and in progress (--readout)", ""] + readout_markdown(rows) + [
            "", f"One row per run with an evaluation. **in progress**: its metrics.csv has not reached config.txt's "
            "rollouts; it is drawn dashed in Fig. 2 and enters no table. rollouts: the rollout of its last evaluation "
            f"of the configured total; {tables.MEASURE_LABELS['last5']} so far: the mean of its last "
            f"{tables.LAST_K} evaluations after the untrained one (of all of them while it has fewer, in parentheses); "
            "best so far: its largest evaluation after the untrained one; wall time: metrics.csv's last wall_time_s. "
            "[readout.csv](readout.csv)", ""]

    if c.groups:
        ov = overview_rows(c)
        figures.overview(ov, out / "overview.png")
        write_csv(out / "overview.csv", list(ov[0]), ov)
        md += ["## Overview: every task's final returns", "", "![overview](overview.png) ([overview.csv](overview.csv))",
               "", overview_caption(ov), ""]

    diag_problems = ensure_diagnostics(c, lans_train, log)
    curv = curvature_rows(c)
    stuck = stuck_methods(c)
    md += ["## Fig. 3: policy curvature", ""]
    if curv:
        figures.curvature_bars(curv, out / "fig3.png", stuck)
        write_csv(out / "fig3.csv", list(curv[0]), curv)
        md += ["![curvature](fig3.png) ([fig3.csv](fig3.csv))", "",
               "Each bar: mean over seeds of the run's mean Frobenius norm of the Hessian of tanh(μ) with "
               "respect to the observed values (diagnostics.txt), divided by the mean of GRU+SAC on the same "
               "task (so GRU+SAC is 1); error bars: standard deviation over seeds, divided the same way.", ""]
        if stuck:
            md += ["Flagged (†) in the figure: tasks where a method has no run that left the untrained return (a "
                   f"run left it when {LEFT}), so the comparison there is between a policy that acts and one "
                   "that does not: " +
                   "; ".join(f"{paper.task_label(t)} ({', '.join(paper.method_label(m) for m in ms)})"
                             for t, ms in stuck.items()) + ".", ""]
        md += ["| task | method | seeds | curvature mean (std) | normalised mean (std) |", "|---|---|---|---|---|"]
        md += [f"| {r['task']} | {paper.method_label(r['method'])} | {r['seeds']} | {r['mean']:.4g} "
               f"({fmt(r['std'], 4)}) | {r['normalised_mean']:.3f} ({fmt(r['normalised_std'], 3)}) |" for r in curv]
        md.append("")
    else:
        md += ["No task has GRU+SAC runs with a curvature: no figure.", ""]

    rob, rob_problems = robustness_groups(c)
    md += ["## Robustness across ω", ""]
    rob_rows = robustness_rows(rob)
    for task in sorted(rob):
        name = f"robustness-{task}.png"
        figures.robustness(task, rob[task], out / name)
        md += [f"![robustness {task}]({name})", ""] + robustness_markdown(rob_rows, task) + [""]
    if not rob:
        md += ["No finished run has robustness.csv: no figure.", ""]
    else:
        write_csv(out / "robustness.csv", list(rob_rows[0]), rob_rows)
        md += ["Points and table: mean over seeds of each run's mean return on A[ω] (lans-train evaluate), "
               "in parentheses the standard deviation over seeds (– with one seed); error bars: that standard "
               "deviation (the run's standard error with one seed); star: the synchronous task. "
               "[robustness.csv](robustness.csv)", ""]

    md += ["## What is missing", ""]
    missing = False
    if c.incomplete:
        missing = True
        md += ["### Incomplete runs (not in Table 1 or the figures)", "",
               "| run | state | last evaluation | learning frames | return |", "|---|---|---|---|---|"]
        for r in c.incomplete:
            last = r.last
            md.append(f"| {c.rel(r)} | {r.state} | {r.problem} | {int(last['learning_frames']) if last else '–'} "
                      f"| {fmt(last['eval_return_mean']) if last else '–'} |")
        md.append("")
    if c.corrupt:
        missing = True
        md += ["### Corrupt run directories", ""] + [f"* {c.rel(r)}: {r.problem}" for r in c.corrupt] + [""]
    if c.excluded:
        missing = True
        md += ["### Excluded runs (configuration differs from their group's)", ""]
        md += [f"* {c.rel(r)}: differs in {', '.join(d)}" for r, d in c.excluded] + [""]
    for title, items in (("Curvature", diag_problems), ("Robustness", rob_problems)):
        if items:
            missing = True
            md += [f"### {title}", ""] + [f"* {p}" for p in items] + [""]
            for p in items:
                print(f"lans-report: {title.lower()}: {p}", file=log)
    if not missing:
        md += ["Nothing: every run is finished, diagnosed and evaluated.", ""]
    (out / "report.md").write_text("\n".join(md))
    print(f"lans-report: wrote {out / 'report.md'}", file=log)
    return 0
