#!/usr/bin/env bash
# Installs dependencies, builds, and runs the main job (see README).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target async_rollout
./build/examples/async_rollout/async_rollout
