#!/usr/bin/env bash
# Times one full SAC gradient step of lans (bench_sac_update) and of the PyTorch reference back to back,
# and prints the ratio. Usage: compare_torch.sh <build-dir> <dir of gru_sac_step.py> [OpenBLAS lib dir]
# The reference reruns its critics over the sampled window, so the lans side is critic_memory = sampled
# (sac_update_sampled: the same work).
# The reference needs `apt-get install python3-torch python3-numpy`; give the OpenBLAS folder that its
# setup_openblas.sh unpacks (…/usr/lib/x86_64-linux-gnu/openblas-openmp) to run it as its README does.
set -euo pipefail
build=$1
ref=$2
bench="$build/benchmarks/sac/bench_sac_update"
[ -x "$bench" ] || { echo "no $bench: build with -DLANS_BUILD_BENCHMARKS=ON (-DLANS_NATIVE=ON -DLANS_OPENMP=ON)"; exit 2; }
out=$(mktemp -d)
lib=${3:-$ref/openblas-openmp/usr/lib/x86_64-linux-gnu/openblas-openmp}
for round in 1 2; do
  OMP_WAIT_POLICY=passive "$bench" --benchmark_filter=sac_update_sampled --benchmark_out="$out/cpp_$round.json" --benchmark_out_format=json > /dev/null
  if [ -d "$lib" ]; then
    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE LD_LIBRARY_PATH="$lib" /usr/bin/python3 "$ref/gru_sac_step.py" \
      --threads 1,2 --reps 9 --no-breakdown --json "$out/torch_$round.json" > /dev/null
  else
    /usr/bin/python3 "$ref/gru_sac_step.py" --threads 1,2 --reps 5 --no-breakdown --json "$out/torch_$round.json" > /dev/null
  fi
done
/usr/bin/python3 - "$out" <<'PY'
import json, sys, glob, os
d = sys.argv[1]
cpp = [b["real_time"] for f in sorted(glob.glob(os.path.join(d, "cpp_*.json")))
       for b in json.load(open(f))["benchmarks"] if b["name"].startswith("sac_update_sampled")]
torch = []
for f in sorted(glob.glob(os.path.join(d, "torch_*.json"))):
    for run in json.load(open(f))["runs"]:
        torch.append(run["step"]["median_s"] * 1e3)
cpp_ms = sorted(cpp)[len(cpp) // 2]
print(f"lans   : {cpp_ms:8.1f} ms/step  {1000 / cpp_ms:6.2f} steps/s")
if torch:
    t = min(torch)
    print(f"PyTorch: {t:8.1f} ms/step  {1000 / t:6.2f} steps/s (best thread count)")
    print(f"speed-up lans / PyTorch: {t / cpp_ms:.2f}x")
else:
    print("PyTorch figures not found in", d)
PY
