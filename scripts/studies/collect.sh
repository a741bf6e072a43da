#!/usr/bin/env bash
# Copies what a study's run directories hold besides checkpoints (config.txt, metrics.csv,
# robustness.csv, diagnostics.txt, diagnostics.json) into the repository and draws the report from those copies alone,
# so that the committed tables and figures can be redrawn from the committed metrics.
#   bash scripts/studies/collect.sh RUNS_ROOT/STUDY results/STUDY
set -euo pipefail
cd "$(dirname "$0")/../.."
src=${1:?run root of a study}
dst=${2:?destination under results/}
mkdir -p "$dst/runs"
find "$src" -name config.txt -not -path '*/.lans-sweep/*' | while read -r conf; do
  cell=$(dirname "$conf")
  rel=${cell#"$src"/}
  mkdir -p "$dst/runs/$rel"
  for f in config.txt metrics.csv robustness.csv diagnostics.txt diagnostics.json; do
    [ -f "$cell/$f" ] && cp "$cell/$f" "$dst/runs/$rel/$f"
  done
  # diagnostics.txt names the run directory it was measured in; the copy names the cell instead.
  if [ -f "$dst/runs/$rel/diagnostics.txt" ]; then
    sed -i "1s|diagnostics of .*, \([0-9]* observations\)|diagnostics of $rel, \1|" "$dst/runs/$rel/diagnostics.txt"
  fi
done
scripts/lans-report "$dst/runs" --out "$dst/report" || true
