"""The result tables of docs/results.md (and the README's quick start) against the committed metrics in
results/: every number those tables print is recomputed here from the run directories (metrics.csv,
robustness.csv) with the csv module, so that the pages cannot drift from the data they report."""

import pathlib
import re
import statistics
import sys
import tempfile
import unittest

import synth

sys.path.insert(0, str(synth.SOURCE / "scripts"))
from lans_tools import paper, rundir  # noqa: E402  (the scripts' package, found through the path above)

README = synth.SOURCE / "README.md"
RESULTS = synth.SOURCE / "docs" / "results.md"
HC = synth.SOURCE / "results" / "halfcheetah" / "runs" / "async-halfcheetah"
HC_SAMPLED = synth.SOURCE / "results" / "halfcheetah-sampled" / "runs" / "async-halfcheetah"
TABLE1 = synth.SOURCE / "results" / "table1"
LABELS = {"LANS": "lans", "GRU+SAC": "gru_sac", "DAE": "dae", "GAUSSNOISE": "gauss"}


def number(text: str) -> float:
    """A README number: U+2212 minus, thousands commas."""
    return float(text.replace("−", "-").replace(",", "").strip())


def pair(text: str) -> tuple[float, float]:
    """`472.0 (51.7)` -> (472.0, 51.7)."""
    m = re.fullmatch(r"\s*(\S+) \((\S+)\)\s*", text)
    assert m, text
    return number(m.group(1)), number(m.group(2))


def section(title: str, page: pathlib.Path = RESULTS) -> str:
    """The page's text from the heading `title` to the next heading of the same or a higher level."""
    text = page.read_text()
    start = text.index(title)
    level = len(title) - len(title.lstrip("#"))
    rest = text[start + len(title):]
    m = re.search(rf"^#{{1,{level}}} ", rest, re.M)
    return rest[:m.start()] if m else rest


def table_after(text: str, header_start: str) -> list[list[str]]:
    """The rows (cells) of the markdown table whose header line starts with `header_start`."""
    lines = text.splitlines()
    i = next((k for k, l in enumerate(lines) if l.startswith(header_start)), None)
    assert i is not None, f"no table headed {header_start!r}"
    rows = []
    for line in lines[i + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows


def metrics(run) -> list[dict]:
    return synth.read_csv(run / "metrics.csv")


def finals(base, method) -> list[float]:
    return [float(metrics(base / method / f"seed-{s}")[-1]["eval_return_mean"]) for s in (1, 2)]


def close(a: float, b: float, digits: int) -> bool:
    """Whether `a`, printed with `digits` decimals, is `b` (half a unit of the last place, plus rounding slack)."""
    return abs(a - b) <= 0.5 * 10 ** -digits + 1e-9


class HalfCheetahSection(unittest.TestCase):
    text = section("## Results on asynchronous HalfCheetah")

    def test_table1(self):
        rows = table_after(self.text, "| method | final return, mean (std) over 2 seeds")
        self.assertEqual([r[0] for r in rows], list(LABELS))
        for r in rows:
            got = finals(HC, LABELS[r[0]])
            mean, std = pair(r[1])
            self.assertTrue(close(mean, statistics.fmean(got), 1), r)
            self.assertTrue(close(std, statistics.stdev(got), 1), r)
            lo, hi = (number(x) for x in r[2].strip("[]").split(", "))
            # Two seeds: the bootstrap interval of the mean runs from the smaller seed to the larger.
            self.assertTrue(close(lo, min(got), 1) and close(hi, max(got), 1), r)
            per_seed = [number(x) for x in r[3].split(", ")]
            self.assertEqual(sorted(per_seed), sorted(round(x, 1) for x in got), r)

    def test_robustness(self):
        rows = table_after(self.text, "| method | ω = 0.39 |")
        header = "| method | ω = 0.39 | 0.3 | 0.2 | 0.1 | 0.05 | synchronous |"
        self.assertIn(header, self.text)
        keys = [("omega", 0.39), ("omega", 0.3), ("omega", 0.2), ("omega", 0.1), ("omega", 0.05), ("sync", 1.0)]
        for r in rows:
            per_seed = [synth.read_csv(HC / LABELS[r[0]] / f"seed-{s}" / "robustness.csv") for s in (1, 2)]
            for cell, (kind, omega) in zip(r[1:], keys):
                got = [float(x["mean"]) for rows_ in per_seed for x in rows_
                       if x["kind"] == kind and float(x["omega"]) == omega]
                self.assertEqual(len(got), 2, (r[0], omega))
                mean, std = pair(cell)
                self.assertTrue(close(mean, statistics.fmean(got), 1), (r[0], omega, cell, got))
                self.assertTrue(close(std, statistics.stdev(got), 1), (r[0], omega, cell, got))

    def test_critic_memory(self):
        rows = table_after(self.text, "| method | `critic_memory` |")
        self.assertEqual(len(rows), 4)
        for r in rows:
            base = HC if r[1] == "replayed" else HC_SAMPLED
            runs = [metrics(base / LABELS[r[0]] / f"seed-{s}") for s in (1, 2)]
            final = [float(m[-1]["eval_return_mean"]) for m in runs]
            best_rows = [max(m[1:], key=lambda x: float(x["eval_return_mean"])) for m in runs]
            best = [float(b["eval_return_mean"]) for b in best_rows]
            for cell, got in ((r[2], final), (r[3], best)):
                mean, std = pair(cell)
                self.assertTrue(close(mean, statistics.fmean(got), 1) and close(std, statistics.stdev(got), 1), r)
            for s, part in enumerate(r[4].split("; ")):
                m = re.fullmatch(r"(\d): (\S+) / (\S+) \((\d+)k\)", part)
                self.assertIsNotNone(m, part)
                self.assertEqual(int(m.group(1)), s + 1)
                self.assertTrue(close(number(m.group(2)), final[s], 1), part)
                self.assertTrue(close(number(m.group(3)), best[s], 1), part)
                self.assertEqual(int(m.group(4)) * 1000, int(float(best_rows[s]["env_frames"])), part)

    def test_wall_time_sentence(self):
        # "trained for 695–1,008 s against 626–685 s …, per seed 1.11 and 1.07 … for GRU+SAC and 1.47 and 1.27 for LANS"
        def wall(base, method, s):
            return float(metrics(base / method / f"seed-{s}")[-1]["wall_time_s"])
        replayed = [wall(HC, m, s) for m in ("lans", "gru_sac") for s in (1, 2)]
        sampled = [wall(HC_SAMPLED, m, s) for m in ("lans", "gru_sac") for s in (1, 2)]
        self.assertIn(f"trained for {min(replayed):,.0f}–{max(replayed):,.0f} s", self.text)
        self.assertIn(f"against {min(sampled):,.0f}–{max(sampled):,.0f} s", self.text)
        ratio = {(m, s): wall(HC, m, s) / wall(HC_SAMPLED, m, s) for m in ("lans", "gru_sac") for s in (1, 2)}
        self.assertIn(f"per seed {ratio[('gru_sac', 1)]:.2f} and {ratio[('gru_sac', 2)]:.2f} times as long for "
                      f"GRU+SAC and {ratio[('lans', 1)]:.2f} and\n{ratio[('lans', 2)]:.2f} for LANS", self.text)


class Table1Section(unittest.TestCase):
    def test_progress_matches_the_committed_cells(self):
        text = section("## Table 1 at 6% of the paper's budget")
        m = re.search(r"(\d+) of the grid's 60 cells are finished|[Tt]he grid is complete: all (60) of its cells", text)
        self.assertIsNotNone(m, "the section must say how many cells are finished")
        done = [p for p in (TABLE1 / "runs").glob("*/*/seed-*")
                if all((p / f).exists() for f in ("config.txt", "metrics.csv", "robustness.csv", "diagnostics.txt"))]
        self.assertEqual(int(m.group(1) or m.group(2)), len(done))
        status = (TABLE1 / "status.md").read_text()
        self.assertEqual(status.count("| done |"), len(done))

    def test_wall_times_are_the_cells(self):
        # The fastest and slowest cells and the mean train wall time the section gives, from the finished
        # cells' metrics.csv (the last wall_time_s).
        text = " ".join(section("## Table 1 at 6% of the paper's budget").split())
        m = re.search(r"took (\d+) minutes \((\w+), ([\w+]+), seed (\d)[^)]*\) to (\d+) h (\d+) min "
                      r"\((\w+), ([\w+]+), seed (\d)\) on 2-core machines, (\d+) minutes on average", text)
        self.assertIsNotNone(m, "the section must give the fastest, slowest and mean cell")
        walls = {}
        for p in (TABLE1 / "runs").glob("*/*/seed-*"):
            if all((p / f).exists() for f in ("config.txt", "metrics.csv", "robustness.csv", "diagnostics.txt")):
                walls[(p.parent.parent.name, p.parent.name, int(p.name.split("-")[1]))] = \
                    float(metrics(p)[-1]["wall_time_s"]) / 60
        fastest, slowest = min(walls, key=walls.get), max(walls, key=walls.get)

        def cell(task, method, seed):
            return ("async-" + task.lower(), LABELS[method], int(seed))

        self.assertEqual(cell(*m.group(2, 3, 4)), fastest)
        self.assertAlmostEqual(int(m.group(1)), walls[fastest], delta=0.5)
        self.assertEqual(cell(*m.group(7, 8, 9)), slowest)
        self.assertAlmostEqual(int(m.group(5)) * 60 + int(m.group(6)), walls[slowest], delta=0.5)
        self.assertAlmostEqual(int(m.group(10)), statistics.mean(walls.values()), delta=0.5)

    def test_hours_left_are_status_md_s(self):
        # The README's hours are status.md's cell-hours shared by the cells table1.sh runs side by side.
        text = " ".join(section("## Table 1 at 6% of the paper's budget").split())
        status = (TABLE1 / "status.md").read_text()
        parallel = int(re.search(r"LANS_TABLE1_PARALLEL:-(\d+)",
                                 (synth.SOURCE / "scripts/studies/table1.sh").read_text()).group(1))
        est = re.search(r"in all: (\d+) cells, ([\d.]+) cell-hours; phase 1 \([^)]*\): \d+ cells, ([\d.]+) "
                        r"cell-hours", status)
        self.assertIsNotNone(est, "status.md must estimate the time left")
        phase1_left = int(re.search(r"phase 1 \([^)]*\): (\d+) cells", status).group(1))
        if int(est.group(1)) == 0:
            # Nothing left: the section says the grid is complete and gives no hours.
            self.assertIn("the grid is complete", text.lower())
            self.assertNotIn("remaining cells need", text)
            return
        said = re.search(r"the (\d+) remaining cells need about ([\d.]+) hours? of the machine(, phase 1 \([^)]*\) "
                         r"about ([\d.]+) of them)?", text)
        self.assertIsNotNone(said, "the section must say how many hours are left")
        self.assertEqual(int(said.group(1)), int(est.group(1)))
        # Where status.md paces by the cells trained under its root, the README names that count and pace.
        here = re.search(r"the (\d+) finished cells? trained under this root, (?:(\d+)h)?(\d+)m(\d+)s a cell", status)
        if here:
            pace = re.search(r"the (\d+) cells? trained on the [^,]+ machine, (\d+) minutes a cell", text)
            self.assertIsNotNone(pace, "the section must give the pace status.md estimates with")
            self.assertEqual(int(pace.group(1)), int(here.group(1)))
            minutes = int(here.group(2) or 0) * 60 + int(here.group(3)) + int(here.group(4)) / 60
            self.assertAlmostEqual(int(pace.group(2)), minutes, delta=0.5)
        # The README rounds (to whole hours, or to a half below ten).
        self.assertAlmostEqual(float(said.group(2)), float(est.group(2)) / parallel, delta=0.5)
        # Phase 1's share is given while it has cells left, and then the section says it is complete.
        self.assertEqual(said.group(3) is not None, phase1_left > 0, said.group(0))
        if phase1_left:
            self.assertAlmostEqual(float(said.group(4)), float(est.group(3)) / parallel, delta=0.5)
        else:
            self.assertIn("phase 1 is complete", text.lower())


def table1_finals(task: str, method: str) -> list[float]:
    """The final returns of a task's and method's finished cells in results/table1/runs, by seed."""
    runs = sorted(p for p in (TABLE1 / "runs" / task / method).glob("seed-*")
                  if all((p / f).exists() for f in ("config.txt", "metrics.csv", "robustness.csv", "diagnostics.txt")))
    return [float(metrics(p)[-1]["eval_return_mean"]) for p in runs]


def assert_difference(tc: unittest.TestCase, row: list[str], diff: float, csv_row: dict) -> None:
    """A README row's `difference [low, high]` (cell 3) and exact p (cell 4) against the difference of the
    cells' means and the report csv's interval and p; the csv's difference must be the cells' too."""
    tc.assertAlmostEqual(float(csv_row["difference"]), diff, delta=1e-6)
    m = re.fullmatch(r"(\S+) \[(\S+), (\S+)\]", row[3])
    tc.assertIsNotNone(m, row[3])
    tc.assertTrue(close(number(m.group(1)), diff, 1), row)
    tc.assertTrue(close(number(m.group(2)), float(csv_row["difference_ci95_low"]), 1), row)
    tc.assertTrue(close(number(m.group(3)), float(csv_row["difference_ci95_high"]), 1), row)
    tc.assertTrue(close(number(row[4]), float(csv_row["permutation_p"]), 2), row)


class Table1Phase1(unittest.TestCase):
    """The tables of LANS against GRU+SAC the section prints once phase 1 is complete: the means and spreads
    recomputed from the cells' metrics.csv, the intervals, exact p and verdicts read from the report's csv
    files (whose computation test_report covers), which must themselves be those of the committed cells."""

    text = section("## Table 1 at 6% of the paper's budget")

    @staticmethod
    def task_of(label: str) -> str:
        return next(t for t in paper.TASK_LABELS if paper.task_label(t) == label)

    def rows_with_csv(self, header_start: str, csv_name: str):
        """(README row, its task, the csv's row of that task) for the table whose header starts so; the
        table must have every task of the csv, once."""
        labelled = [(r, self.task_of(r[0])) for r in table_after(self.text, header_start)]
        report = {r["task"]: r for r in synth.read_csv(TABLE1 / csv_name)}
        self.assertEqual(sorted(task for _, task in labelled), sorted(report))
        return [(r, task, report[task]) for r, task in labelled]

    def test_returns_and_ordering(self):
        ref = paper.table1()
        for r, task, a in self.rows_with_csv("| task | LANS, mean (std) | GRU+SAC, mean (std) |", "agreement.csv"):
            lans, gru = table1_finals(task, "lans"), table1_finals(task, "gru_sac")
            self.assertEqual((len(lans), len(gru)), (3, 3), task)  # phase 1 is complete
            for cell, got in ((r[1], lans), (r[2], gru)):
                mean, std = pair(cell)
                self.assertTrue(close(mean, statistics.fmean(got), 1) and close(std, statistics.stdev(got), 1), r)
            diff = statistics.fmean(lans) - statistics.fmean(gru)
            assert_difference(self, r, diff, a)
            self.assertTrue(close(number(r[5]), ref[(task, "lans")][0] - ref[(task, "gru_sac")][0], 1), r)
            self.assertEqual(r[6], a["verdict"])

    def test_spread(self):
        ref = paper.table1()
        for r, task, s in self.rows_with_csv("| task | LANS / GRU+SAC std [95% CI] |", "spread.csv"):
            ratio = statistics.stdev(table1_finals(task, "lans")) / statistics.stdev(table1_finals(task, "gru_sac"))
            self.assertAlmostEqual(float(s["std_ratio"]), ratio, delta=1e-9 * ratio)
            m = re.fullmatch(r"(\S+) \[(\S+), (\S+)\]", r[1])
            self.assertIsNotNone(m, r[1])
            self.assertTrue(close(number(m.group(1)), ratio, 2), r)
            self.assertTrue(close(number(m.group(2)), float(s["std_ratio_ci95_low"]), 2), r)
            self.assertTrue(close(number(m.group(3)), float(s["std_ratio_ci95_high"]), 2), r)
            self.assertEqual([number(x) for x in r[2].split(", ")], [ref[(task, "lans")][1], ref[(task, "gru_sac")][1]])
            self.assertEqual(r[3], s["verdict"])

    def test_how_far_the_budget_got(self):
        # "… between −0.70 (Ant, GRU+SAC) and 0.11 (Hopper, LANS) …; on Reacher LANS is at 0.74 and GRU+SAC at 0.49"
        rows = synth.read_csv(TABLE1 / "overview.csv")
        means = {}
        for task, method in {(r["task"], r["method"]) for r in rows if r["method"] in ("lans", "gru_sac")}:
            means[(task, method)] = statistics.fmean(float(r["normalised"]) for r in rows
                                                     if (r["task"], r["method"]) == (task, method))
        text = " ".join(self.text.split())
        m = re.search(r"between (\S+) \((\S+), (\S+)\) and (\S+) \((\S+), (\S+)\) of the way from the untrained "
                      r"policy to the paper's LANS", text)
        self.assertIsNotNone(m, "the section must say how far the locomotion tasks got")
        locomotion = {k: v for k, v in means.items() if k[0] != "async-reacher"}
        for value, task, method, pick in ((m.group(1), m.group(2), m.group(3), min),
                                          (m.group(4), m.group(5), m.group(6), max)):
            key = pick(locomotion, key=locomotion.get)
            self.assertEqual((f"async-{task.lower()}", {"LANS": "lans", "GRU+SAC": "gru_sac"}[method]), key)
            self.assertTrue(close(number(value), locomotion[key], 2), (value, locomotion[key]))
        m = re.search(r"on Reacher LANS is at (\S+) and GRU\+SAC at (\S+)", text)
        self.assertIsNotNone(m, "the section must say how far Reacher got")
        self.assertTrue(close(number(m.group(1)), means[("async-reacher", "lans")], 2), m.group(0))
        self.assertTrue(close(number(m.group(2).rstrip(".,;")), means[("async-reacher", "gru_sac")], 2), m.group(0))

    def test_curvature_sentence(self):
        # "LANS's mean over GRU+SAC's is 0.43 on Ant, 0.52 on Hopper, …"
        text = " ".join(self.text.split())
        m = re.search(r"LANS's mean over GRU\+SAC's is ([^.]+(?:\.\d+[^.]*)*)\.", text)
        self.assertIsNotNone(m, "the section must give the curvature ratios")
        said = {f"async-{t.lower()}": number(v) for v, t in re.findall(r"(\d+\.\d+) on (\w+)", m.group(1))}
        fig3 = {r["task"]: float(r["normalised_mean"]) for r in synth.read_csv(TABLE1 / "fig3.csv")
                if r["method"] == "lans"}
        self.assertEqual(sorted(said), sorted(fig3))
        for task, value in said.items():
            self.assertTrue(close(value, fig3[task], 2), (task, value, fig3[task]))


class Table1Phase2(unittest.TestCase):
    """The table of LANS against DAE and GAUSSNOISE the section prints once the grid is complete, and its
    count of the runs that left the untrained return: means and spreads from the cells' metrics.csv, the
    counts by rundir.left_untrained (whose rule test_report covers) over the committed runs, the intervals,
    p and verdicts from regularisers.csv, which must be the committed cells'."""

    text = section("## Table 1 at 6% of the paper's budget")

    def test_regularisers_table(self):
        ref = paper.table1()
        rows = table_after(self.text, "| task | X | X, mean (std) | LANS − X [95% CI] |")
        report = {(r["task"], r["method"]): r for r in synth.read_csv(TABLE1 / "regularisers.csv")}
        keyed = [(Table1Phase1.task_of(r[0]), LABELS[r[1]], r) for r in rows]
        self.assertEqual(sorted((t, m) for t, m, _ in keyed), sorted(report))
        for task, method, r in keyed:
            a = report[(task, method)]
            lans, other = table1_finals(task, "lans"), table1_finals(task, method)
            self.assertEqual((len(lans), len(other)), (3, 3), (task, method))  # the grid is complete
            mean, std = pair(r[2])
            self.assertTrue(close(mean, statistics.fmean(other), 1) and close(std, statistics.stdev(other), 1), r)
            diff = statistics.fmean(lans) - statistics.fmean(other)
            assert_difference(self, r, diff, a)
            if a["paper_matchable"] == "True":
                self.assertTrue(close(number(r[5]), ref[(task, "lans")][0] - ref[(task, method)][0], 1), r)
            else:
                self.assertTrue(r[5].startswith("LANS ahead (text"), r)  # docs/paper-readings.md §16
            self.assertEqual(r[6], a["verdict"])

    def test_signs_and_intervals(self):
        # "The sign agrees with the paper's in 9 of 10 comparisons, and 5 of the intervals leave out 0"
        text = " ".join(self.text.split())
        m = re.search(r"The sign agrees with the paper's in (\d+) of (\d+) comparisons\*\*, and (\d+) of the "
                      r"intervals leave out 0", text)
        self.assertIsNotNone(m, "the section must count the regularisers' verdicts")
        verdicts = [r["verdict"] for r in synth.read_csv(TABLE1 / "regularisers.csv")]
        self.assertEqual(int(m.group(2)), len(verdicts))
        self.assertEqual(int(m.group(1)), sum(v.startswith("agrees on the sign") for v in verdicts))
        self.assertEqual(int(m.group(3)), sum("our interval leaves out 0" in v for v in verdicts))

    def test_runs_that_left_the_untrained_return(self):
        # "… N of DAE's 15 runs and M of GAUSSNOISE's 15 left the untrained return, against K of LANS's 15
        # and J of GRU+SAC's 15 …"
        text = " ".join(self.text.split())
        m = re.search(r"(\d+) of DAE's (\d+) runs and (\d+) of GAUSSNOISE's (\d+) left the untrained return, "
                      r"against (\d+) of LANS's (\d+) and (\d+) of GRU\+SAC's (\d+)", text)
        self.assertIsNotNone(m, "the section must count the runs that left the untrained return")
        for k, method in enumerate(("dae", "gauss", "lans", "gru_sac")):
            runs = [rundir.inspect(p) for p in sorted((TABLE1 / "runs").glob(f"*/{method}/seed-*"))]
            self.assertEqual(int(m.group(2 * k + 2)), len(runs), method)
            self.assertEqual(int(m.group(2 * k + 1)), sum(rundir.left_untrained(r) for r in runs), method)


class HeadlineSection(unittest.TestCase):
    """The README's "What it achieves": its table and its one number, from results/table1."""
    text = section("## What it achieves", README)

    def test_table_is_table1_csv(self):
        rows = table_after(self.text, "| task | LANS | GRU+SAC | paper: LANS | paper: GRU+SAC |")
        csv_rows = {(r["task"], r["method"]): r for r in synth.read_csv(TABLE1 / "table1.csv")}
        self.assertEqual(len(rows), len({t for t, _ in csv_rows}))
        for r in rows:
            task = "async-" + r[0].split("-", 1)[1].lower()
            for cell, method in ((r[1], "lans"), (r[2], "gru_sac")):
                mean, std = pair(cell)
                c = csv_rows[(task, method)]
                self.assertTrue(close(mean, float(c["final_return_mean"]), 1), (r, c))
                self.assertTrue(close(std, float(c["final_return_std"]), 1), (r, c))
            self.assertEqual(number(r[3]), float(csv_rows[(task, "lans")]["paper_mean"]))
            self.assertEqual(number(r[4]), float(csv_rows[(task, "gru_sac")]["paper_mean"]))

    def test_how_far_the_locomotion_tasks_got(self):
        rows = synth.read_csv(TABLE1 / "overview.csv")
        means = [statistics.fmean(float(r["normalised"]) for r in rows if (r["task"], r["method"]) == k)
                 for k in {(r["task"], r["method"]) for r in rows
                           if r["method"] in ("lans", "gru_sac") and r["task"] != "async-reacher"}]
        m = re.search(r"every LANS and GRU\+SAC mean there is\s+at most (\S+) of the way", self.text)
        self.assertIsNotNone(m, "the section must say how far the locomotion tasks got")
        self.assertTrue(close(number(m.group(1)), max(means), 2), (m.group(1), max(means)))


class QuickStartSection(unittest.TestCase):
    def test_table_has_the_columns_main_sh_prints(self):
        # The quick start shows the output of scripts/main.sh, which prints the report's table1.md: its
        # header must be the one lans-report writes today.
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import report

        with tempfile.TemporaryDirectory() as tmp:
            header = report.write_table([], pathlib.Path(tmp)).splitlines()[0]
        text = section("## Quick start", README)
        shown = next(line for line in text.splitlines() if line.startswith("| task | method |"))
        self.assertEqual(shown, header)


if __name__ == "__main__":
    unittest.main()
