#!/usr/bin/env bash
# lans-train status on real run directories: fresh -> partial (an extension stopped by --time-limit)
# -> done; restart for a run killed before its first checkpoint; the JSON parses and agrees with the
# text; bad directories exit 2 (3 for an unreadable checkpoint) naming the value, with --json as one
# JSON object too; diagnose writes diagnostics.json with the text's numbers at full precision.
set -uo pipefail
bin=$1
work=$2
py=/usr/bin/python3
rm -rf "$work"
mkdir -p "$work"
fail=0
args=(--env point-mass --method lans --seed 2 --grad-steps 5 --set eval_every=5 --set eval_episodes=2 --quiet)

# field <json file> <python expression over d>: prints the value, or FAIL when the JSON does not parse.
field() { "$py" -c "import json, sys; d = json.load(open(sys.argv[1])); print(($2))" "$1" 2>&1; }
expect() {  # expect <what> <got> <wanted>
  if [ "$2" = "$3" ]; then echo "ok: $1 = $2"; else echo "FAIL: $1 = $2, expected $3"; fail=1; fi
}
status_json() {  # status_json <dir> <out file>: lans-train status --json, its exit status echoed
  "$bin" status --run "$1" --json > "$2" 2> "$2.err"
  echo $?
}

# Bad input: exit 2, the directory named on stderr and in the JSON's error.
rc=$(status_json "$work/absent" "$work/absent.json")
expect "exit status of a missing directory" "$rc" 2
grep -q "lans-train: run directory $work/absent does not exist" "$work/absent.json.err" ||
  { echo "FAIL: missing directory message: $(cat "$work/absent.json.err")"; fail=1; }
expect "JSON error of a missing directory" "$(field "$work/absent.json" 'd["error"], d["exit_status"], d["format"]')" \
  "('run directory $work/absent does not exist', 2, 'lans-status')"
"$bin" status --run "$work/absent" > "$work/absent.txt" 2>&1
expect "exit status of a missing directory (text)" "$?" 2
[ -s "$work/absent.txt" ] && ! grep -q '^{' "$work/absent.txt" || { echo "FAIL: text mode printed JSON"; fail=1; }
mkdir -p "$work/foreign"
echo mine > "$work/foreign/notes.txt"
expect "exit status of a directory of other files" "$(status_json "$work/foreign" "$work/foreign.json")" 2
grep -q "foreign is not empty and holds no checkpoint" "$work/foreign.json.err" ||
  { echo "FAIL: foreign directory message: $(cat "$work/foreign.json.err")"; fail=1; }
[ "$(cat "$work/foreign/notes.txt")" = mine ] || { echo "FAIL: status changed a file"; fail=1; }
"$bin" status > /dev/null 2>&1
expect "exit status without --run" "$?" 2

# fresh: an empty directory.
dir="$work/run"
mkdir -p "$dir"
expect "exit status of an empty directory" "$(status_json "$dir" "$work/s0.json")" 0
expect "empty directory" "$(field "$work/s0.json" 'd["state"], d["rerun"], d["checkpoint"]')" "('fresh', 'fresh', None)"

# done at 1 rollout, then partial: extended to 2 and stopped by a time limit that leaves no room for a
# rollout (the library's stop rule keeps a second in reserve), then done at 2.
"$bin" "${args[@]}" --rollouts 1 --out "$dir" > "$work/train1.log" 2>&1 || { echo "FAIL: training 1 rollout"; exit 1; }
status_json "$dir" "$work/s1.json" > /dev/null
expect "after 1 of 1 rollouts" \
  "$(field "$work/s1.json" 'd["state"], d["rollouts_done"], d["rollouts_planned"], d["checkpoint"]["rollouts"]')" \
  "('done', 1, 1, 1)"
"$bin" "${args[@]}" --rollouts 2 --time-limit 1 --out "$dir" > "$work/train2.log" 2>&1
expect "exit status of the extension stopped by --time-limit" "$?" 75
status_json "$dir" "$work/s2.json" > /dev/null
expect "extended to 2, stopped" \
  "$(field "$work/s2.json" 'd["state"], d["rerun"], d["rollouts_done"], d["rollouts_planned"], d["checkpoint"]["rollouts"], d["checkpoint"]["pending_steps"]')" \
  "('partial', 'resume', 1, 2, 1, 0)"
"$bin" status --run "$dir" > "$work/s2.txt"
grep -q "^$dir: partial (1 of 2 rollouts; rerun the same command to resume)$" "$work/s2.txt" ||
  { echo "FAIL: partial text: $(cat "$work/s2.txt")"; fail=1; }
grep -q "^  checkpoint: rollout 1, gradient step 5, " "$work/s2.txt" || { echo "FAIL: checkpoint line: $(cat "$work/s2.txt")"; fail=1; }
"$bin" "${args[@]}" --rollouts 2 --out "$dir" > "$work/train3.log" 2>&1 || { echo "FAIL: resuming to 2 rollouts"; exit 1; }
status_json "$dir" "$work/s3.json" > /dev/null
rows=$(($(wc -l < "$dir/metrics.csv") - 1))
expect "after 2 of 2 rollouts" \
  "$(field "$work/s3.json" 'd["state"], d["rollouts_done"], d["checkpoint"]["grad_steps"], d["metrics"]["last_rollouts"], d["metrics"]["rows"]')" \
  "('done', 2, 10, 2, $rows)"
expect "result files before evaluate and diagnose" "$(field "$work/s3.json" 'sorted(k for k, v in d["files"].items() if v)')" "[]"

# diagnose writes diagnostics.json beside the text: the same numbers, every digit.
"$bin" diagnose --run "$dir" --what curvature --observations 20 > "$work/diag.log" 2>&1 || { echo "FAIL: diagnose"; fail=1; }
expect "diagnostics.json" "$(field "$dir/diagnostics.json" 'd["format"], d["version"], d["observations"], d["curvature"]["coords"], d["prop2"]')" \
  "('lans-diagnostics', 1, 20, 'values', None)"
text_mean=$(sed -n 's/.*||_F = \([^ ]*\) .*/\1/p' "$dir/diagnostics.txt")
expect "the text's mean is the JSON's to six digits" "$(field "$dir/diagnostics.json" "'%.6g' % d['curvature']['mean']")" "$text_mean"
expect "the JSON's mean has more digits than the text's" \
  "$(field "$dir/diagnostics.json" "len(repr(d['curvature']['mean'])) > len('$text_mean')")" True
status_json "$dir" "$work/s4.json" > /dev/null
expect "result files after diagnose" "$(field "$work/s4.json" 'sorted(k for k, v in d["files"].items() if v)')" \
  "['diagnostics.json', 'diagnostics.txt']"
expect "still done beside the diagnostics" "$(field "$work/s4.json" 'd["state"]')" done

# restart: killed before its first checkpoint (config.txt, the header, a temporary state).
early="$work/early"
mkdir -p "$early/checkpoint"
cp "$dir/config.txt" "$early/"
head -n 1 "$dir/metrics.csv" > "$early/metrics.csv"
echo partial > "$early/checkpoint/state.bin.tmp"
status_json "$early" "$work/s5.json" > /dev/null
expect "killed before its first checkpoint" "$(field "$work/s5.json" 'd["state"], d["rerun"], d["rollouts_planned"]')" \
  "('restart', 'restart', 2)"

# A checkpoint without its config.txt (2), a state file that cannot be read (3).
cp -r "$dir" "$work/orphan"
rm "$work/orphan/config.txt"
expect "exit status of a checkpoint without config.txt" "$(status_json "$work/orphan" "$work/s6.json")" 2
grep -q "orphan holds a checkpoint but no config.txt" "$work/s6.json.err" || { echo "FAIL: orphan message"; fail=1; }
cp -r "$dir" "$work/corrupt"
echo junk > "$work/corrupt/checkpoint/state.bin"
expect "exit status of a damaged state.bin" "$(status_json "$work/corrupt" "$work/s7.json")" 3
grep -q "corrupt/checkpoint/state.bin" "$work/s7.json.err" || { echo "FAIL: damaged state message: $(cat "$work/s7.json.err")"; fail=1; }
expect "JSON of a damaged state.bin" "$(field "$work/s7.json" 'd["exit_status"]')" 3

exit $fail
