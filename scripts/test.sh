#!/usr/bin/env bash
# Installs dependencies, builds and runs the whole test suite; every build treats warnings as errors
# (LANS_WERROR), so that the -Wall -Wextra -Wpedantic builds stay clean:
# - an optimised build with GCC in the project's default configuration (for this CPU, with OpenMP),
#   every test;
# - an AddressSanitizer/UBSan build with clang, skipping the tests labelled `slow` (the optimised build's
#   learning runs, not memory-safety checks of other code), the Python tools' tests (they run no C++ of
#   their own) and the format check;
# - the neural-network and agent unit tests (not the slow learning runs) once more in the portable
#   build (-DLANS_NATIVE=OFF -DLANS_OPENMP=OFF: SSE2, Eigen's products, one thread), whose kernels the
#   default build does not take.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLANS_BUILD_BENCHMARKS=ON -DLANS_WERROR=ON
cmake --build build -j "$jobs"
OMP_WAIT_POLICY=passive ctest --test-dir build --output-on-failure -j "$jobs"

# -O1 -g1: line tables are enough for sanitizer reports, and full debug info would double the build.
# clang, not GCC: GCC's ASan+UBSan instrumentation of the Eigen-heavy tests takes about 2.4 times as long
# to compile (UBSan's null, alignment and object-size checks on every inlined accessor), and the suite
# then also builds with a second compiler.
cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" \
  -DLANS_SANITIZE=ON -DLANS_NATIVE=OFF -DLANS_OPENMP=OFF -DLANS_BUILD_BENCHMARKS=OFF -DLANS_BUILD_EXAMPLES=OFF -DLANS_WERROR=ON
cmake --build build-asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE "slow|compile|consumer|docs|tools|format"

cmake -S . -B build-portable -DCMAKE_BUILD_TYPE=Release -DLANS_NATIVE=OFF -DLANS_OPENMP=OFF \
  -DLANS_BUILD_BENCHMARKS=OFF -DLANS_BUILD_EXAMPLES=OFF -DLANS_WERROR=ON
# Not the slow learning runs (the default build above ran them): the unit tests of the portable kernels,
# the networks' and the agent's (the rest of sac/ runs the same products through the agent).
portable='^test_(nn_|sac_agent$)'
mapfile -t portable_tests < <(ctest --test-dir build-portable -N -R "$portable" -LE 'compile|slow' | awk '/Test +#/ {print $3}')
cmake --build build-portable -j "$jobs" --target "${portable_tests[@]}"
ctest --test-dir build-portable --output-on-failure -j "$jobs" -R "$portable" -LE 'compile|slow'
