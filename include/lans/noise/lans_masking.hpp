/// @file lans_masking.hpp
/// @brief LANS noise simulation (Eq. 6): mask each sub-trajectory down to a random ω_b ∈ [c·ω̃, ω̃].
#pragma once

#include <string_view>
#include <type_traits>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/data/imputation.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/data/window_history.hpp"

namespace lans {

/// @brief Eq. 6 with docs/paper-readings.md §5: per sub-trajectory draw ω_b ~ U[c·ω̃, ω̃] and mask each
/// received reading with probability (ω̃ − ω_b)/ω̃; then recompute δ and the hold-last values.
///
/// Since ω_b/ω̃ ~ U[c, 1], ω̃ itself is not needed: the keep probability c_b is drawn from U[c, 1].
/// Masking a renewal process is thinning (docs/paper-readings.md §6). When the caller passes the
/// recordings behind the windows (a `WindowHistory`, as `sac::replay_window_history` provides) the
/// readings before each window are thinned with the same c_b (`thin_prefix`) and an all-read reset
/// reading is kept, so sub-trajectory b is an exact sample of A[ω_b] from its first step on; without
/// one (`no_window_history`) the prefix is used as recorded. c = 1 changes nothing. Already-null
/// readings stay null.
class lans_masking {
 public:
  static constexpr std::string_view name = "lans";  ///< method name

  /// @brief c ∈ (0, 1], the lower end of the simulated noise range as a fraction of ω̃ (paper: 0.5).
  explicit lans_masking(double c = 0.5) : c_(c) {
    require_in_open_closed("lans::lans_masking", "c", c, 0.0, 1.0);
  }

  /// @brief Masks `batch` in place (Eq. 6) and recomputes its imputation; `history`: the recordings
  /// behind the windows, or `no_window_history`.
  template <class Scalar, class Space, class H = no_window_history>
  void apply(sequence_batch<Scalar, Space>& batch, rng& g, const H& history = {}) const {
    constexpr bool with_history = WindowHistory<H, Scalar>;
    static_assert(with_history || std::is_same_v<H, no_window_history>,
                  "lans::lans_masking::apply: the history argument must model lans::WindowHistory for the "
                  "batch's scalar, or be lans::no_window_history");
    for (int b = 0; b < batch.batch; ++b) {
      const double keep = c_ == 1.0 ? 1.0 : random::uniform<double>(g, c_, 1.0);
      if constexpr (with_history) thin_prefix(batch, history, b, keep, g);
      for (int t = 0; t < batch.length; ++t) {
        const Eigen::Index col = batch.column(t, b);
        if constexpr (with_history) {
          if (is_reset_reading(history, b, t)) continue;
        }
        for (int i = 0; i < Space::n_channels; ++i) {
          if (batch.received(i, col) && !random::bernoulli(g, keep)) batch.received(i, col) = false;
        }
      }
    }
    recompute_imputation(batch);
  }

  /// @brief c.
  [[nodiscard]] double c() const noexcept { return c_; }

 private:
  double c_;
};

}  // namespace lans
