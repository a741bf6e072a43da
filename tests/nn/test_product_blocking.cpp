#include "lans/nn/product_blocking.hpp"

#include <cmath>
#include <random>

#include <doctest/doctest.h>
#include <Eigen/Core>

namespace {

// A weight-gradient shaped product, A (48 x 2048) times B^T (2048 x 40), whose depth every L1 size here
// cuts into blocks, under whatever cache sizes Eigen holds. Filled from a fixed seed, so only the blocking
// can change the result.
template <class T>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> product() {
  std::mt19937 gen(20261218);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> a(48, 2048), b(40, 2048);
  for (auto* m : {&a, &b}) {
    for (Eigen::Index k = 0; k < m->size(); ++k) m->data()[k] = static_cast<T>(u(gen));
  }
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> c(48, 40);
  c.noalias() = a * b.transpose();
  return c;
}

template <class T>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> product_at(std::ptrdiff_t l1) {
  Eigen::setCpuCacheSizes(l1, lans::nn::pinned_cache_sizes::l2, lans::nn::pinned_cache_sizes::l3);
  return product<T>();
}

template <class T>
Eigen::Index kc_at(std::ptrdiff_t l1, Eigen::Index depth) {  // one thread's blocking
  Eigen::setCpuCacheSizes(l1, lans::nn::pinned_cache_sizes::l2, lans::nn::pinned_cache_sizes::l3);
  Eigen::Index k = depth, m = 48, n = 40;
  Eigen::internal::computeProductBlockingSizes<T, T>(k, m, n, Eigen::Index{1});
  return k;
}

}  // namespace

TEST_CASE_TEMPLATE("pin_product_blocking sets the pinned sizes whatever Eigen read off the CPU", T, float,
                   double) {
  const std::ptrdiff_t detected[] = {16 * 1024, 48 * 1024, 64 * 1024};
  for (const std::ptrdiff_t l1 : detected) {
    Eigen::setCpuCacheSizes(l1, 2 * 1024 * 1024, 256 * 1024 * 1024);
    lans::nn::pin_product_blocking();
    CHECK(Eigen::l1CacheSize() == lans::nn::pinned_cache_sizes::l1);
    CHECK(Eigen::l2CacheSize() == lans::nn::pinned_cache_sizes::l2);
    CHECK(Eigen::l3CacheSize() == lans::nn::pinned_cache_sizes::l3);
  }
}

TEST_CASE_TEMPLATE("the L1 size Eigen blocks by changes a long product's sums; the pin makes them one", T,
                   float, double) {
  // Products on one thread, as use_network_level_threading() sets every training binary up (Eigen's
  // threaded product caps the block depth at 320, which hides the L1 size on these shapes).
  Eigen::setNbThreads(1);
  // The hazard is real: a 32 KiB and a 48 KiB L1 cut the 2,048-step contraction at different depths,
  // and the two results differ in their last bits.
  REQUIRE(kc_at<T>(32 * 1024, 2048) < 2048);
  REQUIRE(kc_at<T>(32 * 1024, 2048) != kc_at<T>(48 * 1024, 2048));
  const auto at_32k = product_at<T>(32 * 1024);
  const auto at_48k = product_at<T>(48 * 1024);
  CHECK((at_32k.array() != at_48k.array()).any());
  // The same product summed in another order: each entry within 2 n eps sum|a_k b_k| of the other
  // (Higham's bound for both orders), and sum|a_k b_k| is about 0.75 sqrt(n) times |sum a_k b_k| here.
  const T n = 2048;
  CHECK(at_32k.isApprox(at_48k, 2 * n * Eigen::NumTraits<T>::epsilon() * std::sqrt(n)));

  // Whatever sizes were detected, the product after the pin is the pinned blocking's, bit for bit; the
  // product itself leaves Eigen's sizes alone, so this is the pin's doing. Unpinned, the 48 KiB detection
  // gives the other sums.
  for (const std::ptrdiff_t l1 : {48 * 1024, 64 * 1024, 16 * 1024}) {
    Eigen::setCpuCacheSizes(l1, 2 * 1024 * 1024, 256 * 1024 * 1024);
    if (l1 == 48 * 1024) CHECK((product<T>().array() != at_32k.array()).any());
    lans::nn::pin_product_blocking();
    const auto pinned = product<T>();
    CHECK((pinned.array() == at_32k.array()).all());
  }
}
