/// @file no_noise.hpp
/// @brief GRU+SAC baseline: the batch is used as recorded.
#pragma once

#include <string_view>

#include "lans/core/random.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/data/window_history.hpp"

namespace lans {

/// @brief The identity noise policy: trained with it, the learner is plain GRU+SAC, Table 1's baseline.
struct no_noise {
  /// @brief The method a run with this policy is (`method = gru_sac`): named after what is trained, since
  /// "no noise" is what the policy does, not a method of the paper.
  static constexpr std::string_view name = "gru_sac";
  /// @brief Leaves `batch` unchanged.
  template <class Scalar, class Space, class H = no_window_history>
  void apply(sequence_batch<Scalar, Space>& /*batch*/, rng& /*g*/, const H& /*history*/ = {}) const noexcept {
  }
};

}  // namespace lans
