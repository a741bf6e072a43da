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
#include "lans/noise/noise_config.hpp"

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

  /// @brief Applies the chosen policy (with the recordings behind the windows, if given).
  template <class Scalar, class Space, class H = no_window_history>
  void apply(sequence_batch<Scalar, Space>& batch, rng& g, const H& history = {}) const {
    std::visit([&](const auto& p) { p.apply(batch, g, history); }, v_);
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

static_assert(noise_methods[0].name == lans_masking::name && noise_methods[1].name == no_noise::name &&
                  noise_methods[2].name == dae_masking::name && noise_methods[3].name == gaussian_noise::name,
              "lans::noise_methods names the policies make_noise makes, in its order");

/// @brief The policy `cfg` names, with its parameter; throws `std::invalid_argument` naming an unknown
/// method or a parameter out of range.
[[nodiscard]] inline any_noise make_noise(const noise_config& cfg) {
  cfg.validate();
  if (cfg.method == lans_masking::name) return lans_masking(cfg.lans_c);
  if (cfg.method == no_noise::name) return no_noise{};
  if (cfg.method == dae_masking::name) return dae_masking(cfg.dae_nu, cfg.dae_mode);
  return gaussian_noise(cfg.gauss_sigma);
}

}  // namespace lans
