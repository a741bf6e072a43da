#!/usr/bin/python3
"""Runs the PyTorch reference step (gru_sac_step.py) and bench_nn back to back, several rounds, and
prints steps/s, GFLOP/s, inference latency and the C++/PyTorch ratios of each round.

    benchmarks/nn/compare_torch.py --reference DIR --openblas LIBDIR --bench build/benchmarks/nn/bench_nn

DIR holds gru_sac_step.py; LIBDIR is the OpenMP OpenBLAS unpacked by the reference's setup_openblas.sh
(without it torch uses the netlib reference BLAS). The machines are noisy: compare within a round.
The reference runs with the environment its README gives; bench_nn with OMP_WAIT_POLICY=passive.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


def run_torch(ref, libdir, reps):
    env = dict(os.environ)
    env.pop("OPENBLAS_CORETYPE", None)
    env.pop("OPENBLAS_L2_SIZE", None)
    env.pop("OMP_WAIT_POLICY", None)  # the reference runs as its README says
    if libdir:
        env["LD_LIBRARY_PATH"] = libdir
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
        out = f.name
    subprocess.run(["/usr/bin/python3", os.path.join(ref, "gru_sac_step.py"), "--reps", str(reps), "--no-breakdown",
                    "--json", out], env=env, check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        res = json.load(f)
    os.unlink(out)
    return {r["threads"]: (r["step"]["steps_per_s"], r["step"]["gflops_matched"], r["infer"]["median_us"])
            for r in res["runs"]}


def run_cpp(bench, min_time):
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    p = subprocess.run([bench, "--benchmark_filter=BM_sac_step|BM_actor_inference", "--benchmark_format=json",
                        f"--benchmark_min_time={min_time}"], check=True, capture_output=True, text=True, env=env)
    res = json.loads(p.stdout)
    out = {}
    for b in res["benchmarks"]:
        name = b["name"]
        if name.startswith("BM_sac_step/"):
            threads = int(name.split("/")[1])
            out[threads] = (b["steps/s"], b["GFLOP/s"],
                            {k: b[k] for k in b if k.startswith("ms_")})
        elif name.startswith("BM_actor_inference"):
            out["infer_us"] = b["real_time"]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reference", required=True)
    ap.add_argument("--openblas", default="")
    ap.add_argument("--bench", required=True)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--min-time", default="3")
    args = ap.parse_args()
    for r in range(args.rounds):
        t = run_torch(args.reference, args.openblas, args.reps)
        c = run_cpp(args.bench, args.min_time)
        t_best = max(t.values(), key=lambda v: v[0])
        print(f"round {r}: load {os.getloadavg()[0]:.2f}")
        for th in (1, 2):
            if th in t and th in c:
                print(f"  threads={th}: torch {t[th][0]:6.2f} steps/s ({t[th][1]:6.1f} GFLOP/s) | "
                      f"lans {c[th][0]:6.2f} steps/s ({c[th][1]:6.1f} GFLOP/s) | ratio {c[th][0] / t[th][0]:.2f}")
        c_best = max(c[1][0], c[2][0]) if 2 in c else c[1][0]
        print(f"  best of each: torch {t_best[0]:.2f}, lans {c_best:.2f} steps/s -> ratio {c_best / t_best[0]:.2f}")
        if 2 in c:
            print("  lans 2-thread phases (ms): " + ", ".join(f"{k[3:]} {v:.1f}" for k, v in c[2][2].items()))
        ti = min(v[2] for v in t.values())
        print(f"  actor inference: torch {ti:.1f} us, lans {c['infer_us']:.2f} us -> {ti / c['infer_us']:.1f}x")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
