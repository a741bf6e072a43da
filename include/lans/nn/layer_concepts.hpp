/// @file layer_concepts.hpp
/// @brief Concepts for the scalar types and the column-wise layers of lans::nn.
#pragma once

#include <concepts>
#include <type_traits>

#include "lans/core/random.hpp"
#include "lans/nn/types.hpp"

namespace lans::nn {

/// @brief A scalar the networks compute in. Satisfied by float (training) and double (gradient checks).
template <class T>
concept NnScalar = std::same_as<T, float> || std::same_as<T, double>;

/// @brief A stateless layer applied to every column independently, with its parameters in a caller's flat
/// buffer.
///
/// Satisfied by dense and relu. `forward(p, x, y)` writes y from x; `backward(p, g, x, y, dy, dx)`
/// writes dL/dx into dx and, when g is not null, accumulates dL/dparams into g.
template <class L>
concept ColumnLayer = requires(const L& l, const typename L::scalar* p, typename L::scalar* g,
                               const Eigen::Ref<const matrix<typename L::scalar>>& x,
                               Eigen::Ref<matrix<typename L::scalar>> y, lans::rng& gen) {
  requires NnScalar<typename L::scalar>;
  { l.in_dim() } -> std::convertible_to<index>;
  { l.out_dim() } -> std::convertible_to<index>;
  { l.param_count() } -> std::convertible_to<index>;
  l.init(g, gen);
  l.forward(p, x, y);
  l.backward(p, g, x, x, x, y);
};

}  // namespace lans::nn
