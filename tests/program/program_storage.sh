#!/usr/bin/env bash
# A full disk with the real program: a point-mass run on a small tmpfs warns once that the
# next checkpoint may not fit, then stops with status 74 naming the operation, the file and the
# system's reason; its last checkpoint loads; once the file system is enlarged, the same command
# resumes and ends with metrics.csv identical (but for wall time) to an uninterrupted run's.
# Needs to mount a tmpfs (root, or CAP_SYS_ADMIN); without that it is skipped (status 77).
set -uo pipefail
bin=$1
work=$2
umount "$work/disk" 2> /dev/null
rm -rf "$work"
mkdir -p "$work/disk"
fail=0
args=(--env point-mass --method lans --seed 5 --rollouts 12 --grad-steps 10 --set eval_every=40
      --set eval_episodes=1 --checkpoint-every 1 --quiet)
"$bin" "${args[@]}" --out "$work/full" > "$work/full.log" 2>&1 || { echo "FAIL: the uninterrupted run: $(cat "$work/full.log")"; exit 1; }
state=$(stat -c %s "$work/full/checkpoint/state.bin")
segment=$(stat -c %s "$work/full/checkpoint/replay-000000.seg")
# Room for two state files (the new one is written beside the old), the run's two small files and about
# six one-page segments: a later save finds the disk full.
kib=$(( (2 * state + 8 * 4096) / 1024 ))
if ! mount -t tmpfs -o "size=${kib}k" lans-test "$work/disk" 2> "$work/mount.log"; then
  echo "SKIP: cannot mount a tmpfs here: $(cat "$work/mount.log")"
  exit 77
fi
trap 'umount "$work/disk" 2> /dev/null' EXIT
dir="$work/disk/run"
"$bin" "${args[@]}" --out "$dir" > "$work/full-disk.log" 2>&1
rc=$?
log=$(cat "$work/full-disk.log")
[ $rc -eq 74 ] || { echo "FAIL: full disk: exit status $rc, expected 74: $log"; fail=1; }
echo "$log" | grep -q "storage error: write of $dir/checkpoint/.* failed: No space left on device" ||
  { echo "FAIL: the message does not name the operation, the file and the reason: $log"; fail=1; }
echo "$log" | grep -q "still holds the previous checkpoint, intact" ||
  { echo "FAIL: the message does not say the checkpoint is intact: $log"; fail=1; }
echo "$log" | grep -q "rerun the same command" || { echo "FAIL: no advice: $log"; fail=1; }
[ "$(echo "$log" | grep -c 'warning: .* bytes are free in')" -eq 1 ] ||
  { echo "FAIL: expected one warning naming the free and needed bytes: $log"; fail=1; }
echo "ok: full disk -> status $rc: $(echo "$log" | grep 'storage error' | head -c 240)"
rollouts_before=$(( $(wc -l < "$dir/metrics.csv") ))
mount -o remount,size=64m "$work/disk" || { echo "FAIL: cannot enlarge the tmpfs"; exit 1; }
"$bin" "${args[@]}" --out "$dir" > "$work/resumed.log" 2>&1 || { echo "FAIL: resume after the disk was enlarged: $(cat "$work/resumed.log")"; fail=1; }
grep -q "resuming $dir at rollout" "$work/resumed.log" || { echo "FAIL: did not resume: $(cat "$work/resumed.log")"; fail=1; }
if diff <(cut -d, -f1-9 "$work/full/metrics.csv") <(cut -d, -f1-9 "$dir/metrics.csv") > /dev/null; then
  echo "ok: resumed after the disk was freed ($rollouts_before metrics lines before): metrics identical to the uninterrupted run"
else
  echo "FAIL: metrics after the resume differ from the uninterrupted run"
  fail=1
fi
leftover=$(find "$dir" -name '*.tmp')
[ -z "$leftover" ] || { echo "FAIL: temporaries left after the resumed run: $leftover"; fail=1; }
[ "$segment" -gt 0 ] || fail=1
exit $fail
