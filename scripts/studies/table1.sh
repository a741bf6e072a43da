#!/usr/bin/env bash
# Table 1 on all five asynchronous MuJoCo tasks (scripts/studies/table1.toml): starts or
# resumes the grid with the one pinned lans-train, copies each finished cell into results/table1/runs,
# then redraws results/table1 from the committed metrics alone. The same command resumes on this
# machine (checkpoints in the runs root) or on a new one with only the repository (committed cells are
# not run again; unfinished ones start afresh). SIGTERM stops it cleanly (every running cell
# checkpoints, exit 75). The paper's budget on HalfCheetah has its own script and binary
# (scripts/studies/halfcheetah_budget.sh).
#   bash scripts/studies/table1.sh [RUNS_ROOT]     (default ../runs-table1, beside the repository)
# Environment: LANS_TABLE1_PARALLEL (cells at once, default 2: measured faster than one cell with two
# threads, results/table1/README.md), LANS_TABLE1_WORKTREE (where the pinned commit is checked out,
# default ../lans-table1).
set -euo pipefail

# One function, which bash reads whole before running it: an edit of this file while a grid runs
# cannot change what the running copy does next.
main() {
  cd "$(dirname "$0")/../.."
  root=${1:-../runs-table1}
  pin_file=results/table1/binary.txt
  train=$(bash scripts/studies/pinned_lans_train.sh "$pin_file" "${LANS_TABLE1_WORKTREE:-../lans-table1}" build-table1)

  export OMP_WAIT_POLICY=passive
  status=0
  scripts/lans-sweep run scripts/studies/table1.toml --lans-train "$train" --root "$root" \
    --parallel "${LANS_TABLE1_PARALLEL:-2}" || status=$?
  scripts/lans-report results/table1/runs --out results/table1 --study scripts/studies/table1.toml || true
  exit "$status"
}

main "$@"
