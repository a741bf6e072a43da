#!/usr/bin/env bash
# Installs dependencies, builds lans-train, and runs the main job: a short LANS training on the
# asynchronous point mass (paper's renewal law, omega = 0.39), ending with its learning curve.
# Extra arguments go to lans-train (e.g. --env async-reacher --rollouts 40).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target lans-train
out="runs/quickstart-$(date +%Y%m%d-%H%M%S)"
./build/examples/train/lans-train --env point-mass --method lans --seed 1 --out "$out" "$@"
