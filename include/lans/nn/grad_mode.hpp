/// @file grad_mode.hpp
/// @brief Which gradients a backward pass computes.
#pragma once

namespace lans::nn {

/// @brief Selects the gradients of a backward pass.
///
/// `params`: accumulate parameter gradients only (a critic's own update). `input`: only the gradient
/// with respect to the network input, parameters frozen (the critic inside the actor loss); about a
/// third cheaper, since no dW products are formed. `both`: everything (gradient checks).
enum class grad_mode : unsigned { params = 1, input = 2, both = 3 };

/// @brief True when mode includes the parameter gradients.
[[nodiscard]] constexpr bool wants_params(grad_mode m) noexcept {
  return (static_cast<unsigned>(m) & 1U) != 0;
}
/// @brief True when mode includes the input gradient.
[[nodiscard]] constexpr bool wants_input(grad_mode m) noexcept {
  return (static_cast<unsigned>(m) & 2U) != 0;
}

}  // namespace lans::nn
