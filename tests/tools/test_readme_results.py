"""The result tables of docs/results.md (and the README's quick start) against the committed metrics in
results/: every number those tables print is recomputed here from the run directories (metrics.csv,
robustness.csv) with the csv module, so that the pages cannot drift from the data they report."""

import math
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


def table1_runs(task: str, method: str) -> list[pathlib.Path]:
    """A task's and method's finished cells in results/table1/runs, by seed."""
    return sorted(p for p in (TABLE1 / "runs" / task / method).glob("seed-*")
                  if all((p / f).exists() for f in ("config.txt", "metrics.csv", "robustness.csv", "diagnostics.txt")))


def table1_finals(task: str, method: str) -> list[float]:
    """The last evaluation of each finished cell."""
    return [float(metrics(p)[-1]["eval_return_mean"]) for p in table1_runs(task, method)]


def table1_last5(task: str, method: str) -> list[float]:
    """The mean of the last 5 evaluations after the untrained one of each finished cell."""
    return [synth.last_k_mean(p) for p in table1_runs(task, method)]


def table1_bests(task: str, method: str) -> list[float]:
    """The largest evaluation after the untrained one of each finished cell."""
    return [max(float(r["eval_return_mean"]) for r in metrics(p)[1:]) for p in table1_runs(task, method)]


def left_count(task: str, method: str) -> int:
    """How many of the cells left the untrained return (rundir's rule, which test_report covers)."""
    return sum(rundir.left_untrained(rundir.inspect(p)) for p in table1_runs(task, method))


def sign(x: float) -> int:
    return (x > 0) - (x < 0)


def decides(lo: float, hi: float) -> bool:
    return lo > 0 or hi < 0


def assert_welch(tc: unittest.TestCase, cell: str, x: list[float], y: list[float]) -> tuple[float, float, float]:
    """A page's `difference [low, high]` against Welch's interval of mean(x) − mean(y), recomputed here;
    returns (difference, low, high)."""
    diff, lo, hi, _ = synth.welch(x, y)
    m = re.fullmatch(r"(\S+) \[(\S+), (\S+)\]", cell)
    tc.assertIsNotNone(m, cell)
    for got, want in zip(m.groups(), (diff, lo, hi)):
        tc.assertTrue(close(number(got), want, 1), (cell, want))
    return diff, lo, hi


def assert_sign_verdict(tc: unittest.TestCase, verdict: str, paper_sign: int, diff: float, lo: float, hi: float):
    """A verdict's words against the signs and the Welch interval recomputed here: its head names the
    paper's sign against ours, and it points to a sign exactly when the interval leaves out 0."""
    head = "the paper has a tie" if paper_sign == 0 else "agrees on the sign" if sign(diff) == paper_sign \
        else "the opposite sign"
    tc.assertTrue(verdict.startswith(head + "; "), (verdict, head))
    tc.assertEqual("the Welch interval leaves out 0" in verdict, decides(lo, hi), verdict)
    tc.assertEqual("the seeds do not separate them" in verdict, not decides(lo, hi), verdict)


class Table1Phase1(unittest.TestCase):
    """The tables of LANS against GRU+SAC the section prints once phase 1 is complete, and the sentences
    that count or compare from them: every mean, spread, Welch interval, exact p and spread test
    recomputed from the cells' metrics.csv (the last-5 means, the last snapshots, the best returns), and
    every verdict's words checked against that recomputation; the verdicts must also be the report's
    (agreement.csv, spread.csv)."""

    text = section("## Table 1 at 6% of the paper's budget")

    @staticmethod
    def task_of(label: str) -> str:
        return next(t for t in paper.TASK_LABELS if paper.task_label(t) == label)

    def rows_with_csv(self, header_start: str, csv_name: str):
        """(page row, its task, the csv's row of that task) for the table whose header starts so; the
        table must have every task of the csv, once."""
        labelled = [(r, self.task_of(r[0])) for r in table_after(self.text, header_start)]
        report = {r["task"]: r for r in synth.read_csv(TABLE1 / csv_name)}
        self.assertEqual(sorted(task for _, task in labelled), sorted(report))
        return [(r, task, report[task]) for r, task in labelled]

    def test_returns_and_ordering(self):
        ref = paper.table1()
        for r, task, a in self.rows_with_csv("| task | LANS, last-5 mean (std) | GRU+SAC, last-5 mean (std) |",
                                             "agreement.csv"):
            lans, gru = table1_last5(task, "lans"), table1_last5(task, "gru_sac")
            self.assertEqual((len(lans), len(gru)), (3, 3), task)  # phase 1 is complete
            for cell, got in ((r[1], lans), (r[2], gru)):
                mean, std = pair(cell)
                self.assertTrue(close(mean, statistics.fmean(got), 1) and close(std, statistics.stdev(got), 1), r)
            diff, lo, hi = assert_welch(self, r[3], lans, gru)
            self.assertAlmostEqual(float(a["difference"]), diff, delta=1e-6)
            self.assertTrue(close(number(r[4]), synth.mask_permutation_p(lans, gru), 2), r)
            assert_welch(self, r[5], table1_finals(task, "lans"), table1_finals(task, "gru_sac"))
            theirs = ref[(task, "lans")][0] - ref[(task, "gru_sac")][0]
            self.assertTrue(close(number(r[6]), theirs, 1), r)
            self.assertEqual(r[7], a["verdict"])
            assert_sign_verdict(self, r[7], sign(theirs), diff, lo, hi)
            stuck = [m for m in ("lans", "gru_sac") if left_count(task, m) == 0]
            suffix = ("; neither method left the untrained return" if len(stuck) == 2 else
                      f"; {paper.method_label(stuck[0])} never left the untrained return" if stuck else "")
            if stuck:
                self.assertTrue(r[7].endswith(suffix), (r, suffix))
            else:
                self.assertNotIn("left the untrained return", r[7], r)

    def test_headline_counts(self):
        # "the sign agrees with the paper's on 2 of the 4 tasks where it has one, and the Welch interval
        # leaves out 0 on 1"
        text = " ".join(self.text.split())
        m = re.search(r"the sign agrees with the paper's on (\d+) of the (\d+) tasks where it has one, and the "
                      r"Welch interval leaves out 0 on (\d+)", text)
        self.assertIsNotNone(m, "the section must count the headline comparison's verdicts")
        ref = paper.table1()
        signed = same = decided = 0
        for task in {t for t, _ in ref}:
            theirs = sign(ref[(task, "lans")][0] - ref[(task, "gru_sac")][0])
            diff, lo, hi, _ = synth.welch(table1_last5(task, "lans"), table1_last5(task, "gru_sac"))
            decided += decides(lo, hi)
            if theirs:
                signed += 1
                same += sign(diff) == theirs
        self.assertEqual((int(m.group(1)), int(m.group(2)), int(m.group(3))), (same, signed, decided))

    def test_how_to_read(self):
        text = " ".join(section("### How to read these tables").split())
        self.assertIn("cannot go below 0.10 with three seeds a side", text)
        self.assertEqual(synth.mask_permutation_p([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]), 0.1)  # complete separation
        self.assertIn(f"±{synth.t_quantile(0.975, 2):.2f} standard errors", text)
        dfs, widths = {}, {}
        for task in {t for t, _ in paper.table1()}:
            diff, lo, hi, df = synth.welch(table1_last5(task, "lans"), table1_last5(task, "gru_sac"))
            dfs[task], widths[task] = df, (hi - lo) / 2
        m = re.search(r"has between (\S+) and (\S+) degrees of freedom here", text)
        self.assertIsNotNone(m)
        self.assertTrue(close(number(m.group(1)), min(dfs.values()), 1) and close(number(m.group(2)), max(dfs.values()), 1))
        m = re.search(r"at the spreads they have: ([^(]+) \(the report", text)
        self.assertIsNotNone(m, "the section must give the smallest difference the Welch interval resolves")
        said = {f"async-{t.lower()}": number(v) for v, t in re.findall(r"(\S+) on (\w+)", m.group(1).replace(" and ", ", "))}
        self.assertEqual(sorted(said), sorted(widths))
        for task, value in said.items():
            self.assertTrue(close(value, widths[task], 1), (task, value, widths[task]))
        # The report prints the same numbers.
        for row in synth.read_csv(TABLE1 / "agreement.csv"):
            self.assertAlmostEqual(float(row["welch_half_width"]), widths[row["task"]], delta=1e-6)

    def test_spread(self):
        ref = paper.table1()
        for r, task, s in self.rows_with_csv("| task | LANS / GRU+SAC std, last-5 mean [95% F interval] |", "spread.csv"):
            lans, gru = table1_last5(task, "lans"), table1_last5(task, "gru_sac")
            self.assertEqual((len(lans), len(gru)), (3, 3), task)
            ratio = statistics.stdev(lans) / statistics.stdev(gru)
            self.assertAlmostEqual(float(s["std_ratio"]), ratio, delta=1e-9 * ratio)
            # Three seeds a side: F(2, 2), whose 97.5% point is 39, so the interval is ratio ×/÷ √39.
            lo, hi = ratio / math.sqrt(39), ratio * math.sqrt(39)
            m = re.fullmatch(r"(\S+) \[(\S+), (\S+)\]", r[1])
            self.assertIsNotNone(m, r[1])
            for got, want in zip(m.groups(), (ratio, lo, hi)):
                self.assertTrue(close(number(got), want, 2), (r, want))
            p = synth.spread_mask_p(lans, gru)
            self.assertTrue(close(number(r[2]), p, 2), (r, p))
            others = [statistics.stdev(get(task, "lans")) / statistics.stdev(get(task, "gru_sac"))
                      for get in (table1_finals, table1_bests)]
            self.assertEqual(len(r[3].split(", ")), 2)
            for got, want in zip(r[3].split(", "), others):
                self.assertTrue(close(number(got), want, 2), (r, want))
            self.assertEqual([number(x) for x in r[4].split(", ")], [ref[(task, "lans")][1], ref[(task, "gru_sac")][1]])
            self.assertEqual(r[5], s["verdict"])
            paper_smaller = "lans" if ref[(task, "lans")][1] < ref[(task, "gru_sac")][1] else "gru_sac"
            self.assertTrue(r[5].startswith("agrees on the direction" if (ratio < 1) == (paper_smaller == "lans")
                                            else "the opposite direction"), r)
            normal = lo > 1 or hi < 1
            self.assertEqual("leaves out 1 only if returns are normal" in r[5], normal and p > 0.05, r)
            self.assertEqual("F interval includes 1" in r[5], not normal, r)
            self.assertNotIn("settled:", r[5].replace("not settled", ""))  # three a side: p is 0.1 at least

    def test_hopper_spread_sentence(self):
        text = " ".join(self.text.split())
        m = re.search(r"On the last snapshot LANS's seeds spread (\S+) times as widely as GRU\+SAC's \((\S+) against "
                      r"(\S+)\), and the F interval of that ratio leaves out 1, but it assumes normal returns; the "
                      r"permutation test of the spreads, which does not, gives p = (\S+), the smallest three seeds a "
                      r"side allow. On the best return the ratio reverses \((\S+):.*?on the last-5 mean it is (\S+), "
                      r"with an F interval that includes 1 and a permutation p of (\S+)\.", text)
        self.assertIsNotNone(m, "the Hopper bullet must give the spread ratios it reads")
        get = {"final": table1_finals, "best": table1_bests, "last5": table1_last5}
        x = {k: f("async-hopper", "lans") for k, f in get.items()}
        y = {k: f("async-hopper", "gru_sac") for k, f in get.items()}
        ratio = {k: statistics.stdev(x[k]) / statistics.stdev(y[k]) for k in get}
        self.assertTrue(close(number(m.group(1)), ratio["final"], 2))
        self.assertTrue(close(number(m.group(2)), statistics.stdev(x["final"]), 1))
        self.assertTrue(close(number(m.group(3)), statistics.stdev(y["final"]), 1))
        self.assertGreater(ratio["final"] / math.sqrt(39), 1)  # "leaves out 1"
        self.assertTrue(close(number(m.group(4)), synth.spread_mask_p(x["final"], y["final"]), 2))
        self.assertAlmostEqual(synth.spread_mask_p(x["final"], y["final"]), 0.1, delta=1e-12)  # the floor
        self.assertTrue(close(number(m.group(5)), ratio["best"], 2))
        self.assertLess(ratio["best"], 1)  # "reverses"
        self.assertTrue(close(number(m.group(6)), ratio["last5"], 2))
        self.assertLess(ratio["last5"] / math.sqrt(39), 1)  # "includes 1"
        self.assertTrue(close(number(m.group(7)), synth.spread_mask_p(x["last5"], y["last5"]), 2))

    def test_how_far_the_budget_got(self):
        # "… between −0.69 (Ant, GRU+SAC) and 0.12 (Hopper, LANS) …; on Reacher LANS is at 0.76 and GRU+SAC at
        # 0.56", recomputed from the cells: each seed's last-5 mean as (R − R_untrained) / (R_ref −
        # R_untrained), R_untrained the mean first evaluation of the task's cells, R_ref the paper's LANS.
        ref = paper.table1()
        means = {}
        for task in {t for t, _ in ref}:
            first = [float(metrics(p)[0]["eval_return_mean"]) for m in LABELS.values() for p in table1_runs(task, m)]
            untrained = statistics.fmean(first)
            for method in ("lans", "gru_sac"):
                means[(task, method)] = statistics.fmean((x - untrained) / (ref[(task, "lans")][0] - untrained)
                                                         for x in table1_last5(task, method))
        rows = synth.read_csv(TABLE1 / "overview.csv")
        for (task, method), value in means.items():  # the report's overview.csv is the same
            got = statistics.fmean(float(r["normalised"]) for r in rows if (r["task"], r["method"]) == (task, method))
            self.assertAlmostEqual(got, value, delta=1e-9)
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

    def test_machines(self):
        # The pinned binary's numbers were checked on every machine the grid ran on: results/table1/README.md
        # names a third.
        text = " ".join(self.text.split())
        self.assertIn("the three machines the grid has run on", text)
        readme = " ".join((TABLE1 / "README.md").read_text().split())
        self.assertIn("trained on a third machine", readme)
        self.assertNotIn("both machines", text)


class Table1Phase2(unittest.TestCase):
    """The table of LANS against DAE and GAUSSNOISE the section prints once the grid is complete, and its
    counts: means, spreads, Welch intervals and exact p recomputed from the cells' metrics.csv, the runs
    that left the untrained return by rundir.left_untrained (whose rule test_report covers), and every
    verdict's words checked against them; the verdicts must also be regularisers.csv's."""

    text = section("## Table 1 at 6% of the paper's budget")

    def test_regularisers_table(self):
        ref = paper.table1()
        rows = table_after(self.text, "| task | X | X, last-5 mean (std) | LANS − X [95% Welch] |")
        report = {(r["task"], r["method"]): r for r in synth.read_csv(TABLE1 / "regularisers.csv")}
        keyed = [(Table1Phase1.task_of(r[0]), LABELS[r[1]], r) for r in rows]
        self.assertEqual(sorted((t, m) for t, m, _ in keyed), sorted(report))
        for task, method, r in keyed:
            a = report[(task, method)]
            lans, other = table1_last5(task, "lans"), table1_last5(task, method)
            self.assertEqual((len(lans), len(other)), (3, 3), (task, method))  # the grid is complete
            mean, std = pair(r[2])
            self.assertTrue(close(mean, statistics.fmean(other), 1) and close(std, statistics.stdev(other), 1), r)
            diff, lo, hi = assert_welch(self, r[3], lans, other)
            self.assertAlmostEqual(float(a["difference"]), diff, delta=1e-6)
            self.assertTrue(close(number(r[4]), synth.mask_permutation_p(lans, other), 2), r)
            snap = statistics.fmean(table1_finals(task, "lans")) - statistics.fmean(table1_finals(task, method))
            self.assertTrue(close(number(r[5]), snap, 1), r)
            if a["paper_matchable"] == "True":
                claim = ref[(task, "lans")][0] - ref[(task, method)][0]
                self.assertTrue(close(number(r[6]), claim, 1), r)
            else:
                claim = 1.0
                self.assertTrue(r[6].startswith("LANS ahead (text"), r)  # docs/paper-readings.md §16
            self.assertEqual(r[7], a["verdict"])
            assert_sign_verdict(self, r[7], sign(claim), diff, lo, hi)
            left = left_count(task, method)
            label = paper.method_label(method)
            self.assertIn(f"{label} never left the untrained return" if left == 0 else
                          f"{label} left the untrained return in {left} of 3 runs", r[7])

    def test_signs_and_intervals(self):
        # "The sign agrees with the paper's in 9 of 10 comparisons, and 2 of the Welch intervals leave out 0",
        # recomputed from the cells.
        text = " ".join(self.text.split())
        m = re.search(r"The sign agrees with the paper's in (\d+) of (\d+) comparisons\*\*, and (\d+) of the "
                      r"Welch intervals leave out 0", text)
        self.assertIsNotNone(m, "the section must count the regularisers' verdicts")
        ref = paper.table1()
        same = decided = total = 0
        for task in {t for t, _ in ref}:
            for method in ("dae", "gauss"):
                total += 1
                matchable = paper.matchable(task, ref[(task, "lans")][0]) and paper.matchable(task, ref[(task, method)][0])
                claim = sign(ref[(task, "lans")][0] - ref[(task, method)][0]) if matchable else 1
                diff, lo, hi, _ = synth.welch(table1_last5(task, "lans"), table1_last5(task, method))
                same += sign(diff) == claim
                decided += decides(lo, hi)
        self.assertEqual((int(m.group(1)), int(m.group(2)), int(m.group(3))), (same, total, decided))

    def test_runs_that_left_the_untrained_return(self):
        # "… N of DAE's 15 runs and M of GAUSSNOISE's 15 left the untrained return, against K of LANS's 15
        # and J of GRU+SAC's 15: fewer than LANS's, more than GRU+SAC's", and again under what the grid
        # cannot show.
        text = " ".join(self.text.split())
        counts = {}
        for method in ("dae", "gauss", "lans", "gru_sac"):
            runs = [rundir.inspect(p) for p in sorted((TABLE1 / "runs").glob(f"*/{method}/seed-*"))]
            counts[method] = (sum(rundir.left_untrained(r) for r in runs), len(runs))
        m = re.search(r"(\d+) of DAE's (\d+) runs and (\d+) of GAUSSNOISE's (\d+) left the untrained return, "
                      r"against (\d+) of LANS's (\d+) and (\d+) of GRU\+SAC's (\d+): (fewer|more) than LANS's, "
                      r"(fewer|more) than GRU\+SAC's", text)
        self.assertIsNotNone(m, "the section must count the runs that left the untrained return")
        for k, method in enumerate(("dae", "gauss", "lans", "gru_sac")):
            self.assertEqual((int(m.group(2 * k + 1)), int(m.group(2 * k + 2))), counts[method], method)
        both = [counts["dae"][0], counts["gauss"][0]]
        for word, other in ((m.group(9), counts["lans"][0]), (m.group(10), counts["gru_sac"][0])):
            self.assertTrue(all(n < other for n in both) if word == "fewer" else all(n > other for n in both),
                            (word, both, other))
        m = re.search(r"(\d+) of DAE's (\d+) runs and (\d+) of GAUSSNOISE's (\d+) left the untrained return, "
                      r"(less|more) often than LANS's \((\d+) of (\d+)\) and (less|more) often than GRU\+SAC's "
                      r"\((\d+) of (\d+)\)", text)
        self.assertIsNotNone(m, "the section must say what the counts say about the paper's claim")
        self.assertEqual([(int(m.group(1)), int(m.group(2))), (int(m.group(3)), int(m.group(4))),
                          (int(m.group(6)), int(m.group(7))), (int(m.group(9)), int(m.group(10)))],
                         [counts[k] for k in ("dae", "gauss", "lans", "gru_sac")])
        for word, other in ((m.group(5), counts["lans"][0]), (m.group(8), counts["gru_sac"][0])):
            self.assertTrue(all(n < other for n in both) if word == "less" else all(n > other for n in both),
                            (word, both, other))
        self.assertNotIn("about as often as LANS", text)


class HeadlineSection(unittest.TestCase):
    """The README's "What it achieves": its table and its one number, recomputed from the grid's runs."""
    text = section("## What it achieves", README)

    def test_table_is_the_last_5_means_of_the_runs(self):
        rows = table_after(self.text, "| task | LANS | GRU+SAC | paper: LANS | paper: GRU+SAC |")
        tasks = sorted(p.name for p in (TABLE1 / "runs").iterdir())
        self.assertEqual(["async-" + r[0].split("-", 1)[1].lower() for r in rows], tasks)
        ref = {(r["task"], r["method"]): r for r in synth.read_csv(TABLE1 / "table1.csv")}
        for r in rows:
            task = "async-" + r[0].split("-", 1)[1].lower()
            for cell, method in ((r[1], "lans"), (r[2], "gru_sac")):
                # Each run's last 5 evaluations after the untrained one, straight from metrics.csv.
                runs = sorted((TABLE1 / "runs" / task / method).glob("seed-*"))
                per_run = [statistics.fmean(float(m["eval_return_mean"]) for m in metrics(run)[1:][-5:])
                           for run in runs]
                mean, std = pair(cell)
                self.assertTrue(close(mean, statistics.fmean(per_run), 1), (r, per_run))
                self.assertTrue(close(std, statistics.stdev(per_run), 1), (r, per_run))
            self.assertEqual(number(r[3]), float(ref[(task, "lans")]["paper_mean"]))
            self.assertEqual(number(r[4]), float(ref[(task, "gru_sac")]["paper_mean"]))

    def test_budget_study_sentence(self):
        text = " ".join(self.text.split())
        m = re.search(r"LANS seed 1, had a last-5 mean of ([\d,.]+) at (\d+) rollouts, [^:]*: ([\d.]+) of the "
                      r"paper's 4\.9K \(`results/halfcheetah-budget/readout-(\d+)/`\)", text)
        if m is None:  # once the cell is finished the README reads its final return instead
            m = re.search(r"LANS seed 1, ended with a last-5 mean of ([\d,.]+) at ([\d,]+) rollouts, [^:]*: ([\d.]+) "
                          r"of the paper's 4\.9K", text)
            self.assertIsNotNone(m, "the README must say where the budget study's first run stands")
            rows = metrics(synth.SOURCE / "results" / "halfcheetah-budget" / "runs" / "async-halfcheetah" / "lans"
                           / "seed-1")
            last5 = statistics.fmean(float(r["eval_return_mean"]) for r in rows[1:][-5:])
        else:
            self.assertEqual(m.group(2), m.group(4))
            row = synth.read_csv(synth.SOURCE / "results" / "halfcheetah-budget" / f"readout-{m.group(4)}"
                                 / "readout.csv")[0]
            self.assertEqual(int(row["rollouts_reached"]), int(m.group(2)))
            last5 = float(row["last5_mean"])
        self.assertTrue(close(number(m.group(1)), last5, 1))
        self.assertTrue(close(float(m.group(3)), last5 / 4900, 2))

    def test_how_far_the_locomotion_tasks_got(self):
        rows = synth.read_csv(TABLE1 / "overview.csv")
        keys = {(r["task"], r["method"]) for r in rows
                if r["method"] in ("lans", "gru_sac") and r["task"] != "async-reacher"}
        means = [statistics.fmean(float(r["normalised"]) for r in rows if (r["task"], r["method"]) == k)
                 for k in keys]
        m = re.search(r"every LANS and GRU\+SAC mean there is\s+at most (\S+) of the way", self.text)
        self.assertIsNotNone(m, "the section must say how far the locomotion tasks got")
        self.assertTrue(close(number(m.group(1)), max(means), 2), (m.group(1), max(means)))


class BudgetSection(unittest.TestCase):
    """docs/results.md's "At the paper's budget": every readout's numbers, from the committed metrics."""
    text = " ".join(section("## At the paper's budget").split())
    BUDGET = synth.SOURCE / "results" / "halfcheetah-budget"

    def test_readouts(self):
        readouts = re.findall(r"\*\*Readout at (\d+) rollouts\*\* \(`readout-(\d+)/`\): (.*?)(?=\*\*Readout|$)", self.text)
        self.assertTrue(readouts or not list(self.BUDGET.glob("readout-*")),
                        "a committed readout must be read in the section")
        for at, folder, body in readouts:
            self.assertEqual(at, folder)
            who = re.search(r"(LANS|GRU\+SAC) seed (\d) has trained", body)
            self.assertIsNotNone(who, body[:200])
            m = re.search(r"seed \d has trained (\d+) of its ([\d,]+) rollouts \(([\d.]+)M learning frames", body)
            self.assertIsNotNone(m, body[:200])
            run = (self.BUDGET / f"readout-{at}" / "runs" / "async-halfcheetah" / BudgetCells.LABELS[who.group(1)]
                   / f"seed-{who.group(2)}")
            rows = metrics(run)
            config = dict(l.split(" = ", 1) for l in (run / "config.txt").read_text().splitlines() if " = " in l)
            self.assertEqual(int(m.group(1)), int(rows[-1]["rollouts"]))
            self.assertEqual(int(m.group(1)), int(at))
            self.assertEqual(number(m.group(2)), float(config["rollouts"]))
            self.assertTrue(close(float(m.group(3)), int(rows[-1]["learning_frames"]) / 1e6, 1))
            evals = [float(r["eval_return_mean"]) for r in rows[1:]]
            last5 = statistics.fmean(evals[-5:])
            best = max(evals)
            best_at = int(rows[1:][evals.index(best)]["rollouts"])
            said = re.search(r"Its last evaluation is ([\d,.]+), the mean of its last 5 evaluations ([\d,.]+), its "
                             r"best ([\d,.]+) at rollout (\d+)", body)
            self.assertIsNotNone(said, body[:300])
            self.assertTrue(close(number(said.group(1)), evals[-1], 1))
            self.assertTrue(close(number(said.group(2)), last5, 1))
            self.assertTrue(close(number(said.group(3)), best, 1))
            self.assertEqual(int(said.group(4)), best_at)
            # The same readout in readout.csv, as lans-report wrote it.
            csv_row = synth.read_csv(self.BUDGET / f"readout-{at}" / "readout.csv")[0]
            self.assertTrue(close(number(said.group(2)), float(csv_row["last5_mean"]), 1))
            for level, where in re.findall(r"past ([\d,]+) at rollout (\d+)", body):
                first = next(int(r["rollouts"]) for r in rows[1:] if float(r["eval_return_mean"]) > number(level)
                             and int(r["rollouts"]) > 96)
                self.assertEqual(int(where), first, level)
            share = re.search(r"last-5 mean is ([\d.]+) of the paper's 4\.9K", body)
            self.assertIsNotNone(share)
            self.assertTrue(close(float(share.group(1)), last5 / 4900, 2))
            # Its first 96 rollouts are the two-seed study's LANS seed 1, digit for digit.
            if "to the last digit, the two-seed study's LANS seed 1" in body:
                old = metrics(HC / "lans" / "seed-1")
                cols = [c for c in old[0] if c != "wall_time_s"]
                self.assertEqual([[r[c] for c in cols] for r in rows[:len(old)]], [[r[c] for c in cols] for r in old])


class BudgetCells(unittest.TestCase):
    """docs/results.md's paragraph on each finished cell of the budget study, from its committed files."""
    text = " ".join(section("## At the paper's budget").split())
    RUNS = synth.SOURCE / "results" / "halfcheetah-budget" / "runs" / "async-halfcheetah"
    LABELS = {"LANS": "lans", "GRU+SAC": "gru_sac"}

    @classmethod
    def finished_last5(cls, method: str) -> list[float]:
        """The last-5 mean of each finished seed of `method` (its folder name), in seed order."""
        return [statistics.fmean([float(r["eval_return_mean"]) for r in metrics(p)[1:]][-5:])
                for p in sorted((cls.RUNS / method).glob("seed-*")) if (p / "diagnostics.txt").exists()]

    def test_every_finished_cell_is_read(self):
        done = sorted(p for p in self.RUNS.glob("*/seed-*") if (p / "diagnostics.txt").exists()) \
            if self.RUNS.exists() else []
        said = re.findall(r"\*\*(LANS|GRU\+SAC) seed (\d), finished\*\*", self.text)
        self.assertEqual(sorted((self.LABELS[m], int(k)) for m, k in said),
                         sorted((p.parent.name, int(p.name.split("-")[1])) for p in done))

    def test_numbers(self):
        for method, seed, body in re.findall(r"\*\*(LANS|GRU\+SAC) seed (\d), finished\*\* (.*?)(?=\*\*|$)",
                                             self.text):
            run = self.RUNS / self.LABELS[method] / f"seed-{seed}"
            rows = metrics(run)
            evals = [float(r["eval_return_mean"]) for r in rows[1:]]
            m = re.search(r"([\d,]+) rollouts, ([\d.]+)M learning frames, trained in (\d+) h (\d+) min\): the mean "
                          r"of its last 5 evaluations is ([−\d,.]+) \(the last snapshot ([−\d,.]+), the best ([−\d,.]+) "
                          r"at rollout (\d+)\), ([\d.]+) of the paper's ([\d.]+)K", body)
            self.assertIsNotNone(m, body[:300])
            self.assertEqual(number(m.group(1)), int(rows[-1]["rollouts"]))
            self.assertTrue(close(float(m.group(2)), int(rows[-1]["learning_frames"]) / 1e6, 1))
            wall = float(rows[-1]["wall_time_s"])
            self.assertEqual(int(m.group(3)) * 60 + int(m.group(4)), int(wall // 60))
            self.assertTrue(close(number(m.group(5)), statistics.fmean(evals[-5:]), 1))
            self.assertTrue(close(number(m.group(6)), evals[-1], 1))
            self.assertTrue(close(number(m.group(7)), max(evals), 1))
            self.assertEqual(int(m.group(8)), int(rows[1:][evals.index(max(evals))]["rollouts"]))
            paper_k = float(m.group(10))
            self.assertTrue(close(float(m.group(9)), statistics.fmean(evals[-5:]) / (paper_k * 1000), 2))
            rob = {(r["kind"], r["omega"]): float(r["mean"]) for r in synth.read_csv(run / "robustness.csv")}
            for omega, value in re.findall(r"ω = ([\d.]+): ([−\d,.]+)", body):
                self.assertTrue(close(number(value), rob[("omega", omega)], 1), (omega, value))
            sync = re.search(r"synchronous: ([−\d,.]+)", body)
            self.assertIsNotNone(sync)
            self.assertTrue(close(number(sync.group(1)), rob[("sync", "1")], 1))
            curv = rundir.read_curvature(run / "diagnostics.txt")
            c = re.search(r"policy curvature (\d+\.\d+)", body)
            self.assertIsNotNone(c)
            self.assertTrue(close(float(c.group(1)), curv["mean"], 2), (c.group(1), curv))


    def test_method_summary(self):
        # "**LANS at the paper's budget, 2 of 3 seeds**: the last-5 means of its 2 finished seeds average …
        # (…), … of the paper's 4.9K, and each is at least … of it. … the 95% t-interval of their mean, with
        # one degree of freedom, is ±…K."
        paper = {"LANS": 4900, "GRU+SAC": 3000}
        for method, k, n, avg, each, share, least, dof, half in re.findall(
                r"\*\*(LANS|GRU\+SAC) at the paper's budget, (\d) of 3 seeds\*\*: the last-5 means of its (\d) "
                r"finished seeds average ([\d,.]+) \(([^)]*)\), ([\d.]+) of the paper's [\d.]+K, and each is at least "
                r"([\d.]+) of it\. .*?t-interval of their mean, with (\w+) degrees? of freedom, is ±([\d.]+)K", self.text):
            last5 = self.finished_last5(self.LABELS[method])
            self.assertEqual(int(k), len(last5))
            self.assertEqual(int(n), len(last5))
            self.assertTrue(close(number(avg), statistics.fmean(last5), 1))
            self.assertEqual(sorted(number(x) for x in each.replace(" and ", ", ").split(", ")),
                             sorted(round(x, 1) for x in last5))
            self.assertTrue(close(float(share), statistics.fmean(last5) / paper[method], 2))
            # "At least": the smallest share cut, not rounded, to the printed digits.
            self.assertEqual(float(least), math.floor(min(last5) / paper[method] * 100) / 100)
            self.assertEqual({"one": 1, "two": 2}[dof], len(last5) - 1)
            t975 = {1: 12.7062, 2: 4.3027}[len(last5) - 1]
            self.assertTrue(close(float(half), t975 * statistics.stdev(last5) / math.sqrt(len(last5)) / 1000, 1))

    def test_methods_compared(self):
        # "**LANS against GRU+SAC, 2 and 2 seeds**: every LANS run ends above every GRU+SAC run (last-5
        # means … against …), the difference of the means is …, the paper's sign, and its 95% Welch
        # interval, [lo, hi] at df degree(s) of freedom (…), includes 0 / leaves out 0"
        said = re.search(r"\*\*LANS against GRU\+SAC, (\d) and (\d) seeds\*\*: (every|not every) LANS run ends above "
                         r"every GRU\+SAC run \(last-5 means ([^)]*) against ([^)]*)\), the difference of the means is "
                         r"([−\d,.]+), (the paper's|not the paper's) sign, and its 95% Welch interval, \[([−\d,.]+), "
                         r"([−\d,.]+)\] at ([\d.]+) degrees? of freedom .*?, (includes 0|leaves out 0)", self.text)
        done = {m: self.finished_last5(m) for m in ("lans", "gru_sac")}
        if not (done["lans"] and done["gru_sac"]):
            self.assertIsNone(said)
            return
        self.assertIsNotNone(said, "docs/results.md compares the finished LANS and GRU+SAC seeds")
        row = next(r for r in synth.read_csv(self.RUNS.parent.parent / "comparison.csv") if r["measure"] == "last5")
        self.assertEqual((int(said.group(1)), int(said.group(2))), (len(done["lans"]), len(done["gru_sac"])))
        self.assertEqual(said.group(3) == "every", min(done["lans"]) > max(done["gru_sac"]))
        for group, runs in ((4, done["lans"]), (5, done["gru_sac"])):
            self.assertEqual(sorted(number(x) for x in said.group(group).replace(" and ", ", ").split(", ")),
                             sorted(round(x, 1) for x in runs))
        diff = statistics.fmean(done["lans"]) - statistics.fmean(done["gru_sac"])
        self.assertTrue(close(number(said.group(6)), diff, 1))
        self.assertTrue(close(diff, float(row["difference"]), 6))
        self.assertEqual(said.group(7) == "the paper's", diff > 0)  # the paper: 4.9K against 3.0K
        lo, hi = number(said.group(8)), number(said.group(9))
        self.assertTrue(close(lo, float(row["welch_ci95_low"]), 1))
        self.assertTrue(close(hi, float(row["welch_ci95_high"]), 1))
        self.assertTrue(close(float(said.group(10)), float(row["welch_df"]), 1))
        self.assertEqual(said.group(11) == "includes 0", lo <= 0 <= hi)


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
