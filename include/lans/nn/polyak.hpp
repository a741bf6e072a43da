/// @file polyak.hpp
/// @brief Polyak (exponential moving) averaging of parameters, for SAC's target critics.
#pragma once

#include "lans/core/error.hpp"
#include "lans/nn/network_concepts.hpp"

namespace lans::nn {

/// @brief target <- (1 - tau) target + tau source, element-wise; tau in [0, 1] (docs/paper-readings.md §11:
/// tau = 5e-3).
template <NnScalar T>
void polyak_update(Eigen::Ref<vector<T>> target, const Eigen::Ref<const vector<T>>& source, T tau) {
  require_in_closed("lans::nn::polyak_update", "tau", tau, T(0), T(1));
  if (target.size() != source.size()) {
    throw_invalid("lans::nn::polyak_update", "source.size()", source.size(),
                  "must equal target.size() " + std::to_string(target.size()));
  }
  target = (T(1) - tau) * target + tau * source;
}

/// @brief Polyak averaging of a whole network's flat parameters (both networks must have the same shape).
template <Network N>
void polyak_update(N& target, const N& source, typename N::scalar tau) {
  if (target.shape() != source.shape()) {
    throw_invalid("lans::nn::polyak_update", "source.param_count()", source.param_count(),
                  "networks must have the same shape");
  }
  polyak_update<typename N::scalar>(target.params(), source.params(), tau);
}

}  // namespace lans::nn
