/// @file backbone_owner.hpp
/// @brief The part of the actor and the critic that only hands their backbone's parameters through.
#pragma once

#include <cstdint>
#include <vector>

#include "lans/nn/backbone.hpp"

namespace lans::nn::detail {

/// @brief Owns a backbone by value and exposes its parameter accessors, which SAC's optimiser, Polyak
/// averaging and the checkpoint code use on the actor and the critics alike.
template <NnScalar T, BackboneSpec Spec>
class backbone_owner {
 public:
  using backbone_type = backbone<T, Spec>;

  /// @brief The underlying backbone (parameters, tape).
  [[nodiscard]] backbone_type& net() noexcept { return net_; }
  /// @brief The underlying backbone.
  [[nodiscard]] const backbone_type& net() const noexcept { return net_; }
  /// @brief Total parameters.
  [[nodiscard]] index param_count() const noexcept { return net_.param_count(); }
  /// @brief Flat parameters.
  [[nodiscard]] vector<T>& params() noexcept { return net_.params(); }
  /// @brief Flat parameters.
  [[nodiscard]] const vector<T>& params() const noexcept { return net_.params(); }
  /// @brief Flat gradients.
  [[nodiscard]] vector<T>& grads() noexcept { return net_.grads(); }
  /// @brief Flat gradients.
  [[nodiscard]] const vector<T>& grads() const noexcept { return net_.grads(); }
  /// @brief Sets the gradients to zero.
  void zero_grad() { net_.zero_grad(); }
  /// @brief The backbone's shape signature.
  [[nodiscard]] std::vector<std::int64_t> shape() const { return net_.shape(); }

 protected:
  /// @brief A backbone from `in` input rows to `out` output rows, parameters from `seed`.
  backbone_owner(index in, index out, std::uint64_t seed) : net_(in, out, seed) {}

  backbone_type net_;  ///< the wrapped network
};

}  // namespace lans::nn::detail
