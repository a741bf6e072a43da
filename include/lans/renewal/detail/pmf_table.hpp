/// @file pmf_table.hpp
/// @brief Finite interval law stored as a table: the shared machinery of the bounded processes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "lans/core/random.hpp"

namespace lans::renewal::detail {

/// Interval law on {1, …, K} given by P(Δ = k); derives survival, hazard, mean and an inverse-CDF
/// sampler. Tables are built once; sampling allocates nothing.
class pmf_table {
 public:
  pmf_table() = default;
  explicit pmf_table(std::vector<double> pmf) : pmf_(std::move(pmf)) {
    const std::size_t n = pmf_.size();
    cdf_.resize(n);
    survival_.resize(n);
    double acc = 0.0;
    mean_ = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      acc += pmf_[i];
      cdf_[i] = acc;
      mean_ += static_cast<double>(i + 1) * pmf_[i];
    }
    // Survival from the tail up avoids 1 - cdf cancellation for long tables.
    double tail = 0.0;
    for (std::size_t i = n; i-- > 0;) {
      survival_[i] = tail;
      tail += pmf_[i];
    }
    // Normalisation errors of order 1e-16 must not leave a sliver of probability unsampled.
    if (n > 0) cdf_[n - 1] = 1.0;
  }

  [[nodiscard]] int size() const noexcept { return static_cast<int>(pmf_.size()); }
  [[nodiscard]] double mean() const noexcept { return mean_; }

  [[nodiscard]] double pmf(int k) const noexcept {
    return (k >= 1 && k <= size()) ? pmf_[static_cast<std::size_t>(k - 1)] : 0.0;
  }
  [[nodiscard]] double survival(int k) const noexcept {
    if (k < 1) return 1.0;
    return k <= size() ? survival_[static_cast<std::size_t>(k - 1)] : 0.0;
  }
  [[nodiscard]] double hazard(int k) const noexcept {
    const double alive = survival(k - 1);
    if (k > size() || alive <= 0.0) return 1.0;
    return std::min(1.0, pmf(k) / alive);
  }
  template <class G>
  [[nodiscard]] int sample(G& g) const {
    const double u = lans::random::uniform01(g);
    const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
    return static_cast<int>(it - cdf_.begin()) + 1;
  }

 private:
  std::vector<double> pmf_, cdf_, survival_;
  double mean_ = 0.0;
};

}  // namespace lans::renewal::detail
