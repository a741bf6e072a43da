#!/usr/bin/env bash
# Installs dependencies, builds and runs the whole test suite; every build treats warnings as errors
# (LANS_WERROR), so that the -Wall -Wextra -Wpedantic builds stay clean:
# - an optimised portable build with GCC (-DLANS_NATIVE=OFF -DLANS_OPENMP=OFF: the compiler's default
#   x86-64 target, SSE2 and Eigen's products, one thread), every test;
# - an AddressSanitizer/UBSan build with clang, skipping the tests labelled `slow` (the optimised build's
#   learning runs, not memory-safety checks of other code), the Python tools' tests (they run no C++ of
#   their own) and the format check;
# - on a CPU with FMA (AVX2 or AVX-512), the neural-network and agent unit tests (not the slow learning
#   runs) once more in the project's default configuration (-march=native register tiles, OpenMP halves),
#   which the portable build does not take.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLANS_NATIVE=OFF -DLANS_OPENMP=OFF -DLANS_BUILD_BENCHMARKS=ON \
  -DLANS_WERROR=ON
cmake --build build -j "$jobs"
ctest --test-dir build --output-on-failure -j "$jobs"

# -O1 -g1: line tables are enough for sanitizer reports, and full debug info would double the build.
# clang, not GCC: GCC's ASan+UBSan instrumentation of the Eigen-heavy tests takes about 2.4 times as long
# to compile (UBSan's null, alignment and object-size checks on every inlined accessor), and the suite
# then also builds with a second compiler.
cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" \
  -DLANS_SANITIZE=ON -DLANS_NATIVE=OFF -DLANS_OPENMP=OFF -DLANS_BUILD_BENCHMARKS=OFF -DLANS_BUILD_EXAMPLES=OFF -DLANS_WERROR=ON
cmake --build build-asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE "slow|compile|consumer|docs|tools|format"

if grep -qwE "avx512f|fma" /proc/cpuinfo; then
  cmake -S . -B build-native -DCMAKE_BUILD_TYPE=Release -DLANS_NATIVE=ON -DLANS_OPENMP=ON \
    -DLANS_BUILD_BENCHMARKS=OFF -DLANS_BUILD_EXAMPLES=OFF -DLANS_WERROR=ON
  # Not the slow learning runs (the optimised build above ran them): the unit tests of the native kernels,
  # the networks' and the agent's (the rest of sac/ runs the same products through the agent).
  native='^test_(nn_|sac_agent$)'
  mapfile -t native_tests < <(ctest --test-dir build-native -N -R "$native" -LE 'compile|slow' | awk '/Test +#/ {print $3}')
  cmake --build build-native -j "$jobs" --target "${native_tests[@]}"
  OMP_WAIT_POLICY=passive ctest --test-dir build-native --output-on-failure -j "$jobs" -R "$native" -LE 'compile|slow'
fi
