"""The Slurm backend: one sbatch array script, one array task per unfinished cell.

Each array task runs its cell's remaining lans-train steps (train, evaluate, diagnose), with the same
logs, staging and failure records as the local backend (see cellrun). lans-train resumes from the
cell's checkpoint, so a requeued or preempted task continues where it stopped. SIGTERM (scancel,
preemption) is passed on to lans-train, which checkpoints and exits with status 75 ("stopped cleanly,
resume later"); with `grace` > 0, Slurm sends USR1 that many seconds before the time limit, and the task
then stops lans-train the same way and requeues itself. Slurm's own output of each array task goes to
ROOT/.lans-sweep/slurm/<job name>-<job id>_<index>.out, which starts with the cell's name.
"""

from __future__ import annotations

import datetime
import pathlib
import shlex
import subprocess

from . import cellrun
from .sweepfile import Sweep

TEMPLATE = r"""#!/bin/bash
@@SBATCH@@
# Written by lans-sweep from @@FILE@@ on @@DATE@@: @@COUNT@@ unfinished cell(s) of @@ROOT@@.
# Array task i runs cell i's remaining lans-train steps; a requeued task resumes from its checkpoint.
set -u
LANS_TRAIN=@@LANS_TRAIN@@
STATE=@@STATE@@
i=${SLURM_ARRAY_TASK_ID:?this script is an sbatch array job}
case "$i" in
@@CASES@@
  *) echo "lans-sweep: array index $i has no cell" >&2; exit 2 ;;
esac
echo "lans-sweep: cell $name (array task $i of job ${SLURM_ARRAY_JOB_ID:-?}) on $(hostname), $(date -Is)"

child=0 signalled=0 requeue=0 failed=0
stop_child() { signalled=1; if [ "$child" -gt 0 ]; then kill -TERM "$child" 2>/dev/null; fi; }
trap 'requeue=1; stop_child' USR1
trap 'stop_child' TERM INT

LOGS=(lans-train.stdout.log lans-train.stderr.log)
staged() { echo "$STATE/staging/$name.${1}.log"; }
merge_staged() {  # staged logs into the cell once lans-train has made it
  [ -e "$dir/config.txt" ] || return 0
  local k
  for k in 0 1; do
    local s; s=$(staged "$(echo "${LOGS[$k]}" | cut -d. -f2)")
    if [ -e "$s" ]; then cat "$s" >>"$dir/${LOGS[$k]}" && rm -f "$s"; fi
  done
}
clear_unresumable() {  # a run that died before its first checkpoint: start it again
  [ -d "$dir" ] && [ ! -e "$dir/checkpoint/state.bin" ] || return 0
  local f k
  for f in "$dir"/* "$dir"/.[!.]*; do
    [ -e "$f" ] || continue
    case "${f##*/}" in
      config.txt|metrics.csv|config.txt.tmp|metrics.csv.tmp|checkpoint|lans-train.stdout.log|lans-train.stderr.log) ;;
      *) echo "lans-sweep: $dir has no checkpoint/state.bin but holds ${f##*/}; move it away" >&2; return 1 ;;
    esac
  done
  mkdir -p "$(dirname "$(staged stdout)")"
  for k in 0 1; do
    if [ -e "$dir/${LOGS[$k]}" ]; then
      cat "$dir/${LOGS[$k]}" >>"$(staged "$(echo "${LOGS[$k]}" | cut -d. -f2)")"
    fi
  done
  rm -rf "$dir/config.txt" "$dir/metrics.csv" "$dir/config.txt.tmp" "$dir/metrics.csv.tmp" "$dir/checkpoint" \
    "$dir/${LOGS[0]}" "$dir/${LOGS[1]}"
}
fail() {  # step status log
  mkdir -p "$(dirname "$STATE/failed/$name")"
  local msg
  msg=$(grep '^lans-train: .*error' "$3" 2>/dev/null | tail -n 1 | sed 's/^lans-train: //')
  printf 'step %s\nexit %s\nlog %s\n' "$1" "$2" "$3" >"$STATE/failed/$name.$1.txt"
  [ -z "$msg" ] || printf 'message %s\n' "$msg" >>"$STATE/failed/$name.$1.txt"
  # 74: a storage failure (full disk, I/O error). Not requeued: it would fail again until the storage is
  # fixed; the checkpoint is intact and a resubmission resumes it.
  if [ "$2" = 74 ]; then msg="a storage failure, not requeued: fix the storage and resubmit to resume; $msg"; fi
  echo "lans-sweep: $name $1 failed with exit status $2${msg:+ ($msg)}; log $3" >&2
  failed=1
  [ "$1" != train ] || exit 1
}
run_step() {  # step args...
  local step=$1 out err fresh=0 status
  shift
  if [ "$step" = train ] && [ ! -e "$dir/checkpoint/state.bin" ]; then
    clear_unresumable || fail "$step" 2 "${SLURM_JOB_ID:-?} output in $STATE/slurm"
    fresh=1 out=$(staged stdout) err=$(staged stderr)
  else
    merge_staged
    out=$dir/${LOGS[0]} err=$dir/${LOGS[1]}
  fi
  mkdir -p "$(dirname "$out")"
  local header="==== $(date -Iseconds) $step (slurm job ${SLURM_JOB_ID:-?}): $LANS_TRAIN $*"
  echo "$header" >>"$out"; echo "$header" >>"$err"
  "$LANS_TRAIN" "$@" >>"$out" 2>>"$err" </dev/null &
  child=$!
  while :; do  # wait returns early when a trapped signal arrives; the child may still run
    wait "$child"; status=$?
    kill -0 "$child" 2>/dev/null || break
  done
  child=0
  if [ "$fresh" = 1 ]; then merge_staged; [ -e "$dir/config.txt" ] && err=$dir/${LOGS[1]}; fi
  if [ "$signalled" = 1 ] || [ "$status" = 75 ]; then
    echo "lans-sweep: $name $step stopped (exit $status); it resumes from its checkpoint"
    if [ "$requeue" = 1 ]; then
      scontrol requeue "${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
    fi
    exit 75
  fi
  if [ "$status" = 0 ]; then rm -f "$STATE/failed/$name.$step.txt"; else fail "$step" "$status" "$err"; fi
}

[ -e "$dir/checkpoint/state.bin" ] && merge_staged
for step in "${steps[@]}"; do
  case "$step" in
    train) run_step train "${train[@]}" ;;
    evaluate) [ -e "$dir/robustness.csv" ] || run_step evaluate "${evaluate[@]}" ;;
    diagnose) [ -e "$dir/diagnostics.txt" ] || run_step diagnose "${diagnose[@]}" ;;
  esac
done
[ "$failed" = 0 ] || exit 1
echo "lans-sweep: $name complete, $(date -Is)"
"""


def _array(values) -> str:
    return "(" + " ".join(shlex.quote(str(v)) for v in values) + ")"


def script(sweep: Sweep, lans_train: str, todo: list) -> str:
    """The sbatch array script of `todo`, a list of (cell, pending steps), with absolute paths."""
    s = sweep.slurm
    state = cellrun.state_dir(sweep).resolve()
    lines = [f"#SBATCH --job-name=lans-{sweep.name}",
             f"#SBATCH --array=0-{len(todo) - 1}%{s.max_parallel}",
             f"#SBATCH --cpus-per-task={s.cpus_per_task}",
             f"#SBATCH --time={s.time}",
             f"#SBATCH --output={state}/slurm/%x-%A_%a.out",
             "#SBATCH --open-mode=append",
             "#SBATCH --requeue"]
    if s.grace > 0:
        lines.append(f"#SBATCH --signal=B:USR1@{s.grace}")
    if s.partition:
        lines.append(f"#SBATCH --partition={s.partition}")
    lines += [f"#SBATCH {x}" for x in s.sbatch]
    cases = []
    for i, (cell, steps) in enumerate(todo):
        absolute = cell.__class__(cell.task, cell.method, cell.seed, cell.dir.resolve(),
                                  tuple(str(cell.dir.resolve()) if a == str(cell.dir) else a
                                        for a in cell.train_args))
        body = [f"name={shlex.quote(cell.name)}", f"dir={shlex.quote(str(absolute.dir))}",
                f"steps={_array(steps)}",
                f"train={_array(cellrun.step_args(sweep, absolute, 'train'))}"]
        if sweep.evaluate:
            body.append(f"evaluate={_array(sweep.evaluate.args(absolute.dir))}")
        if sweep.diagnose:
            body.append(f"diagnose={_array(sweep.diagnose.args(absolute.dir))}")
        cases.append(f"  {i})\n    " + "\n    ".join(body) + " ;;")
    text = TEMPLATE
    for key, value in {"SBATCH": "\n".join(lines), "FILE": str(sweep.path.resolve()),
                       "DATE": datetime.datetime.now().isoformat(timespec="seconds"),
                       "COUNT": str(len(todo)), "ROOT": str(sweep.root.resolve()),
                       "LANS_TRAIN": shlex.quote(str(pathlib.Path(lans_train).resolve())),
                       "STATE": shlex.quote(str(state)), "CASES": "\n".join(cases)}.items():
        text = text.replace(f"@@{key}@@", value)
    return text


def submit(sweep: Sweep, lans_train: str, dry_run: bool, out) -> int:
    """Writes the array script of the unfinished cells and submits it (or prints it with dry_run).
    Cells finished in the sweep's `results` are left out; a conflicting copy there refuses (status 2).
    Copying finished cells into `results` is `lans-sweep collect` (or the next `run`)."""
    if cellrun.refuse_conflicts(sweep, out):
        return 2
    if sweep.results is not None and not dry_run:
        from . import local
        local.collect_all(sweep, out)
    todo = [(c, s) for c in sweep.cells if (s := cellrun.pending_steps(sweep, c, lans_train=lans_train))]
    if not todo:
        print(f"lans-sweep: all {len(sweep.cells)} cells of {sweep.path} are complete; nothing to submit",
              file=out)
        return 0
    text = script(sweep, lans_train, todo)
    if dry_run:
        print(text, end="")
        return 0
    state = cellrun.state_dir(sweep)
    (state / "slurm").mkdir(parents=True, exist_ok=True)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = state / "slurm" / f"{sweep.name}-{stamp}.sbatch"
    path.write_text(text)
    path.chmod(0o755)
    try:
        done = subprocess.run(["sbatch", "--parsable", str(path)], capture_output=True, text=True)
    except OSError as e:
        print(f"lans-sweep: cannot run sbatch ({e.strerror}); the script is {path}", file=out)
        return 1
    if done.returncode != 0:
        print(f"lans-sweep: sbatch {path} failed (exit {done.returncode}): {done.stderr.strip()}", file=out)
        return 1
    job = done.stdout.strip().split(";")[0]
    (state / "slurm" / "last-job").write_text(job + "\n")
    print(f"lans-sweep: submitted {len(todo)} cell(s) as array job {job} ({path})", file=out)
    print(job)
    return 0
