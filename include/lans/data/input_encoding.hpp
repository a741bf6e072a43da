/// @file input_encoding.hpp
/// @brief The network input of an AMDP observation, written in one place: [hold-last values, δ·scale,
/// last k actions] for a step, for a batch of recorded windows and for a one-step masked step.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/data/input_layout.hpp"
#include "lans/data/observation.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/space/space_concepts.hpp"

namespace lans {

/// @brief The layout of the network input (Sec. 3.2, docs/paper-readings.md §4 and §14): rows
/// [0, state_dim) the hold-last values, then one δ·delta_scale row per channel, then the last K actions,
/// oldest first.
///
/// Every producer of network inputs (acting, the replayed batch, the diagnostics' masked step) calls
/// this type, so the layout and the δ scale cannot drift apart. The encoding is the policy's, not the
/// AMDP's: the trainer makes it from the AMDP's space and its `delta_scale` option, the agent keeps its
/// `layout()` and saves it, and `from_layout` rebuilds it for a loaded policy after checking that the
/// policy reads what the AMDP gives. Each `encode` computes δ·scale in the
/// scalar of its source and converts once, so a step encoded into float equals the same step taken
/// from a float batch.
template <SignaledSpace Space, int ActionDim, int HistoryK>
class input_encoding {
  static_assert(ActionDim >= 1, "lans::input_encoding: ActionDim must be at least 1");
  static_assert(HistoryK >= 0,
                "lans::input_encoding: the action history length HistoryK must be non-negative");

 public:
  using space_type = Space;                                   ///< channel layout
  static constexpr int state_dim = Space::dim;                ///< Σ dim S_i
  static constexpr int n_channels = Space::n_channels;        ///< n
  static constexpr int action_dim = ActionDim;                ///< |A|
  static constexpr int history = HistoryK;                    ///< k
  static constexpr int history_dim = HistoryK * ActionDim;    ///< rows of the action history
  static constexpr int delta_row = state_dim;                 ///< first δ row
  static constexpr int history_row = state_dim + n_channels;  ///< first action-history row
  static constexpr int dim = history_row + history_dim;       ///< input features
  /// @brief The observation type this encoding reads, for scalar S.
  template <class S>
  using observation_type = async_observation<S, state_dim, n_channels, action_dim, history>;

  /// @brief An encoding with δ scaled by `delta_scale` (> 0; 0.25 maps the paper's δ ≤ 4 to [0, 1]).
  explicit input_encoding(double delta_scale = 0.25) : scale_(delta_scale) {
    require_positive("lans::input_encoding", "delta_scale", delta_scale);
  }

  /// @brief The factor applied to δ.
  [[nodiscard]] double delta_scale() const noexcept { return scale_; }

  /// @brief The run-time description of this input (what a policy trained on it saves).
  [[nodiscard]] input_layout layout() const {
    input_layout l;
    l.channel_dims.resize(static_cast<std::size_t>(n_channels));
    for (int i = 0; i < n_channels; ++i) l.channel_dims[static_cast<std::size_t>(i)] = Space::channel_dim(i);
    l.action_dim = action_dim;
    l.history = history;
    l.delta_scale = scale_;
    return l;
  }

  /// @brief The encoding of a policy whose input is `policy` (e.g. one loaded from a checkpoint), with its
  /// δ scale; throws `std::invalid_argument` naming the first difference when the policy reads another
  /// shape of input than this space, action size and k give. `who` prefixes the message.
  [[nodiscard]] static input_encoding from_layout(
      const input_layout& policy, std::string_view who = "lans::input_encoding::from_layout") {
    const std::string diff = policy.mismatch(input_encoding(0.25).layout());
    if (!diff.empty()) {
      throw std::invalid_argument(std::string(who) + ": the policy's input does not fit this AMDP: " + diff);
    }
    return input_encoding(policy.delta_scale);
  }

  /// @brief Writes the input of observation `o` into `out` (dim × 1, any scalar; a column block works).
  template <class S, class Derived>
  void encode(const observation_type<S>& o, const Eigen::MatrixBase<Derived>& out_) const {
    auto& out = const_cast<Eigen::MatrixBase<Derived>&>(out_);  // Eigen's idiom for writable blocks
    require_shape("lans::input_encoding::encode", "out", out, dim, 1, "dim x 1");
    using T = typename Derived::Scalar;
    // Element loops: GCC 12 warns about Eigen's (never taken) packet path on small fixed vectors.
    for (int j = 0; j < state_dim; ++j) out(j, 0) = static_cast<T>(o.imputed[j]);
    for (int i = 0; i < n_channels; ++i) out(delta_row + i, 0) = scaled_delta<S, T>(o.delta[i]);
    write_history(o, out, history_row);
  }

  /// @brief Writes only the action-history rows of `o` (history_dim × 1), as a replay stores them.
  template <class S, class Derived>
  void encode_history(const observation_type<S>& o, const Eigen::MatrixBase<Derived>& out_) const {
    auto& out = const_cast<Eigen::MatrixBase<Derived>&>(out_);
    require_shape("lans::input_encoding::encode_history", "out", out, history_dim, 1, "history_dim x 1");
    write_history(o, out, 0);
  }

  /// @brief õ (Eq. 38): the input of `current` had every channel read at this step lost its reading,
  /// the one-step form of LANS masking: those channels fall back to `previous`'s hold-last values and
  /// δ_{t−1} + 1; every other row is `current`'s.
  template <class S, class Derived>
  void encode_masked(const observation_type<S>& previous, const observation_type<S>& current,
                     const Eigen::MatrixBase<Derived>& out_) const {
    auto& out = const_cast<Eigen::MatrixBase<Derived>&>(out_);
    encode(current, out);
    using T = typename Derived::Scalar;
    for (int i = 0; i < n_channels; ++i) {
      if (!current.received[i]) continue;
      const int off = Space::offset(i), d = Space::channel_dim(i);
      for (int j = off; j < off + d; ++j) out(j, 0) = static_cast<T>(previous.imputed[j]);
      out(delta_row + i, 0) = scaled_delta<S, T>(previous.delta[i] + 1);
    }
  }

  /// @brief Writes one input column per batch column (dim × B·L): `batch`'s hold-last values and δ,
  /// and the action-history rows `history` (history_dim × B·L) the replay recorded.
  template <class S, class DerivedH, class Derived>
  void encode(const sequence_batch<S, Space>& batch, const Eigen::MatrixBase<DerivedH>& history,
              const Eigen::MatrixBase<Derived>& out_) const {
    auto& out = const_cast<Eigen::MatrixBase<Derived>&>(out_);
    const Eigen::Index cols = batch.imputed.cols();
    require_shape("lans::input_encoding::encode", "history", history, history_dim, cols,
                  "history_dim x the batch's B·L");
    require_shape("lans::input_encoding::encode", "out", out, dim, cols, "dim x the batch's B·L");
    using T = typename Derived::Scalar;
    out.topRows(state_dim) = batch.imputed.template cast<T>();
    out.middleRows(delta_row, n_channels) =
        (batch.delta.template cast<S>() * static_cast<S>(scale_)).matrix().template cast<T>();
    if constexpr (history_dim > 0) out.bottomRows(history_dim) = history.template cast<T>();
  }

  /// @brief Group id per input row: channel i for its values and its δ row, then one group per
  /// action-history row (a channel's values and δ switch together when a reading is lost).
  [[nodiscard]] std::vector<Eigen::Index> groups() const {
    std::vector<Eigen::Index> g(static_cast<std::size_t>(dim));
    for (int i = 0; i < n_channels; ++i) {
      for (int j = Space::offset(i); j < Space::offset(i) + Space::channel_dim(i); ++j)
        g[static_cast<std::size_t>(j)] = i;
      g[static_cast<std::size_t>(delta_row + i)] = i;
    }
    for (int j = history_row; j < dim; ++j) g[static_cast<std::size_t>(j)] = n_channels + (j - history_row);
    return g;
  }

 private:
  template <class S, class T>
  [[nodiscard]] T scaled_delta(int delta) const {
    return static_cast<T>(static_cast<S>(delta) * static_cast<S>(scale_));
  }

  template <class S, class Out>
  static void write_history(const observation_type<S>& o, Out& out, int row) {
    using T = typename Out::Scalar;
    for (int c = 0; c < history; ++c)
      for (int a = 0; a < action_dim; ++a) out(row + c * action_dim + a, 0) = static_cast<T>(o.actions(a, c));
  }

  double scale_;
};

/// @brief The network-input encoding of a policy acting on AMDP `A` (any type with a `space_type`, an
/// `action_dim` and a `history`, as every `AsyncMdp` has): its space, action size and k.
template <class A>
requires SignaledSpace<typename A::space_type>
using encoding_for = input_encoding<typename A::space_type, A::action_dim, A::history>;

}  // namespace lans
