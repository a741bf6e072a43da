#!/usr/bin/env bash
# Installs dependencies, builds lans-train, and runs the main job: a small study on the asynchronous
# point mass (paper's renewal law, omega = 0.39) — LANS and GRU+SAC, two seeds each, each policy then
# evaluated across the noise spectrum A[omega] and on the synchronous task, and its curvature measured
# (Sec. 5.3) — ending with the report's Table 1, the returns across the noise spectrum, a line reading
# each, and the names of its figures. A few minutes on 2 cores;
# rerunning resumes an interrupted study, and a finished one only redraws the report.
#   bash scripts/main.sh [ROOT]        (default ROOT: runs/point_mass)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target lans-train
root="${1:-runs/point_mass}"
train=build/examples/train/lans-train
scripts/lans-sweep run scripts/studies/point_mass.toml --lans-train "$train" --root "$root"
scripts/lans-report "$root" --out "$root/report" --lans-train "$train"
echo
PYTHONPATH=scripts /usr/bin/python3 -B -m lans_tools.readout "$root/report"
echo "report: $root/report/report.md"
for f in "$root"/report/*.png; do echo "  figure: $f"; done
