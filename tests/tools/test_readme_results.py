"""The README's result tables against the committed metrics in results/: every number a README table
prints is recomputed here from the run directories (metrics.csv, robustness.csv) with the csv module,
so that the README cannot drift from the data it reports."""

import pathlib
import re
import statistics
import sys
import tempfile
import unittest

import synth

README = synth.SOURCE / "README.md"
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


def section(title: str) -> str:
    """The README text from the heading `title` to the next heading of the same or a higher level."""
    text = README.read_text()
    start = text.index(title)
    level = len(title) - len(title.lstrip("#"))
    rest = text[start + len(title):]
    m = re.search(rf"^#{{1,{level}}} ", rest, re.M)
    return rest[:m.start()] if m else rest


def table_after(text: str, header_start: str) -> list[list[str]]:
    """The rows (cells) of the markdown table whose header line starts with `header_start`."""
    lines = text.splitlines()
    i = next(k for k, l in enumerate(lines) if l.startswith(header_start))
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
        m = re.search(r"(\d+) of the grid's 60 cells are finished", text)
        self.assertIsNotNone(m, "the section must say how many cells are finished")
        done = [p for p in (TABLE1 / "runs").glob("*/*/seed-*")
                if all((p / f).exists() for f in ("config.txt", "metrics.csv", "robustness.csv", "diagnostics.txt"))]
        self.assertEqual(int(m.group(1)), len(done))
        status = (TABLE1 / "status.md").read_text()
        self.assertEqual(status.count("| done |"), len(done))

    def test_hours_left_are_status_md_s(self):
        # The README's hours are status.md's cell-hours shared by the cells table1.sh runs side by side.
        text = " ".join(section("## Table 1 at 6% of the paper's budget").split())
        status = (TABLE1 / "status.md").read_text()
        parallel = int(re.search(r"LANS_TABLE1_PARALLEL:-(\d+)",
                                 (synth.SOURCE / "scripts/studies/table1.sh").read_text()).group(1))
        est = re.search(r"in all: (\d+) cells, ([\d.]+) cell-hours; phase 1 \([^)]*\): \d+ cells, ([\d.]+) "
                        r"cell-hours", status)
        self.assertIsNotNone(est, "status.md must estimate the time left")
        said = re.search(r"the (\d+) remaining cells need about ([\d.]+) hours of the machine, phase 1 \([^)]*\) "
                         r"about ([\d.]+) of them", text)
        self.assertIsNotNone(said, "the section must say how many hours are left")
        self.assertEqual(int(said.group(1)), int(est.group(1)))
        # The README rounds (to whole hours, or to a half below ten).
        self.assertAlmostEqual(float(said.group(2)), float(est.group(2)) / parallel, delta=0.5)
        self.assertAlmostEqual(float(said.group(3)), float(est.group(3)) / parallel, delta=0.5)


class QuickStartSection(unittest.TestCase):
    def test_table_has_the_columns_main_sh_prints(self):
        # The quick start shows the output of scripts/main.sh, which prints the report's table1.md: its
        # header must be the one lans-report writes today.
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import report

        with tempfile.TemporaryDirectory() as tmp:
            header = report.write_table([], pathlib.Path(tmp)).splitlines()[0]
        text = section("## Quick start")
        shown = next(line for line in text.splitlines() if line.startswith("| task | method |"))
        self.assertEqual(shown, header)


if __name__ == "__main__":
    unittest.main()
