#!/usr/bin/env bash
# kill -9 a training run at an arbitrary moment, restart it on the same directory, and compare its
# metrics CSV with an uninterrupted run's: every column but the wall time must be identical.
set -euo pipefail
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
args=(--env point-mass --method lans --seed 3 --rollouts 24 --grad-steps 20 --set eval_every=40
      --set eval_episodes=3 --quiet)

"$bin" "${args[@]}" --out "$work/full" > "$work/full.log"

for kill_after in 4 9; do
  dir="$work/killed_$kill_after"
  "$bin" "${args[@]}" --out "$dir" > "$work/killed_$kill_after.log" 2>&1 &
  pid=$!
  # Kill once the run is part-way: a given number of checkpoints written plus a little more work.
  for _ in $(seq 1 600); do
    if [ -f "$dir/metrics.csv" ] && [ "$(wc -l < "$dir/metrics.csv")" -ge "$kill_after" ]; then break; fi
    sleep 0.05
  done
  sleep 0.3
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  rows_before=$(wc -l < "$dir/metrics.csv")
  "$bin" "${args[@]}" --out "$dir" > "$work/resumed_$kill_after.log" 2>&1
  grep -q "resuming" "$work/resumed_$kill_after.log" || { echo "run killed after $kill_after rows did not resume"; exit 1; }
  if ! diff <(cut -d, -f1-9 "$work/full/metrics.csv") <(cut -d, -f1-9 "$dir/metrics.csv"); then
    echo "resumed run (killed at $rows_before CSV lines) differs from the uninterrupted run"
    exit 1
  fi
  echo "killed at $rows_before CSV lines, resumed: metrics identical to the uninterrupted run"
done
