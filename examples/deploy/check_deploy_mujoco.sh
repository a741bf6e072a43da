#!/usr/bin/env bash
# `deploy --run DIR` on a lans-train run on a MuJoCo task (about a minute): a tiny async-halfcheetah run
# (one random rollout, no gradient step) runs live on the task's plant ticked at its own step, one sensor
# thread per channel of the task. The channel tables name the task's nine channels with fitted rates
# near the run's law, both live episodes complete, no reading is refused or overwritten, the latencies
# are printed, the log replays through lans-train replay-log, and the run's exported policy file runs
# live the same way. Run directories deploy cannot run
# (unknown env, no checkpoint) exit 2 naming what is wrong. In a build without MuJoCo the script checks
# that such a run is refused with exit 2 naming the env, then exits 77 (skipped).
#   check_deploy_mujoco.sh DEPLOY LANS_TRAIN WORK_DIR HAVE_MUJOCO (1 or 0)
set -uo pipefail
deploy=$1
train=$2
work=$3
mujoco=$4
rm -rf "$work"
mkdir -p "$work"
fail=0
py=/usr/bin/python3
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }
channels="rootx rootz rooty bthigh bshin bfoot fthigh fshin ffoot"

# A run directory naming a MuJoCo task (config.txt only).
mkdir -p "$work/config-only"
printf 'env = async-halfcheetah\nrenewal = gamma\n' > "$work/config-only/config.txt"
out=$("$deploy" --quick --run "$work/config-only" --out "$work/out-refused" 2>&1); rc=$?
if [ "$mujoco" != 1 ]; then
  { [ $rc -eq 2 ] && grep -q "async-halfcheetah" <<< "$out" && grep -q "has no MuJoCo" <<< "$out"; } &&
    ok "without MuJoCo a MuJoCo run is refused ($rc): $out" || bad "without MuJoCo: $rc $out"
  [ -e "$work/out-refused" ] && bad "a refused run wrote its log"
  [ $fail -eq 0 ] || exit 1
  echo "check_deploy_mujoco: this build has no MuJoCo; the live run is skipped"
  exit 77
fi
{ [ $rc -eq 2 ] && grep -q "has no checkpoint" <<< "$out"; } && ok "a run without a checkpoint is refused ($rc)" ||
  bad "a run without a checkpoint: $rc $out"
[ -e "$work/out-refused" ] && bad "a refused run wrote its log"
mkdir -p "$work/unknown"
printf 'env = async-nonesuch\n' > "$work/unknown/config.txt"
out=$("$deploy" --quick --run "$work/unknown" --out "$work/out-refused" 2>&1); rc=$?
{ [ $rc -eq 2 ] && grep -q 'env = "async-nonesuch", which deploy does not know' <<< "$out"; } &&
  ok "an unknown env is refused ($rc)" || bad "an unknown env: $rc $out"

# The tiny run: one rollout of random actions, 50 frames, no gradient step, one evaluation episode.
if ! "$train" --env async-halfcheetah --rollouts 1 --set random_rollouts=1 --set grad_steps_per_rollout=0 \
  --set max_rollout_frames=50 --set eval_episodes=1 --quiet --out "$work/run" > "$work/train.out" 2>&1; then
  echo "FAIL: lans-train: $(tail -5 "$work/train.out")"
  exit 1
fi
grep -Eq '^env *= *async-halfcheetah' "$work/run/config.txt" || bad "config.txt: $(cat "$work/run/config.txt")"

# Live: 8 s of log, 2 episodes of the run's 50 frames at 20 Hz.
if ! "$deploy" --quick --run "$work/run" --out "$work/out" > "$work/deploy.out" 2>&1; then
  echo "FAIL: deploy --run: $(tail -5 "$work/deploy.out")"
  exit 1
fi
cat "$work/deploy.out"
grep -q "async-halfcheetah from the lans-train run $work/run, control at 20 Hz" "$work/deploy.out" &&
  ok "the plant is the run's task at its step (20 Hz)" || bad "no title line naming the task at 20 Hz"
grep -q "policy loaded from $work/run/checkpoint" "$work/deploy.out" && ! grep -q "training LANS" "$work/deploy.out" &&
  ok "the run's policy loaded, nothing trained" || bad "the policy was not loaded from the run"
for ch in $channels; do
  row=$(awk -v c="$ch" '$1 == c && $7 ~ /^\[/ {print $5, $6; exit}' "$work/deploy.out")
  if [ -z "$row" ]; then
    bad "$ch: no row in the fit table"
    continue
  fi
  # The run's law is the paper's gamma(1,1,4), lambda 0.3917; about 60 reads in 8 s give a standard
  # error near 0.02.
  "$py" -c "import sys; r, f = map(float, sys.argv[1:]); sys.exit(0 if abs(r - 0.3917) < 1e-3 and abs(f - r) <= 0.1 else 1)" \
    $row && ok "$ch: fitted lambda near the run's (requested, fitted: $row)" || bad "$ch: requested, fitted $row"
  live=$(awk -v c="$ch" '$1 == c && NF == 9 {print $8, $9; exit}' "$work/deploy.out")
  [ "$live" = "0 0" ] && ok "$ch: live, none overwritten or refused" || bad "$ch: live overwritten, refused: '$live'"
done
grep -q "over 100 ticks" "$work/deploy.out" && ok "both live episodes complete (100 acting ticks)" ||
  bad "expected 100 acting ticks"
grep -Eq "live returns by episode: -?[0-9.]+ -?[0-9.]+$" "$work/deploy.out" && ok "two live returns" ||
  bad "no two live returns"
grep -Eq "return: live -?[0-9.]+ .* simulated on the fitted AMDP -?[0-9.]+" "$work/deploy.out" &&
  ok "live and simulated returns printed" || bad "no return line"
grep -Eq "tick \+ act: p50 [0-9.]+ us, p99 [0-9.]+ us" "$work/deploy.out" && ok "latency percentiles printed" ||
  bad "no latency line"

# The log: the task's channels with their values padded to two columns, which replay-log reads back.
head -1 "$work/out/sensors.csv" | grep -qx "channel,timestamp_ns,v0,v1" && ok "sensors.csv header" ||
  bad "sensors.csv header: $(head -1 "$work/out/sensors.csv")"
if "$train" replay-log --run "$work/run" --log "$work/out/sensors.csv" --period 0.05 --out "$work/replay" \
  > "$work/replay.out" 2>&1; then
  ok "lans-train replay-log reads the example's log: $(grep -c . "$work/replay/actions.csv") lines of actions"
else
  bad "replay-log on the example's log: $(tail -3 "$work/replay.out")"
fi

# The run's policy exported as a file of its own runs live the same way, the task read from its source.
if "$train" export-policy --run "$work/run" --out "$work/hc.policy" > "$work/export.out" 2>&1 &&
  "$deploy" --quick --episodes 1 --run "$work/hc.policy" --out "$work/out-file" > "$work/deploy-file.out" 2>&1; then
  grep -q "async-halfcheetah from the lans-train run $work/hc.policy, control at 20 Hz" "$work/deploy-file.out" &&
    grep -q "policy loaded from $work/hc.policy" "$work/deploy-file.out" && grep -q "over 50 ticks" "$work/deploy-file.out" &&
    ok "an exported policy file runs live on its task" || bad "deploy --run FILE: $(tail -5 "$work/deploy-file.out")"
else
  bad "export-policy, then deploy --run FILE: $(tail -3 "$work/export.out") $(tail -3 "$work/deploy-file.out" 2>/dev/null)"
fi

[ $fail -eq 0 ] && echo "check_deploy_mujoco: all passed"
exit $fail
