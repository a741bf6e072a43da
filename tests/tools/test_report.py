"""lans-report on synthetic run directories: Table 1 and Fig. 3 numbers against a recomputation with
the standard library, the pictures, and incomplete / corrupt / excluded runs being reported."""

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


def mask_permutation_p(xs, ys):
    """The exact two-sided permutation p by walking every bit mask of the pooled values with len(xs) bits
    set (another enumeration than the tool's, with fractions instead of floats)."""
    from fractions import Fraction
    pooled = [Fraction(v) for v in list(xs) + list(ys)]
    n, m = len(xs), len(ys)
    observed = abs(sum(pooled[:n]) / n - sum(pooled[n:]) / m)
    extreme = total = 0
    for mask in range(1 << (n + m)):
        if bin(mask).count("1") != n:
            continue
        a = [v for i, v in enumerate(pooled) if mask >> i & 1]
        b = [v for i, v in enumerate(pooled) if not mask >> i & 1]
        total += 1
        extreme += abs(sum(a) / n - sum(b) / m) >= observed
    return extreme / total


def best_after_untrained(run_dir):
    return max(float(r["eval_return_mean"]) for r in synth.read_csv(pathlib.Path(run_dir) / "metrics.csv")[1:])


def t_cdf(x, nu):
    """Student's t distribution function by Simpson's rule on its density over [0, x] (x >= 0)."""
    if x > 50:
        return 1.0
    c = math.exp(math.lgamma((nu + 1) / 2) - math.lgamma(nu / 2)) / math.sqrt(nu * math.pi)
    m, h = 2000, x / 2000

    def f(t):
        return c * (1 + t * t / nu) ** (-(nu + 1) / 2)

    return 0.5 + h / 3 * (f(0) + f(x) + sum((4 if k % 2 else 2) * f(k * h) for k in range(1, m)))


def left_untrained(run_dir):
    """Whether any evaluation after the first beats the first by Welch's t above its 1 − 0.05/K point (K such
    evaluations, each over config.txt's eval_episodes n; the spreads in metrics.csv have divisor n)."""
    rows = synth.read_csv(pathlib.Path(run_dir) / "metrics.csv")
    config = dict(line.split(" = ", 1) for line in (pathlib.Path(run_dir) / "config.txt").read_text().splitlines())
    n = int(config["eval_episodes"])
    m0, v0 = float(rows[0]["eval_return_mean"]), float(rows[0]["eval_return_std"]) ** 2
    for r in rows[1:]:
        gap, v = float(r["eval_return_mean"]) - m0, float(r["eval_return_std"]) ** 2
        if gap > 0 and (v + v0 == 0 or t_cdf(gap / ((v + v0) / (n - 1)) ** 0.5,
                                             (n - 1) * (v + v0) ** 2 / (v * v + v0 * v0)) > 1 - 0.05 / (len(rows) - 1)):
            return True
    return False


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
                                    rng_seed=n, curvature=curv, robustness=rob)
        # Not to be averaged in: a partial run, a corrupt CSV, a missing config, another configuration.
        synth.write_run(root / "async-hopper/lans/seed-9", env="async-hopper", method="lans", seed=9,
                        finished=False, rng_seed=100)
        bad = root / "async-hopper/gru_sac/seed-8"
        synth.write_run(bad, env="async-hopper", method="gru_sac", seed=8, rng_seed=101)
        with open(bad / "metrics.csv", "a") as f:
            f.write("1,2,three\n")
        orphan = root / "async-reacher/dae/seed-7"
        synth.write_run(orphan, env="async-reacher", method="dae", seed=7, rng_seed=102)
        (orphan / "config.txt").unlink()
        synth.write_run(root / "async-reacher/lans/seed-6", env="async-reacher", method="lans", seed=6,
                        rng_seed=103, extra={"lans_c": "0.1"})
        synth.write_run(root / "async-reacher/gru_sac/seed-11", env="async-reacher", method="gru_sac", seed=11,
                        rng_seed=104, extra={"eval_episodes": "many"})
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
            finals = [synth.final_return(d) for d in dirs]
            self.assertEqual(int(row["seeds"]), len(SEEDS), row)
            self.assertEqual(row["seed_list"].split(), [str(s) for s in SEEDS])
            self.assertAlmostEqual(float(row["final_return_mean"]), statistics.fmean(finals), delta=1e-9)
            self.assertAlmostEqual(float(row["final_return_std"]), statistics.stdev(finals), delta=1e-9)
            middle = sorted(finals)[1:-1]  # 5 seeds: one dropped at each end
            self.assertAlmostEqual(float(row["final_return_iqm"]), statistics.fmean(middle), delta=1e-9)
            lo, hi = float(row["ci95_low"]), float(row["ci95_high"])
            self.assertLessEqual(min(finals), lo)
            self.assertLess(lo, statistics.fmean(finals))
            self.assertLess(statistics.fmean(finals), hi)
            self.assertLessEqual(hi, max(finals))
            ilo, ihi = independent_bootstrap(finals)
            spread = max(finals) - min(finals)
            self.assertAlmostEqual(lo, ilo, delta=0.03 * spread)
            self.assertAlmostEqual(hi, ihi, delta=0.03 * spread)
            frames = {synth.read_csv(d / "metrics.csv")[-1]["learning_frames"] for d in dirs}
            self.assertEqual(row["learning_frames"], "/".join(sorted(frames)))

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
        self.assertEqual(len(rows), 2 * len(TASKS))
        for row in rows:
            task, measure = row["task"], row["measure"]
            get = synth.final_return if measure == "final" else best_after_untrained
            x = [get(self.root / task / "lans" / f"seed-{s}") for s in SEEDS]
            y = [get(self.root / task / "gru_sac" / f"seed-{s}") for s in SEEDS]
            diff = statistics.fmean(x) - statistics.fmean(y)
            self.assertAlmostEqual(float(row["difference"]), diff, delta=1e-9)
            self.assertAlmostEqual(float(row["p_improvement"]), pairs_probability(x, y), delta=1e-12)
            lo, hi = float(row["difference_ci95_low"]), float(row["difference_ci95_high"])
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
        text = (self.out / "table1.md").read_text()
        self.assertIn("## LANS vs GRU+SAC", text)
        self.assertIn("| Async-Hopper | best | 5 / 5 |", text)

    def test_against_the_papers_ordering(self):
        with open(synth.SOURCE / "scripts/lans_tools/paper_table1.csv", newline="") as f:
            paper = {(r["task"], r["method"]): float(r["mean"])
                     for r in csv.DictReader(line for line in f if not line.startswith("#"))}
        comparison = {r["task"]: r for r in synth.read_csv(self.out / "comparison.csv") if r["measure"] == "final"}
        rows = synth.read_csv(self.out / "agreement.csv")
        self.assertEqual([r["task"] for r in rows], sorted(TASKS))
        for row in rows:
            task = row["task"]
            theirs = paper[(task, "lans")] - paper[(task, "gru_sac")]
            self.assertAlmostEqual(float(row["paper_difference"]), theirs, delta=1e-9)
            ours = comparison[task]
            self.assertEqual(row["difference"], ours["difference"])
            self.assertEqual((row["permutation_p"], row["permutation_p_floor"]),
                             (ours["permutation_p"], ours["permutation_p_floor"]))
            lo, hi = float(ours["difference_ci95_low"]), float(ours["difference_ci95_high"])
            self.assertEqual(row["decided"], str(lo > 0 or hi < 0))  # five seeds a side: the interval decides
            same = (float(ours["difference"]) > 0) == (theirs > 0)
            self.assertEqual(row["sign"], "same" if same else "opposite")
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
            x = [synth.final_return(self.root / task / "lans" / f"seed-{s}") for s in SEEDS]
            y = [synth.final_return(self.root / task / "dae" / f"seed-{s}") for s in SEEDS]
            diff = statistics.fmean(x) - statistics.fmean(y)
            self.assertAlmostEqual(float(row["difference"]), diff, delta=1e-9)
            self.assertAlmostEqual(float(row["p_improvement"]), pairs_probability(x, y), delta=1e-12)
            self.assertAlmostEqual(float(row["permutation_p"]), mask_permutation_p(x, y), delta=1e-12)
            lo, hi = float(row["difference_ci95_low"]), float(row["difference_ci95_high"])
            ilo, ihi = independent_difference_ci(x, y)
            self.assertAlmostEqual(lo, ilo, delta=0.04 * (ihi - ilo))  # as for LANS vs GRU+SAC
            self.assertAlmostEqual(hi, ihi, delta=0.04 * (ihi - ilo))
            self.assertEqual(row["decided"], str(lo > 0 or hi < 0))  # five seeds a side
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
                self.assertAlmostEqual(t_cdf(q, nu), p, delta=2e-4 if nu >= 15 else 1e-3)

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
        from lans_tools import paper, report

        self.assertFalse(paper.matchable("async-reacher", 0.0))
        self.assertFalse(paper.matchable("async-reacher", 1.1))
        self.assertTrue(paper.matchable("async-reacher", -6.7))
        self.assertTrue(paper.matchable("async-hopper", 200.0))
        # (difference, interval, seeds a side, claim, X's runs that left, GRU+SAC's) -> (decided, verdict)
        cases = [((4.0, 1.0, 7.0, 3, 3, 1, 2, 3), True,
                  "agrees on the sign; our interval leaves out 0; DAE left the untrained return in 2 of 3 runs"),
                 ((-4.0, -7.0, -1.0, 3, 3, 1, 3, 3), True,
                  "the opposite sign; our interval leaves out 0; DAE left the untrained return in 3 of 3 runs"),
                 ((4.0, -1.0, 7.0, 3, 3, 1, 0, 2), False,
                  "agrees on the sign; our interval includes 0; DAE never left the untrained return"),
                 # Neither X nor GRU+SAC left it: at this budget that may be the budget's doing.
                 ((4.0, 1.0, 7.0, 3, 3, 1, 0, 0), True,
                  "agrees on the sign; our interval leaves out 0; DAE never left the untrained return, nor did "
                  "GRU+SAC"),
                 ((4.0, 1.0, 7.0, 3, 3, 1, 0, None), True,
                  "agrees on the sign; our interval leaves out 0; DAE never left the untrained return"),
                 ((4.0, 1.0, 7.0, 3, 2, 1, 1, 3), False,
                  "agrees on the sign; too few seeds to tell (fewer than 3 a side); DAE left the untrained return "
                  "in 1 of 2 runs"),
                 ((-4.0, -7.0, -1.0, 3, 3, 0, 3, 3), True,
                  "the paper has a tie; our interval leaves out 0, favouring DAE; DAE left the untrained return in "
                  "3 of 3 runs")]
        for (diff, lo, hi, n, m, claim, left, gru_left), decided, verdict in cases:
            got = report.regulariser_verdict(diff, lo, hi, n, m, claim, "dae", left, gru_left)
            self.assertEqual(got, (decided, verdict), (diff, lo, hi, n, m, claim, left, gru_left))
        self.assertIn("GAUSSNOISE never left", report.regulariser_verdict(1.0, 0.5, 2.0, 3, 3, 1, "gauss", 0)[1])

    def test_agreement_needs_seeds_and_an_interval_without_zero(self):
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import report

        ref = {("a", "lans"): (10.0, 1.0), ("a", "gru_sac"): (5.0, 1.0),
               ("t", "lans"): (3.0, 1.0), ("t", "gru_sac"): (3.0, 1.0)}

        def row(task, n, diff, lo, hi, measure="final"):
            return {"task": task, "measure": measure, "lans_seeds": n, "gru_sac_seeds": n, "difference": diff,
                    "difference_ci95_low": lo, "difference_ci95_high": hi}

        cases = [(row("a", 3, 4.0, 1.0, 7.0), "same", True, "agrees on the sign; our interval leaves out 0"),
                 (row("a", 3, -4.0, -7.0, -1.0), "opposite", True, "the opposite sign; our interval leaves out 0"),
                 (row("a", 3, 2.0, -1.0, 5.0), "same", False, "agrees on the sign; our interval includes 0"),
                 (row("a", 3, -2.0, -5.0, 1.0), "opposite", False, "the opposite sign; our interval includes 0"),
                 # One seed a side: the bootstrap interval is the point itself, which decides nothing.
                 (row("a", 1, -4.0, -4.0, -4.0), "opposite", False,
                  "the opposite sign; too few seeds to tell (fewer than 3 a side)"),
                 # Two a side: the interval is the range of the seeds' differences; it leaves out 0
                 # whenever both seeds of one method beat both of the other's, which is no evidence.
                 (row("a", 2, 4.0, 1.0, 7.0), "same", False,
                  "agrees on the sign; too few seeds to tell (fewer than 3 a side)"),
                 (dict(row("a", 3, 4.0, 1.0, 7.0), gru_sac_seeds=2), "same", False,
                  "agrees on the sign; too few seeds to tell (fewer than 3 a side)"),
                 (row("t", 3, 4.0, 1.0, 7.0), "paper_tie", True,
                  "the paper has a tie; our interval leaves out 0, favouring LANS"),
                 (row("t", 3, -4.0, -7.0, 1.0), "paper_tie", False, "the paper has a tie; our interval includes 0"),
                 (row("t", 3, -4.0, -7.0, -1.0), "paper_tie", True,
                  "the paper has a tie; our interval leaves out 0, favouring GRU+SAC"),
                 (row("t", 2, 4.0, 1.0, 7.0), "paper_tie", False,
                  "the paper has a tie; too few seeds to tell (fewer than 3 a side)")]
        for given, sign, decided, verdict in cases:
            (got,) = report.agreement_rows([given, dict(given, measure="best")], ref)
            self.assertEqual((got["sign"], got["decided"], got["verdict"]), (sign, decided, verdict), given)
            self.assertEqual(got["paper_difference"], ref[(given["task"], "lans")][0] - ref[(given["task"], "gru_sac")][0])
        # A task the paper's table does not have gets no row.
        self.assertEqual(report.agreement_rows([row("point-mass", 3, 1.0, 0.5, 1.5)], ref), [])
        # A method that never left the untrained return is named; the sign and the decision stay.
        decided = row("a", 3, -4.0, -7.0, -1.0)
        for stuck, not_learned, suffix in (({"a": ["gru_sac"]}, "gru_sac", "; GRU+SAC never left the untrained return"),
                                           ({"a": ["lans"]}, "lans", "; LANS never left the untrained return"),
                                           ({"a": ["gru_sac", "lans"]}, "lans gru_sac",
                                            "; neither method left the untrained return"),
                                           ({"t": ["lans"]}, "", ""), ({}, "", "")):
            (got,) = report.agreement_rows([decided], ref, stuck)
            self.assertEqual(got["not_learned"], not_learned, stuck)
            self.assertEqual(got["verdict"], "the opposite sign; our interval leaves out 0" + suffix, stuck)
            self.assertEqual((got["sign"], got["decided"]), ("opposite", True))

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
        from lans_tools import report

        # The synthetic report: five seeds a side, every paper task.
        comparison = {r["task"]: r for r in synth.read_csv(self.out / "comparison.csv") if r["measure"] == "final"}
        rows = synth.read_csv(self.out / "spread.csv")
        self.assertEqual([r["task"] for r in rows], sorted(TASKS))
        for row in rows:
            x = [synth.final_return(self.root / row["task"] / "lans" / f"seed-{s}") for s in SEEDS]
            y = [synth.final_return(self.root / row["task"] / "gru_sac" / f"seed-{s}") for s in SEEDS]
            ratio = statistics.stdev(x) / statistics.stdev(y)
            self.assertAlmostEqual(float(row["std_ratio"]), ratio, delta=1e-9 * ratio)
            self.assertAlmostEqual(float(row["std_ratio_ci95_low"]), ratio / math.sqrt(9.6045), delta=1e-4 * ratio)
            self.assertAlmostEqual(float(row["std_ratio_ci95_high"]), ratio * math.sqrt(9.6045), delta=1e-4 * ratio)
            self.assertEqual(row["std_ratio"], comparison[row["task"]]["std_ratio"])
            self.assertEqual(row["ours_smaller"], "lans" if ratio < 1 else "gru_sac")
        self.assertIn("## Spread over seeds, against the paper's", (self.out / "table1.md").read_text())

        ref = {("a", "lans"): (10.0, 1.0), ("a", "gru_sac"): (5.0, 2.0),
               ("t", "lans"): (3.0, 1.0), ("t", "gru_sac"): (3.0, 1.0)}

        def row(task, n, ratio, lo, hi, m=None):
            return {"task": task, "measure": "final", "lans_seeds": n, "gru_sac_seeds": n if m is None else m,
                    "lans_std": ratio, "gru_sac_std": 1.0, "std_ratio": ratio, "std_ratio_ci95_low": lo,
                    "std_ratio_ci95_high": hi}

        nan = math.nan
        cases = [(row("a", 3, 0.1, 0.02, 0.6), "lans", True, "agrees on the direction; our interval leaves out 1"),
                 (row("a", 3, 8.0, 1.3, 50.0), "gru_sac", True, "the opposite direction; our interval leaves out 1"),
                 (row("a", 3, 0.5, 0.08, 3.1), "lans", False, "agrees on the direction; our interval includes 1"),
                 (row("a", 3, 2.0, 0.3, 12.0), "gru_sac", False, "the opposite direction; our interval includes 1"),
                 (row("a", 2, 0.01, 0.0, 0.2), "lans", False,
                  "agrees on the direction; too few seeds to tell (fewer than 3 a side)"),
                 (row("a", 3, nan, nan, nan, m=1), "", False, "a spread needs two seeds a side (and GRU+SAC's not 0)"),
                 (row("t", 3, 0.1, 0.02, 0.6), "lans", True,
                  "the paper has a tie; our interval leaves out 1, LANS spreading less"),
                 (row("t", 3, 2.0, 0.3, 12.0), "gru_sac", False, "the paper has a tie; our interval includes 1"),
                 (row("t", 3, 8.0, 1.3, 50.0), "gru_sac", True,
                  "the paper has a tie; our interval leaves out 1, GRU+SAC spreading less"),
                 (row("t", 2, 8.0, 1.3, 50.0), "gru_sac", False,
                  "the paper has a tie; too few seeds to tell (fewer than 3 a side)")]
        for given, ours, decided, verdict in cases:
            (got,) = report.spread_rows([given, dict(given, measure="best")], ref)
            self.assertEqual((got["ours_smaller"], got["decided"], got["verdict"]), (ours, decided, verdict), given)
            self.assertEqual(got["paper_smaller"], "lans" if given["task"] == "a" else "tie")
        self.assertEqual(report.spread_rows([row("point-mass", 3, 1.0, 0.5, 1.5)], ref), [])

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
                want = (synth.final_return(self.root / task / r["method"] / f"seed-{r['seed']}") - untrained) / span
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
            d = root / task / method / f"seed-{seed}"
            synth.write_run(d, env=task, method=method, seed=seed, rng_seed=seed)
            lines = (d / "metrics.csv").read_text().splitlines()
            for i, ret in ((1, untrained), (len(lines) - 1, final)):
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
