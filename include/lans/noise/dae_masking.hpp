/// @file dae_masking.hpp
/// @brief DAE baseline (Sec. 5.2, docs/paper-readings.md §7): time-unaware masking of input coordinates.
#pragma once

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/data/window_history.hpp"

namespace lans {

/// @brief How `dae_masking` chooses the coordinates it masks.
enum class dae_selection {
  fixed,        ///< exactly round(ν·d) of the d value coordinates per step, uniformly without replacement
  independent,  ///< each value coordinate independently with probability ν
};

/// @brief Name of a DAE mode (`fixed`, `independent`), as config files spell it.
[[nodiscard]] inline std::string_view to_string(dae_selection m) noexcept {
  return m == dae_selection::fixed ? "fixed" : "independent";
}

/// @brief The DAE modes as config files spell them, for `config_table::schema`.
[[nodiscard]] constexpr std::string_view config_choices(dae_selection) noexcept {
  return "fixed, independent";
}

/// @brief Parses a DAE mode; throws `std::invalid_argument` naming an unknown one.
inline void parse_config_value(std::string_view text, dae_selection& out) {
  if (text == "fixed") {
    out = dae_selection::fixed;
  } else if (text == "independent") {
    out = dae_selection::independent;
  } else {
    throw std::invalid_argument("lans::dae_masking: dae_mode = \"" + std::string(text) +
                                "\" is unknown; known: fixed, independent");
  }
}

/// @brief Sets value coordinates of the network input (the hold-last values) to 0; δ and the received
/// mask are left as recorded.
///
/// The paper masks "a fixed percentage ν of input coordinates at every gradient step": by default
/// exactly round(ν·d) of the d value coordinates of every step of every window, chosen uniformly without
/// replacement (`dae_selection::fixed`); `dae_selection::independent` masks each coordinate with probability
/// ν.
class dae_masking {
 public:
  static constexpr std::string_view name = "dae";  ///< method name

  /// @brief ν ∈ [0, 1], the fraction of masked coordinates (paper: 0.5), and how they are chosen.
  explicit dae_masking(double nu = 0.5, dae_selection mode = dae_selection::fixed) : nu_(nu), mode_(mode) {
    require_in_closed("lans::dae_masking", "nu", nu, 0.0, 1.0);
  }

  /// @brief Masks `batch.imputed` in place (what lies before the windows is not read).
  template <class Scalar, class Space, class H = no_window_history>
  void apply(sequence_batch<Scalar, Space>& batch, rng& g, const H& /*history*/ = {}) const {
    if (nu_ == 0.0) return;
    constexpr int d = Space::dim;
    if (mode_ == dae_selection::independent) {
      for (Eigen::Index c = 0; c < batch.imputed.cols(); ++c)
        for (Eigen::Index r = 0; r < d; ++r)
          if (random::bernoulli(g, nu_)) batch.imputed(r, c) = Scalar(0);
      return;
    }
    const int k = masked_count(d);
    std::array<int, static_cast<std::size_t>(d)> idx{};
    for (Eigen::Index c = 0; c < batch.imputed.cols(); ++c) {
      for (int j = 0; j < d; ++j) idx[static_cast<std::size_t>(j)] = j;
      // The first k entries of a partial Fisher–Yates shuffle: a uniform k-subset.
      for (int j = 0; j < k; ++j) {
        const int pick = j + static_cast<int>(random::uniform_index(g, static_cast<std::uint64_t>(d - j)));
        std::swap(idx[static_cast<std::size_t>(j)], idx[static_cast<std::size_t>(pick)]);
        batch.imputed(idx[static_cast<std::size_t>(j)], c) = Scalar(0);
      }
    }
  }

  /// @brief The number of coordinates the fixed mode masks per step out of d: round(ν·d).
  [[nodiscard]] int masked_count(int d) const noexcept { return static_cast<int>(std::lround(nu_ * d)); }
  /// @brief ν.
  [[nodiscard]] double nu() const noexcept { return nu_; }
  /// @brief How the coordinates are chosen.
  [[nodiscard]] dae_selection mode() const noexcept { return mode_; }

 private:
  double nu_;
  dae_selection mode_;
};

}  // namespace lans
