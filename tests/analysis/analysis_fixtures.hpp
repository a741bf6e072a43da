// What the analysis tests share: a small actor, and machine epsilon as a double for tolerances.
#pragma once

#include <limits>

#include "lans/nn/actor.hpp"

namespace lans_test {

// Small enough that every Hessian is cheap, large enough for GRU and MLP nonlinearity to matter.
struct analysis_spec : lans::nn::backbone_spec {
  static constexpr int embed = 6, gru_hidden = 5, mlp_hidden = 8, mlp_layers = 2;
};

template <class T>
using analysis_actor = lans::nn::actor<T, analysis_spec>;

// ε of T, for tolerances computed in double.
template <class T>
double eps() {
  return static_cast<double>(std::numeric_limits<T>::epsilon());
}

}  // namespace lans_test
