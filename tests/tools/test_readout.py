"""lans_tools.readout, the main job's summary: the tables and readings it prints come from the report's
own files, and a reading says what the Welch interval says."""

import csv
import pathlib
import subprocess
import sys
import tempfile
import unittest

import synth

sys.path.insert(0, str(synth.SOURCE / "scripts"))
from lans_tools import readout  # noqa: E402


def write_csv(path: pathlib.Path, rows: list[dict]) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


class Readout(unittest.TestCase):
    def report(self, tmp: str, low: float, high: float) -> pathlib.Path:
        out = pathlib.Path(tmp)
        (out / "table1.md").write_text("# Table 1\n\nintro\n\n| task | method |\n|---|---|\n| point mass | LANS |\n\nafter\n")
        write_csv(out / "comparison.csv", [
            {"task": "point-mass", "measure": "final", "lans_seeds": 2, "gru_sac_seeds": 2, "difference": 9,
             "welch_ci95_low": 1, "welch_ci95_high": 2},
            {"task": "point-mass", "measure": "last5", "lans_seeds": 2, "gru_sac_seeds": 2, "difference": -1.25,
             "welch_ci95_low": low, "welch_ci95_high": high}])
        rob = []
        for method, base in (("lans", -7.0), ("gru_sac", -6.0)):
            for kind, omega, shift in (("omega", "0.39", 0), ("omega", "0.1", -30), ("sync", "", 1)):
                rob.append({"task": "point-mass", "method": method, "kind": kind, "omega": omega, "seeds": 2,
                            "mean": base + shift * (1.5 if method == "gru_sac" else 1), "std": 1})
        write_csv(out / "robustness.csv", rob)
        return out

    def test_tables_and_readings(self):
        with tempfile.TemporaryDirectory() as tmp:
            text = "\n".join(readout.table1(self.report(tmp, -3.0, 0.5)) + readout.robustness(pathlib.Path(tmp)))
        self.assertTrue(text.startswith("| task | method |\n|---|---|\n| point mass | LANS |\n"), text)
        self.assertNotIn("after", text)
        # The last-5 row is read, not the last snapshot's; an interval across 0 separates nothing.
        self.assertIn("LANS − GRU+SAC on the last-5 mean is −1.2, 95% Welch interval [-3.0, 0.5]: "
                      "2 and 2 seeds do not separate the methods.", text)
        self.assertIn("| method | 0.39 (target) | 0.1 | synchronous |", text)
        self.assertIn("| LANS | -7.0 | -37.0 | -6.0 |", text)
        self.assertIn("| GRU+SAC | -6.0 | -51.0 | -4.5 |", text)
        self.assertIn("LANS − GRU+SAC is −1.0 at ω = 0.39, +14.0 at ω = 0.1, −1.5 at the synchronous task.", text)

    def test_an_interval_that_leaves_out_zero_gives_the_sign(self):
        with tempfile.TemporaryDirectory() as tmp:
            text = "\n".join(readout.table1(self.report(tmp, -3.0, -0.5)))
        self.assertIn("[-3.0, -0.5]: the sign these seeds point to.", text)

    def test_a_directory_without_a_report_is_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            r = subprocess.run([sys.executable, "-B", "-m", "lans_tools.readout", tmp], capture_output=True,
                               text=True, cwd=synth.SOURCE / "scripts")
        self.assertEqual(r.returncode, 2)
        self.assertIn("has no table1.md", r.stderr)


if __name__ == "__main__":
    unittest.main()
