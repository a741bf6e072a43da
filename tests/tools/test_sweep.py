"""lans-sweep without lans-train: sweep-file validation, status of synthetic cells, the Slurm script."""

import math
import os
import pathlib
import shutil
import subprocess
import tempfile
import textwrap
import unittest

import synth

GOOD = """\
root = "{root}"
methods = ["lans", "gru_sac"]
seeds = [1, 2]
renewal = "gamma"
[budget]
rollouts = 8
grad_steps = 10
[set]
eval_every = 20
[tasks."async-hopper"]
[tasks."async-hopper".set]
lans_c = 0.1
[tasks."point-mass"]
renewal = "bernoulli(0.5)"
[evaluate]
omegas = [0.39, 0.1]
sync = true
[slurm]
max_parallel = 3
"""


class SweepFiles(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)
        self.root = self.dir / "runs"

    def tearDown(self):
        self.tmp.cleanup()

    def sweep_file(self, text, name="s.toml"):
        path = self.dir / name
        path.write_text(text.format(root=self.root))
        return path

    def status(self, path):
        r = synth.run([synth.SWEEP, "status", str(path)])
        self.assertEqual(r.returncode, 0, r.stderr)
        return {line.split()[0]: line.split(None, 1)[1] for line in r.stdout.splitlines()[:-1]}

    def test_bad_files_name_file_key_and_value(self):
        def swap(old, new):
            return lambda t: t.replace(old, new, 1)

        def add(line):
            return lambda t: line + "\n" + t

        cases = [
            (swap('"gru_sac"]', '"sac"]'), "methods", "'sac'"),
            (swap("seeds = [1, 2]", "seeds = [1, -2]"), "seeds", "-2"),
            (swap("seeds = [1, 2]", "seeds = [1, 1]"), "seeds", "twice"),
            (swap("rollouts = 8", "rollouts = 0"), "budget.rollouts", "0"),
            (swap("rollouts = 8", 'rollouts = "8"'), "budget.rollouts", "'8'"),
            (swap("rollouts = 8", "rolouts = 8"), "budget.rolouts", "not a known key"),
            (swap("eval_every = 20", "rollouts = 3"), "set.rollouts", "[budget] rollouts"),
            (swap("lans_c = 0.1", "lans_c = [0.1]"), "tasks.async-hopper.set.lans_c", "[0.1]"),
            (swap('[tasks."point-mass"]', '[tasks."async-hoper"]'), "tasks.async-hoper", "not a task"),
            (swap("omegas = [0.39, 0.1]", "omegas = [0.39, 1.5]"), "evaluate.omegas", "1.5"),
            (lambda t: t + '[diagnose]\nwhat = "all"\n', "diagnose.what", "'all'"),
            (swap("max_parallel = 3", 'time = "soon"'), "slurm.time", "'soon'"),
            (swap("max_parallel = 3", "max_parallel = 0"), "slurm.max_parallel", "0"),
            (add("colour = 3"), "colour", "not a known key"),
            (swap('root = "{root}"', 'root = 5'), "root", "5"),
        ]
        for mutate, key, value in cases:
            with self.subTest(key=key, value=value):
                text = mutate(GOOD)
                self.assertNotEqual(text, GOOD)
                path = self.sweep_file(text)
                r = synth.run([synth.SWEEP, "status", str(path)])
                self.assertEqual(r.returncode, 2, (text, r.stdout, r.stderr))
                self.assertIn(str(path), r.stderr)
                self.assertIn(f"`{key}`", r.stderr)
                self.assertIn(value, r.stderr)
        self.assertEqual(synth.run([synth.SWEEP, "status", str(self.sweep_file(GOOD))]).returncode, 0)

    def test_not_toml_and_missing(self):
        r = synth.run([synth.SWEEP, "status", str(self.sweep_file("root = [", "broken.toml"))])
        self.assertEqual(r.returncode, 2)
        self.assertIn("broken.toml: is not valid TOML", r.stderr)
        r = synth.run([synth.SWEEP, "status", str(self.dir / "absent.toml")])
        self.assertEqual(r.returncode, 2)
        self.assertIn("absent.toml: cannot be read", r.stderr)

    def test_status_of_done_partial_not_started_failed(self):
        path = self.sweep_file(GOOD.replace("[evaluate]\nomegas = [0.39, 0.1]\nsync = true\n", ""))
        hop = self.root / "async-hopper"
        synth.write_run(hop / "lans/seed-1", env="async-hopper", seed=1, rollouts=8)
        synth.write_run(hop / "lans/seed-2", env="async-hopper", seed=2, rollouts=8, finished=False)
        synth.write_run(hop / "gru_sac/seed-1", env="async-hopper", method="gru_sac", seed=1, rollouts=8)
        (hop / "gru_sac/seed-1/metrics.csv").unlink()  # killed before its first evaluation was written
        failed = self.root / ".lans-sweep/failed/async-hopper/gru_sac/seed-2.train.txt"
        failed.parent.mkdir(parents=True)
        failed.write_text("step train\nexit 2\nlog somewhere.log\n")
        corrupt = self.root / "point-mass/lans/seed-1"
        synth.write_run(corrupt, env="point-mass", seed=1)
        (corrupt / "metrics.csv").write_text("nonsense\n")
        st = self.status(path)
        self.assertTrue(st["async-hopper/lans/seed-1"].startswith("done"))
        self.assertIn("complete", st["async-hopper/lans/seed-1"])
        self.assertTrue(st["async-hopper/lans/seed-2"].startswith("partial"))
        self.assertIn("rollout 6 of 8", st["async-hopper/lans/seed-2"])
        self.assertTrue(st["async-hopper/gru_sac/seed-1"].startswith("partial"))
        self.assertTrue(st["async-hopper/gru_sac/seed-2"].startswith("failed"))
        self.assertIn("exited 2", st["async-hopper/gru_sac/seed-2"])
        self.assertTrue(st["point-mass/lans/seed-1"].startswith("corrupt"))
        self.assertTrue(st["point-mass/gru_sac/seed-2"].startswith("not started"))
        self.assertEqual(len(st), 8)

    def test_done_cell_waits_for_evaluation(self):
        path = self.sweep_file(GOOD)
        d = self.root / "async-hopper/lans/seed-1"
        synth.write_run(d, env="async-hopper", seed=1, rollouts=8)
        self.assertIn("to do: evaluate", self.status(path)["async-hopper/lans/seed-1"])
        synth.write_run(self.dir / "tmp-rob", robustness=[(0.39, 1.0), (1, 2.0)])
        (d / "robustness.csv").write_bytes((self.dir / "tmp-rob/robustness.csv").read_bytes())
        self.assertIn("complete", self.status(path)["async-hopper/lans/seed-1"])

    def test_slurm_script_holds_only_unfinished_cells(self):
        path = self.sweep_file(GOOD.replace("[evaluate]\nomegas = [0.39, 0.1]\nsync = true\n", ""))
        synth.write_run(self.root / "async-hopper/lans/seed-1", env="async-hopper", seed=1, rollouts=8)
        stub = self.dir / "lans-train"
        stub.write_text("#!/bin/sh\nexit 0\n")
        stub.chmod(0o755)
        r = synth.run([synth.SWEEP, "run", str(path), "--backend", "slurm", "--dry-run", "--lans-train", str(stub)])
        self.assertEqual(r.returncode, 0, r.stderr)
        script = r.stdout
        self.assertIn("#SBATCH --array=0-6%3", script)
        self.assertNotIn("name=async-hopper/lans/seed-1\n", script)
        self.assertIn("name=async-hopper/lans/seed-2\n", script)
        self.assertIn("--set lans_c=0.1", script)
        self.assertIn("--renewal 'bernoulli(0.5)'", script)
        self.assertIn("#SBATCH --requeue", script)
        self.assertIn(f"#SBATCH --output={self.root.resolve()}/.lans-sweep/slurm/%x-%A_%a.out", script)
        self.assertEqual(subprocess.run(["bash", "-n"], input=script, text=True).returncode, 0)
        r = synth.run([synth.SWEEP, "run", str(path), "--backend", "slurm", "--dry-run", "--max-parallel", "1",
                       "--lans-train", str(stub)])
        self.assertIn("#SBATCH --array=0-6%1", r.stdout)

    def test_slurm_task_reports_a_storage_failure_and_does_not_requeue(self):
        # An array task whose lans-train exits 74 (a full disk): the failure record and the task's stderr
        # carry lans-train's message; scontrol is never asked to requeue; the task exits 1.
        path = self.sweep_file(GOOD.replace("[evaluate]\nomegas = [0.39, 0.1]\nsync = true\n", ""))
        stub = self.dir / "lans-train-full"
        stub.write_text('#!/bin/sh\necho "lans-train: storage error: write of /x/checkpoint/state.bin.tmp failed: '
                        'No space left on device" >&2\nexit 74\n')
        stub.chmod(0o755)
        r = synth.run([synth.SWEEP, "run", str(path), "--backend", "slurm", "--dry-run", "--lans-train", str(stub)])
        self.assertEqual(r.returncode, 0, r.stderr)
        script = self.dir / "array.sh"
        script.write_text(r.stdout)
        bin_dir = self.dir / "fake-bin"
        bin_dir.mkdir(exist_ok=True)
        calls = self.dir / "scontrol-calls"
        (bin_dir / "scontrol").write_text(f"#!/bin/sh\necho \"$@\" >> {calls}\n")
        (bin_dir / "scontrol").chmod(0o755)
        env = dict(os.environ, SLURM_ARRAY_TASK_ID="0", SLURM_ARRAY_JOB_ID="7", SLURM_JOB_ID="8",
                   PATH=f"{bin_dir}:{os.environ['PATH']}")
        task = subprocess.run(["bash", str(script)], env=env, capture_output=True, text=True, timeout=60)
        self.assertEqual(task.returncode, 1, task.stderr)
        self.assertRegex(task.stderr, r"train failed with exit status 74 \(a storage failure, not requeued: .*; "
                                      r"storage error: write of /x/checkpoint/state.bin.tmp failed: No space left")
        self.assertFalse(calls.exists(), "a storage failure was requeued")
        records = list((self.root / ".lans-sweep" / "failed").rglob("*.train.txt"))
        self.assertEqual(len(records), 1)
        self.assertIn("exit 74\n", records[0].read_text())
        self.assertIn("message storage error: write of /x/checkpoint/state.bin.tmp", records[0].read_text())

    def test_phases_order_the_cells(self):
        import sys
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import sweepfile
        text = GOOD.replace('methods = ["lans", "gru_sac"]', 'methods = ["lans", "gru_sac", "dae"]\n'
                            'phases = [["lans", "gru_sac"], ["dae"]]')
        sweep = sweepfile.load(self.sweep_file(text))
        names = [c.name for c in sweep.cells]
        # Phase by phase; within a phase seed by seed, then task, then method.
        self.assertEqual(names[:4], ["async-hopper/lans/seed-1", "async-hopper/gru_sac/seed-1",
                                     "point-mass/lans/seed-1", "point-mass/gru_sac/seed-1"])
        self.assertEqual(names[4], "async-hopper/lans/seed-2")
        self.assertTrue(all("/dae/" in n for n in names[8:]))
        self.assertEqual(len(names), 12)
        self.assertEqual(sorted(names), sorted(c.name for c in sweepfile.load(self.sweep_file(
            GOOD.replace('methods = ["lans", "gru_sac"]', 'methods = ["lans", "gru_sac", "dae"]'), "plain.toml")).cells))
        for phases, problem in (('[["lans"], ["gru_sac", "lans"]]', "twice"), ('[["lans"]]', "leaves out 'gru_sac'"),
                                ('[["lans", "sac"], ["gru_sac"]]', "'sac'"), ('[[], ["lans", "gru_sac"]]', "non-empty"),
                                ('["lans"]', "'lans'")):
            with self.subTest(phases=phases):
                path = self.sweep_file(GOOD.replace("seeds = [1, 2]", f"seeds = [1, 2]\nphases = {phases}"), "bad.toml")
                r = synth.run([synth.SWEEP, "status", str(path)])
                self.assertEqual(r.returncode, 2, r.stdout)
                self.assertIn("`phases`", r.stderr)
                self.assertIn(problem, r.stderr)

    def test_committed_cell_counts_and_status_md(self):
        results = self.dir / "results"
        path = self.sweep_file(GOOD.replace("[evaluate]\nomegas = [0.39, 0.1]\nsync = true\n", "")
                               .replace('renewal = "gamma"', f'renewal = "gamma"\nresults = "{results}"'))
        synth.write_run(results / "runs/async-hopper/lans/seed-1", env="async-hopper", seed=1, rollouts=8,
                        extra={"lans_c": "0.10000000000000001", "grad_steps_per_rollout": 10})
        st = self.status(path)
        self.assertTrue(st["async-hopper/lans/seed-1"].startswith("committed"), st)
        self.assertTrue(st["async-hopper/lans/seed-2"].startswith("not started"))
        # Another lans_c than the sweep file's (0.1 on Hopper) is a conflict, named with both values.
        (results / "runs/async-hopper/lans/seed-1/config.txt").write_text(
            (results / "runs/async-hopper/lans/seed-1/config.txt").read_text().replace("0.10000000000000001", "0.5"))
        line = self.status(path)["async-hopper/lans/seed-1"]
        self.assertTrue(line.startswith("conflict"), line)
        self.assertIn("lans_c = 0.5 where the sweep file gives 0.1", line)
        r = synth.run([synth.SWEEP, "collect", str(path)])
        self.assertEqual(r.returncode, 2)
        self.assertIn("conflict, not copied: async-hopper/lans/seed-1", r.stderr)
        status = (results / "status.md").read_text()
        self.assertIn("| 1 | async-hopper/lans/seed-1 | conflict |", status)
        self.assertIn("8 cells", status)

    def test_status_md_estimates_the_time_left(self):
        results = self.dir / "results"
        path = self.sweep_file(GOOD.replace("[evaluate]\nomegas = [0.39, 0.1]\nsync = true\n", "")
                               .replace('renewal = "gamma"', f'renewal = "gamma"\nresults = "{results}"\n'
                                        'phases = [["lans"], ["gru_sac"]]'))
        done = results / "runs/async-hopper/lans/seed-1"
        synth.write_run(done, env="async-hopper", seed=1, rollouts=8,
                        extra={"lans_c": "0.10000000000000001", "grad_steps_per_rollout": 10})
        lines = (done / "metrics.csv").read_text().splitlines()
        lines[-1] = lines[-1].rsplit(",", 1)[0] + ",7200"  # two hours of training
        (done / "metrics.csv").write_text("\n".join(lines) + "\n")
        # Started, at rollout 6 of 8: a quarter of a cell left.
        synth.write_run(self.root / "point-mass/lans/seed-1", env="point-mass", seed=1, rollouts=8, finished=False)
        r = synth.run([synth.SWEEP, "collect", str(path)])
        self.assertEqual(r.returncode, 0, r.stderr)
        status = (results / "status.md").read_text()
        # Eight cells, one finished in 2 h: 6 untouched cells and a quarter are 12.5 cell-hours; lans has two
        # untouched and the quarter (4.5), gru_sac four (8.0).
        self.assertIn("at the 1 finished cell's mean train wall time of 2h00m a cell", status)
        self.assertIn("in all: 7 cells, 12.5 cell-hours; phase 1 (lans): 3 cells, 4.5 cell-hours; "
                      "phase 2 (gru_sac): 4 cells, 8.0 cell-hours.", status)

    def test_status_md_paces_by_the_cells_trained_here(self):
        # One cell committed from another machine (2 h), one trained under this root and collected (1 h): the
        # cells left run here, so the estimate takes this root's hour and gives the mean of both beside it.
        results = self.dir / "results"
        path = self.sweep_file(GOOD.replace("[evaluate]\nomegas = [0.39, 0.1]\nsync = true\n", "")
                               .replace('renewal = "gamma"', f'renewal = "gamma"\nresults = "{results}"'))

        def set_wall(d, seconds):
            lines = (d / "metrics.csv").read_text().splitlines()
            lines[-1] = lines[-1].rsplit(",", 1)[0] + f",{seconds}"
            (d / "metrics.csv").write_text("\n".join(lines) + "\n")

        elsewhere = results / "runs/async-hopper/lans/seed-1"
        synth.write_run(elsewhere, env="async-hopper", seed=1, rollouts=8,
                        extra={"lans_c": "0.10000000000000001", "grad_steps_per_rollout": 10})
        set_wall(elsewhere, 7200)
        here = self.root / "point-mass/lans/seed-1"
        synth.write_run(here, env="point-mass", seed=1, rollouts=8, extra={"renewal": "bernoulli(0.5)"})
        set_wall(here, 3600)
        r = synth.run([synth.SWEEP, "collect", str(path)])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue((results / "runs/point-mass/lans/seed-1/metrics.csv").exists(), r.stderr)
        status = (results / "status.md").read_text()
        self.assertIn("at the mean train wall time of the 1 finished cell trained under this root, 1h00m a cell "
                      "(this machine's pace; all 2 finished cells' mean: 1h30m)", status)
        self.assertIn("in all: 6 cells, 6.0 cell-hours.", status)
        # Without the run directory the committed cell no longer counts as trained here: the mean of all.
        shutil.rmtree(here)
        synth.run([synth.SWEEP, "collect", str(path)])
        status = (results / "status.md").read_text()
        self.assertIn("at the 2 finished cells' mean train wall time of 1h30m a cell", status)
        self.assertIn("in all: 6 cells, 9.0 cell-hours.", status)

    def test_root_override_and_help(self):
        path = self.sweep_file(GOOD)
        other = self.dir / "elsewhere"
        synth.write_run(other / "async-hopper/lans/seed-1", env="async-hopper", seed=1, rollouts=8)
        r = synth.run([synth.SWEEP, "status", str(path), "--root", str(other)])
        self.assertIn(f"cells under {other}", r.stdout)
        self.assertRegex(r.stdout, r"async-hopper/lans/seed-1\s+done")
        for tool in (synth.SWEEP, synth.REPORT):
            h = synth.run([tool, "--help"])
            self.assertEqual(h.returncode, 0)
            self.assertIn("usage:", h.stdout)


class OneSourceOfTruth(unittest.TestCase):
    """What the tools read from lans-train instead of re-deriving it: metrics.csv's columns from the schema,
    diagnostics.json's numbers, `lans-train status --json`'s decision; and the fallbacks for directories and
    binaries older than those (diagnostics.txt's text, the files themselves)."""

    def setUp(self):
        import sys
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import cellrun, rundir, schema, sweepfile
        self.cellrun, self.rundir, self.schema, self.sweepfile = cellrun, rundir, schema, sweepfile
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def stub(self, name, body):
        path = self.dir / name
        path.write_text("#!/bin/sh\n" + body)
        path.chmod(0o755)
        return str(path)

    def test_metrics_columns_are_the_schemas_and_committed_runs_have_them(self):
        self.assertEqual(self.rundir.METRICS_COLUMNS, self.schema.metrics_columns())
        self.assertEqual(",".join(self.schema.metrics_columns()), synth.HEADER)
        committed = sorted((synth.SOURCE / "results").rglob("metrics.csv"))
        self.assertGreater(len(committed), 20)
        for path in committed:
            self.assertGreater(len(self.rundir.read_metrics(path)), 0, path)
        # A file whose header is not the schema's is refused, naming the file and the expected columns.
        bad = self.dir / "metrics.csv"
        bad.write_text(synth.HEADER.replace("alpha", "temperature") + "\n1,2,3,4,5,6,7,8,9,10\n")
        with self.assertRaises(self.rundir.RunDirError) as e:
            self.rundir.read_metrics(bad)
        self.assertIn(str(bad), str(e.exception))
        self.assertIn("expected env_frames,", str(e.exception))

    def test_diagnostics_json_wins_over_the_text_and_the_text_serves_older_runs(self):
        import json
        d = self.dir / "run"
        synth.write_run(d, curvature=0.123457)
        text = self.rundir.read_diagnostics(d)
        self.assertEqual((text["source"], text["observations"]), ("diagnostics.txt", 1000))
        self.assertEqual(text["curvature"]["mean"], 0.123457)
        self.assertIsNone(text["prop2"])
        exact = 0.12345678901234568
        (d / "diagnostics.json").write_text(json.dumps({
            "format": "lans-diagnostics", "version": 1, "observations": 50, "seed": 7,
            "curvature": {"coords": "values", "mean": exact, "std": None, "stderr": 0.5, "h": 0.25, "count": 50},
            "prop2": {"lans_c": 0.5, "variance": 1.0}}))
        got = self.rundir.read_diagnostics(d)
        self.assertEqual((got["source"], got["observations"]), ("diagnostics.json", 50))
        self.assertEqual(got["curvature"]["mean"], exact)  # every digit, where the text has six
        self.assertTrue(math.isnan(got["curvature"]["std"]))  # null: not finite
        self.assertEqual(self.rundir.read_curvature(d / "diagnostics.txt")["mean"], exact)
        self.assertEqual(got["prop2"]["variance"], 1.0)
        for broken, message in (("{", "is not JSON"), ('{"format": "other", "version": 1}', "expected 'lans-diagnostics'"),
                                ('{"format": "lans-diagnostics", "version": 2}', "version 2"),
                                ('{"format": "lans-diagnostics", "version": 1, "observations": 5, '
                                 '"curvature": {"mean": "big"}}', "curvature.mean = 'big'")):
            (d / "diagnostics.json").write_text(broken)
            with self.assertRaises(self.rundir.RunDirError) as e:
                self.rundir.read_diagnostics(d)
            self.assertIn(str(d / "diagnostics.json"), str(e.exception))
            self.assertIn(message, str(e.exception))
        # The committed copies written by older lans-train: text only, still read.
        old = [p.parent for p in (synth.SOURCE / "results").rglob("diagnostics.txt")
               if not (p.parent / "diagnostics.json").exists()]
        self.assertGreater(len(old), 10)
        for run in old:
            got = self.rundir.read_diagnostics(run)
            self.assertEqual(got["source"], "diagnostics.txt", run)
            self.assertIsInstance(got["observations"], int, run)

    def test_status_decides_when_lans_train_answers_and_files_decide_otherwise(self):
        import json
        path = self.dir / "s.toml"
        path.write_text(f'root = "{self.dir / "runs"}"\nmethods = ["lans"]\nseeds = [1]\n[budget]\nrollouts = 8\n'
                        '[tasks."point-mass"]\n')
        sweep = self.sweepfile.load(path)
        cell = sweep.cells[0]
        synth.write_run(cell.dir, env="point-mass", rollouts=8)  # metrics.csv's last row at rollout 8
        status = {"format": "lans-status", "version": 1, "run": str(cell.dir), "state": "partial",
                  "rerun": "resume", "rollouts_planned": 8, "rollouts_done": 7}
        calls = self.dir / "calls"
        answers = self.stub("answers", f'echo "$@" >> {calls}\necho \'{json.dumps(status)}\'\n')
        # The checkpoint is short of the last rollout (killed after the last row, before its checkpoint):
        # lans-train says partial, and the cell trains again, resuming.
        self.assertEqual(self.cellrun.train_status(answers, cell.dir)["state"], "partial")
        self.assertEqual(self.cellrun.pending_steps(sweep, cell, lans_train=answers), ["train"])
        self.assertTrue(self.cellrun.resumes(cell, answers))
        self.assertIn(f"status --run {cell.dir} --json", calls.read_text())
        # Without lans-train, or with one older than `status` (CLI11 refuses the word, nothing on stdout),
        # or one that refuses the directory: the files decide, as they did.
        old = self.stub("old", 'echo "The following arguments were not expected: --json status" >&2\nexit 2\n')
        refusing = self.stub("refusing", "echo '" + json.dumps({"format": "lans-status", "version": 1, "error": "no",
                                                                 "exit_status": 2}) + "'\nexit 2\n")
        for binary in (None, old, refusing, str(self.dir / "no-such-program")):
            with self.subTest(binary=binary):
                self.assertEqual(self.cellrun.pending_steps(sweep, cell, lans_train=binary), [])
                self.assertTrue(self.cellrun.resumes(cell, binary))
        self.assertIsNone(self.cellrun.train_status(old, cell.dir))
        self.assertEqual(self.cellrun.train_status(refusing, cell.dir)["exit_status"], 2)
        # Another format or version is not taken for lans-train's answer.
        other = self.stub("other", "echo '" + json.dumps(dict(status, version=2)) + "'\n")
        self.assertIsNone(self.cellrun.train_status(other, cell.dir))
        # A directory that does not exist yet is not asked about.
        calls.unlink()
        self.assertIsNone(self.cellrun.train_status(answers, self.dir / "runs" / "absent"))
        self.assertFalse(calls.exists())
        done = self.stub("done", "echo '" + json.dumps(dict(status, state="done")) + "'\n")
        (cell.dir / "metrics.csv").write_text(synth.HEADER + "\n")  # the files alone would say not done
        self.assertEqual(self.cellrun.pending_steps(sweep, cell, lans_train=done), [])

    def test_committed_diagnosis_is_read_from_diagnostics_json(self):
        import json
        results = self.dir / "results"
        path = self.dir / "s.toml"
        path.write_text(f'root = "{self.dir / "runs"}"\nresults = "{results}"\nmethods = ["lans"]\nseeds = [1]\n'
                        '[budget]\nrollouts = 8\n[tasks."point-mass"]\n[diagnose]\nobservations = 50\n')
        sweep = self.sweepfile.load(path)
        cell = sweep.cells[0]
        synth.write_run(cell.result_dir, env="point-mass", rollouts=8, curvature=0.5)
        # The text says 1000 observations: not the sweep's diagnosis.
        self.assertEqual(self.cellrun.committed_state(sweep, cell)[0], "incomplete")
        (cell.result_dir / "diagnostics.json").write_text(json.dumps({
            "format": "lans-diagnostics", "version": 1, "observations": 50, "seed": 7,
            "curvature": {"coords": "values", "mean": 0.5, "std": 0.1, "stderr": 0.01, "h": 0.02, "count": 50},
            "prop2": None}))
        self.assertEqual(self.cellrun.committed_state(sweep, cell)[0], "finished")
        self.assertIn("diagnostics.json", self.cellrun.RESULT_FILES)


if __name__ == "__main__":
    unittest.main()


class CommittedStudies(unittest.TestCase):
    """The sweep files the repository's scripts run: they parse, the scripts name only files that exist,
    and the critic-memory study differs from the HalfCheetah study in critic_memory alone."""

    STUDIES = synth.SOURCE / "scripts" / "studies"

    def test_every_study_file_parses(self):
        files = sorted(self.STUDIES.glob("*.toml"))
        self.assertGreaterEqual(len(files), 3)
        with tempfile.TemporaryDirectory() as tmp:
            for f in files:
                r = synth.run([synth.SWEEP, "status", str(f), "--root", tmp])
                self.assertEqual(r.returncode, 0, f"{f.name}: {r.stderr}")
                self.assertIn("not started", r.stdout, f.name)

    def test_scripts_name_existing_study_files(self):
        import re
        scripts = list((synth.SOURCE / "scripts").glob("*.sh")) + list(self.STUDIES.glob("*.sh"))
        named = {m for s in scripts for m in re.findall(r"scripts/studies/[A-Za-z0-9_.-]+\.(?:toml|sh)", s.read_text())}
        self.assertIn("scripts/studies/halfcheetah_sampled.toml", named)
        for path in sorted(named):
            self.assertTrue((synth.SOURCE / path).is_file(), f"{path} is named by a script but does not exist")

    def test_budget_study_extends_the_table1_halfcheetah_cells(self):
        # The budget study: table1's HalfCheetah cells of LANS and GRU+SAC, seeds 1-3, at the paper's
        # 1,536 rollouts, every other argument the grid's, seed by seed (the seed-1 pair first); its own
        # script runs it one cell at a time with the binary its pin file names, after checking the CPU.
        import sys
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import sweepfile
        grid = sweepfile.load(self.STUDIES / "table1.toml", root_override="/r")
        budget = sweepfile.load(self.STUDIES / "halfcheetah_budget.toml", root_override="/r")
        by_name = {c.name: c for c in grid.cells}
        self.assertEqual([c.name for c in budget.cells],
                         [f"async-halfcheetah/{m}/seed-{s}" for s in (1, 2, 3) for m in ("lans", "gru_sac")])
        for c in budget.cells:
            twin = by_name[c.name]
            k = twin.train_args.index("--rollouts")
            self.assertEqual(twin.train_args[k + 1], "96")
            self.assertEqual(c.train_args, twin.train_args[:k + 1] + ("1536",) + twin.train_args[k + 2:], c.name)
        self.assertEqual((budget.evaluate, budget.diagnose), (grid.evaluate, grid.diagnose))
        script = (self.STUDIES / "halfcheetah_budget.sh").read_text()
        self.assertIn("scripts/studies/halfcheetah_budget.toml --lans-train \"$train\"", script)
        self.assertIn("--parallel 1", script)
        self.assertNotIn("halfcheetah_budget", (self.STUDIES / "table1.sh").read_text().split("main() {", 1)[1])
        pin = dict(line.split(" ", 1) for line in
                   (synth.SOURCE / "results" / "halfcheetah-budget" / "binary.txt").read_text().splitlines())
        self.assertRegex(pin["commit"], r"^[0-9a-f]{40}$")
        self.assertIn("-march=", pin["cmake_flags"])
        self.assertIn("avx512f", pin["cpu_features"].split())

    def test_budget_study_refuses_a_cpu_without_the_pinned_features(self):
        # The pin names a feature no CPU has: the script stops before any build or run, exit 3, naming it.
        import shutil
        import subprocess
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            repo = pathlib.Path(tmp) / "repo"
            (repo / "scripts" / "studies").mkdir(parents=True)
            (repo / "results" / "halfcheetah-budget").mkdir(parents=True)
            shutil.copy(self.STUDIES / "halfcheetah_budget.sh", repo / "scripts" / "studies")
            (repo / "results" / "halfcheetah-budget" / "binary.txt").write_text(
                "commit 0123456789abcdef0123456789abcdef01234567\n"
                "cmake_flags -DCMAKE_CXX_FLAGS=-march=x86-64-v4\n"
                "cpu_features sse2 no_such_feature_xyz\n")
            r = subprocess.run(["bash", str(repo / "scripts" / "studies" / "halfcheetah_budget.sh"),
                                str(pathlib.Path(tmp) / "runs")], capture_output=True, text=True)
            self.assertEqual(r.returncode, 3, r.stderr)
            self.assertIn("lacks no_such_feature_xyz", r.stderr)
            self.assertNotIn("sse2", r.stderr.split("lacks", 1)[1].split(",", 1)[0])
            self.assertFalse((pathlib.Path(tmp) / "runs").exists(), "nothing may be written before the check")

    def test_critic_memory_study_pairs_the_halfcheetah_cells(self):
        import sys
        sys.path.insert(0, str(synth.SOURCE / "scripts"))
        from lans_tools import sweepfile
        main = sweepfile.load(self.STUDIES / "halfcheetah.toml", root_override="/r")
        sampled = sweepfile.load(self.STUDIES / "halfcheetah_sampled.toml", root_override="/r")
        by_name = {c.name: c for c in main.cells}
        self.assertEqual(len(sampled.cells), 4)
        for c in sampled.cells:
            twin = by_name[c.name]
            extra = [a for a in c.train_args if a not in twin.train_args]
            self.assertEqual(extra, ["--set", "critic_memory=sampled"], c.name)
            self.assertEqual([a for a in c.train_args if a not in ("--set", "critic_memory=sampled")],
                             [a for a in twin.train_args], c.name)
