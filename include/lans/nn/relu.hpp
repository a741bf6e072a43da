/// @file relu.hpp
/// @brief Rectified linear unit, max(x, 0) per element; no parameters.
#pragma once

#include "lans/core/error.hpp"
#include "lans/nn/layer_concepts.hpp"

namespace lans::nn {

/// @brief ReLU over `dim` features. Works in place (x and y may be the same matrix).
template <NnScalar T>
class relu {
 public:
  using scalar = T;

  /// @brief A 0-feature placeholder.
  relu() = default;
  /// @brief ReLU over `dim` features; dim must be positive.
  explicit relu(index dim) : dim_(dim) {
    if (dim <= 0) throw_invalid("lans::nn::relu", "dim", dim, "must be positive");
  }

  /// @brief Number of input features.
  [[nodiscard]] index in_dim() const noexcept { return dim_; }
  /// @brief Number of output features (equal to the input).
  [[nodiscard]] index out_dim() const noexcept { return dim_; }
  /// @brief ReLU has no parameters.
  [[nodiscard]] static constexpr index param_count() noexcept { return 0; }
  /// @brief Nothing to initialise.
  void init(T* /*p*/, lans::rng& /*g*/) const noexcept {}

  /// @brief y = max(x, 0).
  void forward(const T* /*p*/, const Eigen::Ref<const matrix<T>>& x, Eigen::Ref<matrix<T>> y) const {
    y = x.cwiseMax(T(0));
  }

  /// @brief dx = dy where the output y is positive, else 0 (the subgradient at 0 is taken as 0).
  void backward(const T* /*p*/, T* /*g*/, const Eigen::Ref<const matrix<T>>& /*x*/,
                const Eigen::Ref<const matrix<T>>& y, const Eigen::Ref<const matrix<T>>& dy,
                Eigen::Ref<matrix<T>> dx) const {
    dx = (y.array() > T(0)).select(dy, T(0));
  }

 private:
  index dim_ = 0;
};

static_assert(ColumnLayer<relu<float>> && ColumnLayer<relu<double>>);

}  // namespace lans::nn
