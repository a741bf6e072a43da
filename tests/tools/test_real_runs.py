"""lans-sweep and lans-report on tiny real point-mass runs of lans-train (LANS_TRAIN, passed by ctest)."""

import os
import pathlib
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
import unittest

import synth

sys.path.insert(0, str(synth.SOURCE / "scripts"))
from lans_tools import cellrun, rundir, sweepfile  # noqa: E402

TINY = """\
root = "{root}"
methods = ["lans", "gru_sac"]
seeds = [{seeds}]
{top}
[budget]
rollouts = {rollouts}
grad_steps = 5
[set]
eval_every = 5
eval_episodes = 2
{extra}
[tasks."point-mass"]
"""


def metrics_without_wall_time(path):
    return [line.rsplit(",", 1)[0] for line in pathlib.Path(path).read_text().splitlines()]


class RealRuns(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lans_train = synth.lans_train()
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = pathlib.Path(cls.tmp.name)
        # lans-train, except that `evaluate` fails (exit 3): a step failing after a finished training.
        cls.wrapper = cls.dir / "lans-train-no-evaluate"
        cls.wrapper.write_text(f'#!/bin/sh\n[ "$1" = evaluate ] && {{ echo "no evaluate here" >&2; exit 3; }}\n'
                               f'exec {cls.lans_train} "$@"\n')
        cls.wrapper.chmod(0o755)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def sweep(self, name, rollouts=3, seeds="1, 2", extra="", top=""):
        path = self.dir / f"{name}.toml"
        path.write_text(TINY.format(root=self.dir / name, rollouts=rollouts, seeds=seeds, extra=extra, top=top))
        return path

    def run_sweep(self, path, lans_train=None, *more):
        return synth.run([synth.SWEEP, "run", str(path), "--lans-train", str(lans_train or self.lans_train), *more])

    def status(self, path):
        r = synth.run([synth.SWEEP, "status", str(path)])
        return {l.split()[0]: l.split(None, 1)[1] for l in r.stdout.splitlines()[:-1]}

    def test_sweep_then_report(self):
        path = self.sweep("full", extra='[evaluate]\nomegas = [0.3]\n[diagnose]\nobservations = 50\n')
        first = self.run_sweep(path, self.wrapper)
        # evaluate fails in every cell: reported with cell, status and log; diagnose still runs.
        self.assertEqual(first.returncode, 1, first.stderr)
        for cell in ("point-mass/lans/seed-1", "point-mass/gru_sac/seed-2"):
            self.assertRegex(first.stderr, rf"{cell} evaluate failed with exit status 3; log \S+stderr.log")
            log = re.search(rf"{cell} evaluate failed with exit status 3; log (\S+)", first.stderr).group(1)
            self.assertIn("no evaluate here", pathlib.Path(log).read_text())
        st = self.status(path)
        self.assertEqual(len(st), 4)
        for cell, line in st.items():
            self.assertTrue(line.startswith("failed"), line)
            self.assertIn("evaluate exited 3", line)
        root = self.dir / "full" / "point-mass"
        for d in root.glob("*/seed-*"):
            self.assertTrue((d / "diagnostics.txt").exists(), d)
            self.assertIn("==== ", (d / "lans-train.stdout.log").read_text())
        # The report: Table 1 from the last metrics rows, recomputed here with the csv module.
        out = self.dir / "full-report"
        r = synth.run([synth.REPORT, str(self.dir / "full"), "--out", str(out)])
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = {row["method"]: row for row in synth.read_csv(out / "table1.csv")}
        self.assertEqual(set(rows), {"lans", "gru_sac"})
        for method, row in rows.items():
            finals = [synth.final_return(root / method / f"seed-{s}") for s in (1, 2)]
            self.assertAlmostEqual(float(row["final_return_mean"]), statistics.fmean(finals), delta=1e-9)
            self.assertAlmostEqual(float(row["final_return_std"]), statistics.stdev(finals), delta=1e-9)
            self.assertEqual(row["learning_frames"], synth.read_csv(root / method / "seed-1/metrics.csv")[-1]
                             ["learning_frames"])
            self.assertEqual(row["rollouts"], "3")
        for name in ("fig2-point-mass.png", "fig3.png"):
            h, w, colours, flat = synth.png_stats(out / name)
            self.assertGreater(colours, 50, name)
            self.assertGreater(synth.fraction_near(flat, (31, 119, 180), 20), 1e-4, name)
        self.assertIn("no robustness.csv", (out / "report.md").read_text())

    def test_evaluate_step_and_robustness_figure(self):
        # A stand-in for `lans-train evaluate` (not in lans-train yet): records its arguments and writes
        # robustness.csv in the agreed format; everything else is the real lans-train.
        calls = self.dir / "evaluate-calls"
        fake = self.dir / "lans-train-fake-evaluate"
        fake.write_text(textwrap.dedent(f"""\
            #!/bin/sh
            if [ "$1" = evaluate ]; then
              echo "$@" >>{calls}
              run=$3
              printf 'kind,omega,mean,std,stderr,episodes\\nomega,0.3,-20.5,3,1,4\\nomega,0.1,-40.25,5,2,4\\nsync,1,-10,1,0.5,4\\n' >"$run/robustness.csv"
              exit 0
            fi
            exec {self.lans_train} "$@"
            """))
        fake.chmod(0o755)
        path = self.sweep("rob", extra="[evaluate]\nomegas = [0.3, 0.1]\nsync = true\nepisodes = 4\n")
        r = self.run_sweep(path, fake)
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = calls.read_text().splitlines()
        self.assertEqual(len(lines), 4)
        for line in lines:
            self.assertRegex(line, r"^evaluate --run \S+/point-mass/\w+/seed-\d --episodes 4 --omega 0.3,0.1 --sync$")
        self.assertTrue(all("complete" in l for l in self.status(path).values()))
        self.assertEqual(self.run_sweep(path, fake).returncode, 0)
        self.assertEqual(len(calls.read_text().splitlines()), 4)  # evaluated cells are not evaluated again
        out = self.dir / "rob-report"
        self.assertEqual(synth.run([synth.REPORT, str(self.dir / "rob"), "--out", str(out)]).returncode, 0)
        h, w, colours, flat = synth.png_stats(out / "robustness-point-mass.png")
        self.assertGreater(colours, 50)
        self.assertGreater(synth.fraction_near(flat, (255, 127, 14), 20), 1e-4)

    def test_rerun_is_a_no_op(self):
        path = self.sweep("noop", seeds="1")
        self.assertEqual(self.run_sweep(path).returncode, 0)
        before = {p: p.stat().st_mtime_ns for p in (self.dir / "noop").rglob("*") if p.is_file()}
        marker = self.dir / "called"
        stub = self.dir / "stub"
        # `status` is the real program's (the sweep asks it whether a cell is done); anything else fails.
        stub.write_text(f'#!/bin/sh\n[ "$1" = status ] && exec {self.lans_train} "$@"\ntouch {marker}\nexit 1\n')
        stub.chmod(0o755)
        again = self.run_sweep(path, stub)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn("nothing to do", again.stderr)
        self.assertFalse(marker.exists(), "a finished sweep ran lans-train")
        after = {p: p.stat().st_mtime_ns for p in (self.dir / "noop").rglob("*") if p.is_file()}
        self.assertEqual(before, after)
        self.assertTrue(all(l.startswith("done") for l in self.status(path).values()))

    def test_killed_sweep_resumes_to_the_same_csv(self):
        path = self.sweep("killed", rollouts=60, seeds="1")
        cell = self.dir / "killed/point-mass/lans/seed-1"
        p = subprocess.Popen([synth.PYTHON, synth.SWEEP, "run", str(path), "--lans-train", self.lans_train],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if (cell / "checkpoint" / "state.bin").exists() and len(metrics_without_wall_time(cell / "metrics.csv")) > 4:
                break
            time.sleep(0.01)
        os.killpg(p.pid, signal.SIGKILL)  # the sweep and its lans-train, mid-run
        p.wait()
        self.assertTrue(self.status(path)["point-mass/lans/seed-1"].startswith("partial"))
        r = self.run_sweep(path)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(self.status(path)["point-mass/lans/seed-1"].startswith("done"))
        ref = self.dir / "killed-reference"
        subprocess.run([self.lans_train, "--env", "point-mass", "--method", "lans", "--seed", "1", "--out", str(ref),
                        "--rollouts", "60", "--grad-steps", "5", "--set", "eval_every=5", "--set", "eval_episodes=2",
                        "--quiet"], check=True, capture_output=True, timeout=120)
        self.assertEqual(metrics_without_wall_time(cell / "metrics.csv"), metrics_without_wall_time(ref / "metrics.csv"))
        self.assertEqual((cell / "config.txt").read_text(), (ref / "config.txt").read_text())
        log = (cell / "lans-train.stdout.log").read_text()
        self.assertEqual(log.count(" train: "), 2, log)  # the killed attempt's log was kept
        self.assertIn("resuming", (cell / "lans-train.stderr.log").read_text())

    def test_parallel_cells_give_the_serial_numbers_and_commit_their_results(self):
        extra = '[evaluate]\nomegas = [0.3]\nepisodes = 2\n[diagnose]\nobservations = 20\n'
        serial = self.sweep("serial", extra=extra)
        self.assertEqual(self.run_sweep(serial).returncode, 0)
        side = self.sweep("side", extra=extra, top=f'results = "{self.dir / "side-results"}"')
        r = self.run_sweep(side, None, "--parallel", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("2 at a time with 1 thread(s) each", r.stderr)
        self.assertRegex(r.stderr, r"running point-mass/\w+/seed-\d \w+, point-mass/\w+/seed-\d \w+")
        committed = self.dir / "side-results" / "runs"
        for cell in ("point-mass/lans/seed-1", "point-mass/lans/seed-2", "point-mass/gru_sac/seed-1",
                     "point-mass/gru_sac/seed-2"):
            a, b, c = self.dir / "serial" / cell, self.dir / "side" / cell, committed / cell
            self.assertEqual(metrics_without_wall_time(a / "metrics.csv"), metrics_without_wall_time(b / "metrics.csv"))
            for name in ("config.txt", "metrics.csv", "robustness.csv"):
                self.assertEqual((c / name).read_bytes(), (b / name).read_bytes(), f"{cell} {name}")
            self.assertEqual((a / "robustness.csv").read_text(), (b / "robustness.csv").read_text(), cell)
            self.assertTrue((c / "diagnostics.txt").read_text().startswith(f"diagnostics of {cell}, 20 observations"))
            # diagnostics.json is committed as written (it names no directory) and is what the tools read.
            self.assertEqual((c / "diagnostics.json").read_bytes(), (b / "diagnostics.json").read_bytes(), cell)
            diagnosis = rundir.read_diagnostics(c)
            self.assertEqual((diagnosis["source"], diagnosis["observations"]), ("diagnostics.json", 20), cell)
            text_mean = float(re.search(r"\|\|_F = (\S+) ", (c / "diagnostics.txt").read_text()).group(1))
            self.assertEqual(float(f"{diagnosis['curvature']['mean']:.6g}"), text_mean, cell)
        status = (self.dir / "side-results" / "status.md").read_text()
        self.assertIn("4 cells, 4 done", status)
        self.assertEqual(status.count("| done |"), 4)
        # A new machine: only the committed results. Nothing runs (the stub would fail), status says so.
        import shutil
        shutil.rmtree(self.dir / "side")
        stub = self.dir / "never-called"
        stub.write_text("#!/bin/sh\nexit 9\n")
        stub.chmod(0o755)
        again = self.run_sweep(side, stub, "--parallel", "2")
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn("nothing to do", again.stderr)
        self.assertTrue(all(l.startswith("committed") for l in self.status(side).values()), self.status(side))
        # A committed copy made under another configuration is refused, naming the key and both values.
        conf = committed / "point-mass/gru_sac/seed-2/config.txt"
        conf.write_text(conf.read_text().replace("rollouts = 3", "rollouts = 4"))
        refused = self.run_sweep(side, stub)
        self.assertEqual(refused.returncode, 2, refused.stderr)
        self.assertIn("point-mass/gru_sac/seed-2", refused.stderr)
        self.assertIn("rollouts = 4 where the sweep file gives 3", refused.stderr)
        self.assertIn("conflict", self.status(side)["point-mass/gru_sac/seed-2"])
        # Without its robustness.csv a committed cell is not finished: it runs again, locally.
        conf.write_text(conf.read_text().replace("rollouts = 4", "rollouts = 3"))
        (committed / "point-mass/gru_sac/seed-2/robustness.csv").unlink()
        rerun = self.run_sweep(side, None, "--parallel", "2")
        self.assertEqual(rerun.returncode, 0, rerun.stderr)
        self.assertIn("1 of 4 cells", rerun.stderr)
        self.assertTrue((committed / "point-mass/gru_sac/seed-2/robustness.csv").exists())

    def test_sigterm_stops_parallel_cells_and_they_resume_to_the_same_csv(self):
        path = self.sweep("term", rollouts=60)
        p = subprocess.Popen([synth.PYTHON, synth.SWEEP, "run", str(path), "--lans-train", self.lans_train,
                              "--parallel", "2"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        cells = [self.dir / "term/point-mass/lans" / f"seed-{s}" for s in (1, 2)]
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if all((c / "checkpoint/state.bin").exists() and len(metrics_without_wall_time(c / "metrics.csv")) > 3
                   for c in cells):
                break
            time.sleep(0.01)
        p.send_signal(signal.SIGTERM)
        _, err = p.communicate(timeout=60)
        self.assertEqual(p.returncode, 75, err)
        self.assertIn("every running cell checkpointed", err)
        for c in cells:
            self.assertIn("stopped cleanly on SIGTERM", (c / "lans-train.stderr.log").read_text())
        r = self.run_sweep(path, None, "--parallel", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        for seed, c in zip((1, 2), cells):
            ref = self.dir / f"term-reference-{seed}"
            subprocess.run([self.lans_train, "--env", "point-mass", "--method", "lans", "--seed", str(seed), "--out",
                            str(ref), "--rollouts", "60", "--grad-steps", "5", "--set", "eval_every=5", "--set",
                            "eval_episodes=2", "--quiet"], check=True, capture_output=True, timeout=120)
            self.assertEqual(metrics_without_wall_time(c / "metrics.csv"), metrics_without_wall_time(ref / "metrics.csv"))

    def test_lans_train_status_decides_done_where_the_last_row_would_not(self):
        # A cell whose metrics.csv ends at its last rollout while its checkpoint does not (killed after
        # writing the last row, before the checkpoint counting it): the files say done, lans-train status
        # says partial, and the sweep trains it again, resuming; an older lans-train without `status` (CLI11
        # refusing an unknown word) leaves the decision to the files, as before.
        path = self.sweep("facts", rollouts=2, seeds="1")
        sweep = sweepfile.load(path)
        cell = next(c for c in sweep.cells if c.method == "lans")
        args = list(cell.train_args)
        k = args.index("--rollouts")
        one = args[:k + 1] + ["1"] + args[k + 2:]
        subprocess.run([self.lans_train, *one], check=True, capture_output=True, timeout=120)
        stopped = subprocess.run([self.lans_train, *args, "--time-limit", "1"], capture_output=True, text=True,
                                 timeout=120)
        self.assertEqual(stopped.returncode, 75, stopped.stderr)  # extended to 2, stopped at once
        last = (cell.dir / "metrics.csv").read_text().splitlines()[-1].split(",")
        last[3] = "2"
        with open(cell.dir / "metrics.csv", "a") as f:
            f.write(",".join(last) + "\n")
        self.assertEqual(rundir.inspect(cell.dir).state, rundir.DONE)
        status = cellrun.train_status(self.lans_train, cell.dir)
        self.assertEqual((status["state"], status["rollouts_done"], status["checkpoint"]["rollouts"]), ("partial", 1, 1))
        self.assertEqual(cellrun.pending_steps(sweep, cell, lans_train=self.lans_train), ["train"])
        self.assertTrue(cellrun.resumes(cell, self.lans_train))
        older = self.dir / "lans-train-without-status"
        older.write_text(f'#!/bin/sh\n[ "$1" = status ] && {{ shift; exec {self.lans_train} no-such-command "$@"; }}\n'
                         f'exec {self.lans_train} "$@"\n')
        older.chmod(0o755)
        self.assertIsNone(cellrun.train_status(str(older), cell.dir))
        self.assertEqual(cellrun.pending_steps(sweep, cell, lans_train=str(older)), [])
        # The sweep with the real lans-train finishes it: the made-up row is replaced by the real one.
        r = self.run_sweep(path)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(cellrun.train_status(self.lans_train, cell.dir)["state"], "done")
        self.assertEqual(metrics_without_wall_time(cell.dir / "metrics.csv")[-1].split(",")[3], "2")
        self.assertEqual(len(metrics_without_wall_time(cell.dir / "metrics.csv")),
                         cellrun.train_status(self.lans_train, cell.dir)["metrics"]["rows"] + 1)

    def test_run_dead_before_first_checkpoint_restarts(self):
        path = self.sweep("stale", seeds="1")
        cell = self.dir / "stale/point-mass/lans/seed-1"
        cell.mkdir(parents=True)
        (cell / "config.txt").write_text("env = point-mass\nmethod = lans\nseed = 1\nrollouts = 3\n")
        (cell / "metrics.csv").write_text(synth.HEADER + "\n")
        (cell / "lans-train.stdout.log").write_text("old attempt\n")
        r = self.run_sweep(path)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(all(l.startswith("done") for l in self.status(path).values()))
        self.assertTrue((cell / "lans-train.stdout.log").read_text().startswith("old attempt\n"))

    def test_storage_failure_is_reported_with_its_message_and_not_retried(self):
        # lans-train's status 74 (a full disk): the cell fails once with lans-train's message; the sweep
        # neither retries it nor counts it as interrupted.
        path = self.sweep("storage", seeds="1")
        calls = self.dir / "storage-calls"
        stub = self.dir / "lans-train-full-disk"
        stub.write_text(f'#!/bin/sh\necho x >> {calls}\n'
                        'echo "lans-train: storage error: write of /runs/x/checkpoint/state.bin.tmp failed: '
                        'No space left on device; nothing of this save took effect" >&2\nexit 74\n')
        stub.chmod(0o755)
        r = self.run_sweep(path, stub)
        self.assertEqual(r.returncode, 1, r.stderr)
        for cell in ("point-mass/lans/seed-1", "point-mass/gru_sac/seed-1"):
            self.assertRegex(r.stderr, rf"{cell} train failed with exit status 74 \(a storage failure, not "
                                       r"retried: .*; storage error: write of /runs/x/checkpoint/state.bin.tmp "
                                       r"failed: No space left on device; nothing of this save took effect\)")
            self.assertTrue(self.status(path)[cell].startswith("failed"))
        self.assertEqual(len(calls.read_text().splitlines()), 2, "each cell's train ran exactly once")
        records = list((self.dir / "storage" / ".lans-sweep" / "failed").rglob("*.train.txt"))
        self.assertEqual(len(records), 2)
        for rec in records:
            self.assertIn("exit 74\n", rec.read_text())
            self.assertIn("message storage error: write of /runs/x/checkpoint/state.bin.tmp failed", rec.read_text())

    def test_failed_training_is_reported_and_the_sweep_goes_on(self):
        path = self.sweep("bad", seeds="1", extra="")
        # A value the schema accepts (replay_capacity >= 1) that lans-train refuses in relation to another
        # (it must hold a whole rollout of max_rollout_frames): every cell's train fails with status 2.
        text = path.read_text().replace('[tasks."point-mass"]', '[tasks."point-mass"]\n[tasks."point-mass".set]\n'
                                        'replay_capacity = 10')
        path.write_text(text)
        r = self.run_sweep(path)
        self.assertEqual(r.returncode, 1)
        for cell in ("point-mass/lans/seed-1", "point-mass/gru_sac/seed-1"):
            self.assertRegex(r.stderr, rf"{cell} train failed with exit status 2; log \S+")
            self.assertTrue(self.status(path)[cell].startswith("failed"))
        log = re.search(r"lans/seed-1 train failed with exit status 2; log (\S+)", r.stderr).group(1)
        self.assertIn("replay_capacity = 10 must be at least max_rollout_frames", pathlib.Path(log).read_text())


if __name__ == "__main__":
    unittest.main()
