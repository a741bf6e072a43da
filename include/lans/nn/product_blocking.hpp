/// @file product_blocking.hpp
/// @brief Process-wide pin of the cache sizes Eigen blocks its products by, so that a binary's numbers do not
/// depend on the caches of the machine it runs on.
#pragma once

#include <cstddef>

#include <Eigen/Core>

namespace lans::nn {

/// @brief The cache sizes (bytes) pin_product_blocking() gives Eigen: those of the 2-core AMD EPYC (Zen 2)
/// the Table 1 grid started on, so that runs elsewhere reproduce its numbers.
struct pinned_cache_sizes {
  static constexpr std::ptrdiff_t l1 = std::ptrdiff_t{32} * 1024;
  static constexpr std::ptrdiff_t l2 = std::ptrdiff_t{512} * 1024;
  static constexpr std::ptrdiff_t l3 = std::ptrdiff_t{16} * 1024 * 1024;
};

/// @brief Gives Eigen fixed cache sizes in place of the ones it reads off the CPU.
///
/// Eigen's general product cuts the contraction into blocks whose depth kc follows the L1 data cache
/// it detects (evaluateProductBlockingSizesHeuristic), and each block's partial sums are added to the
/// result in turn; a different kc adds in a different order. A critic's weight gradient contracts over
/// the 2,048 columns of a sequence batch, which a 32 KiB L1 cuts at 264 and a 48 KiB one at 416 (float,
/// AVX2), so one binary trained differently on a Zen 2 and a Zen 5 machine from the first gradient step
/// (results/table1/README.md). Call once at start-up, before any product, like keep_freed_memory(); the
/// blocking then depends on the binary alone. It matters with Eigen's products on one thread, which
/// use_network_level_threading() sets; the lans tiles (detail/gemm.hpp) block by constants already.
inline void pin_product_blocking() {
  Eigen::setCpuCacheSizes(pinned_cache_sizes::l1, pinned_cache_sizes::l2, pinned_cache_sizes::l3);
}

}  // namespace lans::nn
