#!/usr/bin/env bash
# Synchronous sanity check of the learner: recurrent SAC (method gru_sac) on HalfCheetah with
# every channel read at every step (renewal `always`, omega = 1) for 100k environment steps
# (100 rollouts of 1,000 frames, 128 gradient steps each, App. B otherwise). Prints the learning curve
# and the wall time. Usage: sync_sanity.sh <build-dir> [run-dir] [extra lans-train args]
set -euo pipefail
build=$1
out=${2:-runs/sync-halfcheetah-$(date +%Y%m%d-%H%M%S)}
shift $(( $# >= 2 ? 2 : 1 ))
start=$(date +%s)
"$build/examples/train/lans-train" --env async-halfcheetah --renewal always --method gru_sac --seed 1 \
  --rollouts 100 --set eval_every=1280 --set eval_episodes=5 --checkpoint-every 10 --out "$out" "$@"
echo "wall time: $(( $(date +%s) - start )) s"
