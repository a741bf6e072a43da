/// @file sequence_batch.hpp
/// @brief A batch of B recorded sub-trajectories of length L of an AMDP, as the noise policies see it.
#pragma once

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/space/space_concepts.hpp"

namespace lans {

/// @brief Recorded AMDP observations of B sub-trajectories × L steps, time-major.
///
/// Every matrix has one column per (t, b) at index t·B + b, so the time slice t is the contiguous
/// block `cols(t*B, B)`; this is the layout of `lans::nn` sequence batches. `prefix_*` hold each
/// sub-trajectory's state just before its first step (t = −1): its hold-last values and δ, so that
/// imputation can be recomputed after masking (docs/paper-readings.md §5). For a sub-trajectory starting at
/// an episode's first step the prefix is ⊥ = 0 with δ = δ_0 − 1 for a channel not read at t = 0 (a stationary
/// start) and 0 otherwise, so that recomputing reproduces the recording.
///
/// Plain data: what lies before the windows (their recordings, the channels' interval laws) is not
/// here but passed to the noise step by its caller (`WindowHistory`, data/window_history.hpp).
template <class Scalar, SignaledSpace Space>
struct sequence_batch {
  using scalar_type = Scalar;                           ///< value type
  using space_type = Space;                             ///< channel layout
  static constexpr int state_dim = Space::dim;          ///< Σ dim S_i
  static constexpr int n_channels = Space::n_channels;  ///< n

  int batch = 0;                                                    ///< B
  int length = 0;                                                   ///< L
  Eigen::Matrix<Scalar, state_dim, Eigen::Dynamic> values;          ///< readings, 0 where ⊥
  Eigen::Array<bool, n_channels, Eigen::Dynamic> received;          ///< reading present
  Eigen::Array<int, n_channels, Eigen::Dynamic> delta;              ///< δ per channel
  Eigen::Matrix<Scalar, state_dim, Eigen::Dynamic> imputed;         ///< hold-last values
  Eigen::Matrix<Scalar, state_dim, Eigen::Dynamic> prefix_imputed;  ///< state_dim × B, at t = −1
  Eigen::Array<int, n_channels, Eigen::Dynamic> prefix_delta;       ///< n × B, at t = −1

  /// @brief Allocates B × L columns (contents unspecified); throws for B < 1 or L < 1.
  void resize(int b, int l) {
    if (b < 1) throw_invalid("lans::sequence_batch::resize", "batch", b, "must be at least 1");
    if (l < 1) throw_invalid("lans::sequence_batch::resize", "length", l, "must be at least 1");
    batch = b;
    length = l;
    const Eigen::Index n = static_cast<Eigen::Index>(b) * l;
    values.resize(state_dim, n);
    received.resize(n_channels, n);
    delta.resize(n_channels, n);
    imputed.resize(state_dim, n);
    prefix_imputed.resize(state_dim, b);
    prefix_delta.resize(n_channels, b);
  }
  /// @brief Column of step t of sub-trajectory b.
  [[nodiscard]] Eigen::Index column(int t, int b) const noexcept {
    return static_cast<Eigen::Index>(t) * batch + b;
  }
};

}  // namespace lans
