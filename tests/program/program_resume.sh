#!/usr/bin/env bash
# kill -9 a training run at arbitrary moments, restart it on the same directory, and compare its
# metrics CSV with an uninterrupted run's: every column but the wall time must be identical. The
# replay holds about four of the 24 rollouts, so checkpoints evict segments while the run is killed.
set -euo pipefail
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
args=(--env point-mass --method lans --seed 3 --rollouts 24 --grad-steps 20 --set eval_every=40
      --set eval_episodes=3 --set replay_capacity=450 --quiet)

"$bin" "${args[@]}" --out "$work/full" > "$work/full.log"

same_as_full() {  # same_as_full <dir> <what>
  if ! diff <(cut -d, -f1-9 "$work/full/metrics.csv") <(cut -d, -f1-9 "$1/metrics.csv"); then
    echo "$2 differs from the uninterrupted run"
    exit 1
  fi
}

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
  same_as_full "$dir" "resumed run (killed at $rows_before CSV lines)"
  echo "killed at $rows_before CSV lines, resumed: metrics identical to the uninterrupted run"
done

# Killed again and again at uneven moments (inside checkpoints too, with luck) until it finishes.
dir="$work/killed_often"
kills=0
for delay in 0.35 0.6 0.2 0.8 0.45 0.3 0.7 0.25 0.55 0.4 0.65 0.5 0.9 0.35 0.75 0.3; do
  "$bin" "${args[@]}" --out "$dir" > "$work/often.log" 2>&1 &
  pid=$!
  sleep "$delay"
  if kill -9 "$pid" 2>/dev/null; then kills=$((kills + 1)); fi
  wait "$pid" 2>/dev/null || true
done
"$bin" "${args[@]}" --out "$dir" > "$work/often.log" 2>&1
same_as_full "$dir" "run killed $kills times"
# Only live segments remain: evicted ones were deleted once the state stopped listing them.
segs=$(find "$dir/checkpoint" -name 'replay-*.seg' | wc -l)
[ "$segs" -le 6 ] || { echo "$segs segment files left for a replay of about four rollouts"; exit 1; }
echo "killed $kills times at uneven moments, resumed: metrics identical; $segs live segment files"

# Killed before its first checkpoint became durable (config.txt, a CSV row, a segment and a temporary
# state, but no state.bin): the same command starts the run again rather than refusing the directory.
dir="$work/killed_early"
mkdir -p "$dir/checkpoint"
cp "$work/full/config.txt" "$dir/"
head -n 2 "$work/full/metrics.csv" > "$dir/metrics.csv"
echo partial > "$dir/checkpoint/replay-000000.seg"
echo partial > "$dir/checkpoint/state.bin.tmp"
"$bin" "${args[@]}" --out "$dir" > "$work/early.log" 2>&1 || { echo "run killed before its first checkpoint did not restart: $(cat "$work/early.log")"; exit 1; }
grep -q "restarting" "$work/early.log" || { echo "no restart message: $(cat "$work/early.log")"; exit 1; }
same_as_full "$dir" "run restarted after a kill before its first checkpoint"
echo "killed before the first checkpoint: restarted, metrics identical"
