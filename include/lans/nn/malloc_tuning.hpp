/// @file malloc_tuning.hpp
/// @brief Process-wide glibc malloc setting that keeps Eigen's large GEMM packing buffers off mmap.
#pragma once

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace lans::nn {

/// @brief Asks glibc to serve large blocks from the heap and not to return freed memory to the system.
///
/// Eigen allocates its GEMM packing buffers on every product once they exceed its stack limit
/// (128 KB); above glibc's mmap threshold each of them is a fresh mmap whose pages fault in again
/// on every call (about 500 page faults per critic backward at the paper's shape). Call once at the
/// start of a training binary; it changes malloc for the whole process (mmap threshold 32 MiB, the
/// largest glibc accepts on 64-bit). Returns false where it is
/// not available (non-glibc) or refused.
inline bool keep_freed_memory() noexcept {
#if defined(__GLIBC__)
  const bool a = mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1;
  const bool b = mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024) == 1;
  return a && b;
#else
  return false;
#endif
}

}  // namespace lans::nn
