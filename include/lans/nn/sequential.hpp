/// @file sequential.hpp
/// @brief Compile-time composition of column layers, and the MLP type generated from a spec.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <string>
#include <tuple>
#include <utility>

#include "lans/core/error.hpp"
#include "lans/nn/dense.hpp"
#include "lans/nn/relu.hpp"

namespace lans::nn {

/// @brief Layers applied one after another; the layer list is a template argument, so calls are static.
///
/// Parameters of layer i live at `p + offset(i)` of one flat buffer. Activations live in a
/// `workspace` owned by the caller, so a network can keep one for training and another for acting.
template <NnScalar T, ColumnLayer... Layers>
class sequential {
  static_assert(sizeof...(Layers) > 0, "lans::nn::sequential needs at least one layer");
  static_assert((std::same_as<typename Layers::scalar, T> && ...),
                "lans::nn::sequential: every layer must use the sequential's scalar type");

 public:
  using scalar = T;
  /// @brief Number of layers.
  static constexpr std::size_t size = sizeof...(Layers);

  /// @brief Per-layer outputs (forward) and output gradients (backward).
  struct workspace {
    /// act[i]: output of layer i; not written for a dense layer followed by a ReLU, which run as one pass
    /// (act[i + 1] holds max(W x + b, 0))
    std::array<matrix<T>, size> act;
    /// grad[i]: dL/d act[i] (last one unused); not written for a ReLU followed by a dense layer, whose
    /// input gradient goes straight to grad[i - 1]
    std::array<matrix<T>, size> grad;
  };

  /// @brief An empty composition (placeholder).
  sequential() = default;

  /// @brief Composes the given layers; consecutive dimensions must match.
  explicit sequential(Layers... layers) : layers_(std::move(layers)...) {
    offsets_[0] = 0;
    set_offsets(std::make_index_sequence<size>{});
  }

  /// @brief The i-th layer.
  template <std::size_t I>
  [[nodiscard]] const auto& layer() const noexcept {
    return std::get<I>(layers_);
  }
  /// @brief Offset of layer i's parameters in the flat buffer.
  [[nodiscard]] index offset(std::size_t i) const noexcept { return offsets_[i]; }
  /// @brief Input features of the first layer.
  [[nodiscard]] index in_dim() const noexcept { return std::get<0>(layers_).in_dim(); }
  /// @brief Output features of the last layer.
  [[nodiscard]] index out_dim() const noexcept { return std::get<size - 1>(layers_).out_dim(); }
  /// @brief Total parameters of all layers.
  [[nodiscard]] index param_count() const noexcept { return offsets_[size]; }

  /// @brief Initialises every layer in order from one generator.
  void init(T* p, lans::rng& g) const {
    std::apply(
        [&](const auto&... l) {
          std::size_t i = 0;
          (l.init(p + offsets_[i++], g), ...);
        },
        layers_);
  }

  /// @brief Sizes the workspace for `cols` columns; allocates only when the shape changes.
  void reserve(workspace& ws, index cols) const { reserve_impl(ws, cols, std::make_index_sequence<size>{}); }

  /// @brief Runs every layer on x; returns the last output (a reference into ws).
  const matrix<T>& forward(const T* p, const Eigen::Ref<const matrix<T>>& x, workspace& ws) const {
    reserve(ws, x.cols());
    forward_impl<0>(p, x, ws);
    return ws.act[size - 1];
  }

  /// @brief Backpropagates dy (dL/d output) through the layers of the last forward with the same x.
  ///
  /// Writes dL/dx into dx; when g is not null accumulates parameter gradients into g (same layout as p).
  void backward(const T* p, T* g, const Eigen::Ref<const matrix<T>>& x, const Eigen::Ref<const matrix<T>>& dy,
                workspace& ws, Eigen::Ref<matrix<T>> dx) const {
    backward_impl<size - 1>(p, g, x, dy, ws, dx);
  }

  /// @brief forward() restricted to columns [c0, c0 + nc) of a workspace already sized by reserve().
  ///
  /// Column ranges are independent, so two threads may fill disjoint ranges of one workspace.
  void forward_cols(const T* p, const Eigen::Ref<const matrix<T>>& x, workspace& ws, index c0,
                    index nc) const {
    forward_cols_impl<0>(p, x, ws, c0, nc);
  }

  /// @brief backward_input() restricted to columns [c0, c0 + nc) (after a full forward()).
  void backward_input_cols(const T* p, const Eigen::Ref<const matrix<T>>& x,
                           const Eigen::Ref<const matrix<T>>& dy, workspace& ws, Eigen::Ref<matrix<T>> dx,
                           index c0, index nc) const {
    backward_cols_impl<size - 1>(p, x, dy, ws, dx, c0, nc);
  }

  /// @brief The input-gradient chain alone: fills ws.grad and dx, no parameter gradient.
  ///
  /// With backward_params() afterwards this equals backward(); the split lets the dW products run
  /// concurrently with the layers below (the backbone overlaps them with the GRU's BPTT).
  void backward_input(const T* p, const Eigen::Ref<const matrix<T>>& x, const Eigen::Ref<const matrix<T>>& dy,
                      workspace& ws, Eigen::Ref<matrix<T>> dx) const {
    backward_impl<size - 1>(p, nullptr, x, dy, ws, dx);
  }

  /// @brief Accumulates the parameter gradients into g from the ws.grad left by backward_input().
  void backward_params(T* g, const Eigen::Ref<const matrix<T>>& x, const Eigen::Ref<const matrix<T>>& dy,
                       workspace& ws) const {
    params_impl(g, x, dy, ws, std::make_index_sequence<size>{});
  }

 private:
  template <std::size_t... I>
  void set_offsets(std::index_sequence<I...>) {
    ((offsets_[I + 1] = offsets_[I] + std::get<I>(layers_).param_count()), ...);
    (check_link<I>(), ...);
  }
  template <std::size_t I>
  void check_link() const {
    if constexpr (I + 1 < size) {
      if (std::get<I>(layers_).out_dim() != std::get<I + 1>(layers_).in_dim()) {
        throw_invalid(
            "lans::nn::sequential", "layer " + std::to_string(I + 1) + " in_dim",
            std::get<I + 1>(layers_).in_dim(),
            "must equal the previous layer's out_dim " + std::to_string(std::get<I>(layers_).out_dim()));
      }
    }
  }
  template <std::size_t... I>
  void reserve_impl(workspace& ws, index cols, std::index_sequence<I...>) const {
    ((ws.act[I].resize(std::get<I>(layers_).out_dim(), cols)), ...);
    ((I + 1 < size ? ws.grad[I].resize(std::get<I>(layers_).out_dim(), cols) : void()), ...);
  }
  // Layer I is a dense layer and layer I + 1 a ReLU: their forward is one pass (dense::forward_relu), with
  // the bits of the two.
  template <std::size_t I>
  static constexpr bool dense_then_relu = [] {
    if constexpr (I + 1 < size) {
      return std::same_as<std::tuple_element_t<I, std::tuple<Layers...>>, dense<T>> &&
             std::same_as<std::tuple_element_t<I + 1, std::tuple<Layers...>>, relu<T>>;
    } else {
      return false;
    }
  }();
  // Layer I is a dense layer with a ReLU below it (layer I - 1): its input gradient through the ReLU is
  // one pass (dense::backward_input_relu).
  template <std::size_t I>
  static constexpr bool relu_then_dense = [] {
    if constexpr (I >= 1 && I < size) {
      return std::same_as<std::tuple_element_t<I - 1, std::tuple<Layers...>>, relu<T>> &&
             std::same_as<std::tuple_element_t<I, std::tuple<Layers...>>, dense<T>>;
    } else {
      return false;
    }
  }();

  // The input of layer I: x for the first, else the previous layer's output.
  template <std::size_t I>
  Eigen::Ref<const matrix<T>> input_of(const Eigen::Ref<const matrix<T>>& x, workspace& ws) const {
    if constexpr (I == 0) {
      return x;
    } else {
      return ws.act[I - 1];
    }
  }

  template <std::size_t I>
  void forward_impl(const T* p, const Eigen::Ref<const matrix<T>>& x, workspace& ws) const {
    forward_cols_impl<I>(p, x, ws, 0, x.cols());
  }

  template <std::size_t I>
  void backward_impl(const T* p, T* g, const Eigen::Ref<const matrix<T>>& x,
                     const Eigen::Ref<const matrix<T>>& dy, workspace& ws, Eigen::Ref<matrix<T>> dx) const {
    const auto& l = std::get<I>(layers_);
    T* gi = g == nullptr ? nullptr : g + offsets_[I];
    const Eigen::Ref<const matrix<T>> dyi = I + 1 == size ? dy : Eigen::Ref<const matrix<T>>(ws.grad[I]);
    if constexpr (relu_then_dense<I>) {
      // This layer's input is the ReLU's output; the ReLU's input gradient is written at once.
      if (gi != nullptr) l.backward_params(gi, ws.act[I - 1], dyi);
      if constexpr (I == 1) {
        l.backward_input_relu(p + offsets_[I], dyi, ws.act[0], dx);
      } else {
        l.backward_input_relu(p + offsets_[I], dyi, ws.act[I - 1], ws.grad[I - 2]);
        backward_impl<I - 2>(p, g, x, dy, ws, dx);
      }
    } else if constexpr (I == 0) {
      l.backward(p + offsets_[0], gi, x, ws.act[0], dyi, dx);
    } else {
      l.backward(p + offsets_[I], gi, ws.act[I - 1], ws.act[I], dyi, ws.grad[I - 1]);
      backward_impl<I - 1>(p, g, x, dy, ws, dx);
    }
  }

  template <std::size_t I>
  void forward_cols_impl(const T* p, const Eigen::Ref<const matrix<T>>& x, workspace& ws, index c0,
                         index nc) const {
    const Eigen::Ref<const matrix<T>> whole = input_of<I>(x, ws);
    const auto in = whole.middleCols(c0, nc);
    if constexpr (dense_then_relu<I>) {
      // act[I] (the pre-activation) is not written: nothing reads it, the ReLU's backward reads act[I + 1].
      std::get<I>(layers_).forward_relu(p + offsets_[I], in, ws.act[I + 1].middleCols(c0, nc));
      if constexpr (I + 2 < size) forward_cols_impl<I + 2>(p, x, ws, c0, nc);
    } else {
      std::get<I>(layers_).forward(p + offsets_[I], in, ws.act[I].middleCols(c0, nc));
      if constexpr (I + 1 < size) forward_cols_impl<I + 1>(p, x, ws, c0, nc);
    }
  }
  template <std::size_t I>
  void backward_cols_impl(const T* p, const Eigen::Ref<const matrix<T>>& x,
                          const Eigen::Ref<const matrix<T>>& dy, workspace& ws, Eigen::Ref<matrix<T>> dx,
                          index c0, index nc) const {
    const auto& l = std::get<I>(layers_);
    const Eigen::Ref<const matrix<T>> dyi =
        I + 1 == size ? dy.middleCols(c0, nc) : Eigen::Ref<const matrix<T>>(ws.grad[I].middleCols(c0, nc));
    if constexpr (relu_then_dense<I>) {
      if constexpr (I == 1) {
        l.backward_input_relu(p + offsets_[I], dyi, ws.act[0].middleCols(c0, nc), dx.middleCols(c0, nc));
      } else {
        l.backward_input_relu(p + offsets_[I], dyi, ws.act[I - 1].middleCols(c0, nc),
                              ws.grad[I - 2].middleCols(c0, nc));
        backward_cols_impl<I - 2>(p, x, dy, ws, dx, c0, nc);
      }
    } else if constexpr (I == 0) {
      l.backward(p + offsets_[0], nullptr, x.middleCols(c0, nc), ws.act[0].middleCols(c0, nc), dyi,
                 dx.middleCols(c0, nc));
    } else {
      l.backward(p + offsets_[I], nullptr, ws.act[I - 1].middleCols(c0, nc), ws.act[I].middleCols(c0, nc),
                 dyi, ws.grad[I - 1].middleCols(c0, nc));
      backward_cols_impl<I - 1>(p, x, dy, ws, dx, c0, nc);
    }
  }
  template <std::size_t... I>
  void params_impl(T* g, const Eigen::Ref<const matrix<T>>& x, const Eigen::Ref<const matrix<T>>& dy,
                   workspace& ws, std::index_sequence<I...>) const {
    (param_grad<I>(g, x, dy, ws), ...);
  }
  template <std::size_t I>
  void param_grad(T* g, const Eigen::Ref<const matrix<T>>& x, const Eigen::Ref<const matrix<T>>& dy,
                  workspace& ws) const {
    const auto& l = std::get<I>(layers_);
    if (l.param_count() == 0) return;
    const Eigen::Ref<const matrix<T>> xi =
        I == 0 ? x : Eigen::Ref<const matrix<T>>(ws.act[I == 0 ? 0 : I - 1]);
    const Eigen::Ref<const matrix<T>> dyi = I + 1 == size ? dy : Eigen::Ref<const matrix<T>>(ws.grad[I]);
    if constexpr (requires { l.backward_params(g, xi, dyi); }) {
      l.backward_params(g + offsets_[I], xi, dyi);
    } else {
      // A layer without a split form: recompute its input gradient into a scratch buffer.
      matrix<T> scratch(l.in_dim(), xi.cols());
      l.backward(nullptr, g + offsets_[I], xi, ws.act[I], dyi, scratch);
    }
  }

  std::tuple<Layers...> layers_;
  std::array<index, size + 1> offsets_{};
};

namespace detail {
template <class T, int K, class... Ls>
struct make_mlp {
  using type = typename make_mlp<T, K - 1, Ls..., dense<T>, relu<T>>::type;
};
template <class T, class... Ls>
struct make_mlp<T, 0, Ls...> {
  using type = sequential<T, Ls..., dense<T>>;
};
}  // namespace detail

/// @brief The type `dense, relu` repeated `hidden_layers` times, then a final `dense` (no activation).
template <NnScalar T, int hidden_layers>
using mlp_t = typename detail::make_mlp<T, hidden_layers>::type;

/// @brief Builds an mlp_t: in -> hidden (ReLU) x hidden_layers -> out.
template <NnScalar T, int hidden_layers>
[[nodiscard]] mlp_t<T, hidden_layers> make_mlp(index in, index hidden, index out) {
  static_assert(hidden_layers >= 0, "lans::nn::make_mlp: hidden_layers must be >= 0");
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    constexpr std::size_t n = 2 * static_cast<std::size_t>(hidden_layers) + 1;
    auto make = [&]<std::size_t J>(std::integral_constant<std::size_t, J>) {
      if constexpr (J % 2 == 1) {
        return relu<T>(hidden);
      } else {
        return dense<T>(J == 0 ? in : hidden, J + 1 == n ? out : hidden);
      }
    };
    return mlp_t<T, hidden_layers>(make(std::integral_constant<std::size_t, I>{})...);
  }
  (std::make_index_sequence<2 * static_cast<std::size_t>(hidden_layers) + 1>{});
}

}  // namespace lans::nn
