"""lans-report's tables as CSV and markdown (table1.md, comparison/agreement/spread/regularisers.csv),
with the notes that say what each column and verdict reads."""

from __future__ import annotations

import csv
import math
import pathlib

from . import paper, rundir, stats, tables, verdicts

K = tables.LAST_K
LAST = tables.MEASURE_LABELS[tables.VERDICT_MEASURE]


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


def markdown_table(header: list[str], rows: list[dict], cells) -> list[str]:
    """A markdown table: the header, its rule, and a line of cells(row) per row."""
    return (["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
            + ["| " + " | ".join(cells(r)) + " |" for r in rows])


def interval(lo, hi, digits=1) -> str:
    """`[lo, hi]`, or an en dash without an interval."""
    if lo == "" or (isinstance(lo, float) and math.isnan(lo)):
        return "–"
    return f"[{fmt(lo, digits)}, {fmt(hi, digits)}]"


def with_interval(x, lo, hi, digits=1) -> str:
    """`x [lo, hi]`."""
    return f"{fmt(x, digits)} {interval(lo, hi, digits)}"


def welch_cell(r: dict, prefix: str = "") -> str:
    """A difference with its Welch interval, from r[prefix + "difference"] and r[prefix + "welch_ci95_*"]."""
    return with_interval(r[prefix + "difference"], r[prefix + "welch_ci95_low"], r[prefix + "welch_ci95_high"])


def exact_p(r: dict) -> str:
    """The permutation test's p and, in parentheses, the smallest p its seed counts allow."""
    if r.get("permutation_p", "") == "":
        return "–"
    return f"{fmt(r['permutation_p'], 3)} ({fmt(r['permutation_p_floor'], 3)})"


def t_words(ns) -> str:
    """`±4.30 standard errors at 3 seeds (2 degrees of freedom)` for each seed count n ≥ 2 in ns."""
    parts = [f"±{rundir.t_quantile(0.975, n - 1):.2f} standard errors at {n} seeds ({n - 1} degree"
             f"{'s' if n > 2 else ''} of freedom{', valid for normal returns but wide' if n == 2 else ''})"
             for n in sorted({n for n in ns if n >= 2})]
    return "; ".join(parts)


def table1_markdown(rows: list[dict]) -> list[str]:
    """Table 1: a row per task and method."""
    planned = any(r["seeds_planned"] != "" for r in rows)
    boot = any(r["seeds"] >= stats.BOOTSTRAP_MIN_SEEDS for r in rows)
    iqm = any(r["seeds"] >= stats.IQM_MIN_SEEDS for r in rows)
    header = (["task", "method", "setting", "seeds", f"{LAST}, mean (std)", "95% t interval of the mean"]
              + ([f"95% bootstrap interval ({stats.BOOTSTRAP_MIN_SEEDS}+ seeds)"] if boot else [])
              + ([f"IQM ({stats.IQM_MIN_SEEDS}+ seeds)"] if iqm else [])
              + ["last snapshot, mean (std)", f"per seed, {LAST}", "learning frames",
                 "paper, mean (spread) at 400M frames"])

    def cells(r):
        theirs = f"{fmt(r['paper_mean'], 1)} ({fmt(r['paper_spread'], 1)})" if r["paper_mean"] != "" else "–"
        seeds = f"{r['seeds']} of {r['seeds_planned']}" if planned and r["seeds_planned"] != "" else str(r["seeds"])
        per_seed = ", ".join(f"{float(x):,.1f}" for x in r["per_seed_last5"].split())
        out = [paper.task_label(r["task"]), paper.method_label(r["method"]), r["setting"] or "–", seeds,
               f"{fmt(r['last5_mean'])} ({fmt(r['last5_std'])})",
               interval(r["last5_t_ci95_low"], r["last5_t_ci95_high"], 2)]
        if boot:
            out.append(interval(r["last5_bootstrap_ci95_low"], r["last5_bootstrap_ci95_high"], 2))
        if iqm:
            out.append(fmt(r["last5_iqm"]))
        return out + [f"{fmt(r['final_return_mean'])} ({fmt(r['final_return_std'])})", per_seed,
                      r["learning_frames"], theirs]

    return markdown_table(header, rows, cells)


def eval_span(rows: list[dict], groups: dict | None) -> str:
    """`the last 5,120 gradient steps at eval_every = 1,024` when every group evaluates as often."""
    every = {(g[0].config or {}).get("eval_every") for g in (groups or {}).values() if g}
    if len(every) == 1 and None not in every:
        e = int(next(iter(every)))
        return f"; at eval_every = {e:,} gradient steps, the last {K * e:,} gradient steps"
    return ""


def table1_notes(rows: list[dict], groups: dict | None = None) -> str:
    """What Table 1's columns are; says once that the IQM and the bootstrap need four and five seeds."""
    ns = [r["seeds"] for r in rows]
    text = (f"Final return: the mean of each finished run's last {K} evaluations after the untrained one "
            f"(the {LAST}{eval_span(rows, groups)}; all of its evaluations where a run has fewer), "
            "eval_return_mean of a deterministic policy without reward scaling. The interval and every verdict "
            f"below read the {LAST}: a single evaluation of 16 episodes of one policy snapshot moves by more "
            "than the methods differ. The last snapshot (the last evaluation alone) is beside it. std: sample "
            "standard deviation over seeds (– with one seed). 95% t interval of the mean: mean ± t × std / √n, "
            "Student's t with n − 1 degrees of freedom, exact for normally distributed returns (– with one seed)")
    if any(n >= 2 for n in ns):
        text += ": " + t_words(ns)
    text += (f". A percentile bootstrap of the mean is shown only from {stats.BOOTSTRAP_MIN_SEEDS} seeds on "
             f"({stats.BOOTSTRAP_RESAMPLES} resamples, seed {stats.BOOTSTRAP_SEED}): below that its 95% interval "
             "is the range of the seeds, or nearly, not an interval of the mean. The interquartile mean (IQM) "
             f"is shown only from {stats.IQM_MIN_SEEDS} seeds on: below that it drops no seed and is the mean. "
             "Paper: Table 1 after 400M learning frames over five runs, in return units; its parenthesised "
             "spread is what the paper calls the variance. setting: the method's own hyperparameter as the "
             "runs used it (LANS c, DAE ν, GAUSSNOISE σ). table1.csv has the same numbers for the last snapshot "
             "(with its t interval) and the best return.")
    return text


def comparison_markdown(rows: list[dict]) -> list[str]:
    """The LANS vs GRU+SAC table, a row per task and measure."""
    return markdown_table(
        ["task", "return", "seeds (LANS / GRU+SAC)", "LANS − GRU+SAC [95% Welch interval]", "Welch df",
         "95% bootstrap interval", "exact test p (smallest possible)", "P(LANS > GRU+SAC) [bootstrap]"], rows,
        lambda r: [paper.task_label(r["task"]), tables.MEASURE_LABELS[r["measure"]],
                   f"{r['lans_seeds']} / {r['gru_sac_seeds']}", welch_cell(r), fmt(r["welch_df"], 1),
                   interval(r["bootstrap_ci95_low"], r["bootstrap_ci95_high"]), exact_p(r),
                   with_interval(r["p_improvement"], r["p_improvement_ci95_low"], r["p_improvement_ci95_high"], 2)])


def agreement_markdown(rows: list[dict]) -> list[str]:
    """The table of our LANS − GRU+SAC against the paper's."""
    return markdown_table(
        ["task", "seeds (LANS / GRU+SAC)", "paper: LANS, GRU+SAC at 400M frames", "paper: LANS − GRU+SAC",
         f"ours, {LAST}: LANS − GRU+SAC [95% Welch]", "95% bootstrap", "exact test p (smallest possible)",
         "smallest difference the Welch interval resolves", "last snapshot: LANS − GRU+SAC [95% Welch]",
         "against the paper"], rows,
        lambda r: [paper.task_label(r["task"]), f"{r['lans_seeds']} / {r['gru_sac_seeds']}",
                   f"{fmt(r['paper_lans'], 1)}, {fmt(r['paper_gru_sac'], 1)}", fmt(r["paper_difference"], 1),
                   welch_cell(r), interval(r["bootstrap_ci95_low"], r["bootstrap_ci95_high"]), exact_p(r),
                   fmt(r["welch_half_width"], 1),
                   welch_cell(r, "final_") if r["final_difference"] != "" else "–", r["verdict"]])


def spread_markdown(rows: list[dict]) -> list[str]:
    """The table of our spreads over seeds against the paper's."""
    def p(r):
        return f"{fmt(r['spread_permutation_p'], 3)} ({fmt(r['permutation_p_floor'], 3)})"

    return markdown_table(
        ["task", "seeds (LANS / GRU+SAC)", "paper: LANS, GRU+SAC spread", f"ours, {LAST}: LANS, GRU+SAC std",
         "LANS / GRU+SAC std [95% F interval, normal returns]", "permutation test p (smallest possible)",
         "ratio on the last snapshot, on the best return", "against the paper"], rows,
        lambda r: [paper.task_label(r["task"]), f"{r['lans_seeds']} / {r['gru_sac_seeds']}",
                   f"{fmt(r['paper_lans_spread'], 1)}, {fmt(r['paper_gru_sac_spread'], 1)}",
                   f"{fmt(r['lans_std'], 1)}, {fmt(r['gru_sac_std'], 1)}",
                   with_interval(r["std_ratio"], r["std_ratio_ci95_low"], r["std_ratio_ci95_high"], 2), p(r),
                   f"{fmt(r['final_std_ratio'])}, {fmt(r['best_std_ratio'])}", r["verdict"]])


def regulariser_markdown(rows: list[dict]) -> list[str]:
    """The table of LANS against DAE and GAUSSNOISE."""
    def theirs(r):
        if r["paper_lans"] == "" or r["paper_other"] == "":
            return "–"
        other = fmt(r["paper_other"], 1) + ("" if r["paper_matchable"] else " (no such return, §16)")
        return f"{fmt(r['paper_lans'], 1)}, {other}"

    return markdown_table(
        ["task", "X", "seeds (LANS / X)", "paper: LANS, X at 400M frames", f"ours, {LAST}: LANS − X [95% Welch]",
         "95% bootstrap", "P(LANS > X)", "exact test p (smallest possible)", "last snapshot: LANS − X [95% Welch]",
         "X's runs that left the untrained return", "against the paper"], rows,
        lambda r: [paper.task_label(r["task"]), paper.method_label(r["method"]),
                   f"{r['lans_seeds']} / {r['other_seeds']}", theirs(r), welch_cell(r),
                   interval(r["bootstrap_ci95_low"], r["bootstrap_ci95_high"]), fmt(r["p_improvement"]), exact_p(r),
                   welch_cell(r, "final_"), f"{r['other_left_untrained']} of {r['other_seeds']}", r["verdict"]])


def summary_line(rows: list[dict], what: str) -> str:
    """The counts of tables.summary in a sentence."""
    s = tables.summary(rows)
    ties = s["comparisons"] - s["paper_signed"]
    if s["comparisons"] == 1:
        # One task or comparison: its own sign and interval, not counts of a set.
        what = what[:-1] if what.endswith("s") else what
        text = (f"The one {what} {'has' if s['same_sign'] else 'does not have'} the paper's sign"
                + (" (the paper has a tie)" if ties else "")
                + f"; {'the Welch interval leaves out 0' if s['decided'] else 'its seeds do not decide it'}")
        return text + "."
    text = (f"Of the {s['comparisons']} {what}, {s['same_sign']} have the paper's sign"
            + (f" (not counting {ties} where the paper has a tie)" if ties else "")
            + f"; the Welch interval leaves out 0 in {s['decided']}")
    if s["decided"]:
        text += f", {s['decided_same']} of them with the paper's sign"
        if s["decided_opposite"]:
            text += f" and {s['decided_opposite']} with the opposite one"
    return text + "."


def how_to_read(comparison: list[dict], regularisers: list[dict]) -> str:
    """What the seed counts of these tables can and cannot decide, in numbers."""
    verdict_rows = [r for r in comparison if r["measure"] == tables.VERDICT_MEASURE]
    pairs = sorted({(r["lans_seeds"], r["gru_sac_seeds"]) for r in verdict_rows}
                   | {(r["lans_seeds"], r["other_seeds"]) for r in regularisers})
    floors = ", ".join(f"{stats.permutation_p_floor(n, m):.3f} with {n} / {m} seeds" for n, m in pairs)
    ns = sorted({n for pair in pairs for n in pair})
    dfs = [r["welch_df"] for r in verdict_rows + list(regularisers) if not math.isnan(r["welch_df"])]
    text = ("## How to read these tables\n\n"
            f"What the seed counts here can decide. The exact permutation test's p cannot go below {floors}, "
            "whatever the returns: below five seeds a side no difference can reach p < 0.05 by it (the paper's "
            "five a side could reach 0.008). "
            + (f"A t interval of a mean is {t_words(ns)}." if t_words(ns) else
               "A t interval of a mean needs two seeds: with one a side there is none, and no difference here "
               "is more than the difference between two runs."))
    if dfs:
        lo, hi = min(dfs), max(dfs)
        tq = [f"±{rundir.t_quantile(0.975, d):.2f}" for d in (hi, lo)]
        dfs_text = f"{lo:.1f}" if f"{lo:.1f}" == f"{hi:.1f}" else f"between {lo:.1f} and {hi:.1f}"
        t_text = tq[0] if tq[0] == tq[1] else f"{tq[0]} to {tq[1]}"
        text += (f" The Welch interval of a difference has {dfs_text} degrees of freedom here ({t_text} standard "
                 "errors); "
                 + "it leaves out 0 only for a difference of the means larger than its half-width, printed as the "
                 "smallest difference the Welch interval resolves at the observed spreads (a true difference of "
                 "that size would come out that large only about half the time).")
    text += (" So a Welch interval that leaves out 0 is the sign these seeds point to, at 95% if returns are "
             "normal; it is not significance by a test that assumes nothing, and no table here measures a size. "
             "A spread ratio's F interval leans on normal returns harder still; the permutation test of the "
             "spreads does not, and has the same floor as the test of the means.\n")
    return text


def write_table(rows: list[dict], out: pathlib.Path, comparison: list[dict] | None = None,
                stuck: dict[str, list[str]] | None = None, regularisers: list[dict] | None = None,
                groups: dict | None = None) -> str:
    """Writes table1.csv, table1.md, (with LANS and GRU+SAC) comparison.csv, agreement.csv and spread.csv,
    and (with LANS and DAE or GAUSSNOISE) regularisers.csv; returns the markdown. `stuck`:
    tables.stuck_methods, for the agreement verdicts; `regularisers`: tables.regulariser_rows; `groups`:
    the runs of each (task, method), for how often they evaluate."""
    write_csv(out / "table1.csv", tables.TABLE_COLUMNS, rows)
    text = "\n".join(table1_markdown(rows)) + "\n"
    notes = "\n" + table1_notes(rows, groups) + "\n"
    regularisers = regularisers or []
    if comparison:
        notes += "\n" + how_to_read(comparison, regularisers)
        write_csv(out / "comparison.csv", tables.COMPARISON_COLUMNS, comparison)
        notes += ("\n## LANS vs GRU+SAC\n\n" + "\n".join(comparison_markdown(comparison)) + "\n\n"
                  f"{LAST}: the mean of a run's last {K} evaluations (what the verdicts read); last snapshot: its "
                  "last evaluation; best: its largest evaluation after the untrained one. LANS − GRU+SAC: "
                  "difference of the means over seeds, with Welch's t interval (Welch–Satterthwaite degrees of "
                  "freedom, beside it), exact for normally distributed returns whatever the two spreads. Beside it "
                  "a stratified percentile bootstrap (each method's seeds resampled on their own, "
                  f"{stats.BOOTSTRAP_RESAMPLES} resamples, seed {stats.BOOTSTRAP_SEED}), which at three seeds a "
                  "side is narrower than the seeds' spread warrants, and the exact two-sided permutation test of "
                  "the difference of means over every way to split the pooled seeds into groups of the two "
                  "methods' sizes, with in parentheses the smallest p those sizes allow. P(LANS > GRU+SAC): the "
                  "fraction of (LANS seed, GRU+SAC seed) pairs in which LANS scores higher, ties counting one half "
                  "(rliable's probability of improvement), with the same bootstrap's interval. "
                  "[comparison.csv](comparison.csv)\n")
        agreement = tables.agreement_rows(comparison, stuck=stuck)
        if agreement:
            write_csv(out / "agreement.csv", tables.AGREEMENT_COLUMNS, agreement)
            notes += ("\n## Against the paper's ordering\n\n" + "\n".join(agreement_markdown(agreement)) +
                      f"\n\nThe {LAST}'s LANS − GRU+SAC beside the paper's (Table 1, five runs at 400M frames; ours "
                      "at the learning frames of the table above), with the last snapshot's beside it. The verdict "
                      f"reads the {LAST}'s Welch interval: where it leaves out 0, the sign these seeds point to; "
                      "where it includes 0, the seeds do not separate the methods, whatever the sign of the "
                      "difference. Below the paper's budget, agreeing in sign is the most this table can show, not "
                      "agreeing in size. Where a method never left the untrained return (a run left it when "
                      f"{verdicts.LEFT}), the verdict says so: the difference there is not between two policies "
                      "that learned the task. " + summary_line(agreement, "tasks") +
                      " [agreement.csv](agreement.csv)\n")
        spread = tables.spread_rows(comparison)
        if spread:
            write_csv(out / "spread.csv", tables.SPREAD_COLUMNS, spread)
            notes += ("\n## Spread over seeds, against the paper's\n\n" + "\n".join(spread_markdown(spread)) +
                      "\n\nThe paper's caption claims LANS \"controlled variance\" where it does not have the best "
                      f"return. std: the sample standard deviation over seeds of the {LAST}, which the verdict "
                      "reads; the same ratio on the last snapshot and on the best return is beside it. The ratio's "
                      "95% interval comes from the F distribution of a ratio of sample variances, which holds only "
                      "for normally distributed returns across seeds (with three seeds a side it is [ratio / 6.24, "
                      "ratio × 6.24]); seeds that learn beside seeds that do not are not normal. The check that "
                      "does without it is a permutation test of the log ratio of the spreads: each return replaced "
                      "by its deviation from its method's mean, the pooled deviations split every way into groups "
                      "of the two methods' sizes, and |log(S_a / S_b)| of each split compared with the observed "
                      "one (approximate, since deviations from an estimated mean are only nearly exchangeable); its "
                      "smallest p is that of the test of the means, 0.1 with three seeds a side. The verdict calls a "
                      f"direction settled only when the F interval leaves out 1 and the permutation p is at most "
                      f"{verdicts.ALPHA}. The paper's parenthesised figures (five runs) are compared only in "
                      "direction: its caption calls them variances while they share the means' units, and either "
                      "reading orders the two methods the same way. [spread.csv](spread.csv)\n")
    if regularisers:
        write_csv(out / "regularisers.csv", tables.REGULARISER_COLUMNS, regularisers)
        notes += ("\n## LANS against the other regularisers\n\n" + "\n".join(regulariser_markdown(regularisers)) +
                  "\n\nThe paper's Sec. 5.2 says the competing regularisers, DAE and GAUSSNOISE, \"fail to learn "
                  "meaningful policies\" across all experiments, and its Table 1 puts both below LANS on every "
                  f"locomotion task. LANS − X: the {LAST}'s difference of the means over seeds, with the Welch "
                  "interval, bootstrap interval, probability of improvement and exact test of the LANS vs GRU+SAC "
                  "table, and the last snapshot's difference beside it. The verdict reads the sign against the "
                  "paper's (Table 1's LANS − X; on Reacher, whose return is never positive, the table's DAE and "
                  "GAUSSNOISE entries are no return a run can have, so the text's claim, LANS ahead, is read) from "
                  "the Welch interval, as the ordering above. Apart from the sign it counts X's runs that left the "
                  f"untrained return (a run left it when {verdicts.LEFT}): the paper's \"fail to learn\" is about X "
                  "alone. " + summary_line(regularisers, "comparisons") + " [regularisers.csv](regularisers.csv)\n")
    (out / "table1.md").write_text("# Table 1: final evaluation return\n\n" + text + notes)
    return text + notes


def wall(seconds: float) -> str:
    """Seconds as `1 h 02 min` or `34 min 05 s`."""
    if not math.isfinite(seconds):
        return "–"
    s = int(round(seconds))
    return f"{s // 3600} h {s % 3600 // 60:02d} min" if s >= 3600 else f"{s // 60} min {s % 60:02d} s"


def readout_markdown(rows: list[dict]) -> list[str]:
    """The readout table: a row per run, done or in progress."""
    return markdown_table(
        ["run", "state", "rollouts", "last evaluation", f"{LAST} so far", "best so far (at rollout)", "wall time"],
        rows,
        lambda r: [r["run"], "**in progress**" if r["state"] == "in progress" else r["state"],
                   f"{r['rollouts_reached']} of {r['rollouts_total']}", fmt(r["last_eval_return"], 1),
                   fmt(r["last5_mean"], 1) + ("" if r["last_k"] in (K, 0) else f" (last {r['last_k']})"),
                   f"{fmt(r['best_return'], 1)} ({r['best_rollout']})" if r["best_rollout"] != "" else "–",
                   wall(r["wall_time_s"])])
