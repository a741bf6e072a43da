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
"$bench" --benchmark_report_aggregates_only=true --benchmark_format=json >"$json" 2>/dev/null

declare -A testspeed
if command -v mujoco-testspeed >/dev/null; then
  for m in half_cheetah hopper walker2d ant reacher; do
    # Control noise 1.0 is the closest to a uniform random policy; 1 thread, no pool.
    testspeed[$m]=$(cd "$models" && mujoco-testspeed "$m.xml" "$nstep" 1 1.0 0 | awk '/Steps per second/ {print $NF}')
  done
fi

python3 - "$json" "${testspeed[half_cheetah]:-}" "${testspeed[hopper]:-}" "${testspeed[walker2d]:-}" \
  "${testspeed[ant]:-}" "${testspeed[reacher]:-}" <<'PY'
import json, sys
runs = {b["name"]: b for b in json.load(open(sys.argv[1]))["benchmarks"]}
ts = dict(zip(["half_cheetah", "hopper", "walker2d", "ant", "reacher"], sys.argv[2:7]))
skip = {"half_cheetah": 5, "hopper": 4, "walker2d": 4, "ant": 5, "ant_no_contact": 5, "reacher": 2}
def cpu_ns(kind, task):
    for name, b in runs.items():
        if name.startswith(f"{kind}/{task}/") and name.endswith("_min"):
            return b["cpu_time"] * {"ns": 1, "us": 1e3, "ms": 1e6}[b["time_unit"]]
    return float("nan")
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
