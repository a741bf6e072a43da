#!/usr/bin/env bash
# Clean stops, divergence and extension with the real program:
# - SIGTERM and SIGINT finish the gradient step, write a checkpoint and exit 75; the same command resumes
#   and the metrics equal an uninterrupted run's;
# - --time-limit stops before its deadline the same way;
# - a diverging run (lr = 1e30) exits 4 naming the gradient step and keeps its last finite checkpoint;
# - a larger --rollouts extends a finished run exactly as if it had been asked for at the start, a
#   smaller one is refused.
set -uo pipefail
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
fail=0
args=(--env point-mass --method lans --seed 5 --rollouts 30 --grad-steps 40 --set eval_every=80
      --set eval_episodes=2 --quiet)
"$bin" "${args[@]}" --out "$work/full" > /dev/null 2>&1 || { echo "FAIL: the uninterrupted run"; exit 1; }
same_as() {  # same_as <reference dir> <dir> <what>
  if ! diff <(cut -d, -f1-9 "$1/metrics.csv") <(cut -d, -f1-9 "$2/metrics.csv") > /dev/null; then
    echo "FAIL: $3: metrics differ from the uninterrupted run"
    fail=1
  else
    echo "ok: $3: metrics identical to the uninterrupted run"
  fi
}

for sig in TERM INT; do
  dir="$work/sig$sig"
  "$bin" "${args[@]}" --out "$dir" > "$work/sig$sig.log" 2>&1 &
  pid=$!
  for _ in $(seq 1 600); do
    [ -f "$dir/metrics.csv" ] && [ "$(wc -l < "$dir/metrics.csv")" -ge 4 ] && break
    sleep 0.05
  done
  kill -s "$sig" "$pid"
  wait "$pid"
  rc=$?
  [ $rc -eq 75 ] || { echo "FAIL: SIG$sig: exit status $rc, expected 75: $(cat "$work/sig$sig.log")"; fail=1; }
  grep -q "stopped cleanly on SIG$sig" "$work/sig$sig.log" || { echo "FAIL: SIG$sig message: $(cat "$work/sig$sig.log")"; fail=1; }
  grep -q "rerun the same command to resume" "$work/sig$sig.log" || { echo "FAIL: SIG$sig: no resume hint"; fail=1; }
  [ -f "$dir/checkpoint/state.bin" ] || { echo "FAIL: SIG$sig: no checkpoint"; fail=1; }
  echo "ok: SIG$sig -> status $rc: $(grep 'stopped cleanly' "$work/sig$sig.log" | head -c 200)"
  "$bin" "${args[@]}" --out "$dir" > "$work/sig$sig.resumed.log" 2>&1 || { echo "FAIL: SIG$sig: resume failed"; fail=1; }
  same_as "$work/full" "$dir" "stopped by SIG$sig and resumed"
done

# --time-limit: each invocation of the same command runs a slice and stops before its deadline.
dir="$work/limit"
slices=0
for _ in $(seq 1 40); do
  start=$(date +%s%N)
  "$bin" "${args[@]}" --time-limit 3s --out "$dir" > "$work/limit.log" 2>&1
  rc=$?
  elapsed_ms=$(( ($(date +%s%N) - start) / 1000000 ))
  slices=$((slices + 1))
  if [ $rc -eq 0 ]; then break; fi
  [ $rc -eq 75 ] || { echo "FAIL: --time-limit: status $rc: $(cat "$work/limit.log")"; fail=1; break; }
  grep -q "stopped cleanly on the --time-limit" "$work/limit.log" || { echo "FAIL: --time-limit message: $(cat "$work/limit.log")"; fail=1; }
  # Process start-up and the resume take a little of the slice too; 1 s covers them.
  [ "$elapsed_ms" -lt 4000 ] || { echo "FAIL: --time-limit 3s slice took $elapsed_ms ms"; fail=1; }
done
[ $slices -ge 2 ] || { echo "FAIL: --time-limit never stopped the run ($slices slices)"; fail=1; }
same_as "$work/full" "$dir" "run in $slices slices of --time-limit 3s"

# Divergence: exit 4 naming the gradient step and the quantity, before the diverged policy acts. A
# learning rate of 1e30 diverges in the first gradient step; lr = 3 after the checkpoint of
# rollout 1, which must stay the last finite one: a rerun diverges at the same step and changes nothing.
div=(--env point-mass --seed 1 --rollouts 12 --grad-steps 20 --set eval_every=40 --set eval_episodes=1 --quiet)
for lr in 1e30 3; do
  dir="$work/diverge_$lr"
  "$bin" "${div[@]}" --set lr=$lr --out "$dir" > "$work/diverge_$lr.log" 2>&1
  rc=$?
  [ $rc -eq 4 ] || { echo "FAIL: lr=$lr: status $rc, expected 4: $(cat "$work/diverge_$lr.log")"; fail=1; }
  msg=$(grep -o 'training diverged at gradient step [0-9]*: [a-z0-9 ]* is [A-Za-z ]*' "$work/diverge_$lr.log")
  [ -n "$msg" ] || { echo "FAIL: lr=$lr: divergence message: $(cat "$work/diverge_$lr.log")"; fail=1; }
  grep -q 'must be finite' "$work/diverge_$lr.log" && { echo "FAIL: lr=$lr: the diverged policy acted"; fail=1; }
  echo "ok: lr=$lr -> status $rc: $msg"
done
dir="$work/diverge_3"
if [ -f "$dir/checkpoint/state.bin" ]; then
  grep -q 'still holds the state after rollout 1' "$work/diverge_3.log" || { echo "FAIL: which checkpoint is kept: $(cat "$work/diverge_3.log")"; fail=1; }
  before=$(sha256sum "$dir"/checkpoint/* "$dir/metrics.csv")
  "$bin" "${div[@]}" --set lr=3 --out "$dir" > "$work/diverge_3b.log" 2>&1
  rc=$?
  [ $rc -eq 4 ] || { echo "FAIL: divergence rerun: status $rc"; fail=1; }
  grep -q "$msg" "$work/diverge_3b.log" || { echo "FAIL: the rerun diverged elsewhere: $(cat "$work/diverge_3b.log")"; fail=1; }
  after=$(sha256sum "$dir"/checkpoint/* "$dir/metrics.csv")
  [ "$before" = "$after" ] || { echo "FAIL: the rerun changed the last finite checkpoint"; fail=1; }
  # The kept checkpoint holds finite networks: its policy evaluates.
  "$bin" evaluate --run "$dir" --omega 0.3 --episodes 1 > "$work/diverge_eval.log" 2>&1 ||
    { echo "FAIL: the kept checkpoint does not evaluate: $(cat "$work/diverge_eval.log")"; fail=1; }
  echo "ok: the checkpoint before the divergence is kept, unchanged by a rerun, and evaluates"
else
  echo "FAIL: lr=3 diverged before its first checkpoint: $(cat "$work/diverge_3.log")"
  fail=1
fi

# Extension: 6 rollouts, then 10 on the same directory = 10 from the start (120 steps end on the
# eval_every grid, so the first run's end added no extra evaluation); fewer is refused.
ext=(--env point-mass --seed 2 --grad-steps 20 --set eval_every=40 --set eval_episodes=2 --quiet)
"$bin" "${ext[@]}" --rollouts 10 --out "$work/ten" > /dev/null 2>&1 || { echo "FAIL: 10-rollout run"; fail=1; }
"$bin" "${ext[@]}" --rollouts 6 --out "$work/ext" > /dev/null 2>&1 || { echo "FAIL: 6-rollout run"; fail=1; }
"$bin" "${ext[@]}" --rollouts 10 --out "$work/ext" > "$work/ext.log" 2>&1 || { echo "FAIL: extension: $(cat "$work/ext.log")"; fail=1; }
grep -q "extending .* from 6 to 10 rollouts" "$work/ext.log" || { echo "FAIL: extension message: $(cat "$work/ext.log")"; fail=1; }
grep -q "^rollouts = 10$" "$work/ext/config.txt" || { echo "FAIL: config.txt not updated"; fail=1; }
same_as "$work/ten" "$work/ext" "6 rollouts extended to 10"
before=$(sha256sum "$work"/ext/checkpoint/* "$work/ext/metrics.csv" "$work/ext/config.txt")
out=$("$bin" "${ext[@]}" --rollouts 8 --out "$work/ext" 2>&1)
rc=$?
{ [ $rc -eq 2 ] && grep -q "rollouts = 8 is smaller than the 10" <<< "$out"; } ||
  { echo "FAIL: shortening: status $rc: $out"; fail=1; }
after=$(sha256sum "$work"/ext/checkpoint/* "$work/ext/metrics.csv" "$work/ext/config.txt")
[ "$before" = "$after" ] || { echo "FAIL: a refused shortening changed the run directory"; fail=1; }
echo "ok: shortening refused ($rc): $out"
exit $fail
