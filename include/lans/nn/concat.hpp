/// @file concat.hpp
/// @brief Row-wise concatenation [a; b] of two feature matrices with the same columns.
#pragma once

#include "lans/core/error.hpp"
#include "lans/nn/layer_concepts.hpp"

namespace lans::nn {

/// @brief Stacks a (a_dim x N) on top of b (b_dim x N). The backbone writes its two branches straight
/// into the blocks of one buffer instead (no copy); this type is the stand-alone form of the same map.
template <NnScalar T>
class concat {
 public:
  using scalar = T;

  /// @brief A placeholder with no features.
  concat() = default;
  /// @brief Concatenation of an a_dim-row and a b_dim-row input; both must be positive.
  concat(index a_dim, index b_dim) : a_(a_dim), b_(b_dim) {
    if (a_dim <= 0) throw_invalid("lans::nn::concat", "a_dim", a_dim, "must be positive");
    if (b_dim <= 0) throw_invalid("lans::nn::concat", "b_dim", b_dim, "must be positive");
  }

  /// @brief Rows of the first input.
  [[nodiscard]] index a_dim() const noexcept { return a_; }
  /// @brief Rows of the second input.
  [[nodiscard]] index b_dim() const noexcept { return b_; }
  /// @brief Rows of the output.
  [[nodiscard]] index out_dim() const noexcept { return a_ + b_; }

  /// @brief y = [a; b].
  void forward(const Eigen::Ref<const matrix<T>>& a, const Eigen::Ref<const matrix<T>>& b,
               Eigen::Ref<matrix<T>> y) const {
    y.topRows(a_) = a;
    y.bottomRows(b_) = b;
  }

  /// @brief Splits dy into the gradients of the two inputs.
  void backward(const Eigen::Ref<const matrix<T>>& dy, Eigen::Ref<matrix<T>> da,
                Eigen::Ref<matrix<T>> db) const {
    da = dy.topRows(a_);
    db = dy.bottomRows(b_);
  }

 private:
  index a_ = 0;
  index b_ = 0;
};

}  // namespace lans::nn
