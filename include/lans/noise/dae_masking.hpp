/// @file dae_masking.hpp
/// @brief DAE baseline (Sec. 5.2, docs/paper-readings.md §7): time-unaware masking of input coordinates.
#pragma once

#include <string_view>

#include "lans/data/sequence_batch.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"

namespace lans {

/// @brief Sets each value coordinate of the network input (the hold-last values) to 0 with probability
/// ν, independently per coordinate and step; δ and the received mask are left as recorded.
class dae_masking {
 public:
  static constexpr std::string_view name = "dae";  ///< method name

  /// @brief ν ∈ [0, 1], the expected fraction of masked coordinates (paper: 0.5).
  explicit dae_masking(double nu = 0.5) : nu_(nu) {
    require_in_closed("lans::dae_masking", "nu", nu, 0.0, 1.0);
  }

  /// @brief Masks `batch.imputed` in place.
  template <class Scalar, class Space>
  void apply(sequence_batch<Scalar, Space>& batch, rng& g) const {
    if (nu_ == 0.0) return;
    for (Eigen::Index c = 0; c < batch.imputed.cols(); ++c)
      for (Eigen::Index r = 0; r < batch.imputed.rows(); ++r)
        if (random::bernoulli(g, nu_)) batch.imputed(r, c) = Scalar(0);
  }

  /// @brief ν.
  [[nodiscard]] double nu() const noexcept { return nu_; }

 private:
  double nu_;
};

}  // namespace lans
