"""lans-report: Table 1, Fig. 2, Fig. 3 and robustness plots from a tree of lans-train run directories.

Rules:
* A run directory is any directory below a ROOT holding config.txt, metrics.csv or checkpoint/state.bin
  (hidden directories such as ROOT/.lans-sweep are skipped). Several ROOTs make one report. With
  --study FILE (a lans-sweep file) the ROOT defaults to the study's RESULTS/runs (else its root), and
  the table gives each group's finished seeds out of those the study plans.
* Only *done* runs (metrics.csv's last row at config.txt's rollouts) enter Table 1 and the figures.
  Incomplete runs are listed in report.md under "Incomplete runs" with their last evaluation;
  corrupt ones (config.txt or metrics.csv unreadable) under "Corrupt run directories"; both also on
  stderr.
* Runs are grouped by (task, method). Within a group the configuration (config.txt without the seed)
  that most runs share is the group's; runs with another one are listed as excluded, with the keys
  that differ, and not averaged in.
* Final return of a run: eval_return_mean of its last metrics row. Table 1 gives over seeds the mean,
  the sample standard deviation, a 95% percentile-bootstrap interval of the mean (stats.py, fixed
  seed) and the interquartile mean, the learning frames of the last row, and the paper's value.
  Its `setting` column is the method's own hyperparameter as the runs used it (LANS c, DAE ν,
  GAUSSNOISE σ), so a per-task override (the paper's c = 0.1 on Hopper) shows in the row.
* LANS vs GRU+SAC (comparison.csv, in table1.md): per task with both, the difference of the mean final
  returns with a 95% stratified bootstrap interval (each method's seeds resampled on their own), and the
  probability of improvement P(LANS > GRU+SAC) over all seed pairs, ties counting one half (rliable's
  definition), with its bootstrap interval; the exact two-sided permutation test's p beside the smallest p
  the seed counts allow; the ratio of the standard deviations over seeds with its F interval; the same
  for the best return a run reached (the largest evaluation after the untrained one).
* Spread against the paper's (spread.csv, in table1.md): per task of the paper's Table 1, whether the
  method with the smaller standard deviation of the final return over seeds is the one with the smaller
  parenthesised spread in the paper (its caption's "controlled variance"), decided like the ordering
  below but with an F interval of the ratio that leaves out 1 (docs/paper-readings.md §19).
* Against the paper's ordering (agreement.csv, in table1.md): per task, the final return's LANS − GRU+SAC
  beside the paper's Table 1 difference: the same or the opposite sign (or a tie in the paper), and
  whether our 95% interval leaves out 0 (read only with at least three seeds a side: "decided" in the
  csv; beside it the exact permutation test's p and the smallest p the seed counts allow); the verdict
  notes a method that never left the untrained return on the task (below).
* LANS against the other regularisers (regularisers.csv, in table1.md): per task, for DAE and GAUSSNOISE,
  the final return's LANS − X with its interval, P(LANS > X), the exact test, and how many of X's runs
  left the untrained return, against the paper's claim that they "fail to learn meaningful policies" and
  trail LANS on every task (Sec. 5.2, Table 1's caption). The claim's sign is Table 1's LANS − X where
  both entries are returns a run could have (paper.matchable), else the text's (LANS ahead): on Reacher,
  whose return is never positive, the table's DAE 0.0 and GAUSSNOISE 1.1 are not (docs §16). Decided as
  the ordering below.
* A run *left the untrained return* when one of its K evaluations after the untrained one (the first
  metrics row) beats it by more than their episodes can explain: Welch's t over the eval_episodes above
  Student's t quantile at 1 − 0.05/K, so that a run no better than its untrained policy passes with
  probability at most 0.05 (rundir.left_untrained; docs/paper-readings.md §21). Fig. 3 flags a task
  where LANS or GRU+SAC has no run that did: its curvature then compares a policy that acts with one
  that does not.
* Fig. 3 divides each task's LANS and GRU+SAC curvature (mean over seeds of diagnostics.txt's mean;
  error bars the std over seeds) by the GRU+SAC mean of the same task.
* overview.png: every task's final returns by method in one panel, each normalised as
  (R − R_untrained) / (R_ref − R_untrained): R_untrained is the mean untrained return of the task's
  runs; R_ref is the paper's LANS return at 400M frames (Table 1) where the paper has the task, else the
  best method's mean final return here. So 0 is the untrained policy and 1 what the paper's LANS
  reached: every paper task is drawn, even one where no method has yet beaten the untrained policy (at
  6% of the budget, Ant and HalfCheetah), and the height says how far the budget got. Not the paper's
  best method: its Reacher entries for DAE (0.0) and GAUSSNOISE (1.1) are at or above the largest return
  Reacher allows (its reward, minus distance and control cost, is never positive). A task whose R_ref
  is not above R_untrained is left out, and the caption names it. Points are seeds, bars the means.
"""

from __future__ import annotations

import collections
import csv
import math
import pathlib
import subprocess
import sys

from . import figures, paper, rundir, stats

TABLE_COLUMNS = ["task", "method", "setting", "seeds", "seeds_planned", "seed_list", "final_return_mean",
                 "final_return_std", "ci95_low", "ci95_high", "final_return_iqm", "per_seed",
                 "best_return_mean", "learning_frames", "rollouts", "grad_steps_per_rollout", "paper_mean",
                 "paper_spread"]
COMPARISON_COLUMNS = ["task", "measure", "lans_seeds", "gru_sac_seeds", "lans_mean", "gru_sac_mean",
                      "difference", "difference_ci95_low", "difference_ci95_high", "p_improvement",
                      "p_improvement_ci95_low", "p_improvement_ci95_high", "permutation_p", "permutation_p_floor",
                      "lans_std", "gru_sac_std", "std_ratio", "std_ratio_ci95_low", "std_ratio_ci95_high"]
AGREEMENT_COLUMNS = ["task", "lans_seeds", "gru_sac_seeds", "paper_lans", "paper_gru_sac", "paper_difference",
                     "difference", "difference_ci95_low", "difference_ci95_high", "permutation_p",
                     "permutation_p_floor", "sign", "decided", "not_learned", "verdict"]
# Below this many seeds on either side the bootstrap interval of a difference is no evidence. With one
# seed a side it is a single point; with two, each side has three resampled means and the 95% interval
# is the range of the four seeds' differences, so "decided" would only mean that both LANS seeds beat
# both GRU+SAC seeds, which exchangeable seeds do one time in six (permutation_p_floor(2, 2) = 1/3
# two-sided). Three a side is what the grid runs.
MIN_SEEDS_TO_DECIDE = 3
SPREAD_COLUMNS = ["task", "lans_seeds", "gru_sac_seeds", "lans_std", "gru_sac_std", "std_ratio", "std_ratio_ci95_low",
                  "std_ratio_ci95_high", "paper_lans_spread", "paper_gru_sac_spread", "paper_smaller", "ours_smaller",
                  "decided", "verdict"]
REGULARISER_COLUMNS = ["task", "method", "lans_seeds", "other_seeds", "lans_mean", "other_mean", "difference",
                       "difference_ci95_low", "difference_ci95_high", "p_improvement", "permutation_p",
                       "permutation_p_floor", "paper_lans", "paper_other", "paper_difference", "paper_matchable",
                       "claim_sign", "other_left_untrained", "gru_sac_left_untrained", "gru_sac_seeds", "decided",
                       "verdict"]
# The methods the paper calls the competing regularisers (Sec. 5.2), in its order.
REGULARISERS = ("dae", "gauss")
# The hyperparameter of each method's own (config.txt key, symbol); GRU+SAC has none.
METHOD_SETTINGS = {"lans": ("lans_c", "c"), "dae": ("dae_nu", "ν"), "gauss": ("gauss_sigma", "σ")}


# When a run has left its untrained return (rundir.left_untrained), in the report's words.
LEFT = ("one of its K evaluations after the untrained one beat it by Welch's t over their episodes above "
        "Student's t at 1 − 0.05/K, docs/paper-readings.md §21")


class Collected:
    """Every run directory below a root, sorted into groups and problems."""

    def __init__(self, roots: list[pathlib.Path], planned: dict | None = None):
        self.roots = roots
        self.planned = planned or {}  # (task, method) -> seeds the study plans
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


def method_setting(method: str, config: dict[str, str]) -> str:
    """The method's own hyperparameter as a run used it, e.g. `c = 0.1`; empty for GRU+SAC."""
    if method not in METHOD_SETTINGS or METHOD_SETTINGS[method][0] not in config:
        return ""
    key, symbol = METHOD_SETTINGS[method]
    return f"{symbol} = {float(config[key]):g}"


def finals(runs) -> list[float]:
    """Each run's final return."""
    return [r.last["eval_return_mean"] for r in runs]


def bests(runs) -> list[float]:
    """Each run's best return (the largest evaluation after the untrained one)."""
    return [rundir.best_row(r.metrics)["eval_return_mean"] for r in runs]


def table_rows(c: Collected) -> list[dict]:
    """One Table 1 row per (task, method) group of done runs."""
    ref = paper.table1()
    rows = []
    for (task, method), runs in c.groups.items():
        final = finals(runs)
        frames = sorted({int(r.last["learning_frames"]) for r in runs})
        lo, hi = stats.bootstrap_ci(final)
        p = ref.get((task, method))
        planned = c.planned.get((task, method))
        rows.append({"task": task, "method": method, "setting": method_setting(method, runs[0].config),
                     "seeds": len(runs), "seeds_planned": len(planned) if planned else "",
                     "seed_list": " ".join(r.config["seed"] for r in runs),
                     "final_return_mean": stats.mean(final), "final_return_std": stats.std(final),
                     "ci95_low": lo, "ci95_high": hi, "final_return_iqm": stats.iqm(final),
                     "per_seed": " ".join(f"{x:.9g}" for x in final), "best_return_mean": stats.mean(bests(runs)),
                     "learning_frames": "/".join(str(f) for f in frames),
                     "rollouts": runs[0].config["rollouts"],
                     "grad_steps_per_rollout": runs[0].config.get("grad_steps_per_rollout", ""),
                     "paper_mean": p[0] if p else "", "paper_spread": p[1] if p else ""})
    return rows


def fmt(x, digits=2) -> str:
    """A number for the markdown tables; NaN as an en dash."""
    if x == "" or x is None:
        return ""
    if isinstance(x, float) and math.isnan(x):
        return "–"
    return f"{x:,.{digits}f}" if isinstance(x, float) else str(x)


def write_csv(path: pathlib.Path, columns: list[str], rows: list[dict]) -> None:
    """A CSV of `rows` (floats in their shortest round-trip form)."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, columns, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})


def comparison_rows(c: Collected) -> list[dict]:
    """Per task with finished LANS and GRU+SAC runs, for the final and the best return: the difference
    of means with its stratified bootstrap interval, P(LANS > GRU+SAC) with its interval, the exact
    permutation test's p with the smallest p that many seeds allow, and the ratio of the standard
    deviations over seeds with its F interval."""
    rows = []
    for task in c.tasks():
        lans, base = c.groups.get((task, "lans")), c.groups.get((task, "gru_sac"))
        if not lans or not base:
            continue
        for measure, get in (("final", finals), ("best", bests)):
            x, y = get(lans), get(base)
            diff, lo, hi = stats.difference_ci(x, y)
            plo, phi = stats.probability_of_improvement_ci(x, y)
            ratio, rlo, rhi = stats.std_ratio_ci(x, y)
            rows.append({"task": task, "measure": measure, "lans_seeds": len(x), "gru_sac_seeds": len(y),
                         "lans_mean": stats.mean(x), "gru_sac_mean": stats.mean(y), "difference": diff,
                         "difference_ci95_low": lo, "difference_ci95_high": hi,
                         "p_improvement": stats.probability_of_improvement(x, y),
                         "p_improvement_ci95_low": plo, "p_improvement_ci95_high": phi,
                         "permutation_p": stats.permutation_p(x, y),
                         "permutation_p_floor": stats.permutation_p_floor(len(x), len(y)),
                         "lans_std": stats.std(x), "gru_sac_std": stats.std(y), "std_ratio": ratio,
                         "std_ratio_ci95_low": rlo, "std_ratio_ci95_high": rhi})
    return rows


def sign(x: float) -> int:
    """-1, 0 or +1."""
    return (x > 0) - (x < 0)


def paper_pairs(comparison: list[dict], ref: dict):
    """The final-return comparison rows of tasks in the paper's Table 1, each as (row, the paper's LANS
    (mean, spread), its GRU+SAC (mean, spread), whether each method has MIN_SEEDS_TO_DECIDE seeds)."""
    for r in comparison:
        if r["measure"] != "final" or (r["task"], "lans") not in ref or (r["task"], "gru_sac") not in ref:
            continue
        enough = min(r["lans_seeds"], r["gru_sac_seeds"]) >= MIN_SEEDS_TO_DECIDE
        yield r, ref[(r["task"], "lans")], ref[(r["task"], "gru_sac")], enough


def verdict_text(same: bool | None, decided: bool, enough: bool, kind: str, null: str, tie_side: str = "") -> str:
    """The plain verdict of our seeds against the paper's `kind` ("sign" or "direction"): whether they
    point the same way (`same` None: the paper has a tie), and whether the interval leaves out `null` (0
    for a difference, 1 for a ratio); where the paper has a tie, `tie_side` says which way ours leans.
    With fewer than MIN_SEEDS_TO_DECIDE seeds a side the interval is not read, whatever it spans: at two a
    side it is only the range of the four seeds' pairings."""
    head = ("the paper has a tie" if same is None else f"agrees on the {kind}" if same else f"the opposite {kind}")
    if not enough:
        return f"{head}; too few seeds to tell (fewer than {MIN_SEEDS_TO_DECIDE} a side)"
    if not decided:
        return f"{head}; our interval includes {null}"
    return f"{head}; our interval leaves out {null}" + (f", {tie_side}" if same is None else "")


def agreement_rows(comparison: list[dict], ref: dict | None = None,
                   stuck: dict[str, list[str]] | None = None) -> list[dict]:
    """Per task, the final return's LANS − GRU+SAC against the paper's Table 1: whether the signs agree
    and whether our seeds decide the sign (at least MIN_SEEDS_TO_DECIDE a side and a 95% interval that
    leaves out 0). `stuck` (stuck_methods) names, per task, the methods none of whose runs left the
    untrained return; the verdict then says so, since the difference is then not between two policies
    that learned the task, whatever its sign."""
    ref = paper.table1() if ref is None else ref
    stuck = {} if stuck is None else stuck
    rows = []
    for r, (pl, _), (pg, _), enough in paper_pairs(comparison, ref):
        theirs = sign(pl - pg)
        lo, hi = r["difference_ci95_low"], r["difference_ci95_high"]
        decided = enough and (lo > 0 or hi < 0)
        ours = sign(r["difference"])
        agreement = "paper_tie" if theirs == 0 else "same" if ours == theirs else "opposite"
        verdict = verdict_text(None if theirs == 0 else ours == theirs, decided, enough, "sign", "0",
                               "favouring LANS" if ours > 0 else "favouring GRU+SAC")
        not_learned = [m for m in ("lans", "gru_sac") if m in stuck.get(r["task"], [])]
        if len(not_learned) == 2:
            verdict += "; neither method left the untrained return"
        elif not_learned:
            verdict += f"; {paper.method_label(not_learned[0])} never left the untrained return"
        rows.append({"task": r["task"], "lans_seeds": r["lans_seeds"], "gru_sac_seeds": r["gru_sac_seeds"],
                     "paper_lans": pl, "paper_gru_sac": pg, "paper_difference": pl - pg,
                     "difference": r["difference"], "difference_ci95_low": lo, "difference_ci95_high": hi,
                     "permutation_p": r.get("permutation_p", ""), "permutation_p_floor": r.get("permutation_p_floor", ""),
                     "sign": agreement, "decided": decided, "not_learned": " ".join(not_learned),
                     "verdict": verdict})
    return rows


def spread_rows(comparison: list[dict], ref: dict | None = None) -> list[dict]:
    """Per task of the paper's Table 1, the final return's spread over seeds: LANS's standard deviation
    over GRU+SAC's with its F interval, against which of the two the paper's parenthesised spread is
    smaller ("controlled variance", its caption's claim for LANS). Decided when each method has at least
    MIN_SEEDS_TO_DECIDE seeds and the interval leaves out 1. The paper's caption calls its figures
    variances while they share the means' units; either reading orders the two methods the same way, so
    only the direction is compared."""
    ref = paper.table1() if ref is None else ref
    rows = []
    for r, (_, sl), (_, sg), enough in paper_pairs(comparison, ref):
        paper_smaller = "lans" if sl < sg else "gru_sac" if sg < sl else "tie"
        ratio, lo, hi = r["std_ratio"], r["std_ratio_ci95_low"], r["std_ratio_ci95_high"]
        if math.isnan(ratio):
            ours_smaller, decided = "", False
            verdict = "a spread needs two seeds a side (and GRU+SAC's not 0)"
        else:
            ours_smaller = "lans" if ratio < 1 else "gru_sac" if ratio > 1 else "tie"
            decided = enough and (lo > 1 or hi < 1)
            verdict = verdict_text(None if paper_smaller == "tie" else ours_smaller == paper_smaller, decided,
                                   enough, "direction", "1", f"{paper.method_label(ours_smaller)} spreading less")
        rows.append({"task": r["task"], "lans_seeds": r["lans_seeds"], "gru_sac_seeds": r["gru_sac_seeds"],
                     "lans_std": r["lans_std"], "gru_sac_std": r["gru_sac_std"], "std_ratio": ratio,
                     "std_ratio_ci95_low": lo, "std_ratio_ci95_high": hi, "paper_lans_spread": sl,
                     "paper_gru_sac_spread": sg, "paper_smaller": paper_smaller, "ours_smaller": ours_smaller,
                     "decided": decided, "verdict": verdict})
    return rows


def regulariser_verdict(difference: float, lo: float, hi: float, lans_seeds: int, other_seeds: int,
                        claim_sign: int, method: str, left: int, gru_sac_left: int | None = None) -> tuple[bool, str]:
    """(decided, verdict) of LANS − `method` against the paper's claimed sign, read like the ordering
    against GRU+SAC, and how many of the method's `other_seeds` runs (`left`) left the untrained return:
    the paper's "fail to learn" is about the method alone, whatever LANS did. `gru_sac_left`: how many of
    the task's GRU+SAC runs did (None without any); when neither did, the budget is as likely the cause
    as the regulariser, and the verdict says so."""
    enough = min(lans_seeds, other_seeds) >= MIN_SEEDS_TO_DECIDE
    decided = enough and (lo > 0 or hi < 0)
    ours = sign(difference)
    verdict = verdict_text(None if claim_sign == 0 else ours == claim_sign, decided, enough, "sign", "0",
                           "favouring LANS" if ours > 0 else f"favouring {paper.method_label(method)}")
    label = paper.method_label(method)
    if left == 0:
        verdict += f"; {label} never left the untrained return" + (", nor did GRU+SAC" if gru_sac_left == 0 else "")
    else:
        verdict += f"; {label} left the untrained return in {left} of {other_seeds} runs"
    return decided, verdict


def regulariser_rows(c: Collected, ref: dict | None = None) -> list[dict]:
    """Per task with finished LANS runs and, for each of DAE and GAUSSNOISE with finished runs, the final
    return's LANS − X (stratified bootstrap interval, probability of improvement, exact permutation test)
    against the paper's claim that X trails LANS, and how many of X's runs left the untrained return."""
    ref = paper.table1() if ref is None else ref
    rows = []
    for task in c.tasks():
        lans = c.groups.get((task, "lans"))
        for method in REGULARISERS:
            other = c.groups.get((task, method))
            if not lans or not other:
                continue
            x, y = finals(lans), finals(other)
            diff, lo, hi = stats.difference_ci(x, y)
            pl, po = ref.get((task, "lans")), ref.get((task, method))
            matchable = (pl is not None and po is not None and paper.matchable(task, pl[0])
                         and paper.matchable(task, po[0]))
            # Where the table has no usable pair, the text's claim: the regularisers trail LANS everywhere.
            claim = sign(pl[0] - po[0]) if matchable else 1
            left = sum(rundir.left_untrained(r) for r in other)
            gru = c.groups.get((task, "gru_sac")) or []
            gru_left = sum(rundir.left_untrained(r) for r in gru) if gru else None
            decided, verdict = regulariser_verdict(diff, lo, hi, len(x), len(y), claim, method, left, gru_left)
            rows.append({"task": task, "method": method, "lans_seeds": len(x), "other_seeds": len(y),
                         "lans_mean": stats.mean(x), "other_mean": stats.mean(y), "difference": diff,
                         "difference_ci95_low": lo, "difference_ci95_high": hi,
                         "p_improvement": stats.probability_of_improvement(x, y),
                         "permutation_p": stats.permutation_p(x, y),
                         "permutation_p_floor": stats.permutation_p_floor(len(x), len(y)),
                         "paper_lans": pl[0] if pl else "", "paper_other": po[0] if po else "",
                         "paper_difference": pl[0] - po[0] if matchable else "", "paper_matchable": matchable,
                         "claim_sign": claim, "other_left_untrained": left,
                         "gru_sac_left_untrained": "" if gru_left is None else gru_left, "gru_sac_seeds": len(gru),
                         "decided": decided, "verdict": verdict})
    return rows


def regulariser_markdown(rows: list[dict]) -> list[str]:
    """The table of LANS against DAE and GAUSSNOISE."""
    def theirs(r):
        if r["paper_lans"] == "" or r["paper_other"] == "":
            return "–"
        other = fmt(r["paper_other"], 1) + ("" if r["paper_matchable"] else " (no such return, §16)")
        return f"{fmt(r['paper_lans'], 1)}, {other}"

    return markdown_table(
        ["task", "X", "seeds (LANS / X)", "paper: LANS, X at 400M frames", "ours: LANS − X [95% CI]", "P(LANS > X)",
         "exact test p (smallest possible)", "X's runs that left the untrained return", "against the paper"], rows,
        lambda r: [paper.task_label(r["task"]), paper.method_label(r["method"]),
                   f"{r['lans_seeds']} / {r['other_seeds']}", theirs(r), f"{fmt(r['difference'], 1)} [{fmt(r['difference_ci95_low'], 1)}, "
                   f"{fmt(r['difference_ci95_high'], 1)}]", fmt(r["p_improvement"]), exact_p(r),
                   f"{r['other_left_untrained']} of {r['other_seeds']}", r["verdict"]])


def markdown_table(header: list[str], rows: list[dict], cells) -> list[str]:
    """A markdown table: the header, its rule, and a line of cells(row) per row."""
    return (["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(cells(r)) + " |" for r in rows])


def spread_markdown(rows: list[dict]) -> list[str]:
    """The table of our spreads over seeds against the paper's."""
    return markdown_table(
        ["task", "seeds (LANS / GRU+SAC)", "paper: LANS, GRU+SAC spread", "ours: LANS, GRU+SAC std",
         "LANS / GRU+SAC std [95% CI]", "against the paper"], rows,
        lambda r: [paper.task_label(r["task"]), f"{r['lans_seeds']} / {r['gru_sac_seeds']}",
                   f"{fmt(r['paper_lans_spread'], 1)}, {fmt(r['paper_gru_sac_spread'], 1)}",
                   f"{fmt(r['lans_std'], 1)}, {fmt(r['gru_sac_std'], 1)}",
                   f"{fmt(r['std_ratio'])} [{fmt(r['std_ratio_ci95_low'])}, {fmt(r['std_ratio_ci95_high'])}]",
                   r["verdict"]])


def agreement_markdown(rows: list[dict]) -> list[str]:
    """The table of our LANS − GRU+SAC against the paper's."""
    return markdown_table(
        ["task", "seeds (LANS / GRU+SAC)", "paper: LANS, GRU+SAC at 400M frames", "paper: LANS − GRU+SAC",
         "ours: LANS − GRU+SAC [95% CI]", "exact test p (smallest possible)", "against the paper"], rows,
        lambda r: [paper.task_label(r["task"]), f"{r['lans_seeds']} / {r['gru_sac_seeds']}",
                   f"{fmt(r['paper_lans'], 1)}, {fmt(r['paper_gru_sac'], 1)}", fmt(r["paper_difference"], 1),
                   f"{fmt(r['difference'], 1)} [{fmt(r['difference_ci95_low'], 1)}, "
                   f"{fmt(r['difference_ci95_high'], 1)}]", exact_p(r), r["verdict"]])


def exact_p(r: dict) -> str:
    """The permutation test's p and, in parentheses, the smallest p its seed counts allow."""
    if r.get("permutation_p", "") == "":
        return "–"
    return f"{fmt(r['permutation_p'], 3)} ({fmt(r['permutation_p_floor'], 3)})"


def comparison_markdown(rows: list[dict]) -> list[str]:
    """The LANS vs GRU+SAC table."""
    return markdown_table(
        ["task", "return", "seeds (LANS / GRU+SAC)", "LANS − GRU+SAC", "95% CI", "P(LANS > GRU+SAC)", "95% CI",
         "exact test p (smallest possible)"], rows,
        lambda r: [paper.task_label(r["task"]), r["measure"], f"{r['lans_seeds']} / {r['gru_sac_seeds']}",
                   fmt(r["difference"], 1), f"[{fmt(r['difference_ci95_low'], 1)}, {fmt(r['difference_ci95_high'], 1)}]",
                   fmt(r["p_improvement"]), f"[{fmt(r['p_improvement_ci95_low'])}, {fmt(r['p_improvement_ci95_high'])}]",
                   exact_p(r)])


def write_table(rows: list[dict], out: pathlib.Path, comparison: list[dict] | None = None,
                stuck: dict[str, list[str]] | None = None, regularisers: list[dict] | None = None) -> str:
    """Writes table1.csv, table1.md, (with LANS and GRU+SAC) comparison.csv, agreement.csv and spread.csv, and
    (with LANS and DAE or GAUSSNOISE) regularisers.csv; returns the markdown. `stuck`: stuck_methods, for the
    agreement verdicts; `regularisers`: regulariser_rows."""
    write_csv(out / "table1.csv", TABLE_COLUMNS, rows)
    planned = any(r["seeds_planned"] != "" for r in rows)
    lines = ["| task | method | setting | seeds | final return, mean (std) | 95% CI of the mean | IQM | per seed "
             "| learning frames | paper, mean (spread) at 400M frames |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ours = f"{fmt(r['final_return_mean'])} ({fmt(r['final_return_std'])})"
        theirs = f"{fmt(r['paper_mean'], 1)} ({fmt(r['paper_spread'], 1)})" if r["paper_mean"] != "" else "–"
        seeds = f"{r['seeds']} of {r['seeds_planned']}" if planned and r["seeds_planned"] != "" else str(r["seeds"])
        per_seed = ", ".join(f"{float(x):,.1f}" for x in r["per_seed"].split())
        lines.append(f"| {paper.task_label(r['task'])} | {paper.method_label(r['method'])} | {r['setting'] or '–'} "
                     f"| {seeds} | {ours} | [{fmt(r['ci95_low'])}, {fmt(r['ci95_high'])}] "
                     f"| {fmt(r['final_return_iqm'])} | {per_seed} | {r['learning_frames']} | {theirs} |")
    text = "\n".join(lines) + "\n"
    notes = ("\nFinal return: the last evaluation of each finished run (eval_return_mean, deterministic policy, "
             "no reward scaling). std: sample standard deviation over seeds (– with one seed). 95% CI: "
             f"percentile bootstrap of the mean over seeds ({stats.BOOTSTRAP_RESAMPLES} resamples, seed "
             f"{stats.BOOTSTRAP_SEED}). IQM: mean of the middle half of the seeds (the mean below four seeds). "
             "Paper: Table 1 after 400M learning frames over five runs, in return units; its parenthesised "
             "spread is what the paper calls the variance. setting: the method's own hyperparameter as the "
             "runs used it (LANS c, DAE ν, GAUSSNOISE σ).\n")
    if comparison:
        write_csv(out / "comparison.csv", COMPARISON_COLUMNS, comparison)
        notes += ("\n## LANS vs GRU+SAC\n\n" + "\n".join(comparison_markdown(comparison)) + "\n\n"
                  "final: the last evaluation; best: the largest evaluation after the untrained one. LANS − GRU+SAC: "
                  "difference of the means over seeds; its 95% CI is a stratified percentile bootstrap (each "
                  f"method's seeds resampled on their own, {stats.BOOTSTRAP_RESAMPLES} resamples, seed "
                  f"{stats.BOOTSTRAP_SEED}). P(LANS > GRU+SAC): the fraction of (LANS seed, GRU+SAC seed) pairs in "
                  "which LANS scores higher, ties counting one half (rliable's probability of improvement), with "
                  "the same bootstrap's interval. With three seeds a side there are nine pairs: P = 1 means every "
                  "LANS seed beat every GRU+SAC seed, which three seeds can show; an interval that reaches 0.5 "
                  "means they cannot tell the methods apart. Exact test p: the two-sided permutation test of the "
                  "difference of means, over every way to split the pooled seeds into groups of the two methods' "
                  "sizes; in parentheses the smallest p those sizes allow whatever the returns (0.333 for two seeds "
                  "a side, 0.1 for three, 0.008 for the paper's five). Three seeds a side cannot reach p < 0.05 "
                  "however far apart the methods are, and the bootstrap interval at that size is narrower than the "
                  "seeds' spread warrants: read an interval without 0 as the sign these seeds point to, not as a "
                  "significant result. [comparison.csv](comparison.csv)\n")
        agreement = agreement_rows(comparison, stuck=stuck)
        if agreement:
            write_csv(out / "agreement.csv", AGREEMENT_COLUMNS, agreement)
            notes += ("\n## Against the paper's ordering\n\n" + "\n".join(agreement_markdown(agreement)) +
                      "\n\nThe final return's LANS − GRU+SAC beside the paper's (Table 1, five runs at 400M "
                      "frames; ours at the learning frames of the table above). The verdict reads our interval only "
                      f"where each method has at least {MIN_SEEDS_TO_DECIDE} seeds, and says whether it leaves "
                      "out 0: the direction our seeds point to, not significance (an exact test could not call "
                      "it significant at 5% with three seeds a side; its p is beside it). Below the paper's "
                      "budget, agreeing in sign is the most this table can show, not agreeing in size. Where a "
                      f"method never left the untrained return (a run left it when {LEFT}), the verdict says "
                      "so: the difference there is not between two policies that learned the task. "
                      "[agreement.csv](agreement.csv)\n")
        spread = spread_rows(comparison)
        if spread:
            write_csv(out / "spread.csv", SPREAD_COLUMNS, spread)
            notes += ("\n## Spread over seeds, against the paper's\n\n" + "\n".join(spread_markdown(spread)) +
                      "\n\nThe paper's caption claims LANS \"controlled variance\" where it does not have the best "
                      "return. std: the sample standard deviation of the final return over seeds. Its ratio's 95% "
                      "CI comes from the F distribution of a ratio of sample variances, which assumes normally "
                      "distributed returns across seeds; with three seeds a side it is [ratio / 6.24, ratio × 6.24], "
                      "so three seeds decide only a ratio below 0.16 or above 6.24. The paper's parenthesised "
                      "figures (five runs) are compared only in direction: its caption calls them variances while "
                      "they share the means' units, and either reading orders the two methods the same way. "
                      f"Read as above: at least {MIN_SEEDS_TO_DECIDE} seeds a side, and whether the interval leaves out 1. "
                      "[spread.csv](spread.csv)\n")
    if regularisers:
        write_csv(out / "regularisers.csv", REGULARISER_COLUMNS, regularisers)
        notes += ("\n## LANS against the other regularisers\n\n" + "\n".join(regulariser_markdown(regularisers)) +
                  "\n\nThe paper's Sec. 5.2 says the competing regularisers, DAE and GAUSSNOISE, \"fail to learn "
                  "meaningful policies\" across all experiments, and its Table 1 puts both below LANS on every "
                  "locomotion task. LANS − X: the final return's difference of the means over seeds, with the "
                  "stratified bootstrap interval, probability of improvement and exact test of the LANS vs GRU+SAC "
                  "table. The verdict reads the sign against the paper's (Table 1's LANS − X; on Reacher, whose "
                  "return is never positive, the table's DAE and GAUSSNOISE entries are no return a run can have, "
                  "so the text's claim, LANS ahead, is read) as the ordering above: at least "
                  f"{MIN_SEEDS_TO_DECIDE} seeds a side and whether the interval leaves out 0. Apart from the sign "
                  f"it counts X's runs that left the untrained return (a run left it when {LEFT}): the "
                  "paper's \"fail to learn\" is about X alone. "
                  "[regularisers.csv](regularisers.csv)\n")
    (out / "table1.md").write_text("# Table 1: final evaluation return\n\n" + text + notes)
    return text + notes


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


def stuck_methods(c: Collected) -> dict[str, list[str]]:
    """task -> the methods among LANS and GRU+SAC none of whose runs left the untrained return."""
    out = {}
    for task in c.tasks():
        stuck = [m for m in ("lans", "gru_sac") if c.groups.get((task, m))
                 and not any(rundir.left_untrained(r) for r in c.groups[(task, m)])]
        if stuck:
            out[task] = stuck
    return out


OVERVIEW_REFERENCE_METHOD = "lans"  # the paper's return that sits at 1 in overview.png


def overview_rows(c: Collected, ref: dict | None = None) -> list[dict]:
    """Per task and method: each seed's final return normalised by the task's untrained mean and its
    reference R_ref (the paper's LANS return where `ref`, paper.table1(), has the task, else the best
    method's mean here); `reference_from` says which ("paper" or "best_here")."""
    ref = paper.table1() if ref is None else ref
    rows = []
    for task in c.tasks():
        groups = {m: runs for (t, m), runs in c.groups.items() if t == task}
        untrained = stats.mean([r.metrics[0]["eval_return_mean"] for runs in groups.values() for r in runs])
        best = max(stats.mean(finals(runs)) for runs in groups.values())
        if (task, OVERVIEW_REFERENCE_METHOD) in ref:
            reference, source = ref[(task, OVERVIEW_REFERENCE_METHOD)][0], "paper"
        else:
            reference, source = best, "best_here"
        span = reference - untrained
        for method, runs in groups.items():
            for r in runs:
                final = r.last["eval_return_mean"]
                rows.append({"task": task, "method": method, "seed": int(r.config["seed"]), "final_return": final,
                             "untrained": untrained, "best_mean": best, "reference": reference,
                             "reference_from": source,
                             "normalised": (final - untrained) / span if span > 0 else math.nan})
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
    text = ("Each point is a seed's final return normalised per task as (R − R_untrained) / (R_ref − R_untrained): "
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


def run(roots, out: pathlib.Path, lans_train: str | None, log=sys.stderr, planned: dict | None = None) -> int:
    """Writes the whole report; returns 0, or 1 when no ROOT holds a run directory at all."""
    roots = [roots] if isinstance(roots, pathlib.Path) else list(roots)
    root = roots[0] if len(roots) == 1 else " ".join(map(str, roots))
    c = Collected(roots, planned)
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
          "rollouts) enter the table and the figures.", ""]
    if c.groups:
        md += ["## Seeds and budgets", ""] + budget_lines(c) + [""]
        md += ["## Table 1", "", "[table1.md](table1.md), [table1.csv](table1.csv)", "",
               write_table(table_rows(c), out, comparison_rows(c), stuck_methods(c), regulariser_rows(c))]
        md += ["## Fig. 2: learning curves", ""]
        for task in c.tasks():
            name = f"fig2-{task}.png"
            figures.learning_curves(task, {m: runs for (t, m), runs in c.groups.items() if t == task}, out / name)
            md += [f"![{task}]({name})", ""]
    else:
        write_table([], out)
        md += ["No finished run: no table and no figures.", ""]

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
