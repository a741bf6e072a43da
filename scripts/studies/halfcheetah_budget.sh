#!/usr/bin/env bash
# The paper's budget on async HalfCheetah (scripts/studies/halfcheetah_budget.toml): LANS and GRU+SAC,
# seeds 1-3, 1,536 rollouts each, run one cell at a time on every core with the one pinned lans-train of
# results/halfcheetah-budget/binary.txt. Finished cells are copied into results/halfcheetah-budget/runs
# (commit them) and the report there is redrawn. The same command resumes on this machine (checkpoints
# in the runs root) or on a new one with only the repository (committed cells are not run again;
# unfinished ones start afresh). SIGTERM stops it cleanly (the running cell checkpoints, exit 75).
#   bash scripts/studies/halfcheetah_budget.sh [RUNS_ROOT]   (default ../runs-halfcheetah-budget)
# Environment: LANS_BUDGET_WORKTREE (where the pinned commit is checked out, default ../lans-budget).
# Exit status: lans-sweep's (0 all cells done, 75 interrupted), or 3 when this CPU cannot run the pinned
# binary, 2 when the pin or the runs root disagree with it.
set -euo pipefail

# One function, which bash reads whole before running it: an edit of this file while the study runs
# cannot change what the running copy does next.
main() {
  cd "$(dirname "$0")/../.."
  root=${1:-../runs-halfcheetah-budget}
  pin_file=results/halfcheetah-budget/binary.txt
  features=$(sed -n 's/^cpu_features //p' "$pin_file")
  [ -n "$features" ] || { echo "halfcheetah_budget.sh: $pin_file names no cpu_features" >&2; exit 2; }

  # The pinned binary's numbers depend on its instruction set: a CPU without one of its features cannot
  # run it, and no other build may finish a cell it started.
  missing=""
  for f in $features; do
    grep -qw "$f" /proc/cpuinfo || missing="$missing $f"
  done
  if [ -n "$missing" ]; then
    echo "halfcheetah_budget.sh: this CPU lacks$missing, which the study's pinned lans-train ($pin_file) needs;" >&2
    echo "  the study's cells can only run on a CPU with: $features" >&2
    exit 3
  fi
  mkdir -p "$root"
  if [ -e "$root/binary.txt" ] && ! cmp -s "$root/binary.txt" "$pin_file"; then
    echo "halfcheetah_budget.sh: $root holds cells of another binary ($root/binary.txt differs from $pin_file)" >&2
    exit 2
  fi
  cp "$pin_file" "$root/binary.txt"

  train=$(bash scripts/studies/pinned_lans_train.sh "$pin_file" "${LANS_BUDGET_WORKTREE:-../lans-budget}" build-budget)

  export OMP_WAIT_POLICY=passive
  status=0
  scripts/lans-sweep run scripts/studies/halfcheetah_budget.toml --lans-train "$train" --root "$root" \
    --parallel 1 || status=$?
  if [ -d results/halfcheetah-budget/runs ]; then
    scripts/lans-report --study scripts/studies/halfcheetah_budget.toml --out results/halfcheetah-budget || true
  fi
  exit "$status"
}

main "$@"
