/// @file network_concepts.hpp
/// @brief Concepts for backbone specs and for networks that keep their parameters in one flat vector.
#pragma once

#include <concepts>
#include <cstdint>
#include <vector>

#include "lans/nn/layer_concepts.hpp"

namespace lans::nn {

/// @brief Compile-time sizes of the recurrent backbone (App. B). Satisfied by backbone_spec and structs
/// derived from it.
template <class S>
concept BackboneSpec = requires {
  { S::embed } -> std::convertible_to<int>;
  { S::gru_hidden } -> std::convertible_to<int>;
  { S::mlp_hidden } -> std::convertible_to<int>;
  { S::mlp_layers } -> std::convertible_to<int>;
};

/// @brief A network whose parameters and gradients are two flat vectors of one layout.
///
/// Satisfied by backbone, actor and critic. Adam, Polyak averaging, gradient clipping and
/// serialization work on any Network; `shape()` is the signature that save/load compare.
template <class N>
concept Network = requires(N& n, const N& cn) {
  typename N::scalar;
  requires NnScalar<typename N::scalar>;
  { n.params() } -> std::same_as<vector<typename N::scalar>&>;
  { n.grads() } -> std::same_as<vector<typename N::scalar>&>;
  { cn.params() } -> std::same_as<const vector<typename N::scalar>&>;
  { cn.param_count() } -> std::convertible_to<index>;
  { cn.shape() } -> std::same_as<std::vector<std::int64_t>>;
  n.zero_grad();
};

}  // namespace lans::nn
