#!/usr/bin/env bash
# The deploy example end to end, short (--quick, about 30 s in all): the sensor log has each thread's
# readings at its rate, the fitted rates lie near the requested ones and are those lans-train
# fit-renewal measures on the same log, the live run refuses and loses no reading and acts at every
# tick, and a policy saved with --save (a policy file) runs again with --run.
#   check_deploy.sh DEPLOY LANS_TRAIN WORK_DIR
set -uo pipefail
deploy=$1
train=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
fail=0
py=/usr/bin/python3
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }

if ! "$deploy" --quick --out "$work/out" --save "$work/pm.policy" > "$work/run1.out" 2>&1; then
  echo "FAIL: deploy --quick: $(tail -5 "$work/run1.out")"
  exit 1
fi
cat "$work/run1.out"

# The log: a header, then each channel at its requested rate over the 8 s (goal: blind 4-6 s).
"$py" - "$work/out/sensors.csv" <<'EOF' && ok "sensors.csv holds every thread's readings at its rate" || bad "sensors.csv"
import collections, sys
lines = open(sys.argv[1]).read().splitlines()
assert lines[0] == "channel,timestamp_ns,value", lines[0]
count, last = collections.Counter(), {}
for line in lines[1:]:
    ch, t, v = line.split(",")
    t, v = int(t), float(v)
    assert t >= last.get(ch, 0), line  # each channel in time order
    last[ch] = t
    count[ch] += 1
    if ch == "goal":
        assert not (4e9 <= t < 6e9), line  # the camera is blind then
want = {"x": 100 * 8, "v": 30 * 8, "goal": 5 * 6}
for ch, n in want.items():
    assert abs(count[ch] - n) <= 0.1 * n + 2, (ch, count[ch], n)
EOF

# The fitted rates: near the requested ones, and the same as lans-train fit-renewal's on the same log.
rates=$(awk '$1 ~ /^(x|v|goal)$/ && $7 ~ /^\[/ {print $1, $5, $6}' "$work/run1.out")
[ "$(wc -l <<< "$rates")" -eq 3 ] || bad "the fit table has not 3 channel rows: $rates"
while read -r ch requested fitted; do
  "$py" -c "import sys; r, f = map(float, sys.argv[1:]); sys.exit(0 if abs(f - r) <= 0.08 * r + 0.01 else 1)" \
    "$requested" "$fitted" && ok "$ch: fitted lambda $fitted, requested $requested" ||
    bad "$ch: fitted lambda $fitted far from the requested $requested"
done <<< "$rates"
if "$train" fit-renewal --log "$work/out/sensors.csv" --period 0.02 > "$work/fit.out" 2>&1; then
  while read -r ch requested fitted; do
    theirs=$(awk -v c="$ch" '$1 == c && NF >= 9 {print $6; exit}' "$work/fit.out")
    "$py" -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(0 if abs(a - b) <= 6e-5 else 1)" "$fitted" "$theirs" &&
      ok "$ch: lans-train fit-renewal measures the same lambda ($theirs)" ||
      bad "$ch: the example fitted $fitted, lans-train fit-renewal $theirs"
  done <<< "$rates"
else
  bad "lans-train fit-renewal on the example's log: $(cat "$work/fit.out")"
fi

# The live run: every tick acted (2 episodes of 100), no reading refused or overwritten, the returns
# and latencies printed as numbers.
grep -q "over 200 ticks" "$work/run1.out" && ok "200 acting ticks" || bad "expected 200 acting ticks"
live=$(awk '$1 ~ /^(x|v|goal)$/ && NF == 9 {print $1, $8, $9}' "$work/run1.out")
[ "$(wc -l <<< "$live")" -eq 3 ] || bad "the live table has not 3 channel rows: $live"
while read -r ch overwritten refused; do
  [ "$overwritten" = 0 ] && [ "$refused" = 0 ] || bad "$ch: $overwritten overwritten, $refused refused"
done <<< "$live"
grep -Eq "return: live -?[0-9.]+ .* simulated on the fitted AMDP -?[0-9.]+" "$work/run1.out" &&
  ok "live and simulated returns printed" || bad "no return line"
grep -Eq "tick \+ act: p50 [0-9.]+ us, p99 [0-9.]+ us" "$work/run1.out" && ok "latency percentiles printed" ||
  bad "no latency line"
# --save wrote a policy file that says what it is: the point mass's layout, its action box, its source.
if "$train" export-policy --help > /dev/null 2>&1 && [ -f "$work/pm.policy" ]; then
  head -c 8 "$work/pm.policy" | grep -q "LANSPOLI" && ok "--save wrote a policy file" || bad "--save: not a policy file"
else
  bad "--save wrote no policy file"
fi

# The saved policy again, with --run (no training), and a --save that would overwrite is refused.
if "$deploy" --quick --measure 5 --episodes 1 --run "$work/pm.policy" --out "$work/out2" > "$work/run2.out" 2>&1; then
  grep -q "policy loaded from $work/pm.policy" "$work/run2.out" && ! grep -q "training LANS" "$work/run2.out" &&
    grep -q "over 100 ticks" "$work/run2.out" && ok "--run: the saved policy runs live" ||
    bad "--run output: $(cat "$work/run2.out")"
else
  bad "deploy --run: $(tail -5 "$work/run2.out")"
fi
out=$("$deploy" --quick --save "$work/pm.policy" --out "$work/out3" 2>&1); rc=$?
{ [ $rc -eq 2 ] && grep -q "refusing to overwrite" <<< "$out"; } && ok "--save over a policy file refused ($rc)" ||
  bad "--save over a policy file: $rc $out"
[ -e "$work/out3" ] && bad "a refused run wrote its log"

[ $fail -eq 0 ] && echo "check_deploy: all passed"
exit $fail
