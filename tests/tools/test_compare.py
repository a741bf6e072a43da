"""lans-compare on synthetic run directories: its numbers against a recomputation from the metrics files
with the csv module, and runs that cannot be compared being named, not dropped."""

import pathlib
import statistics
import tempfile
import unittest

import synth

MEMORIES = ("replayed", "sampled")
METHODS = ("lans", "gru_sac")
SEEDS = (1, 2, 3)


def independent_best(run_dir):
    """(largest eval_return_mean after the first row, its env_frames), read with the csv module."""
    rows = synth.read_csv(pathlib.Path(run_dir) / "metrics.csv")[1:]
    best = max(rows, key=lambda r: float(r["eval_return_mean"]))
    return float(best["eval_return_mean"]), int(best["env_frames"])


class SyntheticComparison(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        tmp = pathlib.Path(cls.tmp.name)
        cls.dirs = {}
        n = 0
        for memory in MEMORIES:
            for method in METHODS:
                for seed in SEEDS:
                    n += 1
                    d = tmp / memory / "async-hopper" / method / f"seed-{seed}"
                    synth.write_run(d, method=method, seed=seed, rng_seed=n, rollouts=12,
                                    extra={"critic_memory": memory})
                    cls.dirs.setdefault((method, memory), []).append(d)
        # Not comparable: a partial run, one with another lans_c in its group, a corrupt CSV.
        synth.write_run(tmp / "sampled/async-hopper/lans/seed-9", method="lans", seed=9, finished=False,
                        rng_seed=50, rollouts=12, extra={"critic_memory": "sampled"})
        synth.write_run(tmp / "sampled/async-hopper/gru_sac/seed-8", method="gru_sac", seed=8, rng_seed=51,
                        rollouts=12, extra={"critic_memory": "sampled", "lans_c": "0.1"})
        bad = tmp / "replayed/async-hopper/lans/seed-7"
        synth.write_run(bad, method="lans", seed=7, rng_seed=52, rollouts=12, extra={"critic_memory": "replayed"})
        with open(bad / "metrics.csv", "a") as f:
            f.write("1,2,three\n")
        cls.out = tmp / "out" / "critic-memory"
        cls.result = synth.run([synth.COMPARE, str(tmp / "replayed"), str(tmp / "sampled"), "--by", "critic_memory",
                                "--out", str(cls.out)])
        cls.rows = synth.read_csv(cls.out.with_suffix(".csv"))
        cls.md = cls.out.with_suffix(".md").read_text()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exit_status(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)

    def test_rows_recomputed_from_metrics(self):
        self.assertEqual(len(self.rows), len(MEMORIES) * len(METHODS) * len(SEEDS))
        for (method, memory), dirs in self.dirs.items():
            mine = [r for r in self.rows if r["method"] == method and r["value"] == memory]
            self.assertEqual([int(r["seed"]) for r in mine], list(SEEDS))
            for r, d in zip(mine, dirs):
                self.assertEqual(float(r["final_return"]), synth.final_return(d))
                best, frames = independent_best(d)
                self.assertEqual(float(r["best_return"]), best)
                self.assertEqual(int(r["best_env_frames"]), frames)
                self.assertGreaterEqual(best, float(synth.read_csv(d / "metrics.csv")[-1]["eval_return_mean"]))

    def test_group_means_in_markdown(self):
        for (method, memory), dirs in self.dirs.items():
            finals = [synth.final_return(d) for d in dirs]
            bests = [independent_best(d)[0] for d in dirs]
            label = {"lans": "LANS", "gru_sac": "GRU+SAC"}[method]
            want = (f"| Async-Hopper | {label} | {memory} | {len(SEEDS)} | {statistics.fmean(finals):,.1f} "
                    f"({statistics.stdev(finals):,.1f}) | {statistics.fmean(bests):,.1f} ({statistics.stdev(bests):,.1f}) |")
            self.assertIn(want, self.md)

    def test_problems_named(self):
        for text in (self.md, self.result.stderr):
            self.assertRegex(text, r"incomplete: .*sampled/async-hopper/lans/seed-9")
            self.assertRegex(text, r"excluded, configuration differs from its group's in lans_c: .*seed-8")
            self.assertRegex(text, r"corrupt: .*replayed/async-hopper/lans/seed-7")

    def test_groups_differing_in_another_key_flagged(self):
        tmp = pathlib.Path(self.tmp.name)
        synth.write_run(tmp / "mixed/a/async-hopper/lans/seed-1", seed=1, rollouts=12,
                        extra={"critic_memory": "replayed"})
        synth.write_run(tmp / "mixed/b/async-hopper/lans/seed-1", seed=1, rollouts=12,
                        extra={"critic_memory": "sampled", "gamma": "0.95"})
        r = synth.run([synth.COMPARE, str(tmp / "mixed"), "--by", "critic_memory"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("async-hopper/lans: the groups also differ in gamma, not in `critic_memory` alone", r.stdout)

    def test_missing_key_named(self):
        tmp = pathlib.Path(self.tmp.name)
        synth.write_run(tmp / "nokey/async-hopper/lans/seed-1", seed=1)
        r = synth.run([synth.COMPARE, str(tmp / "nokey"), "--by", "critic_memory"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertRegex(r.stdout, r"no `critic_memory` in config.txt: .*nokey/async-hopper/lans/seed-1")
        self.assertIn("(no finished run)", r.stdout)

    def test_methods_filter(self):
        r = synth.run([synth.COMPARE, str(pathlib.Path(self.tmp.name) / "replayed"), "--by", "critic_memory",
                       "--methods", "gru_sac"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("| GRU+SAC | replayed | 3 |", r.stdout)
        self.assertNotIn("| LANS |", r.stdout)
        self.assertNotIn("seed-7", r.stdout)  # the corrupt LANS run is another method's: not named
        r = synth.run([synth.COMPARE, str(pathlib.Path(self.tmp.name) / "replayed"), "--by", "critic_memory",
                       "--methods", "lans,sac"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("unknown sac", r.stderr)

    def test_bad_arguments(self):
        tmp = pathlib.Path(self.tmp.name)
        (tmp / "empty").mkdir(exist_ok=True)
        self.assertEqual(synth.run([synth.COMPARE, str(tmp / "empty"), "--by", "critic_memory"]).returncode, 1)
        r = synth.run([synth.COMPARE, str(tmp / "replayed"), "--by", "critic memory"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("'critic memory'", r.stderr)
        r = synth.run([synth.COMPARE, str(tmp / "nowhere"), "--by", "critic_memory"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("nowhere is not a directory", r.stderr)


if __name__ == "__main__":
    unittest.main()
