// Counts every heap allocation of the executable that includes this header (once, first, before any
// Eigen header): global operator new in all its forms, and Eigen's own std::malloc, which Eigen reports
// through eigen_assert when EIGEN_RUNTIME_NO_MALLOC is set. What the no-allocation checks of the
// acting path (tests/deploy, benchmarks/deploy) read: `lans_test::news` and `lans_test::eigen_mallocs`.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>
#include <string_view>

namespace lans_test {
inline std::atomic<long> news{0};           ///< calls of operator new
inline std::atomic<long> eigen_mallocs{0};  ///< Eigen heap allocations while they were forbidden
}  // namespace lans_test

#define EIGEN_RUNTIME_NO_MALLOC
// Only Eigen's malloc check counts; every other assertion stays off as in a release build (evaluating
// them would also hand GCC out-of-range paths to warn about).
#define eigen_assert(x)                                                                   \
  do {                                                                                    \
    if constexpr (std::string_view(#x).find("heap allocation") != std::string_view::npos) \
      if (!(x)) lans_test::eigen_mallocs += 1;                                            \
  } while (false)

// GCC pairs the inlined std::free with the std::allocator's operator new it sees and warns of a
// mismatch that is none: both sides are replaced here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  lans_test::news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  lans_test::news.fetch_add(1, std::memory_order_relaxed);
  const auto al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#include <vector>

#include <Eigen/Core>

namespace lans_test {
// True when both hooks see an allocation of their kind (a std::vector, and an Eigen matrix while
// allocations are forbidden): without that, a count of 0 in a no-allocation check would mean nothing.
inline bool hooks_count() {
  const long n0 = news.load(), e0 = eigen_mallocs.load();
  const std::vector<int> probe(8);
  Eigen::internal::set_is_malloc_allowed(false);
  const Eigen::MatrixXd m(3, 3);
  Eigen::internal::set_is_malloc_allowed(true);
  // Volatile reads, so that neither allocation is optimised away.
  [[maybe_unused]] volatile const void* keep_probe = probe.data();
  [[maybe_unused]] volatile const void* keep_matrix = m.data();
  return news.load() != n0 && eigen_mallocs.load() != e0;
}
}  // namespace lans_test
