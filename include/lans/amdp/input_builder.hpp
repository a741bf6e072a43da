/// @file input_builder.hpp
/// @brief Builds the flat network input [imputed values, δ·scale, action history] for a whole batch.
#pragma once

#include <Eigen/Core>

#include "lans/amdp/sequence_batch.hpp"
#include "lans/core/error.hpp"

namespace lans {

/// @brief Writes one network-input column per batch column: rows [imputed (state_dim), δ·delta_scale
/// (n_channels), action history (the rows of `action_history`)], the layout of
/// `async_env::write_network_input`.
template <class Scalar, class Space, class DerivedA, class DerivedOut>
void build_network_input(const sequence_batch<Scalar, Space>& batch,
                         const Eigen::MatrixBase<DerivedA>& action_history, double delta_scale,
                         Eigen::MatrixBase<DerivedOut>& out) {
  constexpr int sd = Space::dim, nc = Space::n_channels;
  const Eigen::Index cols = batch.imputed.cols();
  if (action_history.cols() != cols) {
    throw_invalid("lans::build_network_input", "action_history.cols()", action_history.cols(),
                  "must equal the batch's B·L = " + std::to_string(cols));
  }
  if (out.rows() != sd + nc + action_history.rows() || out.cols() != cols) {
    throw_invalid("lans::build_network_input", "out.rows()", out.rows(),
                  "must be state_dim + n_channels + history rows = " +
                      std::to_string(sd + nc + action_history.rows()) + " with B·L columns");
  }
  out.topRows(sd) = batch.imputed;
  out.middleRows(sd, nc) = (batch.delta.template cast<Scalar>() * static_cast<Scalar>(delta_scale)).matrix();
  if (action_history.rows() > 0) out.bottomRows(action_history.rows()) = action_history;
}

}  // namespace lans
