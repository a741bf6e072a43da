/// @file parallel.hpp
/// @brief Runs two independent tasks on two threads when OpenMP is enabled, else one after the other.
#pragma once

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "lans/nn/types.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace lans::nn {

/// @brief Process-wide thread setup for lans::nn: Eigen's own GEMM threading off, `threads` OpenMP threads.
///
/// lans::nn parallelises at the level of networks, batch halves and column halves (parallel_invoke,
/// parallel_cols).
/// Eigen's internal GEMM threading synchronises its blocks by spin-waiting and slows down by 10-40x
/// when another process takes one of the cores, so a binary built with OpenMP should call this
/// once at start-up. Without OpenMP it only sets Eigen to one thread (its default there). `threads`
/// must be at least 1 (`std::invalid_argument` otherwise).
inline void use_network_level_threading(int threads = 2) {
  if (threads < 1)
    throw std::invalid_argument("lans::nn::use_network_level_threading: threads = " +
                                std::to_string(threads) + " must be at least 1");
  Eigen::setNbThreads(1);
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
}

/// @brief `use_network_level_threading(threads)`, except that OMP_NUM_THREADS, when the environment
/// sets it, gives the thread count instead (OpenMP reads it itself): what a program does so that a sweep
/// can run its cells side by side on one core each.
inline void use_network_level_threading_unless_omp_num_threads(int threads = 2) {
  if (std::getenv("OMP_NUM_THREADS") != nullptr) {
    Eigen::setNbThreads(1);
  } else {
    use_network_level_threading(threads);
  }
}

/// @brief Calls f() and g() concurrently under OpenMP (e.g. the passes of the twin critics), serially
/// otherwise.
///
/// Inside the parallel region Eigen's products run single-threaded, so the two tasks do not
/// oversubscribe the cores. The callers must not share writable state.
template <class F, class G>
void parallel_invoke(F&& f, G&& g) {
#ifdef _OPENMP
  if (omp_get_max_threads() > 1 && !omp_in_parallel()) {
#pragma omp parallel sections num_threads(2)
    {
#pragma omp section
      { std::forward<F>(f)(); }
#pragma omp section
      { std::forward<G>(g)(); }
    }
    return;
  }
#endif
  std::forward<F>(f)();
  std::forward<G>(g)();
}

/// @brief Calls f(c0, nc) on two column ranges covering [0, n) concurrently (see parallel_invoke).
///
/// The split point is a multiple of 16 columns so that both halves start on a SIMD boundary;
/// small n runs as one range. Column-wise work (dense layers, input projections) gives bit-identical
/// results however it is split.
template <class F>
void parallel_cols(index n, F&& f) {
  const index half = ((n / 2 + 15) / 16) * 16;
  if (n < 64 || half >= n) {
    f(index{0}, n);
    return;
  }
  parallel_invoke([&] { f(index{0}, half); }, [&] { f(half, n - half); });
}

}  // namespace lans::nn
