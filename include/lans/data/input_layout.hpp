/// @file input_layout.hpp
/// @brief The run-time description of a policy's network input: which channels of which sizes, how many
/// actions of history, and the δ scale. A trained policy carries it, so that it can say what it reads.
#pragma once

#include <string>
#include <vector>

#include "lans/core/archive.hpp"
#include "lans/core/error.hpp"

namespace lans {

/// @brief What a policy's input is made of (the layout of `input_encoding`, docs/paper-readings.md §4
/// and §14): the values of `channel_dims.size()` channels of the given dimensions, one δ·delta_scale row
/// per channel, then the last `history` actions of `action_dim` each.
///
/// The agent holds the layout it was trained with and saves it with its networks; `input_encoding`
/// makes one (`layout()`) and checks one against its compile-time space (`from_layout`), so that a
/// policy loaded for an AMDP of another shape is refused with the difference named.
struct input_layout {
  std::vector<int> channel_dims;  ///< dim S_i of each channel, in order
  int action_dim = 0;             ///< |A|
  int history = 0;                ///< k, the actions of history in the input
  double delta_scale = 0.25;      ///< the factor on δ

  /// @brief A layout of exactly `features` inputs and `action_dim` actions with no AMDP behind it (one
  /// channel of features − 1 values and its δ row, no action history): for tests and benchmarks of the
  /// networks alone. Throws `std::invalid_argument` for features < 2 or action_dim < 1.
  [[nodiscard]] static input_layout flat(int features, int action_dim) {
    if (features < 2) throw_invalid("lans::input_layout::flat", "features", features, "must be at least 2");
    if (action_dim < 1)
      throw_invalid("lans::input_layout::flat", "action_dim", action_dim, "must be at least 1");
    return input_layout{{features - 1}, action_dim, 0, 0.25};
  }

  /// @brief Σ dim S_i.
  [[nodiscard]] int state_dim() const noexcept {
    int s = 0;
    for (const int d : channel_dims) s += d;
    return s;
  }
  /// @brief Number of channels n.
  [[nodiscard]] int n_channels() const noexcept { return static_cast<int>(channel_dims.size()); }
  /// @brief Input features: values, δ rows and the action history.
  [[nodiscard]] int dim() const noexcept { return state_dim() + n_channels() + history * action_dim; }

  /// @brief "" when this layout (a policy's) reads what `amdp` (the layout an AMDP produces) gives,
  /// else the first difference in words. The δ scale is the policy's own and never a mismatch.
  [[nodiscard]] std::string mismatch(const input_layout& amdp) const {
    if (n_channels() != amdp.n_channels()) {
      return "the policy reads " + std::to_string(n_channels()) + " channels, the AMDP has " +
             std::to_string(amdp.n_channels());
    }
    for (int i = 0; i < n_channels(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (channel_dims[k] != amdp.channel_dims[k]) {
        return "channel " + std::to_string(i) + " has dimension " + std::to_string(channel_dims[k]) +
               " in the policy, " + std::to_string(amdp.channel_dims[k]) + " in the AMDP";
      }
    }
    if (action_dim != amdp.action_dim) {
      return "the policy acts in " + std::to_string(action_dim) + " dimensions, the AMDP in " +
             std::to_string(amdp.action_dim);
    }
    if (history != amdp.history) {
      return "the policy reads the last " + std::to_string(history) +
             " actions (k), the AMDP's observation " + std::to_string(amdp.history);
    }
    return {};
  }

  /// @brief Equal in every field.
  friend bool operator==(const input_layout&, const input_layout&) = default;
};

/// @brief The fields of an input layout (the head of every saved policy): channel sizes, |A|, k, δ scale.
template <Archive Ar>
void serialize(Ar& ar, input_layout& l) {
  ar(field("channel_dims", l.channel_dims), field("action_dim", l.action_dim), field("history", l.history),
     field("delta_scale", l.delta_scale));
}

}  // namespace lans
