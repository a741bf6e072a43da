#!/usr/bin/env bash
# Env steps/s of each MuJoCo task raw and wrapped asynchronously, beside mujoco-testspeed's physics
# steps/s for the same model file. Usage: run_mujoco_speed.sh <build-dir> [testspeed-steps]
# mujoco-testspeed comes with Debian's libmujoco-samples package; without it that column is skipped.
set -euo pipefail
build=${1:?usage: run_mujoco_speed.sh <build-dir> [testspeed-steps]}
nstep=${2:-100000}
here=$(cd "$(dirname "$0")" && pwd)
models="$here/../../examples/mujoco/models"
bench="$build/benchmarks/mujoco/bench_mujoco_steps"
[[ -x $bench ]] || { echo "no $bench: build the target bench_mujoco_steps first" >&2; exit 1; }

json=$(mktemp)
trap 'rm -f "$json"' EXIT
# Random interleaving runs the repetitions of raw and async in mixed order, so a load change hits both.
"$bench" --benchmark_report_aggregates_only=true --benchmark_enable_random_interleaving=true --benchmark_format=json >"$json" 2>/dev/null

declare -A testspeed testspeed_cpu
if command -v mujoco-testspeed >/dev/null; then
  for m in half_cheetah hopper walker2d ant reacher; do
    # Control noise 1.0 is the closest to a uniform random policy; 1 thread, no pool. testspeed reports
    # wall-clock steps/s; its user CPU time gives the figure comparable to the benchmark's CPU time.
    out=$(cd "$models" && { TIMEFORMAT=%U; time mujoco-testspeed "$m.xml" "$nstep" 1 1.0 0; } 2>&1)
    testspeed[$m]=$(awk '/Steps per second/ {print $NF}' <<<"$out")
    cpu=$(tail -n 1 <<<"$out")
    testspeed_cpu[$m]=$(awk -v n="$nstep" -v c="$cpu" 'BEGIN {printf "%.0f", n / c}')
  done
fi

ts_args=()
for m in half_cheetah hopper walker2d ant reacher; do
  ts_args+=("${testspeed[$m]:-n/a} wall, ${testspeed_cpu[$m]:-n/a} CPU")
done
python3 - "$json" "${ts_args[@]}" <<'PY'
import json, sys
runs = {b["name"]: b for b in json.load(open(sys.argv[1]))["benchmarks"]}
ts = dict(zip(["half_cheetah", "hopper", "walker2d", "ant", "reacher"], sys.argv[2:7]))
skip = {"half_cheetah": 5, "hopper": 4, "walker2d": 4, "ant": 5, "ant_no_contact": 5, "reacher": 2}
def cpu_ns(kind, task):
    for name, b in runs.items():
        if name.startswith(f"{kind}/{task}/") and name.endswith("_min"):
            return b["cpu_time"] * {"ns": 1, "us": 1e3, "ms": 1e6}[b["time_unit"]]
    return float("nan")
print("lans columns: CPU time, minimum over 5 interleaved repetitions; testspeed: wall clock and user CPU time\n")
print("| task | raw env steps/s | async env steps/s | async/raw time | wrapper alone ns/step (share of raw) "
      "| raw physics steps/s | mujoco-testspeed physics steps/s |")
print("|---|---|---|---|---|---|---|")
for task in ["half_cheetah", "hopper", "walker2d", "ant", "ant_no_contact", "reacher"]:
    raw, asy, wrap = cpu_ns("raw", task), cpu_ns("async", task), cpu_ns("wrapper_only", task)
    model = "ant" if task.startswith("ant") else task
    t = ts.get(model) or "n/a"
    print(f"| {task} | {1e9/raw:,.0f} | {1e9/asy:,.0f} | {asy/raw:.3f} | {wrap:.0f} ({100*wrap/raw:.2f} %) "
          f"| {skip[task]*1e9/raw:,.0f} | {t} |")
PY
