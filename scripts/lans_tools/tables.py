"""The numbers of lans-report's tables: one row per (task, method) for Table 1, per task and measure for
LANS against GRU+SAC, against the paper's ordering and spreads, LANS against the other regularisers, and
the readout of runs in progress. `c` is a report.Collected (groups of done runs, partial runs)."""

from __future__ import annotations

import math

from . import paper, rundir, schema, stats, verdicts

LAST_K = rundir.LAST_K
# The three ways a run's return is read: the mean of its last LAST_K evaluations (what the verdicts
# read), its last evaluation alone, and its best evaluation after the untrained one.
MEASURES = ("last5", "final", "best")
MEASURE_LABELS = {"last5": f"last-{LAST_K} mean", "final": "last snapshot", "best": "best"}
VERDICT_MEASURE = "last5"
# The hyperparameter of each method's own (config.txt key, symbol), as lans-train lists them
# (lans::noise_methods); GRU+SAC has none.
METHOD_SETTINGS = {m["name"]: (m["parameter"], m["symbol"]) for m in schema.methods() if m["parameter"]}
# The methods the paper calls the competing regularisers (Sec. 5.2), in its order: every one but LANS and
# the baseline it regularises.
REGULARISERS = tuple(m["name"] for m in schema.methods() if m["name"] not in ("lans", "gru_sac"))

TABLE_COLUMNS = ["task", "method", "setting", "seeds", "seeds_planned", "seed_list", "last_k",
                 "last5_mean", "last5_std", "last5_t_ci95_low", "last5_t_ci95_high", "last5_bootstrap_ci95_low",
                 "last5_bootstrap_ci95_high", "last5_iqm", "per_seed_last5",
                 "final_return_mean", "final_return_std", "final_t_ci95_low", "final_t_ci95_high",
                 "final_return_iqm", "per_seed", "best_return_mean", "learning_frames", "rollouts",
                 "grad_steps_per_rollout", "paper_mean", "paper_spread"]
DIFFERENCE_COLUMNS = ["difference", "welch_ci95_low", "welch_ci95_high", "welch_df", "welch_half_width",
                      "bootstrap_ci95_low", "bootstrap_ci95_high", "p_improvement", "p_improvement_ci95_low",
                      "p_improvement_ci95_high", "permutation_p", "permutation_p_floor"]
COMPARISON_COLUMNS = (["task", "measure", "lans_seeds", "gru_sac_seeds", "lans_mean", "gru_sac_mean"]
                      + DIFFERENCE_COLUMNS + ["lans_std", "gru_sac_std", "std_ratio", "std_ratio_ci95_low",
                                              "std_ratio_ci95_high", "spread_permutation_p"])
AGREEMENT_COLUMNS = ["task", "measure", "lans_seeds", "gru_sac_seeds", "paper_lans", "paper_gru_sac",
                     "paper_difference", "difference", "welch_ci95_low", "welch_ci95_high", "welch_df",
                     "welch_half_width", "bootstrap_ci95_low", "bootstrap_ci95_high", "permutation_p",
                     "permutation_p_floor", "final_difference", "final_welch_ci95_low", "final_welch_ci95_high",
                     "sign", "decided", "not_learned", "verdict"]
SPREAD_COLUMNS = ["task", "measure", "lans_seeds", "gru_sac_seeds", "lans_std", "gru_sac_std", "std_ratio",
                  "std_ratio_ci95_low", "std_ratio_ci95_high", "spread_permutation_p", "permutation_p_floor",
                  "final_std_ratio", "final_spread_permutation_p", "best_std_ratio", "best_spread_permutation_p",
                  "paper_lans_spread", "paper_gru_sac_spread", "paper_smaller", "ours_smaller", "decided_if_normal",
                  "decided", "verdict"]
REGULARISER_COLUMNS = (["task", "method", "measure", "lans_seeds", "other_seeds", "lans_mean", "other_mean"]
                       + DIFFERENCE_COLUMNS + ["final_difference", "final_welch_ci95_low", "final_welch_ci95_high",
                                               "paper_lans", "paper_other", "paper_difference", "paper_matchable",
                                               "claim_sign", "sign", "other_left_untrained", "gru_sac_left_untrained",
                                               "gru_sac_seeds", "decided", "verdict"])
READOUT_COLUMNS = ["run", "task", "method", "seed", "state", "rollouts_reached", "rollouts_total", "last_eval_return",
                   "last_k", "last5_mean", "best_return", "best_rollout",
                   "wall_time_s"]


def finals(runs) -> list[float]:
    """Each run's last evaluation."""
    return [r.last["eval_return_mean"] for r in runs]


def last_k_means(runs) -> list[float]:
    """Each run's mean over its last LAST_K evaluations after the untrained one."""
    return [rundir.last_k_mean(r.metrics) for r in runs]


def bests(runs) -> list[float]:
    """Each run's best return (the largest evaluation after the untrained one)."""
    return [rundir.best_row(r.metrics)["eval_return_mean"] for r in runs]


MEASURE_VALUES = {"last5": last_k_means, "final": finals, "best": bests}


def last_k_used(runs) -> str:
    """How many evaluations each run's last-k mean averages ("5", or e.g. "4/5" where runs differ)."""
    return "/".join(str(k) for k in sorted({len(rundir.last_evaluations(r.metrics)) for r in runs}))


def method_setting(method: str, config: dict[str, str]) -> str:
    """The method's own hyperparameter as a run used it, e.g. `c = 0.1`; empty for GRU+SAC."""
    if method not in METHOD_SETTINGS or METHOD_SETTINGS[method][0] not in config:
        return ""
    key, symbol = METHOD_SETTINGS[method]
    return f"{symbol} = {float(config[key]):g}"


def iqm_or_nan(xs) -> float:
    """The interquartile mean from stats.IQM_MIN_SEEDS seeds on; NaN below (where it is the mean)."""
    return stats.iqm(xs) if len(xs) >= stats.IQM_MIN_SEEDS else math.nan


def bootstrap_or_nan(xs) -> tuple[float, float]:
    """The bootstrap interval of the mean from stats.BOOTSTRAP_MIN_SEEDS seeds on; NaN below."""
    return stats.bootstrap_ci(xs) if len(xs) >= stats.BOOTSTRAP_MIN_SEEDS else (math.nan, math.nan)


def table_rows(c) -> list[dict]:
    """One Table 1 row per (task, method) group of done runs."""
    ref = paper.table1()
    rows = []
    for (task, method), runs in c.groups.items():
        last5, final = last_k_means(runs), finals(runs)
        frames = sorted({int(r.last["learning_frames"]) for r in runs})
        tlo, thi = stats.t_interval(last5)
        blo, bhi = bootstrap_or_nan(last5)
        flo, fhi = stats.t_interval(final)
        p = ref.get((task, method))
        planned = c.planned.get((task, method))
        rows.append({"task": task, "method": method, "setting": method_setting(method, runs[0].config),
                     "seeds": len(runs), "seeds_planned": len(planned) if planned else "",
                     "seed_list": " ".join(r.config["seed"] for r in runs), "last_k": last_k_used(runs),
                     "last5_mean": stats.mean(last5), "last5_std": stats.std(last5),
                     "last5_t_ci95_low": tlo, "last5_t_ci95_high": thi,
                     "last5_bootstrap_ci95_low": blo, "last5_bootstrap_ci95_high": bhi,
                     "last5_iqm": iqm_or_nan(last5), "per_seed_last5": " ".join(f"{x:.9g}" for x in last5),
                     "final_return_mean": stats.mean(final), "final_return_std": stats.std(final),
                     "final_t_ci95_low": flo, "final_t_ci95_high": fhi, "final_return_iqm": iqm_or_nan(final),
                     "per_seed": " ".join(f"{x:.9g}" for x in final), "best_return_mean": stats.mean(bests(runs)),
                     "learning_frames": "/".join(str(f) for f in frames),
                     "rollouts": runs[0].config["rollouts"],
                     "grad_steps_per_rollout": runs[0].config.get("grad_steps_per_rollout", ""),
                     "paper_mean": p[0] if p else "", "paper_spread": p[1] if p else ""})
    return rows


def difference_stats(x, y) -> dict:
    """mean(x) − mean(y) with its Welch interval (and degrees of freedom, and the half-width: the smallest
    difference that interval would leave 0 out for at these spreads), the stratified bootstrap interval,
    P(X > Y) with its bootstrap interval, and the exact permutation test's p with its floor."""
    w = stats.welch(x, y)
    _, blo, bhi = stats.difference_ci(x, y)
    plo, phi = stats.probability_of_improvement_ci(x, y)
    return {"difference": w["difference"], "welch_ci95_low": w["low"], "welch_ci95_high": w["high"],
            "welch_df": w["df"], "welch_half_width": w["half_width"], "bootstrap_ci95_low": blo,
            "bootstrap_ci95_high": bhi, "p_improvement": stats.probability_of_improvement(x, y),
            "p_improvement_ci95_low": plo, "p_improvement_ci95_high": phi,
            "permutation_p": stats.permutation_p(x, y), "permutation_p_floor": stats.permutation_p_floor(len(x), len(y))}


def comparison_rows(c) -> list[dict]:
    """Per task with finished LANS and GRU+SAC runs, for each of MEASURES: difference_stats, the standard
    deviations and their ratio with its F interval and the permutation test of the spreads."""
    rows = []
    for task in c.tasks():
        lans, base = c.groups.get((task, "lans")), c.groups.get((task, "gru_sac"))
        if not lans or not base:
            continue
        for measure in MEASURES:
            x, y = MEASURE_VALUES[measure](lans), MEASURE_VALUES[measure](base)
            ratio, rlo, rhi = stats.std_ratio_ci(x, y)
            rows.append({"task": task, "measure": measure, "lans_seeds": len(x), "gru_sac_seeds": len(y),
                         "lans_mean": stats.mean(x), "gru_sac_mean": stats.mean(y), **difference_stats(x, y),
                         "lans_std": stats.std(x), "gru_sac_std": stats.std(y), "std_ratio": ratio,
                         "std_ratio_ci95_low": rlo, "std_ratio_ci95_high": rhi,
                         "spread_permutation_p": stats.spread_permutation_p(x, y)})
    return rows


def sign(x: float) -> int:
    """-1, 0 or +1."""
    return (x > 0) - (x < 0)


def by_measure(comparison: list[dict]) -> dict:
    """task -> measure -> comparison row."""
    out = {}
    for r in comparison:
        out.setdefault(r["task"], {})[r["measure"]] = r
    return out


def paper_pairs(comparison: list[dict], ref: dict):
    """Per task of the paper's Table 1 with a comparison row of VERDICT_MEASURE: (the task's rows by
    measure, the paper's LANS (mean, spread), its GRU+SAC (mean, spread))."""
    for task, rows in by_measure(comparison).items():
        if VERDICT_MEASURE in rows and (task, "lans") in ref and (task, "gru_sac") in ref:
            yield rows, ref[(task, "lans")], ref[(task, "gru_sac")]


def agreement_rows(comparison: list[dict], ref: dict | None = None,
                   stuck: dict[str, list[str]] | None = None) -> list[dict]:
    """Per task of the paper's Table 1, the last-k mean's LANS − GRU+SAC against the paper's difference:
    whether the signs agree and whether the Welch interval leaves out 0 (verdicts.sign_verdict), the
    last snapshot's difference beside it. `stuck` (stuck_methods) names, per task, the methods none of
    whose runs left the untrained return; the verdict then says so, since the difference is then not
    between two policies that learned the task, whatever its sign."""
    ref = paper.table1() if ref is None else ref
    stuck = {} if stuck is None else stuck
    rows = []
    for by, (pl, _), (pg, _) in paper_pairs(comparison, ref):
        r, snap = by[VERDICT_MEASURE], by.get("final", {})
        theirs, ours = sign(pl - pg), sign(r["difference"])
        agreement = "paper_tie" if theirs == 0 else "same" if ours == theirs else "opposite"
        decided, verdict = verdicts.sign_verdict(None if theirs == 0 else ours == theirs, r["welch_ci95_low"],
                                                 r["welch_ci95_high"], "LANS" if ours > 0 else "GRU+SAC")
        not_learned = [m for m in ("lans", "gru_sac") if m in stuck.get(r["task"], [])]
        verdict += verdicts.stuck_suffix(not_learned)
        rows.append({"task": r["task"], "measure": VERDICT_MEASURE, "lans_seeds": r["lans_seeds"],
                     "gru_sac_seeds": r["gru_sac_seeds"], "paper_lans": pl, "paper_gru_sac": pg,
                     "paper_difference": pl - pg, "difference": r["difference"],
                     "welch_ci95_low": r["welch_ci95_low"], "welch_ci95_high": r["welch_ci95_high"],
                     "welch_df": r.get("welch_df", ""), "welch_half_width": r.get("welch_half_width", ""),
                     "bootstrap_ci95_low": r.get("bootstrap_ci95_low", ""),
                     "bootstrap_ci95_high": r.get("bootstrap_ci95_high", ""),
                     "permutation_p": r.get("permutation_p", ""), "permutation_p_floor": r.get("permutation_p_floor", ""),
                     "final_difference": snap.get("difference", ""), "final_welch_ci95_low": snap.get("welch_ci95_low", ""),
                     "final_welch_ci95_high": snap.get("welch_ci95_high", ""),
                     "sign": agreement, "decided": decided, "not_learned": " ".join(not_learned), "verdict": verdict})
    return rows


def spread_rows(comparison: list[dict], ref: dict | None = None) -> list[dict]:
    """Per task of the paper's Table 1, the last-k mean's spread over seeds: LANS's standard deviation over
    GRU+SAC's with its F interval (which assumes normal returns) and the permutation test of the log ratio
    (which does not), against which of the two the paper's parenthesised spread is smaller ("controlled
    variance", its caption's claim for LANS); the same ratio on the last snapshot and the best return
    beside it. The paper's caption calls its figures variances while they share the means' units; either
    reading orders the two methods the same way, so only the direction is compared."""
    ref = paper.table1() if ref is None else ref
    rows = []
    for by, (_, sl), (_, sg) in paper_pairs(comparison, ref):
        r = by[VERDICT_MEASURE]
        paper_smaller = "lans" if sl < sg else "gru_sac" if sg < sl else "tie"
        ratio, lo, hi = r["std_ratio"], r["std_ratio_ci95_low"], r["std_ratio_ci95_high"]
        ours_smaller = "" if math.isnan(ratio) else "lans" if ratio < 1 else "gru_sac" if ratio > 1 else "tie"
        floor = stats.permutation_p_floor(r["lans_seeds"], r["gru_sac_seeds"])
        perm = r.get("spread_permutation_p", math.nan)
        if_normal, decided, verdict = verdicts.spread_verdict(paper_smaller, ours_smaller, lo, hi, perm,
                                                              r["lans_seeds"], r["gru_sac_seeds"])
        other = {m: by.get(m, {}) for m in ("final", "best")}
        rows.append({"task": r["task"], "measure": VERDICT_MEASURE, "lans_seeds": r["lans_seeds"],
                     "gru_sac_seeds": r["gru_sac_seeds"], "lans_std": r["lans_std"], "gru_sac_std": r["gru_sac_std"],
                     "std_ratio": ratio, "std_ratio_ci95_low": lo, "std_ratio_ci95_high": hi,
                     "spread_permutation_p": perm, "permutation_p_floor": floor,
                     "final_std_ratio": other["final"].get("std_ratio", ""),
                     "final_spread_permutation_p": other["final"].get("spread_permutation_p", ""),
                     "best_std_ratio": other["best"].get("std_ratio", ""),
                     "best_spread_permutation_p": other["best"].get("spread_permutation_p", ""),
                     "paper_lans_spread": sl, "paper_gru_sac_spread": sg, "paper_smaller": paper_smaller,
                     "ours_smaller": ours_smaller, "decided_if_normal": if_normal, "decided": decided,
                     "verdict": verdict})
    return rows


def stuck_methods(c) -> dict[str, list[str]]:
    """task -> the methods among LANS and GRU+SAC none of whose runs left the untrained return."""
    out = {}
    for task in c.tasks():
        stuck = [m for m in ("lans", "gru_sac") if c.groups.get((task, m))
                 and not any(rundir.left_untrained(r) for r in c.groups[(task, m)])]
        if stuck:
            out[task] = stuck
    return out


def regulariser_rows(c, ref: dict | None = None) -> list[dict]:
    """Per task with finished LANS runs and, for each of DAE and GAUSSNOISE with finished runs, the last-k
    mean's LANS − X (difference_stats, the last snapshot's difference beside it) against the paper's
    claim that X trails LANS, and how many of X's runs left the untrained return."""
    ref = paper.table1() if ref is None else ref
    rows = []
    for task in c.tasks():
        lans = c.groups.get((task, "lans"))
        for method in REGULARISERS:
            other = c.groups.get((task, method))
            if not lans or not other:
                continue
            x, y = last_k_means(lans), last_k_means(other)
            d = difference_stats(x, y)
            snap = stats.welch(finals(lans), finals(other))
            pl, po = ref.get((task, "lans")), ref.get((task, method))
            matchable = (pl is not None and po is not None and paper.matchable(task, pl[0])
                         and paper.matchable(task, po[0]))
            # Where the table has no usable pair, the text's claim: the regularisers trail LANS everywhere.
            claim = sign(pl[0] - po[0]) if matchable else 1
            ours = sign(d["difference"])
            left = sum(rundir.left_untrained(r) for r in other)
            gru = c.groups.get((task, "gru_sac")) or []
            gru_left = sum(rundir.left_untrained(r) for r in gru) if gru else None
            decided, verdict = verdicts.regulariser_verdict(d["difference"], d["welch_ci95_low"], d["welch_ci95_high"],
                                                            len(y), claim, method, left, gru_left)
            rows.append({"task": task, "method": method, "measure": VERDICT_MEASURE, "lans_seeds": len(x),
                         "other_seeds": len(y), "lans_mean": stats.mean(x), "other_mean": stats.mean(y), **d,
                         "final_difference": snap["difference"], "final_welch_ci95_low": snap["low"],
                         "final_welch_ci95_high": snap["high"],
                         "paper_lans": pl[0] if pl else "", "paper_other": po[0] if po else "",
                         "paper_difference": pl[0] - po[0] if matchable else "", "paper_matchable": matchable,
                         "claim_sign": claim,
                         "sign": "paper_tie" if claim == 0 else "same" if ours == claim else "opposite",
                         "other_left_untrained": left,
                         "gru_sac_left_untrained": "" if gru_left is None else gru_left, "gru_sac_seeds": len(gru),
                         "decided": decided, "verdict": verdict})
    return rows


def readout_rows(c) -> list[dict]:
    """One row per run with an evaluation, done or in progress (c.readout_runs()): the rollout of its last
    evaluation against its config.txt's rollouts, that evaluation's return, the mean of its last LAST_K evaluations so far, its
    best evaluation so far, and the wall time of its last row."""
    rows = []
    for (task, method), runs in c.readout_runs().items():
        for r in runs:
            last = r.last
            best = rundir.best_row(r.metrics)
            rows.append({"run": c.rel(r), "task": task, "method": method, "seed": int(r.config["seed"]),
                         "state": "done" if r.state == rundir.DONE else "in progress",
                         "rollouts_reached": int(last["rollouts"]), "rollouts_total": int(r.config["rollouts"]),
                         "last_eval_return": last["eval_return_mean"],
                         "last_k": len(rundir.last_evaluations(r.metrics)), "last5_mean": rundir.last_k_mean(r.metrics),
                         "best_return": best["eval_return_mean"] if len(r.metrics) > 1 else math.nan,
                         "best_rollout": int(best["rollouts"]) if len(r.metrics) > 1 else "",
                         "wall_time_s": last["wall_time_s"]})
    return rows


def summary(rows: list[dict]) -> dict:
    """Counts over agreement or regulariser rows: comparisons, those where the paper has a sign, those
    whose point estimate has the paper's sign, those whose Welch interval leaves out 0, and of those how
    many have the paper's sign."""
    signed = [r for r in rows if r["sign"] != "paper_tie"]
    decided = [r for r in rows if r["decided"] is True or r["decided"] == "True"]
    return {"comparisons": len(rows), "paper_signed": len(signed),
            "same_sign": sum(r["sign"] == "same" for r in rows), "decided": len(decided),
            "decided_same": sum(r["sign"] == "same" for r in decided),
            "decided_opposite": sum(r["sign"] == "opposite" for r in decided)}
