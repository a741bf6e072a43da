"""The report's pictures: learning curves (Fig. 2), normalised curvature (Fig. 3), robustness across omega."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .paper import method_label, task_label  # noqa: E402

COLORS = {"lans": "tab:blue", "gru_sac": "tab:orange", "dae": "tab:green", "gauss": "tab:red"}
METHOD_ORDER = ["lans", "gru_sac", "dae", "gauss"]


def method_sort_key(method: str):
    """LANS, GRU+SAC, DAE, GAUSSNOISE first, anything else after, by name."""
    return (METHOD_ORDER.index(method) if method in METHOD_ORDER else len(METHOD_ORDER), method)


def curve_frame(runs) -> pd.DataFrame:
    """Mean and std over seeds of the evaluation return at each learning-frame count every run reached."""
    frames = [pd.DataFrame(r.metrics)[["learning_frames", "eval_return_mean"]].assign(seed=r.config["seed"])
              for r in runs]
    df = pd.concat(frames)
    counts = df.groupby("learning_frames")["seed"].nunique()
    common = counts[counts == len(runs)].index
    g = df[df["learning_frames"].isin(common)].groupby("learning_frames")["eval_return_mean"]
    return pd.DataFrame({"mean": g.mean(), "std": g.std(ddof=1)}).reset_index()


def learning_curves(task: str, groups: dict, path) -> None:
    """Fig. 2 for one task: mean +- std over seeds of the evaluation return against learning frames."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method in sorted(groups, key=method_sort_key):
        runs = groups[method]
        c = curve_frame(runs)
        color = COLORS.get(method)
        ax.plot(c["learning_frames"], c["mean"], color=color, lw=1.8,
                label=f"{method_label(method)} ({len(runs)} seed{'s' if len(runs) > 1 else ''})")
        if len(runs) > 1:
            ax.fill_between(c["learning_frames"], c["mean"] - c["std"], c["mean"] + c["std"], color=color,
                            alpha=0.2, lw=0)
    ax.set_title(f"{task_label(task)}: learning curves (mean ± std over seeds)")
    ax.set_xlabel("learning frames (frames in sampled training batches)")
    ax.set_ylabel("evaluation return per episode")
    ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 3))
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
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
    ax.set_title(f"Final return, normalised per task: 0 = untrained policy, 1 = {one}\n"
                 "(bars: mean over seeds; points: seeds)", fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    if methods:
        ax.legend(fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
