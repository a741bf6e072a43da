#!/usr/bin/env bash
# lans-train fit-renewal end to end: a log generated here from known laws is fitted, the
# --renewal string it writes reads back to the rates measured from the log independently (here, in
# Python), lans-train trains with the string as it stands, and every bad log exits 2 naming the file
# and line with nothing written.
set -uo pipefail
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
fail=0
py=/usr/bin/python3

# Three topics, 10 ms control period, timestamps jittered inside their steps (1-2 readings per step):
# imu from the paper's capped Gamma(1,1) cap 4, joint_a and joint_b with intervals uniform on {2,3,4}.
# Also writes, for each topic and for joint_* merged, the read steps' sample rate (intervals / their
# sum), which is what fit-renewal's lambda must be.
"$py" - "$work" <<'EOF'
import json, math, random, sys
work = sys.argv[1]
random.seed(18)
period, t0 = 10_000_000, 1_700_000_000 * 1_000_000_000
draws = {"imu": lambda: 1 + min(4, max(1, math.ceil(random.gammavariate(1.0, 1.0)))),
         "joint_a": lambda: random.choice([2, 3, 4]), "joint_b": lambda: random.choice([2, 3, 4])}
rows, steps = [], {}
for name, draw in draws.items():
    k, steps[name] = 1, []
    for _ in range(2000):
        steps[name].append(k)
        for _ in range(random.randint(1, 2)):
            rows.append((name, t0 + (k - 1) * period + random.randint(1, period)))
        k += draw()
rows.sort(key=lambda r: r[1])
with open(f"{work}/log.csv", "w") as f:
    f.write("channel,timestamp_ns,value\n")
    f.writelines(f"{n},{t},0.5\n" for n, t in rows)
with open(f"{work}/imu.csv", "w") as f:
    f.write("channel,timestamp\n")
    f.writelines(f"{n},{t // 10**9}.{t % 10**9:09d}\n" for n, t in rows if n == "imu")
def rate(s):
    return (len(s) - 1) / (s[-1] - s[0])
joint = sorted(set(steps["joint_a"]) | set(steps["joint_b"]))
json.dump({"imu": rate(steps["imu"]), "joint_a": rate(steps["joint_a"]), "joint_b": rate(steps["joint_b"]),
           "joint": rate(joint)}, open(f"{work}/rates.json", "w"))
EOF

# The rates of a spec's processes, for the empirical and periodic laws (exact sums), by channel name.
spec_rates() {
  "$py" - "$1" <<'EOF'
import json, re, sys
spec, out = open(sys.argv[1]).read().strip(), {}
for entry in spec.split(";"):
    name, _, proc = entry.rpartition("=")
    m = re.fullmatch(r"empirical\((.*)\)", proc)
    if m:
        p = [float(v) for v in m.group(1).split(",")]
        out[name] = 1.0 / sum((k + 1) * q for k, q in enumerate(p))
    elif (m := re.fullmatch(r"periodic\((\d+)\)", proc)):
        out[name] = 1.0 / int(m.group(1))
    else:
        out[name] = None
print(json.dumps(out))
EOF
}
close() {  # close <a> <b> <relative tolerance>
  "$py" -c "import sys; a, b, t = map(float, sys.argv[1:]); sys.exit(0 if abs(a - b) <= t * abs(b) else 1)" "$@"
}

# lans-train --env point-mass trains one rollout with the --renewal string $1 as printed (in $work/$2).
trains_with() {
  if "$bin" --env point-mass --renewal "$1" --rollouts 1 --grad-steps 1 --set eval_every=1 --set eval_episodes=1 \
      --out "$work/$2" --quiet > "$work/$2.out" 2>&1; then
    grep -qF "renewal = $1" "$work/$2/config.txt" && echo "ok: lans-train --env point-mass trains with $1" ||
      { echo "FAIL: $2/config.txt lacks renewal = $1"; fail=1; }
  else
    echo "FAIL: lans-train refused --renewal $1: $(tail -3 "$work/$2.out")"; fail=1
  fi
}

# 1. Every topic as its own channel, empirical laws: the string's rates are the log's sample rates.
if "$bin" fit-renewal --log "$work/log.csv" --period 0.01 --law empirical --out "$work/r1.txt" > "$work/r1.out" 2>&1; then
  rates=$(spec_rates "$work/r1.txt")
  for ch in imu joint_a joint_b; do
    got=$("$py" -c "import json, sys; print(json.loads(sys.argv[1])['$ch'])" "$rates")
    want=$("$py" -c "import json; print(json.load(open('$work/rates.json'))['$ch'])")
    if close "$got" "$want" 1e-12; then echo "ok: $ch empirical rate $got = log's $want"; else
      echo "FAIL: $ch: string's rate $got, log's $want"; fail=1; fi
    # The table's lambda (5 decimals) is the same rate.
    shown=$(awk -v c="$ch" '$1 == c && NF >= 9 {print $6; exit}' "$work/r1.out")
    close "$shown" "$want" 2e-5 || { echo "FAIL: $ch: table shows lambda $shown, log's $want"; fail=1; }
  done
  # Collapsed readings: one reading in two steps is doubled, so about a third of the readings collapse.
  grep -q "omega = " "$work/r1.out" || { echo "FAIL: no omega line"; fail=1; }
else
  echo "FAIL: fit-renewal on the generated log: $(cat "$work/r1.out")"; fail=1
fi

# 2. One channel, best law, --env point-mass: lans-train trains with the string as it stands.
if "$bin" fit-renewal --log "$work/imu.csv" --period 0.01 --env point-mass --out "$work/r2.txt" > "$work/r2.out" 2>&1; then
  spec=$(cat "$work/r2.txt")
  case "$spec" in gamma\(*) echo "ok: imu (paper's law) written as $spec" ;;
    *) echo "FAIL: imu drawn from the paper's Gamma but written as $spec"; fail=1 ;; esac
  trains_with "$spec" run
else
  echo "FAIL: fit-renewal on imu.csv: $(cat "$work/r2.out")"; fail=1
fi

# 2b. Two log channels mapped onto the point mass's two channels by index: the string names each by its
# index, reads back to both fitted rates, and lans-train trains with it as printed.
if "$bin" fit-renewal --log "$work/log.csv" --period 0.01 --channels 'imu=0,joint_*=1' --env point-mass \
    --law empirical --out "$work/r2b.txt" > "$work/r2b.out" 2>&1; then
  spec=$(cat "$work/r2b.txt")
  rates=$(spec_rates "$work/r2b.txt")
  for pair in 0:imu 1:joint; do
    got=$("$py" -c "import json, sys; print(json.loads(sys.argv[1])['${pair%%:*}'])" "$rates")
    want=$("$py" -c "import json; print(json.load(open('$work/rates.json'))['${pair#*:}'])")
    close "$got" "$want" 1e-12 && echo "ok: point-mass channel ${pair%%:*} rate $got = log's ${pair#*:}" ||
      { echo "FAIL: point-mass channel ${pair%%:*}: string's rate $got, log's $want"; fail=1; }
  done
  grep -q "lans-train --env point-mass reads it back to the fitted rates" "$work/r2b.out" ||
    { echo "FAIL: no point-mass read-back line"; fail=1; }
  trains_with "$spec" run2b
else
  echo "FAIL: fit-renewal --env point-mass on two channels: $(cat "$work/r2b.out")"; fail=1
fi

# 3. A mapping onto a MuJoCo task's channels (when this build has them): the string is read back by
# lans-train's own per-channel parser, and the merged channel's rate is the merged steps' rate. No model
# can be found: the channel names and the parser come from the task's type, no environment is built.
if LANS_MUJOCO_MODEL_DIR="$work/no-models" "$bin" fit-renewal --log "$work/log.csv" --period 0.01 \
    --channels 'imu=1,joint_*=bthigh' --env async-halfcheetah --law empirical --out "$work/r3.txt" \
    > "$work/r3.out" 2>&1; then
  rates=$(spec_rates "$work/r3.txt")
  got=$("$py" -c "import json, sys; print(json.loads(sys.argv[1])['bthigh'])" "$rates")
  want=$("$py" -c "import json; print(json.load(open('$work/rates.json'))['joint'])")
  close "$got" "$want" 1e-12 && echo "ok: joint_* merged into bthigh, rate $got" ||
    { echo "FAIL: merged rate $got, log's $want"; fail=1; }
  grep -q "^rootz=" "$work/r3.txt" && echo "ok: index 1 named rootz" || { echo "FAIL: index 1 not named rootz"; fail=1; }
  grep -q "reads it back to the fitted rates" "$work/r3.out" || { echo "FAIL: no read-back line"; fail=1; }
elif grep -q "built without MuJoCo" "$work/r3.out"; then
  echo "skip: this lans-train has no MuJoCo tasks"
else
  echo "FAIL: fit-renewal with --env async-halfcheetah: $(cat "$work/r3.out")"; fail=1
fi

# 4. Bad logs and options: status 2, the file and line named, no --out file.
expect_bad() {  # expect_bad <pattern> <log text> [extra args...]
  local pattern=$1 text=$2
  shift 2
  printf '%b' "$text" > "$work/bad.csv"
  rm -f "$work/bad.txt"
  out=$("$bin" fit-renewal --log "$work/bad.csv" --period "${period:-0.01}" --out "$work/bad.txt" "$@" 2>&1)
  rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL: status $rc (expected 2) for '$pattern': $out"; fail=1; return; fi
  if ! grep -qF -- "$pattern" <<< "$out"; then echo "FAIL: message lacks '$pattern': $out"; fail=1; return; fi
  [ -e "$work/bad.txt" ] && { echo "FAIL: --out written for a bad log ($pattern)"; fail=1; }
  echo "ok (2): $(head -c 170 <<< "$out")"
}
expect_bad 'bad.csv:4: timestamp of channel "a"' 'channel,timestamp\na,1.0\na,1.02\na,1.01\na,1.05\n'
expect_bad 'bad.csv:3: timestamp = "nan" is not finite' 'channel,timestamp\na,1.0\na,nan\n'
expect_bad 'bad.csv:3: timestamp = "12:30" is not a decimal' 'channel,timestamp\na,1.0\na,12:30\n'
expect_bad 'bad.csv:3: number of fields = 3' 'channel,timestamp\na,1.0\na,1.1,7\n'
expect_bad 'bad.csv:3: channel = "cam" is unknown' 'channel,timestamp\na,1.0\ncam,1.1\n' --channels 'a=x'
expect_bad 'channel = "y" is empty' 'channel,timestamp\na,1.0\na,1.1\n' --channels 'a=x,b*=y'
expect_bad 'bad.csv:2: channel = "" must not be empty' 'channel,timestamp\n,1.0\n'
expect_bad 'the fit needs at least 3' 'channel,timestamp\na,1.0\na,1.1\n'
expect_bad 'channel 0 is an index: pass --env' 'channel,timestamp\na,1.0\na,1.02\na,1.05\nb,1.0\nb,1.02\nb,1.04\n' \
  --channels 'a=0,b=1'

period=0.0 expect_bad '--period = 0.0 must be positive' 'channel,timestamp\na,1.0\n'
period=1e400 expect_bad '--period = "1e400" is out of range' 'channel,timestamp\na,1.0\n'

# 5. An existing --out is refused (status 2, the file untouched) unless --force; an unknown option is a
#    usage error, status 2, as every bad input.
if [ -e "$work/r1.txt" ]; then
  cp "$work/r1.txt" "$work/r1.before"
  out=$("$bin" fit-renewal --log "$work/log.csv" --period 0.02 --law empirical --out "$work/r1.txt" 2>&1)
  rc=$?
  if [ $rc -eq 2 ] && grep -qF -- "--out $work/r1.txt exists; pass --force to overwrite it" <<< "$out" &&
     cmp -s "$work/r1.txt" "$work/r1.before"; then echo "ok (2): existing --out refused"; else
    echo "FAIL: existing --out: status $rc, $out"; fail=1; fi
  if "$bin" fit-renewal --log "$work/log.csv" --period 0.02 --law empirical --out "$work/r1.txt" --force \
       > /dev/null 2>&1 && ! cmp -s "$work/r1.txt" "$work/r1.before"; then echo "ok: --force rewrites --out"; else
    echo "FAIL: --force did not rewrite --out"; fail=1; fi
else
  echo "FAIL: no r1.txt to test --out against"; fail=1
fi
for bad in "fit-renewal --no-such-option" "--no-such-option" "fit-renewal --period"; do
  # shellcheck disable=SC2086  # the words are the arguments
  "$bin" $bad > "$work/usage.out" 2>&1
  rc=$?
  if [ $rc -eq 2 ]; then echo "ok (2): usage error '$bad'"; else
    echo "FAIL: usage error '$bad' exited $rc: $(head -c 200 "$work/usage.out")"; fail=1; fi
done
"$bin" --help > /dev/null 2>&1 || { echo "FAIL: --help did not exit 0"; fail=1; }

# 6. Any period, 1e-12 s to 1e6 s, ends at once: a fit (status 0) or a refusal naming --period (status 2);
#    the cost depends on the readings, never on the period (a hang or a crash fails here).
for p in 1e-12 1e-10 1e-9 1e-7 1e-6 1e-5 1e-4 1e-3 0.01 0.1 1 10 1e3 1e6; do
  start_ns=$(date +%s%N)
  timeout 30 "$bin" fit-renewal --log "$work/log.csv" --period "$p" > "$work/p.out" 2>&1
  rc=$?
  ms=$(( ($(date +%s%N) - start_ns) / 1000000 ))
  if [ $rc -eq 0 ] || { [ $rc -eq 2 ] && grep -qF -- "--period = $p" "$work/p.out"; }; then
    echo "ok ($rc, $ms ms): --period $p: $(grep -m1 -F -- '--period' "$work/p.out" | head -c 150)"
  else
    echo "FAIL: --period $p: status $rc after $ms ms: $(head -c 300 "$work/p.out")"; fail=1
  fi
done

[ $fail -eq 0 ] && echo "program_fit_renewal: all passed"
exit $fail
