"""Synthetic lans-train run directories for the tools' tests (fixed seeds, written the way lans-train
writes them), and small independent readers the tests recompute with."""

import csv
import os
import pathlib
import random
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE.parents[1]
SWEEP = str(SOURCE / "scripts" / "lans-sweep")
REPORT = str(SOURCE / "scripts" / "lans-report")
COMPARE = str(SOURCE / "scripts" / "lans-compare")
PYTHON = "/usr/bin/python3"
HEADER = ("env_frames,learning_frames,grad_steps,rollouts,eval_return_mean,eval_return_std,critic_loss,"
          "actor_loss,alpha,wall_time_s")


def lans_train() -> str:
    """The lans-train under test (LANS_TRAIN), failing loudly when it is not given."""
    path = os.environ.get("LANS_TRAIN")
    if not path or not os.access(path, os.X_OK):
        raise RuntimeError("LANS_TRAIN must name the lans-train program (ctest passes it)")
    return path


def run(argv, **kw) -> subprocess.CompletedProcess:
    """Runs a tool with Debian's interpreter, capturing text output."""
    return subprocess.run([PYTHON, "-B", *argv], capture_output=True, text=True, timeout=kw.pop("timeout", 120), **kw)


def write_run(d, env="async-hopper", method="lans", seed=1, rollouts=8, evals_every=2, grad_steps=10,
              finished=True, rng_seed=0, extra=None, curvature=None, robustness=None):
    """A run directory: config.txt, metrics.csv (one row per evaluation, the first untrained; the last at
    `rollouts` when finished), checkpoint/state.bin, and optionally diagnostics.txt and robustness.csv.
    Returns the evaluation returns written."""
    d = pathlib.Path(d)
    d.mkdir(parents=True)
    rng = random.Random(rng_seed)
    cfg = {"env": env, "method": method, "seed": seed, "renewal": "gamma", "gamma": "0.98999999999999999",
           "rollouts": rollouts, "grad_steps_per_rollout": grad_steps, "eval_every": grad_steps * evals_every,
           "eval_episodes": 16,
           "lans_c": "0.5"}
    cfg.update(extra or {})
    (d / "config.txt").write_text("".join(f"{k} = {v}\n" for k, v in cfg.items()))
    last = rollouts if finished else rollouts - evals_every
    returns = []
    lines = [HEADER]
    for r in range(0, last + 1, evals_every):
        ret = rng.uniform(-500, 3000)
        returns.append(float(f"{ret:.9g}"))
        lines.append(f"{r * 100},{r * grad_steps * 512},{r * grad_steps},{r},{ret:.9g},{rng.uniform(0, 50):.9g},"
                     f"{rng.uniform(0, 5):.9g},{rng.uniform(-3, 0):.9g},{rng.uniform(0, 1):.9g},{r * 0.5:.3f}")
    (d / "metrics.csv").write_text("\n".join(lines) + "\n")
    (d / "checkpoint").mkdir()
    (d / "checkpoint" / "state.bin").write_bytes(b"synthetic")
    if curvature is not None:
        (d / "diagnostics.txt").write_text(
            f"diagnostics of {d} (rollout {rollouts}, 80 gradient steps), 1000 observations\n"
            f"curvature (Sec. 5.3): mean ||Hessian of tanh(mu) w.r.t. the values||_F = {curvature:.6g} "
            f"(std 0.1, stderr 0.003, h = 0.0185814)\n")
    if robustness is not None:
        rows = ["kind,omega,mean,std,stderr,episodes"]
        for omega, mean in robustness:
            kind = "sync" if omega == 1 else "omega"
            rows.append(f"{kind},{omega},{mean:.9g},{abs(mean) * 0.1:.9g},{abs(mean) * 0.025:.9g},16")
        (d / "robustness.csv").write_text("\n".join(rows) + "\n")
    return returns


def read_csv(path) -> list[dict]:
    """A CSV as a list of dicts (csv module)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def final_return(run_dir) -> float:
    """The eval_return_mean of metrics.csv's last row, read with the csv module."""
    return float(read_csv(pathlib.Path(run_dir) / "metrics.csv")[-1]["eval_return_mean"])


def png_stats(path):
    """(height, width, number of distinct colours, fraction of pixels near each given RGB) of a PNG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import numpy as np
    img = mpimg.imread(str(path))[..., :3]
    flat = (img.reshape(-1, 3) * 255).round().astype(int)
    colours = len(np.unique(flat, axis=0))
    return img.shape[0], img.shape[1], colours, flat


def fraction_near(flat, rgb, tol=40) -> float:
    """Fraction of pixels within `tol` (per channel) of the colour `rgb`."""
    import numpy as np
    return float(np.mean(np.all(np.abs(flat - np.array(rgb)) <= tol, axis=1)))


if __name__ == "__main__":
    sys.exit("synth.py is a helper module of the tools' tests")
