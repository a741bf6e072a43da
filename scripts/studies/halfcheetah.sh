#!/usr/bin/env bash
# The asynchronous HalfCheetah example (results/halfcheetah): LANS, GRU+SAC, DAE and GAUSSNOISE, two
# seeds, 96 rollouts each (scripts/studies/halfcheetah.toml), then LANS and GRU+SAC again with the
# critics' memory rolling through sampled actions (halfcheetah_sampled.toml), then the report. Each run
# is about 12 minutes on 2 cores in the benchmark build; rerunning the same command resumes where it
# stopped (runs checkpoint, finished cells are skipped).
#   bash scripts/studies/halfcheetah.sh LANS_TRAIN RUNS_ROOT
# LANS_TRAIN: a lans-train built with -DLANS_NATIVE=ON -DLANS_OPENMP=ON (MuJoCo on);
# RUNS_ROOT: where the run directories (with their checkpoints) live, outside the repository (a
# relative path is taken from the repository root).
set -euo pipefail
cd "$(dirname "$0")/../.."
train=${1:?lans-train binary}
root=${2:?runs root}
export OMP_WAIT_POLICY=passive
scripts/lans-sweep run scripts/studies/halfcheetah.toml --lans-train "$train" --root "$root/halfcheetah"
scripts/lans-sweep run scripts/studies/halfcheetah_sampled.toml --lans-train "$train" --root "$root/halfcheetah-sampled"
bash scripts/studies/collect.sh "$root/halfcheetah" results/halfcheetah
bash scripts/studies/collect.sh "$root/halfcheetah-sampled" results/halfcheetah-sampled
# The critic-memory comparison (replayed against sampled), from the committed copies alone.
scripts/lans-compare results/halfcheetah/runs results/halfcheetah-sampled/runs --by critic_memory \
  --methods lans,gru_sac --out results/critic-memory
