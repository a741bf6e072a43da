#!/usr/bin/env bash
# Bad input: a clear message naming the value, a non-zero exit status, and nothing written over.
set -uo pipefail
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
fail=0
expect_error() {  # expect_error <pattern> <args...>
  local pattern=$1
  shift
  out=$("$bin" "$@" --quiet 2>&1)
  rc=$?
  if [ $rc -eq 0 ]; then echo "FAIL: exit 0 for: $*"; fail=1; return; fi
  if ! grep -q -- "$pattern" <<< "$out"; then echo "FAIL: message for '$*' lacks '$pattern': $out"; fail=1; return; fi
  echo "ok ($rc): $* -> $(head -c 160 <<< "$out")"
}
expect_error 'env = "moon-lander" is unknown' --env moon-lander --out "$work/a"
expect_error 'method = "ppo" is unknown' --method ppo --out "$work/a"
expect_error 'rollouts = -5 must be at least 0' --rollouts -5 --out "$work/a"
expect_error 'grad_steps_per_rollout = -1' --grad-steps -1 --out "$work/a"
expect_error 'lans_c = 1.5 must lie in (0, 1]' --set lans_c=1.5 --out "$work/a"
expect_error 'lans_c = 0 must lie in (0, 1]' --set lans_c=0 --out "$work/a"
expect_error 'unknown hyperparameter "gama"' --set gama=0.9 --out "$work/a"
printf 'gamma = 0.9\nthis line is wrong\n' > "$work/bad.cfg"
expect_error 'bad.cfg:2: expected key = value' --config "$work/bad.cfg" --out "$work/a"
expect_error 'unknown process "poisson"' --renewal 'poisson(3)' --out "$work/a"
[ -e "$work/a" ] && { echo "FAIL: a run directory was created for bad input"; fail=1; }

# A corrupt checkpoint is refused and left as it was.
"$bin" --rollouts 2 --grad-steps 2 --set eval_every=2 --set eval_episodes=1 --out "$work/run" --quiet > /dev/null || { echo "FAIL: short run"; exit 1; }
printf 'X' | dd of="$work/run/checkpoint.bin" bs=1 seek=100 conv=notrunc 2> /dev/null
before=$(sha256sum "$work/run/checkpoint.bin" "$work/run/metrics.csv")
expect_error 'checksum mismatch' --rollouts 2 --grad-steps 2 --set eval_every=2 --set eval_episodes=1 --out "$work/run"
after=$(sha256sum "$work/run/checkpoint.bin" "$work/run/metrics.csv")
[ "$before" = "$after" ] || { echo "FAIL: files changed after a refused resume"; fail=1; }
head -c 50 "$work/run/checkpoint.bin" > "$work/run/checkpoint.cut" && mv "$work/run/checkpoint.cut" "$work/run/checkpoint.bin"
expect_error 'truncated' --rollouts 2 --grad-steps 2 --set eval_every=2 --set eval_episodes=1 --out "$work/run"
# A different configuration on an existing run directory is refused.
"$bin" --rollouts 1 --grad-steps 1 --set eval_every=1 --set eval_episodes=1 --out "$work/run2" --quiet > /dev/null
expect_error 'another configuration' --rollouts 1 --grad-steps 1 --set eval_every=1 --set eval_episodes=1 --seed 9 --out "$work/run2"
# Diagnostics of a saved policy: both reports, and a clear error for a bad choice.
diag=$("$bin" diagnose --run "$work/run2" --observations 20 --samples 20 2>&1) || { echo "FAIL: diagnose: $diag"; fail=1; }
grep -q "curvature (Sec. 5.3)" <<< "$diag" && grep -q "Prop. 2" <<< "$diag" || { echo "FAIL: diagnose output: $diag"; fail=1; }
[ -f "$work/run2/diagnostics.txt" ] || { echo "FAIL: no diagnostics.txt"; fail=1; }
out=$("$bin" diagnose --run "$work/run2" --what hessian 2>&1); rc=$?
{ [ $rc -ne 0 ] && grep -q 'what = "hessian" is unknown' <<< "$out"; } || { echo "FAIL: bad --what: $rc $out"; fail=1; }
out=$("$bin" diagnose --run "$work/none" 2>&1); rc=$?
{ [ $rc -ne 0 ] && grep -q 'has no config.txt' <<< "$out"; } || { echo "FAIL: missing run: $rc $out"; fail=1; }
# Evaluation across the noise spectrum: an omega above the target's is refused naming it; a valid call
# writes one row per omega plus the synchronous task, the same numbers every time.
out=$("$bin" evaluate --run "$work/run2" --omega 0.5 2>&1); rc=$?
{ [ $rc -eq 2 ] && grep -q 'omega = 0.5 exceeds the target' <<< "$out"; } || { echo "FAIL: omega above target: $rc $out"; fail=1; }
[ -e "$work/run2/robustness.csv" ] && { echo "FAIL: robustness.csv written for bad input"; fail=1; }
ev=$("$bin" evaluate --run "$work/run2" --omega 0.3,0.1 --sync --episodes 2 2>&1) || { echo "FAIL: evaluate: $ev"; fail=1; }
first=$(cat "$work/run2/robustness.csv" 2>/dev/null)
"$bin" evaluate --run "$work/run2" --omega 0.3,0.1 --sync --episodes 2 > /dev/null 2>&1
[ "$(head -1 <<< "$first")" = "kind,omega,mean,std,stderr,episodes" ] || { echo "FAIL: robustness.csv header: $first"; fail=1; }
[ "$(grep -c '^omega,' <<< "$first")" -eq 2 ] && [ "$(grep -c '^sync,1,' <<< "$first")" -eq 1 ] || { echo "FAIL: robustness.csv rows: $first"; fail=1; }
[ "$first" = "$(cat "$work/run2/robustness.csv")" ] || { echo "FAIL: evaluate is not reproducible"; fail=1; }
exit $fail
