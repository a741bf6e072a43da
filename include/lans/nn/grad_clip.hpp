/// @file grad_clip.hpp
/// @brief Gradient clipping by global L2 norm, on flat gradient vectors.
#pragma once

#include <cmath>

#include "lans/core/error.hpp"
#include "lans/nn/layer_concepts.hpp"

namespace lans::nn {

/// @brief Scales g so that its L2 norm is at most max_norm (as torch.nn.utils.clip_grad_norm_); returns the
/// norm before.
template <NnScalar T>
T clip_grad_norm(Eigen::Ref<vector<T>> g, T max_norm) {
  require_positive("lans::nn::clip_grad_norm", "max_norm", max_norm);
  const T norm = g.norm();
  if (norm > max_norm) g *= max_norm / (norm + T(1e-6));
  return norm;
}

}  // namespace lans::nn
