#!/usr/bin/env bash
# lans-train replay-log end to end: a log recorded from a simulated episode (--simulate), fed
# through lans::deploy::stream_observer and controller tick by tick, gives exactly the actions that
# lans-train evaluate takes in that episode; the read flags are the log's read steps computed here
# independently (Python, integer nanoseconds); channel mappings, merged channels and epoch timestamps
# give the same actions; the run's policy exported as a file of its own (export-policy) acts and
# evaluates as its checkpoint does, and is the policy.lans the finished run left; outputs are never overwritten without --force; every bad input exits 2 naming
# the value, with nothing written.
set -uo pipefail
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
fail=0
py=/usr/bin/python3
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }

"$bin" --rollouts 6 --grad-steps 10 --set eval_every=60 --set eval_episodes=1 --out "$work/run" --quiet \
  > "$work/train.out" 2>&1 || { echo "FAIL: training the tiny run: $(tail -3 "$work/train.out")"; exit 1; }
rd="$work/run/replay-sim"

# 1. One simulated episode as a log, and the actions evaluate took in it.
if out=$("$bin" replay-log --run "$work/run" --log "$work/sim.csv" --period 0.02 --simulate --seed 5 2>&1); then
  ret=$(sed -n 's/.*steps, return \([^ ]*\) .*/\1/p' <<< "$out")
  [ -n "$ret" ] && [ -f "$work/sim.csv" ] && [ -f "$rd/evaluate_actions.csv" ] && ok "--simulate: return $ret" ||
    bad "--simulate output: $out"
else
  echo "FAIL: --simulate: $out"; exit 1
fi
# The episode is the one `lans-train evaluate --episodes 1 --seed 5` runs (its first row: the target).
"$bin" evaluate --run "$work/run" --episodes 1 --seed 5 > "$work/eval.out" 2>&1 || bad "evaluate: $(cat "$work/eval.out")"
eval_ret=$(awk -F, 'NR == 2 {print $3}' "$work/run/robustness.csv")
[ "$ret" = "$eval_ret" ] && ok "the simulated episode's return is evaluate's ($eval_ret)" ||
  bad "simulated return $ret, evaluate's $eval_ret"
[ "$(wc -l < "$rd/evaluate_actions.csv")" -eq 101 ] || bad "evaluate_actions.csv: $(wc -l < "$rd/evaluate_actions.csv") lines, expected 101"

# 2. Replayed over the episode's 100 acting steps: exactly evaluate's actions, byte for byte.
if out=$("$bin" replay-log --run "$work/run" --log "$work/sim.csv" --period 0.02 --steps 100 2>&1); then
  cmp -s "$rd/evaluate_actions.csv" "$rd/actions.csv" && ok "replayed actions = evaluate's (100 steps)" ||
    bad "replayed actions differ from evaluate's: $(diff "$rd/evaluate_actions.csv" "$rd/actions.csv" | head -4)"
  # The log's stale readings (30% of the reads) collapse into their steps: the path is exercised.
  collapsed=$(awk '$1 ~ /^[01]$/ && NF == 8 {print $7}' <<< "$out")
  [ "$(wc -w <<< "$collapsed")" -eq 2 ] && ! grep -qx 0 <<< "$collapsed" && ok "collapsed readings per channel: $(echo $collapsed)" ||
    bad "expected collapsed readings in both channels: $out"
else
  bad "replay --steps 100: $out"
fi

# 2b. The run's policy exported as a file of its own drives the controller to the same actions, and
# evaluate --policy gives the checkpoint's returns; an existing file is not overwritten without --force.
if out=$("$bin" export-policy --run "$work/run" --out "$work/pm.policy" 2>&1); then
  grep -q "export-policy: wrote $work/pm.policy" <<< "$out" && grep -q "actions in \[-1, 1\]" <<< "$out" &&
    ok "export-policy: $out" || bad "export-policy output: $out"
else
  bad "export-policy: $out"
fi
# A finished run leaves the same file in its directory, which controller::load(run) reads with no AMDP.
cmp -s "$work/run/policy.lans" "$work/pm.policy" && ok "the finished run's policy.lans is export-policy's file" ||
  bad "run/policy.lans differs from export-policy's file (or is missing): $(ls "$work/run")"
if "$bin" replay-log --run "$work/run" --policy "$work/pm.policy" --log "$work/sim.csv" --period 0.02 --steps 100 \
  --out "$work/from-file" > "$work/from-file.out" 2>&1; then
  cmp -s "$rd/evaluate_actions.csv" "$work/from-file/actions.csv" &&
    ok "the exported policy's replayed actions = evaluate's (100 steps)" ||
    bad "exported policy: actions differ: $(diff "$rd/evaluate_actions.csv" "$work/from-file/actions.csv" | head -4)"
else
  bad "replay-log --policy: $(tail -3 "$work/from-file.out")"
fi
cp "$work/run/robustness.csv" "$work/robustness-checkpoint.csv"
if "$bin" evaluate --run "$work/run" --policy "$work/pm.policy" --episodes 1 --seed 5 > "$work/eval-file.out" 2>&1; then
  cmp -s "$work/run/robustness.csv" "$work/robustness-checkpoint.csv" &&
    ok "evaluate --policy: the same returns as the checkpoint's" ||
    bad "evaluate --policy differs: $(diff "$work/run/robustness.csv" "$work/robustness-checkpoint.csv")"
else
  bad "evaluate --policy: $(cat "$work/eval-file.out")"
fi
out=$("$bin" export-policy --run "$work/run" --out "$work/pm.policy" 2>&1); rc=$?
{ [ $rc -eq 2 ] && grep -q "pm.policy exists; pass --force" <<< "$out"; } && ok "export-policy over a file refused ($rc)" ||
  bad "export-policy over an existing file: $rc $out"
"$bin" export-policy --run "$work/run" --out "$work/pm.policy" --force > /dev/null 2>&1 || bad "export-policy --force"
printf 'not a policy' > "$work/junk.policy"
out=$("$bin" evaluate --run "$work/run" --policy "$work/junk.policy" 2>&1); rc=$?
{ [ $rc -eq 3 ] && grep -q "junk.policy: truncated\|junk.policy: neither a lans policy file" <<< "$out"; } &&
  ok "a file that is no policy is refused naming it ($rc)" || bad "evaluate --policy junk: $rc $out"

# 3. The read flags are the log's read steps: step k (from 0) closes (k*0.02, (k+1)*0.02] s.
"$py" - "$work/sim.csv" "$rd/reads.csv" <<'EOF' && ok "reads.csv = the log's read steps" || bad "reads.csv differs from the log's read steps"
import sys
period = 20_000_000
def ns(text):
    whole, _, frac = text.partition(".")
    return int(whole) * 10**9 + int((frac + "000000000")[:9])
read = {}
for line in open(sys.argv[1]).read().splitlines()[1:]:
    ch, t = line.split(",")[:2]
    read.setdefault(ch, set()).add(-(-ns(t) // period) - 1)
rows = open(sys.argv[2]).read().splitlines()
assert rows[0] == "step,t,read_0,read_1", rows[0]
assert len(rows) == 101, len(rows)
for row in rows[1:]:
    f = row.split(",")
    k = int(f[0])
    assert ns(f[1]) == (k + 1) * period, row
    for i, flag in enumerate(f[2:]):
        assert flag == ("1" if k in read[str(i)] else "0"), (row, i)
EOF

# 4. Without --steps: up to the step of the last reading (101 steps; o_100 too), the first 100 the same;
# a second replay is byte-identical (same log, same numbers).
"$bin" replay-log --run "$work/run" --log "$work/sim.csv" --period 0.02 --out "$work/all" > /dev/null 2>&1 || bad "replay --out all"
"$bin" replay-log --run "$work/run" --log "$work/sim.csv" --period 0.02 --out "$work/again" > /dev/null 2>&1 || bad "replay --out again"
[ "$(wc -l < "$work/all/actions.csv")" -eq 102 ] || bad "all/actions.csv: $(wc -l < "$work/all/actions.csv") lines, expected 102"
cmp -s <(head -101 "$work/all/actions.csv") "$rd/evaluate_actions.csv" && ok "the full replay starts with evaluate's 100 actions" ||
  bad "the full replay's first 100 actions differ"
cmp -s "$work/all/actions.csv" "$work/again/actions.csv" && cmp -s "$work/all/reads.csv" "$work/again/reads.csv" &&
  ok "replay is deterministic" || bad "two replays of one log differ"

# 5. The same readings under other names, mapped with --channels (channel 0 split over two log channels
# and merged back), and stamped at the Unix epoch: the same actions.
"$py" - "$work/sim.csv" "$work" <<'EOF'
import sys
lines = open(sys.argv[1]).read().splitlines()
names, epoch, n0 = {"0": "enc", "1": "cam"}, [lines[0]], 0
for line in lines[1:]:
    ch, t, *v = line.split(",")
    whole, frac = t.split(".")
    new = names[ch]
    if ch == "0":
        new, n0 = f"enc_{'ab'[n0 % 2]}", n0 + 1
    epoch.append(",".join([new, f"{int(whole) + 1700000000}.{frac}"] + v))
open(f"{sys.argv[2]}/renamed.csv", "w").write("\n".join(epoch) + "\n")
EOF
if "$bin" replay-log --run "$work/run" --log "$work/renamed.csv" --period 0.02 --channels 'enc_*=0,cam=1' --steps 100 \
    --out "$work/renamed" > "$work/renamed.out" 2>&1; then
  cmp -s <(cut -d, -f1,3- "$work/renamed/actions.csv") <(cut -d, -f1,3- "$rd/evaluate_actions.csv") &&
    ok "mapped, merged and epoch-stamped: the same actions" || bad "the renamed log gives other actions"
  grep -q "^1700000000.020000000" <(cut -d, -f2 "$work/renamed/actions.csv" | sed -n 2p) ||
    bad "renamed actions.csv's first t is not 1700000000.02: $(sed -n 2p "$work/renamed/actions.csv")"
  grep -q "enc_a, enc_b" "$work/renamed.out" || bad "the table does not list the merged log channels: $(cat "$work/renamed.out")"
else
  bad "replay of the renamed log: $(cat "$work/renamed.out")"
fi

# 6. Existing outputs are refused without --force, and left as they were; --force replaces them.
before=$(sha256sum "$rd/actions.csv" "$rd/reads.csv")
out=$("$bin" replay-log --run "$work/run" --log "$work/sim.csv" --period 0.02 2>&1); rc=$?
{ [ $rc -eq 2 ] && grep -q "actions.csv exists; pass --force" <<< "$out"; } && ok "existing outputs refused ($rc)" ||
  bad "existing outputs: status $rc: $out"
[ "$before" = "$(sha256sum "$rd/actions.csv" "$rd/reads.csv")" ] || bad "a refused replay changed its outputs"
out=$("$bin" replay-log --run "$work/run" --log "$work/sim.csv" --period 0.02 --simulate 2>&1); rc=$?
{ [ $rc -eq 2 ] && grep -q "sim.csv exists; pass --force" <<< "$out"; } || bad "--simulate over an existing log: $rc $out"
"$bin" replay-log --run "$work/run" --log "$work/sim.csv" --period 0.02 --force > /dev/null 2>&1 &&
  [ "$(wc -l < "$rd/actions.csv")" -eq 102 ] && ok "--force replaces them" || bad "--force did not replace the outputs"

# 7. Bad input: status 2, the value named, no output directory.
expect_bad() {  # expect_bad <pattern> <log text> [args...]
  local pattern=$1 text=$2
  shift 2
  printf '%b' "$text" > "$work/bad.csv"
  rm -rf "$work/badout"
  out=$("$bin" replay-log --run "$work/run" --log "$work/bad.csv" --period "${period:-0.02}" --out "$work/badout" "$@" 2>&1)
  rc=$?
  if [ $rc -ne 2 ]; then bad "status $rc (expected 2) for '$pattern': $out"; return; fi
  if ! grep -qF -- "$pattern" <<< "$out"; then bad "message lacks '$pattern': $out"; return; fi
  [ -e "$work/badout" ] && bad "output written for bad input ($pattern)"
  echo "ok (2): $(head -c 170 <<< "$out")"
}
good='channel,timestamp,v0,v1\n0,0.01,0.5,-0.1\n1,0.01,0.3,nan\n0,0.03,0.6,0.2\n'
expect_bad 'bad.csv:3: value 1 of channel "0" = nan is not finite' 'channel,timestamp,v0,v1\n0,0.01,0.5,0\n0,0.03,nan,0\n1,0.01,0.3,0\n'
expect_bad 'bad.csv:2: value 2 of channel "1" = 0.5 is not padding' 'channel,timestamp,v0,v1\n1,0.01,0.3,0.5\n0,0.01,0.5,0\n'
expect_bad 'bad.csv:5: channel = "cam" is not a channel of the task; its channels: 0, 1' "${good}cam,0.02,1,0\n"
expect_bad 'bad.csv:4: channel = "7" is not a channel' 'channel,timestamp,v0,v1\n0,0.01,0.5,0\n1,0.01,0.3,0\n7,0.02,1,0\n'
expect_bad 'bad.csv:2: channel = "imu" is unknown: it matches none of the patterns enc*, cam' \
  'channel,timestamp,v0,v1\nimu,0.01,0.5,0\n' --channels 'enc*=0,cam=1'
expect_bad 'the log has no value columns' 'channel,timestamp\n0,0.01\n1,0.01\n'
expect_bad 'channel "0" has 2 values, the log only 1 value column(s)' 'channel,timestamp,v0\n0,0.01,0.5\n1,0.01,0.3\n'
expect_bad 'channel "1" of the task receives no reading' 'channel,timestamp,v0,v1\n0,0.01,0.5,0\n'
expect_bad 'bad.csv:3: timestamp of channel "0" = 0.005000000 s is earlier' 'channel,timestamp,v0,v1\n0,0.01,0.5,0\n0,0.005,0.5,0\n'
expect_bad 'bad.csv:3: number of fields = 3' 'channel,timestamp,v0,v1\n0,0.01,0.5,0\n1,0.01,0.3\n'
period=0 expect_bad '--period = 0 must be positive' "$good"
period=fast expect_bad '--period = "fast" is not a decimal number' "$good"
expect_bad '--steps = "0" must be a whole number of at least 1' "$good" --steps 0
expect_bad '--steps = "ten" must be a whole number' "$good" --steps ten
expect_bad '--time-unit = ms must be auto, s or ns' "$good" --time-unit ms
expect_bad 'is at or after the log'"'"'s last reading' "$good" --start 5
expect_bad '--seed = "-1" must be a whole number' "$good" --simulate --seed -1 --force
out=$("$bin" replay-log --run "$work/none" --log "$work/sim.csv" --period 0.02 2>&1); rc=$?
{ [ $rc -eq 2 ] && grep -q 'none" is not a directory' <<< "$out"; } && ok "missing run ($rc)" || bad "missing run: $rc $out"
mkdir -p "$work/empty"
out=$("$bin" replay-log --run "$work/empty" --log "$work/sim.csv" --period 0.02 2>&1); rc=$?
{ [ $rc -eq 2 ] && grep -q 'has no config.txt' <<< "$out"; } && ok "run without config.txt ($rc)" || bad "no config: $rc $out"
cp "$work/run/config.txt" "$work/empty/"
out=$("$bin" replay-log --run "$work/empty" --log "$work/sim.csv" --period 0.02 2>&1); rc=$?
{ [ $rc -eq 2 ] && grep -q 'has no checkpoint' <<< "$out"; } && ok "run without checkpoint ($rc)" || bad "no checkpoint: $rc $out"
[ "$(ls "$work/empty")" = "config.txt" ] || bad "a refused replay wrote into the run directory: $(ls "$work/empty")"
# A damaged checkpoint (a byte in the middle, inside the agent's record): lans-train's status 3, the file
# named, nothing written.
cp -a "$work/run" "$work/damaged" && rm -rf "$work/damaged/replay-sim"
size=$(stat -c %s "$work/damaged/checkpoint/state.bin")
printf 'X' | dd of="$work/damaged/checkpoint/state.bin" bs=1 seek=$((size / 2)) conv=notrunc 2> /dev/null
out=$("$bin" replay-log --run "$work/damaged" --log "$work/sim.csv" --period 0.02 2>&1); rc=$?
{ [ $rc -eq 3 ] && grep -q 'state.bin' <<< "$out"; } && ok "damaged checkpoint refused ($rc)" || bad "damaged checkpoint: $rc $out"
[ -e "$work/damaged/replay-sim" ] && bad "output written for a damaged checkpoint"

[ $fail -eq 0 ] && echo "program_replay_log: all passed"
exit $fail
