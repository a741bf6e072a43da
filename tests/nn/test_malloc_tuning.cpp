#include "lans/nn/malloc_tuning.hpp"

#include <vector>

#include <doctest/doctest.h>

// GCC says __SANITIZE_ADDRESS__; clang answers __has_feature(address_sanitizer).
#if defined(__SANITIZE_ADDRESS__)
#define LANS_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LANS_TEST_ASAN 1
#endif
#endif

TEST_CASE("keep_freed_memory applies on glibc and leaves allocation working") {
#if defined(LANS_TEST_ASAN)
  // AddressSanitizer replaces malloc; its mallopt() refuses, which must be harmless.
  (void)lans::nn::keep_freed_memory();
#elif defined(__GLIBC__)
  CHECK(lans::nn::keep_freed_memory());
#else
  CHECK_FALSE(lans::nn::keep_freed_memory());
#endif
  std::vector<float> big(1 << 20, 1.0f);
  CHECK(big.back() == 1.0f);
}
