/// @file no_noise.hpp
/// @brief GRU+SAC baseline: the batch is used as recorded.
#pragma once

#include <string_view>

#include "lans/core/random.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/data/window_history.hpp"

namespace lans {

/// @brief The identity noise policy.
struct no_noise {
  static constexpr std::string_view name = "gru_sac";  ///< method name
  /// @brief Leaves `batch` unchanged.
  template <class Scalar, class Space, class H = no_window_history>
  void apply(sequence_batch<Scalar, Space>& /*batch*/, rng& /*g*/, const H& /*history*/ = {}) const noexcept {
  }
};

}  // namespace lans
