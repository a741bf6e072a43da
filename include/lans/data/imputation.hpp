/// @file imputation.hpp
/// @brief Hold-last imputation (Sec. 3.2, Algorithm 1, docs/paper-readings.md §4): ⊥ ← s_{t−δ}, recomputing
/// δ.
#pragma once

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/data/window_history.hpp"

namespace lans {

/// @brief Recomputes `delta`, `values` and `imputed` of every column from `received` and the prefix.
///
/// A received step takes its reading (δ = 0); a null step keeps the previous hold-last values and
/// δ + 1. Readings are taken from `imputed` at received steps, which equals the reading there, so the
/// function is idempotent and may follow any masking of `received`.
template <class Scalar, class Space>
void recompute_imputation(sequence_batch<Scalar, Space>& batch) {
  for (int b = 0; b < batch.batch; ++b) {
    for (int i = 0; i < Space::n_channels; ++i) {
      const int off = Space::offset(i), dim = Space::channel_dim(i);
      Eigen::Index prev = -1;  // column of the previous step of this sub-trajectory
      for (int t = 0; t < batch.length; ++t) {
        const Eigen::Index c = batch.column(t, b);
        if (batch.received(i, c)) {
          batch.delta(i, c) = 0;
        } else {
          batch.values.col(c).segment(off, dim).setZero();
          if (prev < 0) {
            batch.delta(i, c) = batch.prefix_delta(i, b) + 1;
            batch.imputed.col(c).segment(off, dim) = batch.prefix_imputed.col(b).segment(off, dim);
          } else {
            batch.delta(i, c) = batch.delta(i, prev) + 1;
            batch.imputed.col(c).segment(off, dim) = batch.imputed.col(prev).segment(off, dim);
          }
        }
        prev = c;
      }
    }
  }
}

/// @brief True when step t of window b is the first step of an episode whose channels are all read at
/// reset: that reading belongs to every A[ω] (at_omega keeps the start option), so masking keeps it.
template <class H>
[[nodiscard]] bool is_reset_reading(const H& history, int b, int t) {
  return history.window_start(b) + t == 0 && history.start(b) == episode_start::all_read;
}

/// @brief Thins the readings before window b with keep probability `keep` and sets its prefix to the
/// last kept one: per channel, walk back from the window's first step reading by reading, keeping each
/// with probability `keep`, until one is kept (Eq. 6 applied to the whole history).
///
/// `h` holds the recordings behind the windows (`WindowHistory`). An all-read episode start keeps its
/// reset reading, as A[ω] does. Past a stationary start the earlier readings are drawn from the
/// channel's renewal law (`h.pre_episode_interval`; their values are ⊥ = 0, as before any reading in the
/// episode). With the window's own readings thinned by the same `keep` (see `lans_masking`), recomputing
/// the imputation gives an exact sample of A[keep·ω̃] at every step of the window.
template <class Scalar, class Space, WindowHistory<Scalar> H>
void thin_prefix(sequence_batch<Scalar, Space>& batch, const H& h, int b, double keep, rng& g) {
  const int w = h.window_start(b);
  if (w < 0) throw_invalid("lans::thin_prefix", "window_start", w, "must not be negative");
  const bool stationary = h.start(b) == episode_start::stationary;
  for (int i = 0; i < Space::n_channels; ++i) {
    auto interval = [&] { return h.pre_episode_interval(i, g); };
    const int off = Space::offset(i), dim = Space::channel_dim(i);
    if (w == 0 && !stationary) {
      // The reset reading is never masked, so nothing before it can show.
      batch.prefix_delta(i, b) = 0;
      batch.prefix_imputed.col(b).segment(off, dim).setZero();
      continue;
    }
    // r: frame of the latest reading not yet decided (negative: before the episode).
    int r = 0;
    if (w >= 1) {
      r = (w - 1) - h.delta(b, i, w - 1);
    } else {
      const int d0 = h.delta(b, i, 0);
      r = d0 > 0 ? -d0 : -interval();
    }
    for (;;) {
      const bool kept = (r == 0 && !stationary) || random::bernoulli(g, keep);
      if (kept) break;
      if (r > 0) {
        r = (r - 1) - h.delta(b, i, r - 1);
      } else {
        r -= interval();
      }
    }
    batch.prefix_delta(i, b) = (w - 1) - r;
    for (int j = off; j < off + dim; ++j) batch.prefix_imputed(j, b) = r >= 0 ? h.value(b, j, r) : Scalar(0);
  }
}

}  // namespace lans
