"""Every setting named once: the committed schema (scripts/lans_tools/config_schema.json, what the
tools read) is what `lans-train --config-schema` prints; docs/training.md's key list names exactly its keys;
and a sweep file's [set] is checked against it before any cell runs."""

import json
import os
import re
import subprocess
import sys
import tempfile
import pathlib
import unittest

import synth

sys.path.insert(0, str(synth.SOURCE / "scripts"))
from lans_tools import schema, sweepfile  # noqa: E402

TRAINING = synth.SOURCE / "docs" / "training.md"


class ConfigSchema(unittest.TestCase):
    def test_committed_schema_is_the_programs(self):
        program = os.environ.get("LANS_TRAIN")
        if not program:
            self.skipTest("LANS_TRAIN is not set (ctest sets it when lans-train is built with MuJoCo)")
        run = subprocess.run([program, "--config-schema", "--env", "async-halfcheetah"], capture_output=True,
                             text=True)
        if run.returncode != 0 and "built without MuJoCo" in run.stderr:
            self.skipTest("lans-train was built without MuJoCo: the committed schema has the paper's defaults")
        self.assertEqual(run.returncode, 0, run.stderr)
        out = run.stdout
        self.assertEqual(json.loads(out), json.loads(schema.SCHEMA.read_text()),
                         "regenerate: lans-train --config-schema --env async-halfcheetah > "
                         "scripts/lans_tools/config_schema.json")
        self.assertEqual(out, schema.SCHEMA.read_text())

    def test_metrics_columns_are_the_programs(self):
        # Any task's schema lists the same columns (point-mass: no MuJoCo needed), the ones metrics.csv has.
        program = os.environ.get("LANS_TRAIN")
        if not program:
            self.skipTest("LANS_TRAIN is not set (ctest sets it when lans-train is built)")
        run = subprocess.run([program, "--config-schema", "--env", "point-mass"], capture_output=True, text=True)
        self.assertEqual(run.returncode, 0, run.stderr)
        columns = json.loads(run.stdout)["metrics_columns"]
        self.assertEqual(tuple(columns), schema.metrics_columns())
        self.assertIn('\n"metrics_columns": ' + json.dumps(columns) + "}\n", schema.SCHEMA.read_text())
        with tempfile.TemporaryDirectory() as tmp:
            out = pathlib.Path(tmp) / "run"
            trained = subprocess.run([program, "--env", "point-mass", "--rollouts", "1", "--grad-steps", "2",
                                      "--set", "eval_every=2", "--set", "eval_episodes=1", "--quiet", "--out",
                                      str(out)], capture_output=True, text=True, timeout=120)
            self.assertEqual(trained.returncode, 0, trained.stderr)
            self.assertEqual((out / "metrics.csv").read_text().splitlines()[0], ",".join(columns))

    def test_readme_key_list_names_every_key_and_nothing_else(self):
        text = TRAINING.read_text()
        start = text.index("The keys are")
        paragraph = text[start:text.index("\n* ", start)]
        named = set(re.findall(r"`([A-Za-z_][A-Za-z0-9_]*)`", paragraph))
        keys = set(schema.keys())
        self.assertEqual(sorted(keys - named), [], "keys docs/training.md does not list")
        values = {c for f in schema.fields().values() for c in (f["choices"] or ())}
        self.assertEqual(sorted(named - keys - values - {"config_table"}), [],
                         "names in docs/training.md's key list that are neither keys nor their values")

    def test_schema_has_types_ranges_and_choices(self):
        f = schema.fields()
        self.assertEqual(f["lans_c"]["type"], "number")
        self.assertEqual((f["lans_c"]["min"], f["lans_c"]["min_inclusive"], f["lans_c"]["max"]), (0, False, 1))
        self.assertEqual(f["critic_memory"]["choices"], ["replayed", "sampled"])
        self.assertEqual(schema.choices("method"), ("lans", "gru_sac", "dae", "gauss"))
        self.assertIn("async-hopper", schema.choices("env"))
        self.assertEqual(f["batch"]["default"], 32)  # the paper's App. B (async-halfcheetah's spec)
        self.assertIsNone(schema.problem("lans_c", 0.1))
        self.assertIn("must lie in (0, 1]", schema.problem("lans_c", 0))
        self.assertIn("must be an integer", schema.problem("batch", 2.5))
        self.assertIn("not one of replayed, sampled", schema.problem("critic_memory", "both"))
        self.assertIn("is not a lans-train key; known: env, seed, renewal", schema.problem("lans_k", 1))

    def test_methods_are_the_programs_with_labels_and_their_own_setting(self):
        names = [m["name"] for m in schema.methods()]
        self.assertEqual(tuple(names), schema.choices("method"))
        for m in schema.methods():
            if m["parameter"]:
                self.assertIn(m["parameter"], schema.keys("noise"), m)
                self.assertTrue(m["symbol"], m)
            else:
                self.assertEqual(m["symbol"], "", m)
        self.assertEqual({m["name"]: m["label"] for m in schema.methods()}["gru_sac"], "GRU+SAC")
        # The tools' own tables are the schema's.
        from lans_tools import figures, paper, tables
        self.assertEqual(figures.METHOD_ORDER, names)
        self.assertEqual(list(paper.METHOD_LABELS), names)
        self.assertEqual(tables.METHOD_SETTINGS["dae"], ("dae_nu", "ν"))
        self.assertEqual(tables.REGULARISERS, ("dae", "gauss"))

    def test_sweep_file_set_is_checked_before_any_cell_runs(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "s.toml"
            base = ('root = "runs"\nmethods = ["lans"]\nseeds = [1]\n[budget]\nrollouts = 2\n'
                    '[tasks."point-mass"]\n[tasks."point-mass".set]\n')
            for line, message in [("lans_c = 1.5", "`tasks.point-mass.set.lans_c` = 1.5 must lie in (0, 1]"),
                                  ("eval_evry = 3", "`tasks.point-mass.set.eval_evry` is not a lans-train key"),
                                  ('critic_memory = "both"', "is not one of replayed, sampled")]:
                path.write_text(base + line + "\n")
                with self.assertRaises(sweepfile.SweepError) as e:
                    sweepfile.load(path)
                self.assertIn(message, str(e.exception))
            path.write_text(base + "lans_c = 0.1\n")
            self.assertEqual(len(sweepfile.load(path).cells), 1)
        # The committed studies pass the check.
        for study in (synth.SOURCE / "scripts" / "studies").glob("*.toml"):
            sweepfile.load(study)


if __name__ == "__main__":
    unittest.main()
