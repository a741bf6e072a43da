/// @file run_config.hpp
/// @brief A training run's whole configuration (run settings, `noise_config`, `sac::train_config`) and
/// its resolution from a spec, a config file, `key=value` overrides and explicit flags.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "lans/core/config.hpp"
#include "lans/core/file_system.hpp"
#include "lans/noise/noise_config.hpp"
#include "lans/run/run_directory.hpp"
#include "lans/sac/sac_spec.hpp"

namespace lans::run {

/// @brief The run-level settings: the task, the seed of every random stream and the channels'
/// renewal processes; a configuration table like `noise_config`, so every key of a run is parsed,
/// checked, printed and described from one table.
///
/// A program that knows its tasks derives from it and gives `choices("env")`, as lans-train does.
struct run_settings {
  std::string env = "point-mass";  ///< the task, by name
  std::uint64_t seed = 1;          ///< seed of every random stream
  std::string renewal = "gamma";   ///< `renewal::from_string` text

  /// @brief Prefix of error messages.
  static constexpr std::string_view where = "lans::run";
  /// @brief What a key is called in error messages.
  static constexpr std::string_view key_kind = "setting";

  /// @brief The table: name, member, default, description.
  static constexpr auto fields() {
    // The defaults are the members' own (written once, above).
    using r = run_settings;
    // clang-format off
    return std::tuple{
      field("env", &r::env, [](auto) { return r{}.env; }, "the task"),
      field("seed", &r::seed, [](auto) { return r{}.seed; }, "seed of every random stream"),
      field("renewal", &r::renewal, [](auto) { return r{}.renewal; }, "each channel's renewal process, e.g. gamma, bernoulli(0.5), \"gamma; rootz=always\" (lans::renewal::from_string)"),
    };
    // clang-format on
  }
};

/// @brief Every key of a run: `Settings` (run_settings or a program's refinement of it), the noise
/// policy's and the learner's, whose defaults and type come from `Spec` (what a
/// `sac::trainer<A, Noise, Spec>` takes). `text()` is the run directory's `config.txt`.
template <class Settings = run_settings, class Spec = sac::default_spec>
struct basic_run_config {
  using spec_type = Spec;             ///< the learner's spec
  Settings run;                       ///< env, seed, renewal
  noise_config noise;                 ///< the noise policy (Sec. 5.2)
  sac::train_config_for<Spec> train;  ///< the learner (App. B)

  /// @brief `key = value` lines of every key, in table order (the resolved configuration).
  [[nodiscard]] std::string text() const {
    return config_table<Settings>::to_string(run) + noise.to_string() + train.to_string();
  }

  /// @brief Every key, comma-separated, in table order.
  [[nodiscard]] static std::string known_keys() {
    return config_table<Settings>::names() + ", " + config_table<noise_config>::names() + ", " +
           config_table<sac::train_config>::names();
  }

  /// @brief Sets the key of whichever table has it; throws `std::invalid_argument` naming an unknown
  /// key (with every known one) or a bad value, and leaves the configuration unchanged.
  void set(std::string_view key, std::string_view value) {
    if (config_table<Settings>::has(key)) {
      config_table<Settings>::set(run, key, value);
    } else if (config_table<noise_config>::has(key)) {
      noise.set(key, value);
    } else if (config_table<sac::train_config>::has(key)) {
      train.set(key, value);
    } else {
      throw std::invalid_argument("unknown hyperparameter \"" + std::string(key) +
                                  "\"; known: " + known_keys());
    }
  }

  /// @brief The JSON schema of every key: `{"run": [...], "noise": [...], "train": [...], "methods":
  /// [...], "metrics_columns": [...]}`, each default the spec's; `methods` is `noise_methods` (name,
  /// label, parameter, symbol), `metrics_columns` the columns of a run's metrics.csv.
  [[nodiscard]] static std::string schema() {
    std::string methods = "[\n";
    for (std::size_t k = 0; k < noise_methods.size(); ++k) {
      const noise_method& m = noise_methods[k];
      methods += std::string(k ? ",\n" : "") + " {\"name\": " + lans::json_string(m.name) +
                 ", \"label\": " + lans::json_string(m.label) +
                 ", \"parameter\": " + lans::json_string(m.parameter) +
                 ", \"symbol\": " + lans::json_string(m.symbol) + "}";
    }
    methods += "\n]";
    return "{\"run\": " + config_table<Settings>::schema() +
           ",\n\"noise\": " + config_table<noise_config>::schema() +
           ",\n\"train\": " + config_table<sac::train_config>::schema(sac::train_config::from_spec<Spec>()) +
           ",\n\"methods\": " + methods + ",\n\"metrics_columns\": " + metrics_columns_json() + "}\n";
  }
};

/// @brief The configuration of spec `Spec` with the library's run settings.
template <class Spec = sac::default_spec>
using run_config = basic_run_config<run_settings, Spec>;

/// @brief Where a run's configuration comes from, weakest first after the spec's defaults: a config
/// file of `key = value` lines (or such lines already in memory, e.g. a saved policy's source),
/// `key=value` overrides, then flags (each with the label errors use, e.g. "--rollouts").
struct config_sources {
  /// @brief One explicit flag: the key it sets, its value and its label.
  struct flag {
    std::string key, value, label;
  };
  std::filesystem::path file;     ///< empty: none
  std::vector<std::string> sets;  ///< "key=value"
  std::vector<flag> flags;        ///< applied last, in order
  std::string text{};             ///< `key = value` lines applied after the file; empty: none
  std::string text_origin = "configuration text";  ///< what errors call `text` (e.g. the policy file)
};

/// @brief The configuration of spec `Spec` (its App. B values) with `base`'s run settings, then the
/// file, the sets and the flags applied in that order; every error is a `std::invalid_argument`
/// naming where the bad entry came from (`file:line`, `--set key=value`, the flag's label), or, for a
/// constraint between keys (checked once, after every source), the sources.
template <class Spec, class Settings = run_settings>
[[nodiscard]] basic_run_config<Settings, Spec> resolve_config(const config_sources& src, Settings base = {}) {
  basic_run_config<Settings, Spec> rc{std::move(base), {}, {}};
  const auto apply = [&](std::string_view key, std::string_view value, const std::string& where) {
    try {
      rc.set(key, value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
  };
  if (!src.file.empty()) {
    std::string text;
    try {
      text = read_file(src.file);
    } catch (const storage_error& e) {
      // A configuration that cannot be read is bad input, not a failing device of the run.
      throw std::invalid_argument("config file \"" + src.file.string() +
                                  "\" cannot be read: " + e.code().message());
    }
    for (const auto& e : parse_key_values(text, src.file.string()))
      apply(e.key, e.value, src.file.string() + ":" + std::to_string(e.line));
  }
  if (!src.text.empty())
    for (const auto& e : parse_key_values(src.text, src.text_origin))
      apply(e.key, e.value, src.text_origin + ":" + std::to_string(e.line));
  for (const auto& s : src.sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("--set " + s + ": expected key=value");
    apply(lans::detail::trim(std::string_view(s).substr(0, eq)), std::string_view(s).substr(eq + 1),
          "--set " + s);
  }
  for (const auto& f : src.flags) apply(f.key, f.value, f.label);
  // Constraints between keys are checked once every source is applied, so that no order of the
  // entries matters (a file raising max_rollout_frames before replay_capacity reads back as written).
  try {
    rc.noise.validate();
    rc.train.validate();
  } catch (const std::invalid_argument& e) {
    std::string from = "the spec";
    if (!src.file.empty()) from += ", " + src.file.string();
    if (!src.text.empty()) from += ", " + src.text_origin;
    if (!src.sets.empty()) from += ", --set";
    for (const auto& f : src.flags) from += ", " + f.label;
    throw std::invalid_argument("the configuration from " + from + ": " + e.what());
  }
  return rc;
}

}  // namespace lans::run
