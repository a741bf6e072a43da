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

# A corrupt, cut, missing or extra checkpoint file is refused with status 3, naming the file, and
# nothing in the run directory changes.
expect_status() {  # expect_status <status> <pattern> <args...>
  local want=$1
  shift
  expect_error "$@"
  [ "$rc" -eq "$want" ] || { echo "FAIL: status $rc, expected $want, for: $*"; fail=1; }
}
short=(--rollouts 3 --grad-steps 2 --set eval_every=2 --set eval_episodes=1)
"$bin" "${short[@]}" --out "$work/run" --quiet > /dev/null || { echo "FAIL: short run"; exit 1; }
ck="$work/run/checkpoint"
[ -f "$ck/state.bin" ] && [ -f "$ck/replay-000002.seg" ] || { echo "FAIL: checkpoint layout: $(ls "$ck")"; fail=1; }
cp -a "$work/run" "$work/pristine"
damage_case() {  # damage_case <pattern> <file named> <command...>
  local pattern=$1 named=$2
  shift 2
  rm -rf "$work/run" && cp -a "$work/pristine" "$work/run"
  "$@"
  before=$(cd "$work/run" && find . -type f -print0 | sort -z | xargs -0 sha256sum)
  expect_status 3 "$pattern" "${short[@]}" --out "$work/run"
  grep -q -- "$named" <<< "$out" || { echo "FAIL: message does not name $named: $out"; fail=1; }
  after=$(cd "$work/run" && find . -type f -print0 | sort -z | xargs -0 sha256sum)
  [ "$before" = "$after" ] || { echo "FAIL: files changed after a refused resume ($pattern)"; fail=1; }
}
damage_case 'checksum mismatch' replay-000001.seg \
  bash -c "printf 'X' | dd of='$ck/replay-000001.seg' bs=1 seek=200 conv=notrunc 2> /dev/null"
damage_case 'checksum mismatch' state.bin bash -c "printf 'X' | dd of='$ck/state.bin' bs=1 seek=100 conv=notrunc 2> /dev/null"
damage_case 'truncated' state.bin bash -c "head -c 50 '$ck/state.bin' > '$ck/cut' && mv '$ck/cut' '$ck/state.bin'"
damage_case 'missing' replay-000000.seg rm "$ck/replay-000000.seg"
damage_case 'extra segment' replay-000009.seg cp "$ck/replay-000001.seg" "$ck/replay-000009.seg"
damage_case 'extra file' stray.txt bash -c "echo mine > '$ck/stray.txt'"
# A one-file checkpoint of an earlier version is refused by name, not overwritten.
mkdir -p "$work/old" && printf 'LANSCKPT\2\0\0\0' > "$work/old/checkpoint.bin" && cp "$work/pristine/config.txt" "$work/old/"
expect_status 3 'one-file checkpoint of an earlier lans' "${short[@]}" --out "$work/old"
[ "$(ls "$work/old")" = "$(printf 'checkpoint.bin\nconfig.txt')" ] || { echo "FAIL: old run directory changed"; fail=1; }
expect_status 2 'time-limit = "soon" is not a positive duration' "${short[@]}" --time-limit soon --out "$work/tl"
[ -e "$work/tl" ] && { echo "FAIL: a run directory was created for a bad --time-limit"; fail=1; }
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
{ [ $rc -ne 0 ] && grep -q 'none" is not a directory' <<< "$out"; } || { echo "FAIL: missing run: $rc $out"; fail=1; }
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
