/// @file noise_config.hpp
/// @brief The run-time choice of noise policy and its parameters (Sec. 5.2), read from one table of
/// fields like `sac::train_config`.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <tuple>

#include "lans/core/config.hpp"
#include "lans/noise/dae_masking.hpp"

namespace lans {

/// @brief The paper's noise parameters (Sec. 5.2, docs/paper-readings.md §5–7) as compile-time
/// defaults; override by inheritance like `sac::default_spec`.
struct default_noise_spec {
  static constexpr double lans_c = 0.5;       ///< LANS minimum noise factor c
  static constexpr double dae_nu = 0.5;       ///< DAE masked fraction ν
  static constexpr double gauss_sigma = 0.1;  ///< GAUSSNOISE σ (not given by the paper)
};

/// @brief One noise method as programs and tools name it: its `method` value, its label in tables and
/// figures (the paper's), and the key of its own parameter with that parameter's symbol (both empty for
/// `gru_sac`, which has none).
struct noise_method {
  std::string_view name;       ///< the `method` value, the policy type's `name`
  std::string_view label;      ///< the paper's name (Table 1)
  std::string_view parameter;  ///< the key of its parameter, or empty
  std::string_view symbol;     ///< the parameter's symbol in the paper, or empty
};

/// @brief Every method, in the order `make_noise` documents them: the one list lans-train's
/// `--config-schema` prints and the tools read (scripts/lans_tools/schema.py).
inline constexpr std::array<noise_method, 4> noise_methods = {{
    {"lans", "LANS", "lans_c", "c"},
    {"gru_sac", "GRU+SAC", "", ""},
    {"dae", "DAE", "dae_nu", "\u03bd"},
    {"gauss", "GAUSSNOISE", "gauss_sigma", "\u03c3"},
}};

namespace detail {
// True when `joined` is the names of `noise_methods` separated by ", ".
constexpr bool lists_noise_methods(std::string_view joined) {
  std::size_t at = 0;
  for (std::size_t k = 0; k < noise_methods.size(); ++k) {
    const std::string_view n = noise_methods[k].name;
    if (k > 0) {
      if (joined.substr(at, 2) != ", ") return false;
      at += 2;
    }
    if (joined.substr(at, n.size()) != n) return false;
    at += n.size();
  }
  return at == joined.size();
}
}  // namespace detail

/// @brief Which noise policy trains the agent and with which parameter: `method` is `lans` (c =
/// `lans_c`), `gru_sac` (none), `dae` (ν = `dae_nu`) or `gauss` (σ = `gauss_sigma`).
struct noise_config {
  std::string method = "lans";                           ///< lans | gru_sac | dae | gauss
  double lans_c = default_noise_spec::lans_c;            ///< see default_noise_spec
  double dae_nu = default_noise_spec::dae_nu;            ///< see default_noise_spec
  double gauss_sigma = default_noise_spec::gauss_sigma;  ///< see default_noise_spec
  dae_selection dae_mode = dae_selection::fixed;         ///< how DAE picks its coordinates

  /// @brief Prefix of error messages.
  static constexpr std::string_view where = "lans::noise_config";
  /// @brief What a key is called in error messages.
  static constexpr std::string_view key_kind = "noise parameter";
  /// @brief The known methods, in the order `make_noise` documents them (`noise_methods`' names).
  static constexpr std::string_view methods = "lans, gru_sac, dae, gauss";
  static_assert(detail::lists_noise_methods(methods), "lans::noise_config::methods must list noise_methods");

  /// @brief The values a string field accepts (`method`: the methods); `set` and `validate` refuse others.
  static constexpr bool closed_choices = true;
  /// @brief The choices of `key`, for `set`, `validate` and `config_table::schema`.
  [[nodiscard]] static constexpr std::string_view choices(std::string_view key) noexcept {
    return key == "method" ? methods : std::string_view{};
  }

  /// @brief The table: name, member, spec constant, description, range.
  static constexpr auto fields() {
    // Defaults are the members' (a spec's constant where a spec may override it), written once.
    using c = noise_config;
    using b = bound_kind;
    // clang-format off
    return std::tuple{
      field("method", &c::method, [](auto) { return c{}.method; }, "noise policy: lans, gru_sac, dae or gauss"),
      field("lans_c", &c::lans_c, [](auto s) { return decltype(s)::type::lans_c; }, "LANS: omega_b ~ U[c omega, omega] (Eq. 6)", 0, b::open, 1, b::closed),
      field("dae_nu", &c::dae_nu, [](auto s) { return decltype(s)::type::dae_nu; }, "DAE: fraction of value coordinates masked", 0, b::closed, 1, b::closed),
      field("dae_mode", &c::dae_mode, [](auto) { return c{}.dae_mode; }, "DAE: fixed (exactly round(nu d) per step) or independent"),
      field("gauss_sigma", &c::gauss_sigma, [](auto s) { return decltype(s)::type::gauss_sigma; }, "GAUSSNOISE: standard deviation of the shifts", 0, b::closed),
    };
    // clang-format on
  }

  /// @brief Sets field `key` from text; throws `std::invalid_argument` naming the key or value, and
  /// then leaves the configuration unchanged.
  void set(std::string_view key, std::string_view value) {
    config_table<noise_config>::set(*this, key, value);
  }
  /// @brief Checks every field.
  void validate() const { config_table<noise_config>::validate(*this); }
  /// @brief `key = value` lines of every field.
  [[nodiscard]] std::string to_string() const { return config_table<noise_config>::to_string(*this); }
};

}  // namespace lans
