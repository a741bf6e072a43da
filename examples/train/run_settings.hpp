// lans-train's run-level settings (env, seed, renewal): a configuration table like the library's
// `noise_config` and `sac::train_config`, so that every key of a run is parsed, checked, printed and
// described (`--config-schema`) from one table.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <tuple>

#include <lans/core/config.hpp>

namespace lans_train {

struct run_settings {
  std::string env = "point-mass";
  std::uint64_t seed = 1;
  std::string renewal = "gamma";

  static constexpr std::string_view where = "lans-train";
  static constexpr std::string_view key_kind = "setting";
  static constexpr std::string_view envs =
      "point-mass, async-halfcheetah, async-hopper, async-walker2d, async-ant, async-ant-nocontact, "
      "async-reacher";

  static constexpr std::string_view choices(std::string_view key) {
    return key == "env" ? envs : std::string_view{};
  }
  static constexpr auto fields() {
    using r = run_settings;
    // clang-format off
    return std::tuple{
      lans::field("env", &r::env, [](auto) { return std::string("point-mass"); }, "the task"),
      lans::field("seed", &r::seed, [](auto) { return std::uint64_t{1}; }, "seed of every random stream"),
      lans::field("renewal", &r::renewal, [](auto) { return std::string("gamma"); }, "each channel's renewal process, e.g. gamma, bernoulli(0.5), \"gamma; rootz=always\" (lans::renewal::from_string)"),
    };
    // clang-format on
  }
};

}  // namespace lans_train
