/// @file any_noise.hpp
/// @brief One of the four noise policies chosen by name at run time (the program's `--method`).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

#include "lans/noise/dae_masking.hpp"
#include "lans/noise/gaussian_noise.hpp"
#include "lans/noise/lans_masking.hpp"
#include "lans/noise/no_noise.hpp"

namespace lans {

/// @brief A run-time choice among `no_noise`, `lans_masking`, `dae_masking` and `gaussian_noise`.
///
/// Compile-time composition stays available (pass the policy type itself); this type lets one
/// instantiation of a trainer serve every method.
class any_noise {
 public:
  static constexpr std::string_view name = "any";  ///< see method() for the chosen one
  using variant_type = std::variant<no_noise, lans_masking, dae_masking, gaussian_noise>;  ///< alternatives

  /// @brief Holds `p`.
  template <class P>
  requires std::is_constructible_v<variant_type, P> any_noise(P p)
      : v_(std::move(p)) {}  // NOLINT: implicit by design

  /// @brief Applies the chosen policy.
  template <class Scalar, class Space>
  void apply(sequence_batch<Scalar, Space>& batch, rng& g) const {
    std::visit([&](const auto& p) { p.apply(batch, g); }, v_);
  }
  /// @brief Name of the chosen method (`lans`, `gru_sac`, `dae`, `gauss`).
  [[nodiscard]] std::string_view method() const {
    return std::visit([](const auto& p) { return std::remove_cvref_t<decltype(p)>::name; }, v_);
  }
  /// @brief The alternative held.
  [[nodiscard]] const variant_type& get() const noexcept { return v_; }

 private:
  variant_type v_;
};

/// @brief `lans` (c), `gru_sac`, `dae` (ν) or `gauss` (σ); throws `std::invalid_argument` naming an
/// unknown method and listing the known ones.
[[nodiscard]] inline any_noise make_noise(std::string_view method, double c, double nu, double sigma) {
  if (method == lans_masking::name) return lans_masking(c);
  if (method == no_noise::name) return no_noise{};
  if (method == dae_masking::name) return dae_masking(nu);
  if (method == gaussian_noise::name) return gaussian_noise(sigma);
  throw std::invalid_argument("lans::make_noise: method = \"" + std::string(method) +
                              "\" is unknown; known: lans, gru_sac, dae, gauss");
}

}  // namespace lans
