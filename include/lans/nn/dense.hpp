/// @file dense.hpp
/// @brief Fully connected (Linear) layer y = W x + b over the columns of a batch.
#pragma once

#include <cmath>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/nn/detail/gemm.hpp"
#include "lans/nn/layer_concepts.hpp"

namespace lans::nn {

/// @brief Linear layer with out x in weights W (column-major) followed by the bias b in the flat parameters.
template <NnScalar T>
class dense {
 public:
  using scalar = T;

  /// @brief A 0 x 0 placeholder, so that containers of layers can be default-constructed.
  dense() = default;

  /// @brief A layer mapping `in` features to `out` features; both must be positive.
  dense(index in, index out) : in_(in), out_(out) {
    if (in <= 0) throw_invalid("lans::nn::dense", "in", in, "must be positive");
    if (out <= 0) throw_invalid("lans::nn::dense", "out", out, "must be positive");
  }

  /// @brief Number of input features.
  [[nodiscard]] index in_dim() const noexcept { return in_; }
  /// @brief Number of output features.
  [[nodiscard]] index out_dim() const noexcept { return out_; }
  /// @brief Parameters in the flat layout: out*in weights, then out biases.
  [[nodiscard]] index param_count() const noexcept { return out_ * in_ + out_; }

  /// @brief The weight matrix viewed inside the flat parameters p.
  [[nodiscard]] Eigen::Map<const matrix<T>> weight(const T* p) const { return {p, out_, in_}; }
  /// @brief The bias vector viewed inside the flat parameters p.
  [[nodiscard]] Eigen::Map<const vector<T>> bias(const T* p) const { return {p + out_ * in_, out_}; }

  /// @brief PyTorch's default scheme: W and b uniform in [-1/sqrt(in), 1/sqrt(in)), drawn in layout order.
  void init(T* p, lans::rng& g) const {
    const double k = 1.0 / std::sqrt(static_cast<double>(in_));
    for (index i = 0; i < param_count(); ++i) p[i] = lans::random::uniform<T>(g, T(-k), T(k));
  }

  /// @brief y = W x + b for every column of x.
  void forward(const T* p, const Eigen::Ref<const matrix<T>>& x, Eigen::Ref<matrix<T>> y) const {
    // The products start from the bias: adding it after the product would be one more pass.
    detail::gemm_bias<T>(y, weight(p), x, bias(p), false);
  }

  /// @brief y = max(W x + b, 0): this layer and a ReLU after it in one pass (the same bits as the two).
  void forward_relu(const T* p, const Eigen::Ref<const matrix<T>>& x, Eigen::Ref<matrix<T>> y) const {
    detail::gemm_bias<T>(y, weight(p), x, bias(p), true);
  }

  /// @brief dx = W^T dy; when g is not null also g += (dW, db) = (dy x^T, row sums of dy).
  void backward(const T* p, T* g, const Eigen::Ref<const matrix<T>>& x,
                const Eigen::Ref<const matrix<T>>& /*y*/, const Eigen::Ref<const matrix<T>>& dy,
                Eigen::Ref<matrix<T>> dx) const {
    if (g != nullptr) backward_params(g, x, dy);
    backward_input(p, dy, dx);
  }

  /// @brief Accumulates only the parameter gradients: g += (dy x^T, row sums of dy).
  void backward_params(T* g, const Eigen::Ref<const matrix<T>>& x,
                       const Eigen::Ref<const matrix<T>>& dy) const {
    Eigen::Map<matrix<T>> gw(g, out_, in_);
    Eigen::Map<vector<T>> gb(g + out_ * in_, out_);
    detail::gemm_bt<T>(gw, dy, x, true);
    gb.noalias() += dy.rowwise().sum();
  }

  /// @brief Writes only the input gradient dx = W^T dy.
  void backward_input(const T* p, const Eigen::Ref<const matrix<T>>& dy, Eigen::Ref<matrix<T>> dx) const {
    detail::gemm_at<T>(dx, weight(p), dy, false);
  }

  /// @brief The input gradient through a ReLU below this layer: dx = W^T dy where `relu_out` (this layer's
  /// input, the ReLU's output) is positive, else 0; the same bits as backward_input() and relu::backward().
  void backward_input_relu(const T* p, const Eigen::Ref<const matrix<T>>& dy,
                           const Eigen::Ref<const matrix<T>>& relu_out, Eigen::Ref<matrix<T>> dx) const {
    detail::gemm_at_masked<T>(dx, weight(p), dy, relu_out);
  }

  /// @brief Adds the input gradient: dx += W^T dy.
  void backward_input_add(const T* p, const Eigen::Ref<const matrix<T>>& dy, Eigen::Ref<matrix<T>> dx) const {
    detail::gemm_at<T>(dx, weight(p), dy, true);
  }

 private:
  index in_ = 0;
  index out_ = 0;
};

static_assert(ColumnLayer<dense<float>> && ColumnLayer<dense<double>>);

}  // namespace lans::nn
