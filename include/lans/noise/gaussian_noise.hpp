/// @file gaussian_noise.hpp
/// @brief GAUSSNOISE baseline (Sec. 5.2, docs/paper-readings.md §7): additive Gaussian shifts of the inputs.
#pragma once

#include <string_view>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/data/window_history.hpp"

namespace lans {

/// @brief Adds N(0, σ²) independently to every value coordinate of the network input at every step.
///
/// The paper gives no σ; it is a parameter (default 0.1). δ and the received mask are not changed.
class gaussian_noise {
 public:
  static constexpr std::string_view name = "gauss";  ///< method name

  /// @brief σ ≥ 0, finite.
  explicit gaussian_noise(double sigma = 0.1) : sigma_(sigma) {
    require_finite("lans::gaussian_noise", "sigma", sigma);
    if (sigma < 0.0) throw_invalid("lans::gaussian_noise", "sigma", sigma, "must be non-negative");
  }

  /// @brief Perturbs `batch.imputed` in place (what lies before the windows is not read).
  template <class Scalar, class Space, class H = no_window_history>
  void apply(sequence_batch<Scalar, Space>& batch, rng& g, const H& /*history*/ = {}) const {
    if (sigma_ == 0.0) return;
    for (Eigen::Index c = 0; c < batch.imputed.cols(); ++c)
      for (Eigen::Index r = 0; r < batch.imputed.rows(); ++r)
        batch.imputed(r, c) += static_cast<Scalar>(sigma_ * random::normal<double>(g));
  }

  /// @brief σ.
  [[nodiscard]] double sigma() const noexcept { return sigma_; }

 private:
  double sigma_;
};

}  // namespace lans
