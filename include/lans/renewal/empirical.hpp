/// @file empirical.hpp
/// @brief Renewal process with an interval law given as a table, e.g. measured from a real sensor.
#pragma once

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/renewal/detail/pmf_table.hpp"

namespace lans::renewal {

/// @brief Renewal process with P(Δ = k) = pmf[k − 1] for k = 1 … K (a table, e.g. a sensor's log).
class empirical {
 public:
  /// @brief Takes P(Δ = 1), …, P(Δ = K); throws `std::invalid_argument` if the table is empty, has a
  /// negative or non-finite entry, or does not sum to 1 within 1e-9.
  explicit empirical(std::vector<double> pmf) : table_(validated(std::move(pmf))) {}

  /// @brief p(k) = P(Δ = k) / P(Δ ≥ k).
  [[nodiscard]] double hazard(int k) const noexcept { return table_.hazard(k); }
  /// @brief P(Δ = k) from the table.
  [[nodiscard]] double pmf(int k) const noexcept { return table_.pmf(k); }
  /// @brief P(Δ > k).
  [[nodiscard]] double survival(int k) const noexcept { return table_.survival(k); }
  /// @brief μ = Σ k P(Δ = k), exact sum.
  [[nodiscard]] double mean_interval() const noexcept { return table_.mean(); }
  /// @brief λ = 1/μ.
  [[nodiscard]] double rate() const noexcept { return 1.0 / table_.mean(); }
  /// @brief K (the table length).
  [[nodiscard]] int max_interval() const noexcept { return table_.size(); }
  /// @brief Inverse-CDF draw.
  template <class G>
  [[nodiscard]] int sample_interval(G& g) const {
    return table_.sample(g);
  }

 private:
  static std::vector<double> validated(std::vector<double> pmf) {
    constexpr const char* where = "lans::renewal::empirical";
    if (pmf.empty()) throw_invalid(where, "pmf.size()", 0, "must be at least 1 (the table is empty)");
    double sum = 0.0;
    for (std::size_t i = 0; i < pmf.size(); ++i) {
      const std::string name = "pmf[" + std::to_string(i) + "] (P(interval = " + std::to_string(i + 1) + "))";
      if (!std::isfinite(pmf[i])) throw_invalid(where, name, pmf[i], "must be finite");
      if (pmf[i] < 0.0) throw_invalid(where, name, pmf[i], "must be non-negative");
      sum += pmf[i];
    }
    if (std::abs(sum - 1.0) > 1e-9) throw_invalid(where, "sum of pmf", sum, "must equal 1 (within 1e-9)");
    return pmf;
  }
  detail::pmf_table table_;
};

}  // namespace lans::renewal
