"""The main job's summary of a finished report: its Table 1, the robustness table and one line reading
each, printed from the report's own files (table1.md, comparison.csv, robustness.csv).

  python3 -m lans_tools.readout REPORT_DIR
"""

import csv
import pathlib
import sys

from .paper import METHOD_LABELS as LABELS


def signed(x: float) -> str:
    return f"{x:+.1f}".replace("-", "−")


def table1(report: pathlib.Path) -> list[str]:
    """table1.md's Table 1 (its first markdown table) and the line that reads LANS − GRU+SAC on it."""
    lines = report.joinpath("table1.md").read_text().splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("| task |"))
    end = next((i for i in range(start, len(lines)) if not lines[i].startswith("|")), len(lines))
    out = lines[start:end]
    comparison = report / "comparison.csv"
    if comparison.exists():
        for r in csv.DictReader(comparison.open()):
            if r["measure"] != "last5":
                continue
            lo, hi = float(r["welch_ci95_low"]), float(r["welch_ci95_high"])
            reading = ("the sign these seeds point to" if lo > 0 or hi < 0 else
                       f"{r['lans_seeds']} and {r['gru_sac_seeds']} seeds do not separate the methods")
            out += ["", f"Reading ({r['task']}): LANS − GRU+SAC on the last-5 mean is {signed(float(r['difference']))}, "
                        f"95% Welch interval [{lo:.1f}, {hi:.1f}]: {reading}."]
    return out


def robustness(report: pathlib.Path) -> list[str]:
    """A table per task of each method's mean return on A[ω] and on the synchronous task, and the line
    that reads LANS − GRU+SAC across ω."""
    path = report / "robustness.csv"
    if not path.exists():
        return []
    rows = list(csv.DictReader(path.open()))
    out = []
    for task in dict.fromkeys(r["task"] for r in rows):
        mine = [r for r in rows if r["task"] == task]
        cols = list(dict.fromkeys((r["kind"], r["omega"]) for r in mine))
        heads = ["synchronous" if k == "sync" else (f"{w} (target)" if i == 0 else w) for i, (k, w) in enumerate(cols)]
        out += [f"Return across the noise spectrum A[ω] ({task}, mean over seeds):", "",
                "| method | " + " | ".join(heads) + " |", "|---" * (len(cols) + 1) + "|"]
        means = {}
        for method in dict.fromkeys(r["method"] for r in mine):
            cell = {(r["kind"], r["omega"]): float(r["mean"]) for r in mine if r["method"] == method}
            means[method] = cell
            out.append(f"| {LABELS.get(method, method)} | " + " | ".join(f"{cell[c]:.1f}" for c in cols) + " |")
        if "lans" in means and "gru_sac" in means:
            gaps = [f"{signed(means['lans'][c] - means['gru_sac'][c])} at "
                    f"{'the synchronous task' if c[0] == 'sync' else 'ω = ' + c[1]}" for c in cols]
            out += ["", "Reading: LANS − GRU+SAC is " + ", ".join(gaps) + "."]
        out.append("")
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    report = pathlib.Path(argv[1])
    if not report.joinpath("table1.md").exists():
        print(f"readout: {report} has no table1.md (run lans-report first)", file=sys.stderr)
        return 2
    print("\n".join(table1(report) + [""] + robustness(report)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
