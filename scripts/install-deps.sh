#!/usr/bin/env bash
# Installs everything lans needs on Debian 12 (bookworm) from Debian's archive (clang 14, its
# runtime libraries for the libFuzzer test, tests/fuzz, and clang-format-14 for tests/format).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends \
  build-essential cmake git ca-certificates \
  libeigen3-dev doctest-dev libbenchmark-dev libcli11-dev \
  libmujoco-dev libmujoco-samples doxygen \
  clang-14 libclang-rt-14-dev clang-format-14 \
  slurm-wlm munge python3-matplotlib python3-pandas python3-scipy python3-rosbag python3-std-msgs \
  python3-zstandard python3-lz4
