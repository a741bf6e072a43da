/// @file sequence_batch.hpp
/// @brief A batch of B recorded sub-trajectories of length L of an AMDP, as the noise policies see it.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/data/observation.hpp"
#include "lans/space/space_concepts.hpp"

namespace lans {

/// @brief Read access to the recordings a batch's windows were cut from, so that a noise policy can thin
/// the readings before a window together with those in it (Eq. 6 over the whole history,
/// docs/paper-readings.md §5–6). Implemented by whoever cuts the windows (e.g. `sac::sequence_replay`).
template <class Scalar>
class window_history {
 public:
  virtual ~window_history() = default;
  /// @brief δ of channel i at frame f ≥ 0 of window b's recording.
  [[nodiscard]] virtual int delta(int b, int channel, int frame) const = 0;
  /// @brief Hold-last value of flat coordinate j at frame f ≥ 0 of window b's recording (the reading
  /// itself where the channel was read).
  [[nodiscard]] virtual Scalar value(int b, int coordinate, int frame) const = 0;
  /// @brief What the channels of window b's recording showed at its first frame.
  [[nodiscard]] virtual episode_start start(int b) const = 0;
};

/// @brief Recorded AMDP observations of B sub-trajectories × L steps, time-major.
///
/// Every matrix has one column per (t, b) at index t·B + b, so the time slice t is the contiguous
/// block `cols(t*B, B)`; this is the layout of `lans::nn` sequence batches. `prefix_*` hold each
/// sub-trajectory's state just before its first step (t = −1): its hold-last values and δ, so that
/// imputation can be recomputed after masking (docs/paper-readings.md §5). For a sub-trajectory starting at
/// an episode's first step the prefix is ⊥ = 0 with δ = δ_0 − 1 for a channel not read at t = 0 (a stationary
/// start) and 0 otherwise, so that recomputing reproduces the recording.
///
/// Optionally `history` gives access to the recordings before each window (`window_start[b]` is the
/// frame of window b's first step there) and `pre_episode_interval(i, g)` draws an interval of channel
/// i's renewal process, which is what lies before a stationary episode start. With them `lans_masking`
/// thins the readings before a window too, so that a masked window is an exact sample of A[ω_b].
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
  std::shared_ptr<const window_history<Scalar>> history;            ///< recordings, or null
  std::vector<int> window_start;                       ///< first frame of each window in its recording
  std::function<int(int, rng&)> pre_episode_interval;  ///< channel interval sampler, or empty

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
