"""lans-report on synthetic run directories: Table 1 and Fig. 3 numbers against a recomputation with
the standard library (Student's t by Simpson's rule and bisection, synth.t_quantile), the intervals and
tests against values computed by hand, the pictures, the readout of runs in progress, and incomplete /
corrupt / excluded runs being reported."""

import csv
import math
import pathlib
import random
import re
import statistics
import sys
import tempfile
import unittest

import synth

TASKS = ("async-hopper", "async-reacher")
METHODS = ("lans", "gru_sac", "dae")
SEEDS = (1, 2, 3, 4, 5)
# Six evaluations after the untrained one: the last-5 mean leaves out the first of them.
ROLLOUTS = 12
# Student's t quantiles at 97.5% (two-sided 95%), exact to the digits given.
T975 = {1: 12.706204736, 2: 4.302652730, 4: 2.776445105}


def independent_bootstrap(xs, resamples=20000, seed=99):
    """Percentile bootstrap of the mean with Python's random module (another generator, another count)."""
    rng = random.Random(seed)
    means = sorted(statistics.fmean(rng.choices(xs, k=len(xs))) for _ in range(resamples))
    return means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1]


def independent_difference_ci(xs, ys, resamples=20000, seed=98):
    """Stratified percentile bootstrap of mean(xs) - mean(ys) with Python's random module."""
    rng = random.Random(seed)
    d = sorted(statistics.fmean(rng.choices(xs, k=len(xs))) - statistics.fmean(rng.choices(ys, k=len(ys)))
               for _ in range(resamples))
    return d[int(0.025 * resamples)], d[int(0.975 * resamples) - 1]


def pairs_probability(xs, ys):
    """P(X > Y) by counting the pairs, ties one half."""
    wins = sum(1.0 if x > y else 0.5 if x == y else 0.0 for x in xs for y in ys)
    return wins / (len(xs) * len(ys))


mask_permutation_p = synth.mask_permutation_p
spread_mask_p = synth.spread_mask_p


def best_after_untrained(run_dir):
    return max(float(r["eval_return_mean"]) for r in synth.read_csv(pathlib.Path(run_dir) / "metrics.csv")[1:])


t_cdf = synth.t_cdf
left_untrained = synth.left_untrained


def measure_of(measure):
    """The independent reader of a run's return for a comparison row's measure."""
    return {"last5": synth.last_k_mean, "final": synth.final_return, "best": best_after_untrained}[measure]


class SyntheticReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        root = cls.root = pathlib.Path(cls.tmp.name) / "runs"
        n = 0
        for task in TASKS:
            for method in METHODS:
                for seed in SEEDS:
                    n += 1
                    curv = 0.05 + 0.01 * n if method in ("lans", "gru_sac") else None
                    rob = [(w, 1000 * w + n) for w in (0.39, 0.2, 0.05)] + [(1, 2000 + n)]
                    synth.write_run(root / task / method / f"seed-{seed}", env=task, method=method, seed=seed,
                                    rollouts=ROLLOUTS, rng_seed=n, curvature=curv, robustness=rob)
        # Not to be averaged in: a partial run, a corrupt CSV, a missing config, another configuration.
        synth.write_run(root / "async-hopper/lans/seed-9", env="async-hopper", method="lans", seed=9,
                        finished=False, rng_seed=100)
        bad = root / "async-hopper/gru_sac/seed-8"
        synth.write_run(bad, env="async-hopper", method="gru_sac", seed=8, rollouts=ROLLOUTS, rng_seed=101)
        with open(bad / "metrics.csv", "a") as f:
            f.write("1,2,three\n")
        orphan = root / "async-reacher/dae/seed-7"
        synth.write_run(orphan, env="async-reacher", method="dae", seed=7, rollouts=ROLLOUTS, rng_seed=102)
        (orphan / "config.txt").unlink()
        synth.write_run(root / "async-reacher/lans/seed-6", env="async-reacher", method="lans", seed=6,
                        rollouts=ROLLOUTS, rng_seed=103, extra={"lans_c": "0.1"})
        synth.write_run(root / "async-reacher/gru_sac/seed-11", env="async-reacher", method="gru_sac", seed=11,
                        rollouts=ROLLOUTS, rng_seed=104, extra={"eval_episodes": "many"})
        cls.out = pathlib.Path(cls.tmp.name) / "report"
        cls.result = synth.run([synth.REPORT, str(root), "--out", str(cls.out)])
        cls.table = synth.read_csv(cls.out / "table1.csv")
        cls.md = (cls.out / "report.md").read_text()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_status(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)

    def test_table_recomputed_from_metrics(self):
        self.assertEqual(len(self.table), len(TASKS) * len(METHODS))
        for row in self.table:
            dirs = [self.root / row["task"] / row["method"] / f"seed-{s}" for s in SEEDS]
            last5 = [synth.last_k_mean(d) for d in dirs]
            finals = [synth.final_return(d) for d in dirs]
            self.assertEqual(int(row["seeds"]), len(SEEDS), row)
            self.assertEqual(row["seed_list"].split(), [str(s) for s in SEEDS])
            self.assertEqual(row["last_k"], "5")
            self.assertAlmostEqual(float(row["last5_mean"]), statistics.fmean(last5), delta=1e-9)
            self.assertAlmostEqual(float(row["last5_std"]), statistics.stdev(last5), delta=1e-9)
            self.assertEqual([float(x) for x in row["per_seed_last5"].split()], [float(f"{x:.9g}") for x in last5])
            # Five seeds: the t interval is mean ± t(0.975, 4) s / √5.
            for prefix, got in (("last5_t_", last5), ("final_t_", finals)):
                half = T975[4] * statistics.stdev(got) / math.sqrt(len(got))
                self.assertAlmostEqual(float(row[prefix + "ci95_low"]), statistics.fmean(got) - half, delta=1e-6)
                self.assertAlmostEqual(float(row[prefix + "ci95_high"]), statistics.fmean(got) + half, delta=1e-6)
            self.assertAlmostEqual(float(row["final_return_mean"]), statistics.fmean(finals), delta=1e-9)
            self.assertAlmostEqual(float(row["final_return_std"]), statistics.stdev(finals), delta=1e-9)
            # Five seeds: the IQM drops one at each end, and the bootstrap is shown.
            self.assertAlmostEqual(float(row["last5_iqm"]), statistics.fmean(sorted(last5)[1:-1]), delta=1e-9)
            self.assertAlmostEqual(float(row["final_return_iqm"]), statistics.fmean(sorted(finals)[1:-1]), delta=1e-9)
            lo, hi = float(row["last5_bootstrap_ci95_low"]), float(row["last5_bootstrap_ci95_high"])
            self.assertLessEqual(min(last5), lo)
            self.assertLess(lo, statistics.fmean(last5))
            self.assertLess(statistics.fmean(last5), hi)
            self.assertLessEqual(hi, max(last5))
            ilo, ihi = independent_bootstrap(last5)
            spread = max(last5) - min(last5)
            self.assertAlmostEqual(lo, ilo, delta=0.03 * spread)
            self.assertAlmostEqual(hi, ihi, delta=0.03 * spread)
            frames = {synth.read_csv(d / "metrics.csv")[-1]["learning_frames"] for d in dirs}
            self.assertEqual(row["learning_frames"], "/".join(sorted(frames)))
        text = (self.out / "table1.md").read_text()
        self.assertIn("| 95% t interval of the mean | 95% bootstrap interval (5+ seeds) | IQM (4+ seeds) |", text)
        self.assertIn("±2.78 standard errors at 5 seeds (4 degrees of freedom)", text)

    def test_paper_values_beside_ours(self):
        lines = [l for l in (synth.SOURCE / "scripts/lans_tools/paper_table1.csv").read_text().splitlines()
                 if l and not l.startswith("#")]
        ref = {tuple(l.split(",")[:2]): tuple(float(x) for x in l.split(",")[2:]) for l in lines[1:]}
        for row in self.table:
            self.assertEqual((float(row["paper_mean"]), float(row["paper_spread"])),
                             ref[(row["task"], row["method"])])
        self.assertIn("| Async-Hopper | LANS | c = 0.5 | 5 |", (self.out / "table1.md").read_text())

    def test_deterministic(self):
        again = pathlib.Path(self.tmp.name) / "again"
        synth.run([synth.REPORT, str(self.root), "--out", str(again)])
        for name in ("table1.csv", "table1.md", "fig3.csv"):
            self.assertEqual((again / name).read_bytes(), (self.out / name).read_bytes(), name)

    def test_problems_reported(self):
        for rel, word in (("async-hopper/lans/seed-9", "incomplete"), ("async-hopper/gru_sac/seed-8", "corrupt"),
                          ("async-reacher/dae/seed-7", "corrupt"), ("async-reacher/lans/seed-6", "excluded")):
            self.assertIn(rel, self.md, rel)
            self.assertRegex(self.result.stderr, rf"{word}.*{re.escape(rel)}")
        self.assertRegex(self.md, r"async-reacher/lans/seed-6: differs in lans_c")
        self.assertRegex(self.result.stderr, r"corrupt.*async-reacher/gru_sac/seed-11")
        self.assertIn("eval_episodes = 'many' is not a positive integer", self.md)
        self.assertIn("last evaluation at rollout 6 of 8", self.md)

    def test_curvature_normalised_by_gru_sac(self):
        rows = synth.read_csv(self.out / "fig3.csv")
        self.assertEqual(len(rows), 2 * len(TASKS))
        pattern = re.compile(r"_F = (\S+) \(")
        for row in rows:
            def curv(method):
                return [float(pattern.search((self.root / row["task"] / method / f"seed-{s}" /
                                              "diagnostics.txt").read_text()).group(1)) for s in SEEDS]
            base = statistics.fmean(curv("gru_sac"))
            mine = curv(row["method"])
            self.assertAlmostEqual(float(row["normalised_mean"]), statistics.fmean(mine) / base, delta=1e-12)
            self.assertAlmostEqual(float(row["normalised_std"]), statistics.stdev(mine) / base, delta=1e-12)
            if row["method"] == "gru_sac":
                self.assertAlmostEqual(float(row["normalised_mean"]), 1.0, delta=1e-12)

    def test_robustness_recomputed(self):
        rows = synth.read_csv(self.out / "robustness.csv")
        self.assertEqual(len(rows), len(TASKS) * len(METHODS) * 4)
        for r in rows:
            dirs = [self.root / r["task"] / r["method"] / f"seed-{s}" for s in SEEDS]
            got = [float(x["mean"]) for d in dirs for x in synth.read_csv(d / "robustness.csv")
                   if x["kind"] == r["kind"] and float(x["omega"]) == float(r["omega"])]
            self.assertEqual(len(got), len(SEEDS))
            self.assertEqual(int(r["seeds"]), len(SEEDS))
            self.assertTrue(math.isclose(float(r["mean"]), statistics.fmean(got), rel_tol=1e-12))
            self.assertTrue(math.isclose(float(r["std"]), statistics.stdev(got), rel_tol=1e-9))
        # In report.md: a column per omega, highest first, then the synchronous task.
        self.assertIn("| method | seeds | ω = 0.39 | ω = 0.2 | ω = 0.05 | synchronous |", self.md)
        hopper_lans = [r for r in rows if r["task"] == "async-hopper" and r["method"] == "lans"]
        cell = f"{float(hopper_lans[0]['mean']):,.1f} ({float(hopper_lans[0]['std']):,.1f})"
        self.assertIn(f"| LANS | {len(SEEDS)} | {cell} |", self.md)

    def test_pictures(self):
        names = [f"fig2-{t}.png" for t in TASKS] + ["fig3.png"] + [f"robustness-{t}.png" for t in TASKS]
        for name in names:
            path = self.out / name
            self.assertGreater(path.stat().st_size, 15000, name)
            h, w, colours, flat = synth.png_stats(path)
            self.assertGreaterEqual((h, w), (400, 500), name)
            self.assertGreater(colours, 50, name)
            self.assertIn(f"({name})", self.md)
            # LANS (tab:blue) and GRU+SAC (tab:orange) are drawn in every picture.
            self.assertGreater(synth.fraction_near(flat, (31, 119, 180), 20), 1e-4, name)
            self.assertGreater(synth.fraction_near(flat, (255, 127, 14), 20), 1e-4, name)
            if not name.startswith("fig3"):
                self.assertGreater(synth.fraction_near(flat, (44, 160, 44), 20), 1e-4, name)  # DAE

    def test_lans_against_gru_sac(self):
        rows = synth.read_csv(self.out / "comparison.csv")
        self.assertEqual([(r["task"], r["measure"]) for r in rows],
                         [(t, m) for t in sorted(TASKS) for m in ("last5", "final", "best")])
        for row in rows:
            task, get = row["task"], measure_of(row["measure"])
            x = [get(self.root / task / "lans" / f"seed-{s}") for s in SEEDS]
            y = [get(self.root / task / "gru_sac" / f"seed-{s}") for s in SEEDS]
            diff, wlo, whi, df = synth.welch(x, y)
            self.assertAlmostEqual(float(row["difference"]), diff, delta=1e-9)
            self.assertAlmostEqual(float(row["welch_df"]), df, delta=1e-9 * df)
            self.assertAlmostEqual(float(row["welch_ci95_low"]), wlo, delta=1e-6 * (whi - wlo))
            self.assertAlmostEqual(float(row["welch_ci95_high"]), whi, delta=1e-6 * (whi - wlo))
            self.assertAlmostEqual(float(row["welch_half_width"]), (whi - wlo) / 2, delta=1e-6 * (whi - wlo))
            self.assertAlmostEqual(float(row["p_improvement"]), pairs_probability(x, y), delta=1e-12)
            lo, hi = float(row["bootstrap_ci95_low"]), float(row["bootstrap_ci95_high"])
            self.assertLess(lo, diff)
            self.assertLess(diff, hi)
            ilo, ihi = independent_difference_ci(x, y)
            # Two bootstraps of 10,000 and 20,000 resamples: their 2.5% quantiles differ by Monte-Carlo
            # error, about 1% of the interval's width here; 4% leaves room without hiding a wrong method.
            self.assertAlmostEqual(lo, ilo, delta=0.04 * (ihi - ilo))
            self.assertAlmostEqual(hi, ihi, delta=0.04 * (ihi - ilo))
            plo, phi = float(row["p_improvement_ci95_low"]), float(row["p_improvement_ci95_high"])
            self.assertLessEqual(plo, float(row["p_improvement"]))
            self.assertLessEqual(float(row["p_improvement"]), phi)
            self.assertTrue(0 <= plo <= phi <= 1)
            self.assertAlmostEqual(float(row["permutation_p"]), mask_permutation_p(x, y), delta=1e-12)
            self.assertAlmostEqual(float(row["permutation_p_floor"]), 2 / math.comb(10, 5), delta=1e-15)
            self.assertAlmostEqual(float(row["spread_permutation_p"]), spread_mask_p(x, y), delta=1e-12)
        text = (self.out / "table1.md").read_text()
        self.assertIn("## LANS vs GRU+SAC", text)
        self.assertIn("| Async-Hopper | best | 5 / 5 |", text)
        self.assertIn("| Async-Hopper | last-5 mean | 5 / 5 |", text)
        self.assertIn("| Async-Hopper | last snapshot | 5 / 5 |", text)

    def test_against_the_papers_ordering(self):
        with open(synth.SOURCE / "scripts/lans_tools/paper_table1.csv", newline="") as f:
            paper = {(r["task"], r["method"]): float(r["mean"])
                     for r in csv.DictReader(line for line in f if not line.startswith("#"))}
        comparison = {(r["task"], r["measure"]): r for r in synth.read_csv(self.out / "comparison.csv")}
        rows = synth.read_csv(self.out / "agreement.csv")
        self.assertEqual([r["task"] for r in rows], sorted(TASKS))
        for row in rows:
            task = row["task"]
            theirs = paper[(task, "lans")] - paper[(task, "gru_sac")]
            self.assertAlmostEqual(float(row["paper_difference"]), theirs, delta=1e-9)
            self.assertEqual(row["measure"], "last5")
            ours, snap = comparison[(task, "last5")], comparison[(task, "final")]
            for key in ("difference", "welch_ci95_low", "welch_ci95_high", "bootstrap_ci95_low", "permutation_p",
                        "permutation_p_floor", "welch_half_width"):
                self.assertEqual(row[key], ours[key], key)
            self.assertEqual((row["final_difference"], row["final_welch_ci95_low"]),
                             (snap["difference"], snap["welch_ci95_low"]))
            # The verdict reads the last-5 mean's Welch interval, recomputed here.
            x = [synth.last_k_mean(self.root / task / "lans" / f"seed-{s}") for s in SEEDS]
            y = [synth.last_k_mean(self.root / task / "gru_sac" / f"seed-{s}") for s in SEEDS]
            diff, lo, hi, _ = synth.welch(x, y)
            self.assertEqual(row["decided"], str(lo > 0 or hi < 0))
            same = (diff > 0) == (theirs > 0)
            self.assertEqual(row["sign"], "same" if same else "opposite")
            self.assertTrue(row["verdict"].startswith("agrees on the sign; " if same else "the opposite sign; "), row)
            self.assertIn("leaves out 0" if lo > 0 or hi < 0 else "do not separate them", row["verdict"])
            self.assertEqual(row["not_learned"], "")  # every synthetic run rises above its first evaluation
        text = (self.out / "table1.md").read_text()
        self.assertIn("## Against the paper's ordering", text)
        self.assertIn("| Async-Hopper | 5 / 5 | 1,400.0, 2,100.0 | -700.0 |", text)

    def test_lans_against_the_other_regularisers(self):
        with open(synth.SOURCE / "scripts/lans_tools/paper_table1.csv", newline="") as f:
            paper = {(r["task"], r["method"]): float(r["mean"])
                     for r in csv.DictReader(line for line in f if not line.startswith("#"))}
        rows = synth.read_csv(self.out / "regularisers.csv")
        # DAE is the only regulariser the synthetic tree has; GAUSSNOISE, without runs, gets no row.
        self.assertEqual([(r["task"], r["method"]) for r in rows], [(t, "dae") for t in sorted(TASKS)])
        for row in rows:
            task = row["task"]
            x = [synth.last_k_mean(self.root / task / "lans" / f"seed-{s}") for s in SEEDS]
            y = [synth.last_k_mean(self.root / task / "dae" / f"seed-{s}") for s in SEEDS]
            diff, wlo, whi, _ = synth.welch(x, y)
            self.assertAlmostEqual(float(row["difference"]), diff, delta=1e-9)
            self.assertAlmostEqual(float(row["welch_ci95_low"]), wlo, delta=1e-6 * (whi - wlo))
            self.assertAlmostEqual(float(row["welch_ci95_high"]), whi, delta=1e-6 * (whi - wlo))
            self.assertAlmostEqual(float(row["p_improvement"]), pairs_probability(x, y), delta=1e-12)
            self.assertAlmostEqual(float(row["permutation_p"]), mask_permutation_p(x, y), delta=1e-12)
            lo, hi = float(row["bootstrap_ci95_low"]), float(row["bootstrap_ci95_high"])
            ilo, ihi = independent_difference_ci(x, y)
            self.assertAlmostEqual(lo, ilo, delta=0.04 * (ihi - ilo))  # as for LANS vs GRU+SAC
            self.assertAlmostEqual(hi, ihi, delta=0.04 * (ihi - ilo))
            self.assertEqual(row["decided"], str(wlo > 0 or whi < 0))  # the Welch interval decides
            fx = [synth.final_return(self.root / task / "lans" / f"seed-{s}") for s in SEEDS]
            fy = [synth.final_return(self.root / task / "dae" / f"seed-{s}") for s in SEEDS]
            self.assertAlmostEqual(float(row["final_difference"]), statistics.fmean(fx) - statistics.fmean(fy),
                                   delta=1e-9)
            left = {m: sum(left_untrained(self.root / task / m / f"seed-{s}") for s in SEEDS)
                    for m in ("dae", "gru_sac")}
            self.assertEqual((int(row["other_left_untrained"]), int(row["gru_sac_left_untrained"])),
                             (left["dae"], left["gru_sac"]))
            self.assertGreater(left["dae"], 0)  # so the suffix below is the count's
            self.assertTrue(row["verdict"].endswith(f"; DAE left the untrained return in {left['dae']} of 5 runs"), row)
            self.assertEqual(row["claim_sign"], "1")
        by_task = {r["task"]: r for r in rows}
        # Hopper's Table 1 entries are returns, so its LANS − DAE is the claim; Reacher's DAE 0.0 is none
        # (its return is never positive), so the text's claim, LANS ahead, stands in for it.
        hopper, reacher = by_task["async-hopper"], by_task["async-reacher"]
        self.assertEqual(hopper["paper_matchable"], "True")
        self.assertAlmostEqual(float(hopper["paper_difference"]),
                               paper[("async-hopper", "lans")] - paper[("async-hopper", "dae")], delta=1e-9)
        self.assertEqual((reacher["paper_matchable"], reacher["paper_difference"]), ("False", ""))
        text = (self.out / "table1.md").read_text()
        self.assertIn("## LANS against the other regularisers", text)
        self.assertIn("| Async-Reacher | DAE | 5 / 5 | -6.7, 0.0 (no such return, §16) |", text)
        self.assertIn("| Async-Hopper | DAE | 5 / 5 | 1,400.0, 200.0 |", text)

    def test_left_the_untrained_return(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import rundir

        # The t quantile against the distribution function integrated here, where the test reads it.
        for nu in (5, 15, 22.5, 30):
            for p in (0.95, 0.975, 1 - 0.05 / 12):
                q = rundir.t_quantile(p, nu)
                self.assertAlmostEqual(t_cdf(q, nu), p, delta=1e-9)

        def run(evals, episodes="16"):
            rows = [{"eval_return_mean": m, "eval_return_std": s} for m, s in evals]
            return rundir.RunDir(pathlib.Path("r"), rundir.DONE, "", {"eval_episodes": episodes}, rows)

        # Reacher's DAE seed 1 at its best: 3.5 above the untrained -11.3, under twice the untrained spread
        # (8.0), but Welch's t is 3.5 / √((4.0² + 3.2²) / 15) = 2.65 on 28.6 degrees of freedom, above
        # the 1.70 of one evaluation.
        self.assertTrue(rundir.left_untrained(run([(-11.3, 4.0), (-7.8, 3.2)])))
        # The same gap over 4 episodes each: t = 1.18 on 5.7 degrees of freedom, not resolved.
        self.assertFalse(rundir.left_untrained(run([(-11.3, 4.0), (-7.8, 3.2)], episodes="4")))
        # A gain of 12 over spreads of 10, 16 episodes each: t = 3.29 on 30 degrees of freedom, enough for one
        # evaluation (1.70) and for the best of twelve (Bonferroni: 2.83); 6.5 (t = 1.78) only for one.
        self.assertTrue(rundir.left_untrained(run([(0.0, 10.0), (12.0, 10.0)] + [(-5.0, 10.0)] * 11)))
        self.assertTrue(rundir.left_untrained(run([(0.0, 10.0), (6.5, 10.0)])))
        self.assertFalse(rundir.left_untrained(run([(0.0, 10.0), (6.5, 10.0)] + [(-5.0, 10.0)] * 11)))
        # 6.1 gives t = 1.67, short of 1.70; read as sample spreads (divisor n - 1 for n) it would be 1.73.
        self.assertFalse(rundir.left_untrained(run([(0.0, 10.0), (6.1, 10.0)])))
        # A standing untrained 281.5 (spread 7.0) and 332.7 with episodes spread by 117.5: t = 1.69 on 15.1
        # degrees of freedom, not even for one evaluation (1.75). (Walker2d's GAUSSNOISE seed 1 reached
        # 332.7 with a spread of 181.5, t = 1.09, which the old rule, twice the untrained spread, passed.)
        self.assertFalse(rundir.left_untrained(run([(281.5, 7.0), (332.7, 117.5)])))
        # Below the untrained return, however far: not left; a non-finite evaluation is passed over; with
        # no spread at all any gain counts; one episode has no spread to test against.
        self.assertFalse(rundir.left_untrained(run([(995.1, 2.0), (547.1, 60.0), (-53.9, 62.8)])))
        self.assertTrue(rundir.left_untrained(run([(0.0, 1.0), (math.nan, 1.0), (5.0, 1.0)])))
        self.assertTrue(rundir.left_untrained(run([(0.0, 0.0), (0.5, 0.0)])))
        self.assertFalse(rundir.left_untrained(run([(0.0, 0.0), (0.5, 0.0)], episodes="1")))
        self.assertFalse(rundir.left_untrained(run([(0.0, 1.0)])))  # no evaluation after the untrained one
        for bad in (None, "0", "many"):
            with self.assertRaisesRegex(rundir.RunDirError, rf"eval_episodes = {re.escape(repr(bad))} is not a "
                                        "positive integer"):
                rundir.left_untrained(run([(0.0, 1.0), (5.0, 1.0)], episodes=bad))

    def test_regulariser_verdicts(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import paper, verdicts

        self.assertFalse(paper.matchable("async-reacher", 0.0))
        self.assertFalse(paper.matchable("async-reacher", 1.1))
        self.assertTrue(paper.matchable("async-reacher", -6.7))
        self.assertTrue(paper.matchable("async-hopper", 200.0))
        nan = math.nan
        point = "the Welch interval leaves out 0: the sign these seeds point to"
        apart = "the seeds do not separate them (the Welch interval includes 0)"
        # (difference, Welch interval, X's seeds, claim, X's runs that left, GRU+SAC's) -> (decided, verdict)
        cases = [((4.0, 1.0, 7.0, 3, 1, 2, 3), True, f"agrees on the sign; {point}; DAE left the untrained return in 2 of 3 runs"),
                 ((-4.0, -7.0, -1.0, 3, 1, 3, 3), True,
                  f"the opposite sign; {point}; DAE left the untrained return in 3 of 3 runs"),
                 ((4.0, -1.0, 7.0, 3, 1, 0, 2), False, f"agrees on the sign; {apart}; DAE never left the untrained return"),
                 # Neither X nor GRU+SAC left it: at this budget that may be the budget's doing.
                 ((4.0, 1.0, 7.0, 3, 1, 0, 0), True,
                  f"agrees on the sign; {point}; DAE never left the untrained return, nor did GRU+SAC"),
                 ((4.0, 1.0, 7.0, 3, 1, 0, None), True, f"agrees on the sign; {point}; DAE never left the untrained return"),
                 # Two seeds: the Welch interval exists (one degree of freedom or more) and is read.
                 ((4.0, 1.0, 7.0, 2, 1, 1, 3), True, f"agrees on the sign; {point}; DAE left the untrained return in 1 of 2 runs"),
                 # One seed on a side: no interval, nothing decided.
                 ((4.0, nan, nan, 1, 1, 1, 3), False,
                  "agrees on the sign; too few seeds for a Welch interval (it needs two a side): nothing is decided; DAE left the "
                  "untrained return in 1 of 1 runs"),
                 ((-4.0, -7.0, -1.0, 3, 0, 3, 3), True,
                  "the paper has a tie; the Welch interval leaves out 0: these seeds put DAE ahead; DAE left the "
                  "untrained return in 3 of 3 runs")]
        for (diff, lo, hi, m, claim, left, gru_left), decided, verdict in cases:
            got = verdicts.regulariser_verdict(diff, lo, hi, m, claim, "dae", left, gru_left)
            self.assertEqual(got, (decided, verdict), (diff, lo, hi, m, claim, left, gru_left))
        self.assertIn("GAUSSNOISE never left", verdicts.regulariser_verdict(1.0, 0.5, 2.0, 3, 1, "gauss", 0)[1])

    def test_agreement_reads_the_welch_interval(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import tables

        ref = {("a", "lans"): (10.0, 1.0), ("a", "gru_sac"): (5.0, 1.0),
               ("t", "lans"): (3.0, 1.0), ("t", "gru_sac"): (3.0, 1.0)}

        def row(task, n, diff, lo, hi, measure="last5", boot=(-100.0, 100.0)):
            return {"task": task, "measure": measure, "lans_seeds": n, "gru_sac_seeds": n, "difference": diff,
                    "welch_ci95_low": lo, "welch_ci95_high": hi, "bootstrap_ci95_low": boot[0],
                    "bootstrap_ci95_high": boot[1]}

        nan = math.nan
        point = "the Welch interval leaves out 0: the sign these seeds point to"
        apart = "the seeds do not separate them (the Welch interval includes 0)"
        cases = [(row("a", 3, 4.0, 1.0, 7.0), "same", True, f"agrees on the sign; {point}"),
                 (row("a", 3, -4.0, -7.0, -1.0), "opposite", True, f"the opposite sign; {point}"),
                 (row("a", 3, 2.0, -1.0, 5.0), "same", False, f"agrees on the sign; {apart}"),
                 (row("a", 3, -2.0, -5.0, 1.0), "opposite", False, f"the opposite sign; {apart}"),
                 # A bootstrap interval that leaves out 0 decides nothing: the Welch interval is read.
                 (row("a", 3, 2.0, -1.0, 5.0, boot=(0.5, 3.5)), "same", False, f"agrees on the sign; {apart}"),
                 (row("a", 3, 2.0, 0.5, 5.0, boot=(-1.0, 3.5)), "same", True, f"agrees on the sign; {point}"),
                 # One seed a side: no Welch interval.
                 (row("a", 1, -4.0, nan, nan), "opposite", False,
                  "the opposite sign; too few seeds for a Welch interval (it needs two a side): nothing is decided"),
                 (row("t", 3, 4.0, 1.0, 7.0), "paper_tie", True,
                  "the paper has a tie; the Welch interval leaves out 0: these seeds put LANS ahead"),
                 (row("t", 3, -4.0, -7.0, 1.0), "paper_tie", False, f"the paper has a tie; {apart}"),
                 (row("t", 3, -4.0, -7.0, -1.0), "paper_tie", True,
                  "the paper has a tie; the Welch interval leaves out 0: these seeds put GRU+SAC ahead")]
        for given, sign, decided, verdict in cases:
            snapshot = dict(given, measure="final", difference=-9.0, welch_ci95_low=-10.0, welch_ci95_high=-8.0)
            (got,) = tables.agreement_rows([given, snapshot, dict(given, measure="best")], ref)
            self.assertEqual((got["sign"], got["decided"], got["verdict"]), (sign, decided, verdict), given)
            self.assertEqual(got["paper_difference"], ref[(given["task"], "lans")][0] - ref[(given["task"], "gru_sac")][0])
            # The last snapshot is shown beside, never read.
            self.assertEqual((got["final_difference"], got["final_welch_ci95_high"]), (-9.0, -8.0))
        # A task the paper's table does not have gets no row, nor one without a last-5 row.
        self.assertEqual(tables.agreement_rows([row("point-mass", 3, 1.0, 0.5, 1.5)], ref), [])
        self.assertEqual(tables.agreement_rows([row("a", 3, 1.0, 0.5, 1.5, measure="final")], ref), [])
        # A method that never left the untrained return is named; the sign and the decision stay.
        decided = row("a", 3, -4.0, -7.0, -1.0)
        for stuck, not_learned, suffix in (({"a": ["gru_sac"]}, "gru_sac", "; GRU+SAC never left the untrained return"),
                                           ({"a": ["lans"]}, "lans", "; LANS never left the untrained return"),
                                           ({"a": ["gru_sac", "lans"]}, "lans gru_sac",
                                            "; neither method left the untrained return"),
                                           ({"t": ["lans"]}, "", ""), ({}, "", "")):
            (got,) = tables.agreement_rows([decided], ref, stuck)
            self.assertEqual(got["not_learned"], not_learned, stuck)
            self.assertEqual(got["verdict"], f"the opposite sign; {point}" + suffix, stuck)
            self.assertEqual((got["sign"], got["decided"]), ("opposite", True))
        # The counts the notes give: with the paper's sign, and Welch intervals that leave out 0.
        rows = [tables.agreement_rows([r], ref)[0] for r, *_ in cases]
        s = tables.summary(rows)
        self.assertEqual((s["comparisons"], s["paper_signed"], s["same_sign"], s["decided"], s["decided_same"],
                          s["decided_opposite"]), (10, 7, 4, 5, 2, 1))

    def test_exact_permutation_test(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import stats

        # Complete separation of three a side: 2 of the 20 splits (it and its mirror) are as extreme.
        self.assertAlmostEqual(stats.permutation_p([1, 2, 3], [4, 5, 6]), 0.1, delta=1e-15)
        self.assertAlmostEqual(stats.permutation_p([6, 5, 4], [3, 2, 1]), 0.1, delta=1e-15)
        # Means 3 and 4: a split is less extreme only if its first group sums to 10 or 11, which six
        # of the twenty triples of 1..6 do, so p = 14/20.
        self.assertAlmostEqual(stats.permutation_p([1, 5, 3], [2, 4, 6]), 0.7, delta=1e-15)
        # Equal groups: every split is as extreme as the observed one.
        self.assertEqual(stats.permutation_p([2.5, 2.5], [2.5, 2.5]), 1.0)
        # Unequal sizes have no mirror split: one extreme split in three.
        self.assertAlmostEqual(stats.permutation_p([10.0], [0.0, 0.0]), 1 / 3, delta=1e-15)
        # Returns of the grid's size, including a tie that rounding must not break.
        rng = random.Random(7)
        for n, m in ((3, 3), (2, 3), (4, 2), (5, 5)):
            for _ in range(5):
                xs = [round(rng.uniform(-300, 1000), 1) for _ in range(n)]
                ys = [round(rng.uniform(-300, 1000), 1) for _ in range(m)]
                self.assertAlmostEqual(stats.permutation_p(xs, ys), mask_permutation_p(xs, ys), delta=1e-12, msg=(xs, ys))
        self.assertAlmostEqual(stats.permutation_p([0.1, 0.2], [0.3, 0.0]), mask_permutation_p([0.1, 0.2], [0.3, 0.0]),
                               delta=1e-12)
        # Past the enumeration limit, random splits: within four binomial standard errors of the exact p,
        # the same p for the same seed, and never 0.
        xs, ys = [1.0, 5.0, 3.0, 8.0], [2.0, 4.0, 6.0, 7.5]
        exact = stats.permutation_p(xs, ys)
        sampled = stats.permutation_p(xs, ys, exact_limit=10, resamples=4000)
        self.assertAlmostEqual(sampled, exact, delta=4 * math.sqrt(exact * (1 - exact) / 4000) + 1 / 4001)
        self.assertEqual(sampled, stats.permutation_p(xs, ys, exact_limit=10, resamples=4000))
        self.assertNotEqual(sampled, stats.permutation_p(xs, ys, exact_limit=10, resamples=4000, seed=5))
        far = stats.permutation_p([100.0 + i for i in range(12)], [float(i) for i in range(12)], resamples=2000)
        self.assertAlmostEqual(far, 1 / 2001, delta=1e-15)  # 2.7M splits: sampled, and no split is as extreme
        # The floor is the p of a complete separation of values with no symmetry (evenly spaced values
        # would make a mirror split as extreme for unequal sizes too).
        for n, m in ((1, 1), (2, 2), (3, 3), (5, 5), (2, 3), (1, 4)):
            separated = stats.permutation_p([100.0 + i * i for i in range(n)], [0.5 * i for i in range(m)])
            self.assertAlmostEqual(stats.permutation_p_floor(n, m), separated, delta=1e-15, msg=(n, m))
        self.assertAlmostEqual(stats.permutation_p_floor(3, 3), 0.1, delta=1e-15)
        self.assertAlmostEqual(stats.permutation_p_floor(5, 5), 2 / 252, delta=1e-15)
        for bad in (([], [1.0]), ([1.0], [])):
            with self.assertRaisesRegex(ValueError, r"both groups need a value \(got \d and \d\)"):
                stats.permutation_p(*bad)
        with self.assertRaisesRegex(ValueError, r"got 0 and 3"):
            stats.permutation_p_floor(0, 3)

    def test_std_ratio_interval(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import stats

        # F(2, 2) has the CDF x / (1 + x): its 2.5% and 97.5% quantiles are 1/39 and 39.
        r, lo, hi = stats.std_ratio_ci([1.0, 2.0, 3.0], [1.0, 3.0, 5.0])
        self.assertAlmostEqual(r, 0.5, delta=1e-12)
        self.assertAlmostEqual(lo, 0.5 / math.sqrt(39.0), delta=1e-9)
        self.assertAlmostEqual(hi, 0.5 * math.sqrt(39.0), delta=1e-9)
        # Printed tables: F_0.975(4, 4) = 9.6045, F_0.975(2, 4) = 10.649, F_0.975(4, 2) = 39.248.
        xs, ys = [0.0, 1.0, 3.0, 4.0, 7.0], [2.0, 2.5, 1.0, 4.0, 3.0]
        r, lo, hi = stats.std_ratio_ci(xs, ys)
        self.assertAlmostEqual(r, statistics.stdev(xs) / statistics.stdev(ys), delta=1e-12)
        self.assertAlmostEqual(lo, r / math.sqrt(9.6045), delta=1e-4 * r)
        self.assertAlmostEqual(hi, r * math.sqrt(9.6045), delta=1e-4 * r)
        r, lo, hi = stats.std_ratio_ci([1.0, 2.0, 4.0], ys)
        self.assertAlmostEqual(r, statistics.stdev([1.0, 2.0, 4.0]) / statistics.stdev(ys), delta=1e-12)
        self.assertAlmostEqual(lo, r / math.sqrt(10.649), delta=1e-4 * r)
        self.assertAlmostEqual(hi, r * math.sqrt(39.248), delta=1e-4 * r)
        # Not defined: one value a side, or nothing to divide by.
        for bad in (([1.0], [1.0, 2.0]), ([1.0, 2.0], [3.0]), ([1.0, 2.0], [3.0, 3.0])):
            self.assertTrue(all(math.isnan(v) for v in stats.std_ratio_ci(*bad)), bad)
        # Coverage for normal returns, three seeds a side, true ratio 2: 95% of 4,000 intervals, within
        # four binomial standard errors (0.0034 each).
        rng = random.Random(11)
        trials, covered = 4000, 0
        for _ in range(trials):
            x = [rng.gauss(0.0, 2.0) for _ in range(3)]
            y = [rng.gauss(5.0, 1.0) for _ in range(3)]
            _, lo, hi = stats.std_ratio_ci(x, y)
            covered += lo <= 2.0 <= hi
        self.assertAlmostEqual(covered / trials, 0.95, delta=4 * math.sqrt(0.95 * 0.05 / trials))

    def test_spread_against_the_paper(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import tables

        # The synthetic report: five seeds a side, every paper task.
        comparison = {(r["task"], r["measure"]): r for r in synth.read_csv(self.out / "comparison.csv")}
        rows = synth.read_csv(self.out / "spread.csv")
        self.assertEqual([r["task"] for r in rows], sorted(TASKS))
        for row in rows:
            x = [synth.last_k_mean(self.root / row["task"] / "lans" / f"seed-{s}") for s in SEEDS]
            y = [synth.last_k_mean(self.root / row["task"] / "gru_sac" / f"seed-{s}") for s in SEEDS]
            ratio = statistics.stdev(x) / statistics.stdev(y)
            self.assertAlmostEqual(float(row["std_ratio"]), ratio, delta=1e-9 * ratio)
            self.assertAlmostEqual(float(row["std_ratio_ci95_low"]), ratio / math.sqrt(9.6045), delta=1e-4 * ratio)
            self.assertAlmostEqual(float(row["std_ratio_ci95_high"]), ratio * math.sqrt(9.6045), delta=1e-4 * ratio)
            self.assertAlmostEqual(float(row["spread_permutation_p"]), spread_mask_p(x, y), delta=1e-12)
            self.assertEqual(row["std_ratio"], comparison[(row["task"], "last5")]["std_ratio"])
            self.assertEqual(row["final_std_ratio"], comparison[(row["task"], "final")]["std_ratio"])
            self.assertEqual(row["best_std_ratio"], comparison[(row["task"], "best")]["std_ratio"])
            self.assertEqual(row["ours_smaller"], "lans" if ratio < 1 else "gru_sac")
            normal = ratio / math.sqrt(9.6045) > 1 or ratio * math.sqrt(9.6045) < 1
            self.assertEqual(row["decided_if_normal"], str(normal))
            self.assertEqual(row["decided"], str(normal and spread_mask_p(x, y) <= 0.05))
        self.assertIn("## Spread over seeds, against the paper's", (self.out / "table1.md").read_text())

        ref = {("a", "lans"): (10.0, 1.0), ("a", "gru_sac"): (5.0, 2.0),
               ("t", "lans"): (3.0, 1.0), ("t", "gru_sac"): (3.0, 1.0)}

        def row(task, n, ratio, lo, hi, p, m=None):
            return {"task": task, "measure": "last5", "lans_seeds": n, "gru_sac_seeds": n if m is None else m,
                    "lans_std": ratio, "gru_sac_std": 1.0, "std_ratio": ratio, "std_ratio_ci95_low": lo,
                    "std_ratio_ci95_high": hi, "spread_permutation_p": p}

        nan = math.nan
        free = "the permutation test, which does not assume normal returns, gives"
        cases = [(row("a", 3, 0.1, 0.02, 0.6, 0.1), "lans", (True, False),
                  f"agrees on the direction; the F interval leaves out 1 only if returns are normal; {free} p = 0.1, "
                  "the smallest 3 seeds a side allow: not settled"),
                 (row("a", 3, 8.0, 1.3, 50.0, 0.3), "gru_sac", (True, False),
                  f"the opposite direction; the F interval leaves out 1 only if returns are normal; {free} p = 0.3: "
                  "not settled"),
                 (row("a", 3, 0.5, 0.08, 3.1, 0.4), "lans", (False, False),
                  f"agrees on the direction; not settled: the F interval includes 1 even for normal returns ({free} "
                  "p = 0.4)"),
                 # Both checks leave out "no difference" (possible from five seeds a side on): settled.
                 (row("a", 5, 0.1, 0.03, 0.3, 0.0079), "lans", (True, True),
                  f"agrees on the direction; settled: the F interval leaves out 1 and {free} p = 0.0079, the "
                  "smallest 5 seeds a side allow"),
                 (row("a", 4, 8.0, 2.0, 30.0, 0.03, m=5), "gru_sac", (True, True),
                  f"the opposite direction; settled: the F interval leaves out 1 and {free} p = 0.03"),
                 (row("a", 3, nan, nan, nan, nan, m=1), "", (False, False),
                  "a spread needs two seeds a side (and GRU+SAC's not 0)"),
                 (row("t", 3, 0.1, 0.02, 0.6, 0.1), "lans", (True, False),
                  f"the paper has a tie; LANS spreads less here; the F interval leaves out 1 only if returns are "
                  f"normal; {free} p = 0.1, the smallest 3 seeds a side allow: not settled"),
                 (row("t", 3, 2.0, 0.3, 12.0, 0.5), "gru_sac", (False, False),
                  f"the paper has a tie; GRU+SAC spreads less here; not settled: the F interval includes 1 even for "
                  f"normal returns ({free} p = 0.5)")]
        for given, ours, decided, verdict in cases:
            (got,) = tables.spread_rows([given, dict(given, measure="best", std_ratio=9.0)], ref)
            self.assertEqual((got["ours_smaller"], (got["decided_if_normal"], got["decided"]), got["verdict"]),
                             (ours, decided, verdict), given)
            self.assertEqual(got["paper_smaller"], "lans" if given["task"] == "a" else "tie")
            self.assertEqual(got["best_std_ratio"], 9.0)
        self.assertEqual(tables.spread_rows([row("point-mass", 3, 1.0, 0.5, 1.5, 0.5)], ref), [])

    def test_overview_normalised_per_task(self):
        with open(synth.SOURCE / "scripts/lans_tools/paper_table1.csv", newline="") as f:
            paper_lans = {r["task"]: float(r["mean"]) for r in csv.DictReader(line for line in f if not line.startswith("#"))
                          if r["method"] == "lans"}
        rows = synth.read_csv(self.out / "overview.csv")
        self.assertEqual(len(rows), len(TASKS) * len(METHODS) * len(SEEDS))
        defined, left_out = 0, []
        for task in TASKS:
            mine = [r for r in rows if r["task"] == task]
            untrained = statistics.fmean(float(synth.read_csv(self.root / task / m / f"seed-{s}/metrics.csv")[0]
                                               ["eval_return_mean"]) for m in METHODS for s in SEEDS)
            # Both synthetic tasks are the paper's: 1 is the paper's LANS return, whatever ours did.
            self.assertTrue(all(r["reference_from"] == "paper" for r in mine), task)
            self.assertTrue(all(float(r["reference"]) == paper_lans[task] for r in mine), task)
            span = paper_lans[task] - untrained
            if span <= 0:  # the reference is not above the untrained policy: not defined, left out
                self.assertTrue(all(math.isnan(float(r["normalised"])) for r in mine), task)
                left_out.append(task.replace("async-", "Async-").title())
                continue
            defined += 1
            for r in mine:
                want = (synth.last_k_mean(self.root / task / r["method"] / f"seed-{r['seed']}") - untrained) / span
                self.assertAlmostEqual(float(r["normalised"]), want, delta=1e-9)
        self.assertGreaterEqual(defined, 1)  # the synthetic data must exercise the normalisation
        h, w, colours, flat = synth.png_stats(self.out / "overview.png")
        self.assertGreater(colours, 50)
        self.assertGreater(synth.fraction_near(flat, (31, 119, 180), 20), 1e-4)
        self.assertIn("(overview.png)", self.md)
        self.assertIn("R_ref the paper's LANS return at 400M learning frames (Table 1);", self.md)
        if left_out:  # the caption names exactly the tasks the figure leaves out
            self.assertIn("Left out, as R_ref is not above R_untrained there: " + ", ".join(left_out) + ".\n", self.md)
        else:
            self.assertNotIn("Left out", self.md)

    def test_overview_references(self):
        """A paper task no method has learned yet is still drawn against the paper's LANS; a task the paper
        does not have falls back to the best method here; a reference below the untrained return is named
        as left out."""
        tmp = pathlib.Path(self.tmp.name)
        root = tmp / "overview"

        def run_with(task, method, seed, untrained, final):
            # Every evaluation after the untrained one at `final`: so is the last-5 mean.
            d = root / task / method / f"seed-{seed}"
            synth.write_run(d, env=task, method=method, seed=seed, rng_seed=seed)
            lines = (d / "metrics.csv").read_text().splitlines()
            for i, ret in [(1, untrained)] + [(k, final) for k in range(2, len(lines))]:
                cells = lines[i].split(",")
                cells[4] = repr(ret)
                lines[i] = ",".join(cells)
            (d / "metrics.csv").write_text("\n".join(lines) + "\n")

        # Hopper: both methods end below the untrained 100 (the paper's LANS has 1,400).
        for method, finals in (("lans", (50.0, 40.0)), ("gru_sac", (20.0, 30.0))):
            for seed, final in zip((1, 2), finals):
                run_with("async-hopper", method, seed, 100.0, final)
        # Reacher with an untrained return above the paper's -6.7: no reference to normalise by.
        run_with("async-reacher", "lans", 1, 10.0, 5.0)
        # A task of our own: the best method's mean is 1.
        for method, finals in (("lans", (-10.0, -20.0)), ("gru_sac", (-50.0, -40.0))):
            for seed, final in zip((1, 2), finals):
                run_with("point-mass", method, seed, -100.0, final)
        out = tmp / "overview-out"
        r = synth.run([synth.REPORT, str(root), "--out", str(out)])
        self.assertEqual(r.returncode, 0, r.stderr)
        got = {(row["task"], row["method"], row["seed"]): row for row in synth.read_csv(out / "overview.csv")}
        for (method, seed), final in {("lans", "1"): 50.0, ("gru_sac", "2"): 30.0}.items():
            row = got[("async-hopper", method, seed)]
            self.assertEqual((row["reference_from"], float(row["reference"])), ("paper", 1400.0))
            self.assertAlmostEqual(float(row["normalised"]), (final - 100.0) / 1300.0, delta=1e-12)
        self.assertTrue(math.isnan(float(got[("async-reacher", "lans", "1")]["normalised"])))
        pm = [row for (t, _, _), row in got.items() if t == "point-mass"]
        self.assertTrue(all(row["reference_from"] == "best_here" and float(row["reference"]) == -15.0 for row in pm))
        self.assertAlmostEqual(float(got[("point-mass", "gru_sac", "1")]["normalised"]), (-50.0 + 100.0) / 85.0,
                               delta=1e-12)
        self.assertAlmostEqual(statistics.fmean(float(row["normalised"]) for row in pm if row["method"] == "lans"),
                               1.0, delta=1e-12)
        md = (out / "report.md").read_text()
        self.assertIn("on the paper's tasks and the best method's mean final return here on the others", md)
        self.assertIn("Left out, as R_ref is not above R_untrained there: Async-Reacher.", md)

    def test_per_seed_and_setting_columns(self):
        for row in self.table:
            finals = [synth.final_return(self.root / row["task"] / row["method"] / f"seed-{s}") for s in SEEDS]
            self.assertEqual([float(x) for x in row["per_seed"].split()], finals)
            last5 = [synth.last_k_mean(self.root / row["task"] / row["method"] / f"seed-{s}") for s in SEEDS]
            self.assertEqual([float(x) for x in row["per_seed_last5"].split()], [float(f"{x:.9g}") for x in last5])
            self.assertEqual(row["setting"], "c = 0.5" if row["method"] == "lans" else "")

    def test_stuck_method_flagged_in_fig3(self):
        tmp = pathlib.Path(self.tmp.name)
        root = tmp / "stuck"
        for method in ("lans", "gru_sac"):
            for seed in (1, 2):
                d = root / "async-ant" / method / f"seed-{seed}"
                synth.write_run(d, env="async-ant", method=method, seed=seed, rng_seed=seed, curvature=0.1 * seed)
                if method == "gru_sac":  # every evaluation below the untrained one
                    lines = (d / "metrics.csv").read_text().splitlines()
                    first = lines[1].split(",")
                    first[4], first[5] = "5000", "1"
                    lines[1] = ",".join(first)
                    (d / "metrics.csv").write_text("\n".join(lines) + "\n")
        out = tmp / "stuck-out"
        r = synth.run([synth.REPORT, str(root), "--out", str(out)])
        self.assertEqual(r.returncode, 0, r.stderr)
        md = (out / "report.md").read_text()
        self.assertIn("Flagged (†)", md)
        self.assertIn("Async-Ant (GRU+SAC)", md)
        self.assertNotIn("Flagged (†)", self.md)  # the synthetic runs all rise above their first evaluation
        # The ordering against the paper's says so too.
        (row,) = synth.read_csv(out / "agreement.csv")
        self.assertEqual(row["not_learned"], "gru_sac")
        self.assertTrue(row["verdict"].endswith("; GRU+SAC never left the untrained return"), row["verdict"])
        self.assertIn("GRU+SAC never left the untrained return |", (out / "table1.md").read_text())

    def test_several_roots_and_a_study(self):
        tmp = pathlib.Path(self.tmp.name)
        a, b = tmp / "root-a", tmp / "root-b"
        synth.write_run(a / "async-hopper/lans/seed-1", env="async-hopper", seed=1, rng_seed=1)
        synth.write_run(b / "async-hopper/lans/seed-2", env="async-hopper", seed=2, rng_seed=2)
        out = tmp / "two-roots"
        r = synth.run([synth.REPORT, str(a), str(b), "--out", str(out)])
        self.assertEqual(r.returncode, 0, r.stderr)
        row = synth.read_csv(out / "table1.csv")[0]
        self.assertEqual(row["seed_list"], "1 2")
        self.assertEqual(row["seeds_planned"], "")
        study = tmp / "study.toml"
        study.write_text(f'root = "{tmp / "nowhere"}"\nresults = "{tmp / "res"}"\nmethods = ["lans"]\n'
                         'seeds = [1, 2, 3]\n[budget]\nrollouts = 8\n[tasks."async-hopper"]\n')
        synth.write_run(tmp / "res/runs/async-hopper/lans/seed-3", env="async-hopper", seed=3, rng_seed=3)
        out = tmp / "study-out"
        r = synth.run([synth.REPORT, "--study", str(study), "--out", str(out)])
        self.assertEqual(r.returncode, 0, r.stderr)
        row = synth.read_csv(out / "table1.csv")[0]
        self.assertEqual((row["seed_list"], row["seeds_planned"]), ("3", "3"))
        self.assertIn("| 1 of 3 |", (out / "table1.md").read_text())
        bad = synth.run([synth.REPORT, "--study", str(tmp / "absent.toml"), "--out", str(out)])
        self.assertEqual(bad.returncode, 2)
        self.assertIn("absent.toml", bad.stderr)

    def test_missing_diagnostics_listed(self):
        tmp = pathlib.Path(self.tmp.name)
        synth.write_run(tmp / "few/async-ant/lans/seed-1", env="async-ant", method="lans", seed=1)
        synth.write_run(tmp / "few/async-ant/gru_sac/seed-1", env="async-ant", method="gru_sac", seed=1, curvature=0.2)
        r = synth.run([synth.REPORT, str(tmp / "few"), "--out", str(tmp / "few-out")])
        self.assertEqual(r.returncode, 0, r.stderr)
        md = (tmp / "few-out/report.md").read_text()
        self.assertIn("async-ant/lans/seed-1: no diagnostics.txt", md)
        self.assertIn("async-ant/gru_sac/seed-1: no robustness.csv", md)
        row = synth.read_csv(tmp / "few-out/table1.csv")[0]
        self.assertTrue(math.isnan(float(row["final_return_std"])))  # one seed: no std

    def test_student_t_exact(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import rundir, stats

        # Two-sided 95% at one, two and four degrees of freedom (closed forms), and the values the
        # Cornish-Fisher series got wrong by 1.41, 0.032 and 0.00086.
        for nu, want in T975.items():
            self.assertAlmostEqual(rundir.t_quantile(0.975, nu), want, delta=1e-8, msg=nu)
            self.assertAlmostEqual(rundir.t_quantile(0.025, nu), -want, delta=1e-8, msg=nu)
        # Any other (Welch's non-integer) degrees of freedom: against Simpson's rule and bisection.
        for nu in (1.3, 2.5, 3.0, 4.0755, 7.7, 15.3):
            for p in (0.9, 0.975, 1 - 0.05 / 12):
                self.assertAlmostEqual(rundir.t_quantile(p, nu), synth.t_quantile(p, nu), delta=1e-7, msg=(p, nu))
                self.assertAlmostEqual(rundir.t_cdf(synth.t_quantile(p, nu), nu), p, delta=1e-9, msg=(p, nu))
        try:
            from scipy import stats as scipy_stats
        except ImportError:
            scipy_stats = None
        if scipy_stats is not None:  # a cross-check where Debian's python3-scipy is installed
            for nu in (1, 1.5, 2, 3, 4, 6.2, 30):
                self.assertAlmostEqual(rundir.t_quantile(0.975, nu), float(scipy_stats.t.ppf(0.975, nu)), delta=1e-7)
            self.assertAlmostEqual(stats.f_quantile(0.975, 2, 4), float(scipy_stats.f.ppf(0.975, 2, 4)), delta=1e-7)
        with self.assertRaises(ValueError):
            rundir.t_quantile(1.0, 3)

    def test_t_interval_of_the_mean(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import stats

        # 1, 2, 3: mean 2, s = 1, two degrees of freedom: 2 ± 4.302653 / √3.
        lo, hi = stats.t_interval([1.0, 2.0, 3.0])
        self.assertAlmostEqual(lo, 2 - T975[2] / math.sqrt(3), delta=1e-8)
        self.assertAlmostEqual(hi, 2 + T975[2] / math.sqrt(3), delta=1e-8)
        # 0, 2: mean 1, s = √2, one degree of freedom: 1 ± 12.706205 (valid but wide).
        lo, hi = stats.t_interval([0.0, 2.0])
        self.assertAlmostEqual(lo, 1 - T975[1], delta=1e-8)
        self.assertAlmostEqual(hi, 1 + T975[1], delta=1e-8)
        # 1..5: mean 3, s = √2.5, four degrees of freedom.
        lo, hi = stats.t_interval([1.0, 2.0, 3.0, 4.0, 5.0])
        self.assertAlmostEqual(hi - 3, T975[4] * math.sqrt(2.5 / 5), delta=1e-8)
        self.assertAlmostEqual(3 - lo, hi - 3, delta=1e-12)
        self.assertTrue(all(math.isnan(v) for v in stats.t_interval([4.0])))
        # At three seeds the bootstrap interval is the seeds' range; the t interval is far wider.
        xs = [10.0, 11.0, 30.0]
        self.assertEqual(stats.bootstrap_ci(xs), (10.0, 30.0))
        lo, hi = stats.t_interval(xs)
        self.assertAlmostEqual(hi - 17.0, T975[2] * statistics.stdev(xs) / math.sqrt(3), delta=1e-8)
        self.assertLess(lo, 10.0 - 20)
        self.assertGreater(hi, 30.0 + 10)
        # One seed resampled is no spread: no bootstrap interval at all, of a mean, of a difference or of
        # P(X > Y), where it would otherwise be the point itself ([x, x]).
        self.assertTrue(all(math.isnan(v) for v in stats.bootstrap_ci([4.0])))
        d, lo, hi = stats.difference_ci([5.0], [1.0, 2.0, 3.0])
        self.assertEqual(d, 3.0)
        self.assertTrue(math.isnan(lo) and math.isnan(hi))
        self.assertTrue(all(math.isnan(v) for v in stats.probability_of_improvement_ci([5.0], [1.0])))
        self.assertEqual(stats.probability_of_improvement([5.0], [1.0]), 1.0)
        d, lo, hi = stats.difference_ci([5.0, 7.0], [1.0, 2.0])
        self.assertFalse(math.isnan(lo) or math.isnan(hi))

    def test_summary_line_of_one_comparison_names_it_rather_than_counting(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import markdown

        undecided = [{"sign": "same", "decided": False}]
        self.assertEqual(markdown.summary_line(undecided, "tasks"),
                         "The one task has the paper's sign; its seeds do not decide it.")
        decided = [{"sign": "opposite", "decided": True}]
        self.assertEqual(markdown.summary_line(decided, "comparisons"),
                         "The one comparison does not have the paper's sign; the Welch interval leaves out 0.")
        two = [{"sign": "same", "decided": True}, {"sign": "opposite", "decided": False}]
        self.assertEqual(markdown.summary_line(two, "tasks"),
                         "Of the 2 tasks, 1 have the paper's sign; the Welch interval leaves out 0 in 1, 1 of them "
                         "with the paper's sign.")

    def test_how_to_read_with_one_seed_a_side_says_there_is_no_interval(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import markdown

        row = {"measure": "last5", "lans_seeds": 1, "gru_sac_seeds": 1, "welch_df": math.nan}
        text = markdown.how_to_read([row], [])
        self.assertIn("A t interval of a mean needs two seeds: with one a side there is none", text)
        self.assertNotIn("is .", text)

    def test_welch_by_hand(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import stats

        # 1, 2, 3 (s² = 1) against 2, 4, 6, 8 (s² = 20/3): SE² = 1/3 + 5/3 = 2, and
        # ν = 2² / ((1/3)² / 2 + (5/3)² / 3) = 4 / (1/18 + 25/27) = 216/53 = 4.0755.
        w = stats.welch([1.0, 2.0, 3.0], [2.0, 4.0, 6.0, 8.0])
        self.assertAlmostEqual(w["df"], 216 / 53, delta=1e-12)
        self.assertEqual(w["difference"], -3.0)
        half = synth.t_quantile(0.975, 216 / 53) * math.sqrt(2.0)
        self.assertAlmostEqual(w["half_width"], half, delta=1e-7)
        self.assertAlmostEqual(w["low"], -3.0 - half, delta=1e-7)
        self.assertAlmostEqual(w["high"], -3.0 + half, delta=1e-7)
        self.assertLess(w["low"], 0)
        self.assertGreater(w["high"], 0)  # a difference of 3 is not resolved at these spreads
        # Equal sizes and spreads: ν = 2 (n − 1), the pooled t interval.
        w = stats.welch([0.0, 1.0, 2.0], [10.0, 11.0, 12.0])
        self.assertAlmostEqual(w["df"], 4.0, delta=1e-12)
        self.assertAlmostEqual(w["half_width"], T975[4] * math.sqrt(2 / 3), delta=1e-8)
        # One spread 0: ν is the other side's n − 1.
        w = stats.welch([5.0, 5.0, 5.0], [1.0, 2.0, 3.0])
        self.assertAlmostEqual(w["df"], 2.0, delta=1e-12)
        # No interval below two values a side; no spread at all: the point itself.
        self.assertTrue(math.isnan(stats.welch([1.0], [2.0, 3.0])["low"]))
        w = stats.welch([1.0, 1.0], [2.0, 2.0])
        self.assertEqual((w["low"], w["high"], w["half_width"]), (-1.0, -1.0, 0.0))

    def test_last_k_mean(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import rundir

        def rows(*returns):
            return [{"eval_return_mean": r} for r in returns]

        # The untrained evaluation (first) never counts; the last five after it do.
        self.assertEqual(rundir.last_k_mean(rows(1000.0, 1, 2, 3, 4, 5, 6, 7)), 5.0)
        self.assertEqual(rundir.last_evaluations(rows(1000.0, 1, 2, 3, 4, 5, 6, 7)), rows(3, 4, 5, 6, 7))
        # Fewer than five after it: all of them.
        self.assertEqual(rundir.last_k_mean(rows(1000.0, 2, 4)), 3.0)
        self.assertEqual(rundir.last_k_mean(rows(1000.0, 1, 2, 3), k=2), 2.5)
        self.assertTrue(math.isnan(rundir.last_k_mean(rows(1000.0))))

    def test_spread_permutation_by_hand(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import stats

        # 1, 2, 3 and 10, 12, 14: deviations −1, 0, 1 and −2, 0, 2, squares 1, 0, 1 | 4, 0, 4 (total 10).
        # A split is as extreme as the observed 2 against 8 when its first three squares sum to 2 or less
        # or 8 or more: the four triples drawn from the two 1s and two 0s, and their four complements.
        self.assertAlmostEqual(stats.spread_permutation_p([1.0, 2.0, 3.0], [10.0, 12.0, 14.0]), 8 / 20, delta=1e-15)
        # A difference of means alone is no difference of spreads.
        self.assertEqual(stats.spread_permutation_p([1.0, 2.0, 3.0], [101.0, 102.0, 103.0]), 1.0)
        # 1, 2, 3 against 0, 20, 22 (squares 196, 36, 64): only the observed split and its mirror are as
        # extreme, the floor of three a side.
        self.assertAlmostEqual(stats.spread_permutation_p([1.0, 2.0, 3.0], [0.0, 20.0, 22.0]), 0.1, delta=1e-15)
        self.assertAlmostEqual(stats.spread_permutation_p([0.0, 20.0, 22.0], [1.0, 2.0, 3.0]), 0.1, delta=1e-15)
        # Two against three: 0, 2 (squares 1, 1; S² = 2) against 0, 3, 6 (9, 0, 9; S² = 9). A pair of squares
        # summing to s gives the ratio 2s / (20 − s), as extreme as 2/9 for s ≤ 2 or s ≥ 13.85: the pairs
        # {1, 1}, {1, 0}, {1, 0}, {9, 9}, 4 of 10.
        self.assertAlmostEqual(stats.spread_permutation_p([0.0, 2.0], [0.0, 3.0, 6.0]), 0.4, delta=1e-15)
        # Against the bit-mask walk on returns of the grid's size.
        rng = random.Random(5)
        for n, m in ((3, 3), (2, 3), (4, 3), (5, 5)):
            for _ in range(4):
                xs = [round(rng.uniform(-300, 1000), 1) for _ in range(n)]
                ys = [round(rng.uniform(-300, 1000), 1) for _ in range(m)]
                self.assertAlmostEqual(stats.spread_permutation_p(xs, ys), spread_mask_p(xs, ys), delta=1e-12)
        # Undefined below two values a side or with no spread at all.
        for bad in (([1.0], [1.0, 2.0]), ([1.0, 1.0], [3.0, 3.0]), ([1.0, 2.0], [3.0, 3.0])):
            self.assertTrue(math.isnan(stats.spread_permutation_p(*bad)), bad)

    def test_iqm_and_bootstrap_need_seeds(self):
        # Three seeds: no IQM and no bootstrap column (the notes say why, once); Table 1's header is the
        # one the README's quick start shows.
        tmp = pathlib.Path(self.tmp.name)
        root = tmp / "three"
        for method in ("lans", "gru_sac"):
            for seed in (1, 2, 3):
                synth.write_run(root / "async-hopper" / method / f"seed-{seed}", env="async-hopper", method=method,
                                seed=seed, rollouts=ROLLOUTS, rng_seed=10 * seed + len(method))
        r = synth.run([synth.REPORT, str(root), "--out", str(tmp / "three-out")])
        self.assertEqual(r.returncode, 0, r.stderr)
        text = (tmp / "three-out/table1.md").read_text()
        header = text.splitlines()[2]
        self.assertEqual(header, "| task | method | setting | seeds | last-5 mean, mean (std) | 95% t interval of the "
                                 "mean | last snapshot, mean (std) | per seed, last-5 mean | learning frames | paper, "
                                 "mean (spread) at 400M frames |")
        self.assertEqual(text.count("shown only from 4 seeds on"), 1)
        self.assertEqual(text.count("shown only from 5 seeds on"), 1)
        self.assertIn("±4.30 standard errors at 3 seeds (2 degrees of freedom)", text)
        for row in synth.read_csv(tmp / "three-out/table1.csv"):
            self.assertTrue(math.isnan(float(row["last5_iqm"])))
            self.assertTrue(math.isnan(float(row["last5_bootstrap_ci95_low"])))
            x = [synth.last_k_mean(root / "async-hopper" / row["method"] / f"seed-{s}") for s in (1, 2, 3)]
            half = T975[2] * statistics.stdev(x) / math.sqrt(3)
            self.assertAlmostEqual(float(row["last5_t_ci95_high"]), statistics.fmean(x) + half, delta=1e-6)
        # The how-to-read notes give the floor and the Welch degrees of freedom of these seeds.
        self.assertIn("cannot go below 0.100 with 3 / 3 seeds", text)
        (agree,) = synth.read_csv(tmp / "three-out/agreement.csv")
        x, y = ([synth.last_k_mean(root / "async-hopper" / m / f"seed-{s}") for s in (1, 2, 3)] for m in ("lans", "gru_sac"))
        _, lo, hi, df = synth.welch(x, y)
        self.assertAlmostEqual(float(agree["welch_half_width"]), (hi - lo) / 2, delta=1e-6 * (hi - lo))
        self.assertIn(f"| {float(agree['welch_half_width']):,.1f} |", text)
        # With two seeds the t interval is still given (one degree of freedom), and the notes say it is wide.
        two = tmp / "two"
        for seed in (1, 2):
            synth.write_run(two / "async-hopper/lans" / f"seed-{seed}", env="async-hopper", seed=seed, rng_seed=seed)
        synth.run([synth.REPORT, str(two), "--out", str(tmp / "two-out")])
        self.assertIn("±12.71 standard errors at 2 seeds (1 degree of freedom, valid for normal returns but wide)",
                      (tmp / "two-out/table1.md").read_text())

    def test_readout_of_runs_in_progress(self):
        tmp = pathlib.Path(self.tmp.name)
        root = tmp / "progress"
        for method in ("lans", "gru_sac"):
            for seed in (1, 2):
                synth.write_run(root / "async-walker2d" / method / f"seed-{seed}", env="async-walker2d",
                                method=method, seed=seed, rollouts=16, rng_seed=seed + len(method))
        # In progress: a third LANS seed at rollout 14 of 16 (7 evaluations after the untrained one), and a
        # task with no finished run at all.
        partial = root / "async-walker2d/lans/seed-3"
        synth.write_run(partial, env="async-walker2d", method="lans", seed=3, rollouts=16, finished=False, rng_seed=7)
        alone = root / "async-ant/gru_sac/seed-1"
        synth.write_run(alone, env="async-ant", method="gru_sac", seed=1, rollouts=16, finished=False, rng_seed=8)

        plain = tmp / "progress-plain"
        r = synth.run([synth.REPORT, str(root), "--out", str(plain)])
        self.assertEqual(r.returncode, 0, r.stderr)
        md = (plain / "report.md").read_text()
        self.assertFalse((plain / "readout.csv").exists())
        self.assertFalse((plain / "fig2-async-ant.png").exists())  # not drawn without --readout
        self.assertIn("| async-walker2d/lans/seed-3 | partial | last evaluation at rollout 14 of 16 |", md)
        self.assertNotIn("in progress", md)

        out = tmp / "progress-readout"
        r = synth.run([synth.REPORT, str(root), "--out", str(out), "--readout"])
        self.assertEqual(r.returncode, 0, r.stderr)
        md = (out / "report.md").read_text()
        rows = {row["run"]: row for row in synth.read_csv(out / "readout.csv")}
        self.assertEqual(len(rows), 6)
        for run_dir, state in ((partial, "in progress"), (alone, "in progress"),
                               (root / "async-walker2d/gru_sac/seed-2", "done")):
            row = rows[str(run_dir.relative_to(root))]
            metrics = synth.read_csv(run_dir / "metrics.csv")
            self.assertEqual(row["state"], state)
            self.assertEqual((row["rollouts_reached"], row["rollouts_total"]),
                             (metrics[-1]["rollouts"], "16"))
            self.assertEqual(float(row["last_eval_return"]), float(metrics[-1]["eval_return_mean"]))
            self.assertAlmostEqual(float(row["last5_mean"]), synth.last_k_mean(run_dir), delta=1e-9)
            self.assertEqual(float(row["best_return"]), best_after_untrained(run_dir))
            self.assertEqual(float(row["wall_time_s"]), float(metrics[-1]["wall_time_s"]))
        self.assertEqual(rows["async-walker2d/lans/seed-3"]["rollouts_reached"], "14")
        self.assertIn("| async-walker2d/lans/seed-3 | **in progress** | 14 of 16 |", md)
        self.assertIn("Dashed: runs in progress (--readout)", md)
        # The task with no finished run is drawn, and the tables still hold finished runs only.
        self.assertIn("(fig2-async-ant.png)", md)
        h, w, colours, flat = synth.png_stats(out / "fig2-async-ant.png")
        self.assertGreater(synth.fraction_near(flat, (255, 127, 14), 20), 1e-4)
        table = synth.read_csv(out / "table1.csv")
        self.assertEqual(sorted((r["task"], r["method"], r["seeds"]) for r in table),
                         [("async-walker2d", "gru_sac", "2"), ("async-walker2d", "lans", "2")])
        # The in-progress seed changes the figure and nothing else.
        for name in ("table1.md", "table1.csv", "comparison.csv"):
            self.assertEqual((out / name).read_bytes(), (plain / name).read_bytes(), name)
        self.assertNotEqual((out / "fig2-async-walker2d.png").read_bytes(),
                            (plain / "fig2-async-walker2d.png").read_bytes())

    def test_no_runs_is_an_error(self):
        empty = pathlib.Path(self.tmp.name) / "empty"
        empty.mkdir()
        r = synth.run([synth.REPORT, str(empty), "--out", str(empty / "out")])
        self.assertEqual(r.returncode, 1)
        self.assertIn("no run directory", r.stderr)
        r = synth.run([synth.REPORT, str(empty / "nope"), "--out", str(empty / "out")])
        self.assertEqual(r.returncode, 2)
        self.assertIn("nope", r.stderr)


if __name__ == "__main__":
    unittest.main()
