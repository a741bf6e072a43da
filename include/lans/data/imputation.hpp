/// @file imputation.hpp
/// @brief Hold-last imputation (Sec. 3.2, Algorithm 1, docs/paper-readings.md §4): ⊥ ← s_{t−δ}, recomputing δ.
#pragma once

#include "lans/data/sequence_batch.hpp"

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

}  // namespace lans
