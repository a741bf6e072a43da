"""lans-compare: finished runs side by side, split by one configuration key (an ablation table).

Rules:
* Every run directory below each ROOT is read as lans-report reads it; only done runs enter the table.
  Incomplete and corrupt ones are listed under the table (and on stderr), never dropped silently.
* Runs are grouped by (task, method, KEY), KEY read from config.txt (a run without it is reported).
  Within a group the configuration without the seed that most runs share is the group's; a run with
  another one is listed as excluded with the keys that differ. Across the groups of one task and
  method only KEY may differ: any other key that differs is named under the table, because then the
  comparison is not of KEY alone.
* Final return: eval_return_mean of the last metrics row. Best return: the largest eval_return_mean
  of any row after the untrained one, with the environment frames at which it was reached.
  Per group: mean and sample standard deviation over seeds of both.
"""

from __future__ import annotations

import collections
import csv
import pathlib
import sys

from . import figures, paper, rundir, stats
from .report import fmt

RUN_COLUMNS = ["task", "method", "key", "value", "seed", "final_return", "best_return", "best_env_frames",
               "env_frames", "learning_frames", "path"]


def collect(roots: list[pathlib.Path], key: str, methods: list[str] | None = None):
    """(groups, problems): groups maps (task, method, value) to its done runs, sorted by seed; with
    `methods`, runs of other methods are left out without comment."""
    problems, by_group = [], collections.defaultdict(list)
    for root in roots:
        for path in rundir.find_run_dirs(root):
            r = rundir.inspect(path)
            if methods is not None and r.config is not None and r.config.get("method") not in methods:
                continue
            where = str(path)
            if r.state == rundir.CORRUPT:
                problems.append(f"corrupt: {where} ({r.problem})")
            elif r.state != rundir.DONE:
                problems.append(f"incomplete: {where} ({r.problem or r.state})")
            elif key not in r.config:
                problems.append(f"no `{key}` in config.txt: {where}")
            else:
                by_group[(r.config["env"], r.config["method"], r.config[key])].append(r)
    groups = {}
    for g, runs in by_group.items():
        keep, excluded = rundir.split_by_common_config(runs)
        problems += [f"excluded, configuration differs from its group's in {', '.join(diff)}: {r.path}"
                     for r, diff in excluded]
        groups[g] = sorted(keep, key=lambda r: int(r.config["seed"]))
    order = sorted(groups, key=lambda g: (g[0], figures.method_sort_key(g[1]), g[2]))
    groups = {g: groups[g] for g in order}
    # Groups of one task and method must differ in KEY alone.
    by_pair = collections.defaultdict(list)
    for (task, method, value), runs in groups.items():
        by_pair[(task, method)].append((value, dict(runs[0].config_without_seed())))
    for (task, method), items in by_pair.items():
        keys = set().union(*(set(c) for _, c in items)) - {key}
        differ = sorted(k for k in keys if len({c.get(k) for _, c in items}) > 1)
        if differ:
            problems.append(f"{task}/{method}: the groups also differ in {', '.join(differ)}, not in `{key}` alone")
    return groups, problems


def run_rows(groups, key: str) -> list[dict]:
    """One row per done run."""
    rows = []
    for (task, method, value), runs in groups.items():
        for r in runs:
            b = rundir.best_row(r.metrics)
            rows.append({"task": task, "method": method, "key": key, "value": value, "seed": int(r.config["seed"]),
                         "final_return": r.last["eval_return_mean"], "best_return": b["eval_return_mean"],
                         "best_env_frames": int(b["env_frames"]), "env_frames": int(r.last["env_frames"]),
                         "learning_frames": int(r.last["learning_frames"]), "path": str(r.path)})
    return rows


def markdown(groups, rows: list[dict], key: str, problems: list[str]) -> str:
    """The group table, the per-run table and the problems."""
    lines = [f"| task | method | `{key}` | seeds | final return, mean (std) | best return, mean (std) "
             "| per seed: final / best (at env frames) |", "|---|---|---|---|---|---|---|"]
    for (task, method, value), runs in groups.items():
        mine = [r for r in rows if (r["task"], r["method"], r["value"]) == (task, method, value)]
        finals = [r["final_return"] for r in mine]
        bests = [r["best_return"] for r in mine]
        seeds = "; ".join(f"{r['seed']}: {fmt(r['final_return'], 1)} / {fmt(r['best_return'], 1)} "
                          f"({r['best_env_frames']:,})" for r in mine)
        lines.append(f"| {paper.task_label(task)} | {paper.method_label(method)} | {value} | {len(mine)} "
                     f"| {fmt(stats.mean(finals), 1)} ({fmt(stats.std(finals), 1)}) "
                     f"| {fmt(stats.mean(bests), 1)} ({fmt(stats.std(bests), 1)}) | {seeds} |")
    if not groups:
        lines.append("| (no finished run) | | | | | | |")
    text = "\n".join(lines) + "\n"
    text += ("\nFinal: the last evaluation of each finished run (eval_return_mean, deterministic policy, no reward "
             "scaling); best: the largest evaluation after the untrained one. std: sample standard deviation "
             "over seeds (– with one seed).\n")
    if problems:
        text += "\nNot in the table:\n\n" + "".join(f"* {p}\n" for p in problems)
    return text


def run(roots: list[pathlib.Path], key: str, out: pathlib.Path | None, methods: list[str] | None = None,
        log=sys.stderr) -> int:
    """Writes OUT.md and OUT.csv (or prints the markdown); 0, or 1 when no ROOT holds a run directory."""
    if not any(rundir.find_run_dirs(r) for r in roots):
        print(f"lans-compare: no run directory below {', '.join(map(str, roots))}", file=log)
        return 1
    groups, problems = collect(roots, key, methods)
    rows = run_rows(groups, key)
    for p in problems:
        print(f"lans-compare: {p}", file=log)
    text = markdown(groups, rows, key, problems)
    if out is None:
        sys.stdout.write(text)
        return 0
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text(f"# Runs split by `{key}`\n\n" + text)
    with open(out.with_suffix(".csv"), "w", newline="") as f:
        w = csv.DictWriter(f, RUN_COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
    print(f"lans-compare: wrote {out.with_suffix('.md')} and {out.with_suffix('.csv')}", file=log)
    return 0
