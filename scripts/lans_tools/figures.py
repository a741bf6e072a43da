"""The report's pictures: learning curves (Fig. 2), normalised curvature (Fig. 3), robustness across omega."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from . import schema  # noqa: E402
from .paper import method_label, task_label  # noqa: E402
from .rundir import DONE, LAST_K  # noqa: E402

COLORS = {"lans": "tab:blue", "gru_sac": "tab:orange", "dae": "tab:green", "gauss": "tab:red"}
# lans-train's order of its methods (lans::noise_methods): Table 1's columns.
METHOD_ORDER = [m["name"] for m in schema.methods()]


def method_sort_key(method: str):
    """LANS, GRU+SAC, DAE, GAUSSNOISE first, anything else after, by name."""
    return (METHOD_ORDER.index(method) if method in METHOD_ORDER else len(METHOD_ORDER), method)


def learning_frames_per_rollout(runs) -> int | None:
    """The learning frames one rollout adds, when every evaluation of every run has the same ratio
    (lans-train trains a fixed number of gradient steps per rollout); None otherwise."""
    ratios = {row["learning_frames"] / row["rollouts"] for r in runs for row in r.metrics if row["rollouts"] > 0}
    if len(ratios) != 1:
        return None
    ratio = ratios.pop()
    return int(ratio) if float(ratio).is_integer() else None


def mean_curve(runs) -> tuple[list[float], list[float]]:
    """The mean evaluation return over `runs` at each rollout every one of them evaluated at."""
    per_run = [{row["rollouts"]: row["eval_return_mean"] for row in r.metrics} for r in runs]
    common = sorted(set.intersection(*(set(d) for d in per_run))) if per_run else []
    return common, [float(np.mean([d[x] for d in per_run])) for x in common]


def _y_limits(groups: dict, untrained: float, paper_values: dict) -> tuple[float, float]:
    """The return axis: every evaluation and the untrained line, and a paper value when it is no further
    out than 0.3 of the data's span (farther ones are drawn as arrows at the edge, so that the curves keep
    the height)."""
    ys = [row["eval_return_mean"] for runs in groups.values() for r in runs for row in r.metrics
          if math.isfinite(row["eval_return_mean"])] + [untrained]
    lo, hi = min(ys), max(ys)
    span = hi - lo or max(1.0, abs(hi))
    for v in paper_values.values():
        if lo - 0.3 * span <= v <= hi + 0.3 * span:
            lo, hi = min(lo, v), max(hi, v)
    pad = 0.07 * (hi - lo or 1.0)
    return lo - pad, hi + pad


def learning_curves(task: str, groups: dict, path, paper_values: dict | None = None) -> None:
    """Fig. 2 for one task, a panel per method (shared axes): each run a thin line (dashed while it is in
    progress), the mean over the method's runs a thick one (over its done runs where it has any), the
    other methods' means in grey, the untrained return (mean of every run's first evaluation) dotted,
    and the paper's Table 1 value (`paper_values`: method -> return) as a marker at the right edge, or an
    arrow with its number where it is off the scale. x: rollouts, learning frames on the top axis."""
    paper_values = paper_values or {}
    methods = sorted(groups, key=method_sort_key)
    all_runs = [r for m in methods for r in groups[m]]
    untrained = float(np.mean([r.metrics[0]["eval_return_mean"] for r in all_runs]))
    total = max(int(r.config["rollouts"]) for r in all_runs)
    edge = total * 1.05
    means = {}
    for m in methods:
        done = [r for r in groups[m] if r.state == DONE]
        means[m] = (mean_curve(done or groups[m]), not done)
    lo, hi = _y_limits(groups, untrained, paper_values)
    per_rollout = learning_frames_per_rollout(all_runs)

    ncols = 1 if len(methods) == 1 else 2
    nrows = math.ceil(len(methods) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(max(8.0, 5.4 * ncols + 0.4), 3.2 * nrows + 1.5), sharex=True,
                             sharey=True, squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= len(methods):
            ax.set_visible(False)
            continue
        method = methods[k]
        color = COLORS.get(method, "tab:purple")
        for other in methods:
            if other != method:
                (xs, ys), _ = means[other]
                ax.plot(xs, ys, color="0.72", lw=1.0, zorder=1)
        ax.axhline(untrained, color="black", lw=1.0, ls=":", zorder=2)
        runs = groups[method]
        for r in runs:
            xs = [row["rollouts"] for row in r.metrics]
            ys = [row["eval_return_mean"] for row in r.metrics]
            partial = r.state != DONE
            ax.plot(xs, ys, color=color, lw=0.9, alpha=0.75, ls="--" if partial else "-", zorder=3)
            if partial:
                ax.plot(xs[-1:], ys[-1:], "o", mfc="white", mec=color, ms=4, zorder=4)
        (xs, ys), from_partial = means[method]
        if len(runs) > 1:
            ax.plot(xs, ys, color=color, lw=2.6, ls="--" if from_partial else "-", zorder=5)
        if method in paper_values:
            v = paper_values[method]
            shown = min(max(v, lo), hi)
            marker = "D" if v == shown else ("^" if v > hi else "v")
            y = shown if v == shown else (hi - 0.03 * (hi - lo) if v > hi else lo + 0.03 * (hi - lo))
            ax.plot([edge], [y], marker=marker, ms=8, color=color, mec="black", mew=0.8, clip_on=False, zorder=6)
            # Below the marker on a white ground: a curve that ends near the paper's value runs through
            # the space left of it.
            ax.annotate(f"paper {v:,.0f}" if abs(v) >= 100 else f"paper {v:,.1f}", (edge, y), xytext=(0, -9),
                        textcoords="offset points", ha="center", va="top", fontsize=8, color="black", zorder=7,
                        bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
        done = sum(r.state == DONE for r in runs)
        parts = ([f"{done} seed{'s' if done != 1 else ''}"] if done else []) + (
            [f"{len(runs) - done} in progress"] if len(runs) > done else [])
        title = f"{method_label(method)}: {', '.join(parts)}"
        ax.set_title(title, fontsize=10, color=color, fontweight="bold")
        ax.set_xlim(0, edge * 1.02)
        ax.set_ylim(lo, hi)
        ax.grid(alpha=0.3)
        if k % ncols == 0:
            ax.set_ylabel("evaluation return")
        if k >= len(methods) - ncols:
            ax.set_xlabel("rollouts")
            ax.tick_params(labelbottom=True)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True, steps=[1, 2, 5, 10]))
        if per_rollout and k < ncols:
            unit, name = (1e6, "millions") if per_rollout * total >= 1e6 else (1e3, "thousands")
            top = ax.secondary_xaxis("top", functions=(lambda r, f=per_rollout, u=unit: r * f / u,
                                                       lambda m, f=per_rollout, u=unit: m * u / f))
            top.set_xlabel(f"learning frames ({name})", fontsize=8)
            top.tick_params(labelsize=8)
    handles = ([Line2D([], [], color="0.3", lw=2.6, label="mean over seeds")]
               if any(len(groups[m]) > 1 for m in methods) else [])
    if any(r.state == DONE for r in all_runs):
        handles.append(Line2D([], [], color="0.3", lw=0.9, label="a seed"))
    if any(r.state != DONE for r in all_runs):
        handles.append(Line2D([], [], color="0.3", lw=0.9, ls="--", marker="o", mfc="white", ms=4,
                              label="a seed in progress (its last evaluation so far)"))
    if len(methods) > 1:
        handles.append(Line2D([], [], color="0.72", lw=1.0, label="the other methods' means"))
    handles.append(Line2D([], [], color="black", lw=1.0, ls=":", label="untrained return (mean of first evaluations)"))
    if paper_values:
        handles.append(Line2D([], [], color="0.5", marker="D", mec="black", ls="none", ms=7,
                              label="paper's Table 1 at 400M frames (▲▼: off the scale)"))
    legend_cols = 3 if ncols > 1 else 2
    legend_rows = math.ceil(len(handles) / legend_cols)
    bottom = (0.12 + 0.2 * legend_rows) / fig.get_figheight()
    fig.suptitle(f"{task_label(task)}: learning curves, every seed", fontsize=12)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    fig.legend(handles=handles, loc="lower center", ncol=legend_cols, fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 0.01))
    fig.savefig(path, dpi=120)
    plt.close(fig)


def curvature_bars(rows: list[dict], path, stuck: dict | None = None) -> None:
    """Fig. 3: per task, LANS and GRU+SAC mean curvature divided by GRU+SAC's mean, std over seeds as
    error bars (same divisor). `rows`: task, method, values (one curvature mean per seed). `stuck`: task ->
    methods that never left the untrained return, flagged under the task's name."""
    stuck = stuck or {}
    tasks = sorted({r["task"] for r in rows})
    methods = [m for m in ("lans", "gru_sac") if any(r["method"] == m for r in rows)]
    fig, ax = plt.subplots(figsize=(max(7, 1.8 * len(tasks) + 2), 4.8))
    width = (0.6 if len(tasks) == 1 else 0.8) / max(len(methods), 1)
    x = np.arange(len(tasks))
    for j, method in enumerate(methods):
        heights, errors = [], []
        for task in tasks:
            r = next((r for r in rows if r["task"] == task and r["method"] == method), None)
            heights.append(r["normalised_mean"] if r else math.nan)
            errors.append(r["normalised_std"] if r and not math.isnan(r["normalised_std"]) else 0.0)
        ax.bar(x + (j - (len(methods) - 1) / 2) * width, heights, width, yerr=errors, capsize=4,
               color=COLORS.get(method), label=method_label(method))
    ax.axhline(1.0, color="gray", lw=0.8, ls="--")
    ax.set_xticks(x, [task_label(t) + (f"\n† {', '.join(method_label(m) for m in stuck[t])}\nnever left untrained"
                                       if t in stuck else "") for t in tasks])
    ax.set_title("Policy curvature (Sec. 5.3)\nmean ‖Hessian of tanh(μ)‖_F over observations, "
                 "divided by GRU+SAC's mean of the task", fontsize=10)
    ax.set_ylabel("normalised curvature (GRU+SAC = 1)")
    ax.set_xlabel("task (error bars: std over seeds)")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def robustness(task: str, groups: dict, path) -> None:
    """Return against omega per method (mean over seeds, std over seeds as error bars, or the run's
    standard error with one seed); the synchronous task as a star at omega = 1."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ticks = set()
    for k, method in enumerate(sorted(groups, key=method_sort_key)):
        per_seed = groups[method]  # list of robustness rows of each seed
        df = pd.concat([pd.DataFrame(rows).assign(seed=i) for i, rows in enumerate(per_seed)])
        color = COLORS.get(method)
        n = len(per_seed)
        for kind, style in (("omega", dict(marker="o", ls="-")), ("sync", dict(marker="*", ms=14, ls="none"))):
            d = df[df["kind"] == kind].groupby("omega")
            if not len(d):
                continue
            m = d["mean"].mean()
            err = d["mean"].std(ddof=1) if n > 1 else d["stderr"].mean()
            offset = 1 + 0.012 * (k - 1.5)  # keep overlapping error bars apart
            label = f"{method_label(method)} ({n} seed{'s' if n > 1 else ''})" if kind == "omega" else None
            ax.errorbar(m.index * offset, m.values, yerr=err.values, color=color, capsize=3, label=label, **style)
            ticks.update(m.index)
    if any(p.get_marker() == "*" for p in ax.lines):
        ax.plot([], [], marker="*", ms=12, ls="none", color="gray", label="synchronous task (ω = 1)")
    ax.set_xscale("log")
    ax.set_xticks(sorted(ticks), [f"{t:g}" for t in sorted(ticks)])
    ax.minorticks_off()
    ax.set_title(f"{task_label(task)}: robustness across the noise spectrum A[ω]")
    ax.set_xlabel("ω, mean fraction of channels observed per step (log scale)")
    ax.set_ylabel("evaluation return per episode")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def overview(rows: list[dict], path) -> None:
    """Every task's final returns by method in one panel, normalised per task as
    (R - R_untrained) / (R_ref - R_untrained) (report.overview_rows); points are seeds, bars the means."""
    df = pd.DataFrame(rows)
    df = df[np.isfinite(df["normalised"])]
    tasks = sorted(df["task"].unique())
    sources = set(df["reference_from"])
    methods = sorted(df["method"].unique(), key=method_sort_key)
    fig, ax = plt.subplots(figsize=(max(8, 1.9 * len(tasks) + 2), 4.8))
    width = 0.8 / max(len(methods), 1)
    x = np.arange(len(tasks))
    for j, method in enumerate(methods):
        pos = x + (j - (len(methods) - 1) / 2) * width
        color = COLORS.get(method)
        means = [df[(df["task"] == t) & (df["method"] == method)]["normalised"].mean() for t in tasks]
        ax.bar(pos, means, width * 0.9, color=color, alpha=0.45, label=method_label(method))
        for p, t in zip(pos, tasks):
            pts = df[(df["task"] == t) & (df["method"] == method)]["normalised"]
            ax.plot(np.full(len(pts), p), pts, "o", color=color, ms=4)
    ax.axhline(0.0, color="gray", lw=0.8)
    ax.axhline(1.0, color="gray", lw=0.8, ls="--")
    mixed = len(sources) > 1
    source_of = dict(zip(df["task"], df["reference_from"]))
    ax.set_xticks(x, [task_label(t) + ("\n(1 = best here)" if mixed and source_of[t] == "best_here" else "")
                      for t in tasks])
    if not tasks:
        ax.text(0.5, 0.5, "no task whose reference return\nis above the untrained policy's",
                ha="center", va="center", transform=ax.transAxes)
    ax.set_ylabel("(R − R_untrained) / (R_ref − R_untrained)")
    one = {frozenset({"paper"}): "the paper's LANS (400M frames)",
           frozenset({"best_here"}): "best method's mean here"}.get(frozenset(sources),
                                                                    "the paper's LANS (400M frames) or best here")
    ax.set_title(f"Final return (mean of the last {LAST_K} evaluations), normalised per task: 0 = untrained policy, "
                 f"1 = {one}\n"
                 "(bars: mean over seeds; points: seeds)", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    if methods:
        ax.legend(fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
