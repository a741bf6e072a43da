/// @file sequence_checks.hpp
/// @brief The argument checks every recurrent pass over a time-major sequence batch shares.
#pragma once

#include <string>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/nn/types.hpp"

namespace lans::nn::detail {

/// @brief Throws, naming the bad value, unless x is in_dim x (L·batch) with L ≥ 1, the mask (if any)
/// has one entry per column and the initial state h0 (if any) is hidden x batch.
template <class T>
void check_sequence_batch(const char* where, const Eigen::Ref<const matrix<T>>& x, index in_dim, index hidden,
                          index batch, const row_mask<T>* mask, const matrix<T>* h0) {
  if (x.rows() != in_dim) {
    throw_invalid(where, "x.rows()", x.rows(), "must equal in_dim " + std::to_string(in_dim));
  }
  if (batch <= 0) throw_invalid(where, "batch", batch, "must be positive");
  if (x.cols() % batch != 0 || x.cols() == 0) {
    throw_invalid(where, "x.cols()", x.cols(),
                  "must be a positive multiple of batch " + std::to_string(batch));
  }
  if (mask != nullptr && mask->size() != x.cols()) {
    throw_invalid(where, "mask.size()", mask->size(), "must equal x.cols() " + std::to_string(x.cols()));
  }
  if (h0 != nullptr) require_shape(where, "h0", *h0, hidden, batch, "hidden x batch");
}

}  // namespace lans::nn::detail
