/// @file saved_run.hpp
/// @brief What a finished or stopped run's directory answers: its stored settings, its agent (networks
/// only, the replay stays on disk), its returns across the noise spectrum A[ω] and its diagnostics
/// (curvature, Sec. 5.3; Prop. 2) as text and as JSON.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lans/acting/encoded_policy.hpp"
#include "lans/acting/evaluate.hpp"
#include "lans/amdp/at_omega.hpp"
#include "lans/analysis/async_input.hpp"
#include "lans/analysis/curvature.hpp"
#include "lans/analysis/jacobian_penalty.hpp"
#include "lans/core/config.hpp"
#include "lans/core/error.hpp"
#include "lans/core/file_system.hpp"
#include "lans/core/random.hpp"
#include "lans/policy/policy_file.hpp"
#include "lans/policy/saved_policy.hpp"
#include "lans/run/run_config.hpp"
#include "lans/run/run_directory.hpp"
#include "lans/sac/agent.hpp"
#include "lans/sac/checkpoint.hpp"

namespace lans::run {

namespace detail {

// What a run directory lacks, in the same words for every reader of it (lans-train's commands on a
// saved run, replay-log, deploy).
inline void require_config(const run_directory& dir) {
  if (!std::filesystem::exists(dir.config_path()))
    throw std::invalid_argument("run directory " + dir.path().string() + " has no config.txt");
}

inline void require_checkpoint(const run_directory& dir) {
  if (!dir.has_checkpoint())
    throw std::invalid_argument("run directory " + dir.path().string() +
                                " has no checkpoint (checkpoint/state.bin)");
}

[[nodiscard]] inline std::vector<config_entry> stored_entries(const run_directory& dir) {
  require_config(dir);
  return parse_key_values(read_file(dir.config_path()), dir.config_path().string());
}

}  // namespace detail

/// @brief The value of `key` in the run's `config.txt`; throws `std::invalid_argument` when the
/// directory has no `config.txt` or it lacks the key.
[[nodiscard]] inline std::string stored_setting(const run_directory& dir, std::string_view key) {
  for (const auto& e : detail::stored_entries(dir))
    if (e.key == key) return e.value;
  throw std::invalid_argument(dir.config_path().string() + " has no key \"" + std::string(key) + "\"");
}

/// @brief The run-level settings (`env`, `seed`, `renewal`) of a run's configuration `text` (its
/// config.txt, or a saved policy's source), each absent key at `Settings{}`'s default (lans-train's),
/// the other keys skipped; throws `std::invalid_argument` naming `origin:line` and the key of a bad value.
template <class Settings = run_settings>
[[nodiscard]] Settings run_settings_of(std::string_view text, const std::string& origin) {
  Settings s{};
  for (const auto& e : parse_key_values(text, origin)) {
    // The noise policy's and the learner's keys need the run's spec: resolve_config reads those.
    if (!config_table<Settings>::has(e.key)) continue;
    try {
      config_table<Settings>::set(s, e.key, e.value);
    } catch (const std::invalid_argument& x) {
      throw std::invalid_argument(origin + ":" + std::to_string(e.line) + ": " + x.what());
    }
  }
  return s;
}

/// @brief `run_settings_of` the run's `config.txt`; throws `std::invalid_argument` when there is none.
template <class Settings = run_settings>
[[nodiscard]] Settings stored_run_settings(const run_directory& dir) {
  detail::require_config(dir);
  return run_settings_of<Settings>(read_file(dir.config_path()), dir.config_path().string());
}

/// @brief A run directory opened for reading: the directory and its run-level settings.
template <class Settings = run_settings>
struct saved_run_info {
  run_directory dir;  ///< where it is
  Settings settings;  ///< env, seed, renewal (`Settings{}`'s defaults for keys its config.txt lacks)
};

/// @brief Opens the run directory `path` (what `option` names, e.g. `--run`): throws
/// `std::invalid_argument` naming the option and the path when it is not a directory, or when it has no
/// `config.txt`; a checkpoint is not required (a policy file may stand in for it).
template <class Settings = run_settings>
[[nodiscard]] saved_run_info<Settings> open_saved_run(const std::string& path,
                                                      std::string_view option = "--run") {
  if (path.empty() || !std::filesystem::is_directory(path))
    throw std::invalid_argument(std::string(option) + " = " + lans::quoted(path) + " is not a directory");
  run_directory dir(path);
  Settings settings = stored_run_settings<Settings>(dir);
  return {std::move(dir), std::move(settings)};
}

/// @brief Throws `std::invalid_argument` unless `dir` holds a saved run, naming what it lacks: its
/// `config.txt` or a complete checkpoint.
inline void require_saved_run(const run_directory& dir) {
  detail::require_config(dir);
  detail::require_checkpoint(dir);
}

/// @brief The saved agent of the run in `dir`, refused (by `load_agent`, naming the mismatch) when its
/// input does not fit `Amdp`'s; `train` and `seed` are the run's (its resolved configuration).
template <class Spec, class Amdp>
[[nodiscard]] sac::agent<Spec> load_run_agent(const run_directory& dir, const sac::train_config& train,
                                              std::uint64_t seed) {
  detail::require_checkpoint(dir);
  sac::agent<Spec> a(encoding_for<Amdp>(train.delta_scale).layout(), seed, train);
  sac::load_agent(dir.checkpoint_path(), a);
  return a;
}

/// @brief The policy of the run in `dir` (its checkpoint's actor and input layout; neither the critics
/// nor the replay are read), with the run's `config.txt` as its source. The action box is the caller's
/// to set (the run's AMDP knows it). Throws `std::invalid_argument` when `dir` lacks its config.txt or
/// checkpoint, `record_error` naming the file when the checkpoint cannot be read or holds networks of
/// other sizes than `Actor`'s.
template <SavableActor Actor = nn::actor<float>>
[[nodiscard]] saved_policy<Actor> load_run_policy(const run_directory& dir) {
  require_saved_run(dir);
  saved_policy<Actor> p = load_policy<Actor>(dir.checkpoint_path());
  p.set_source(read_file(dir.config_path()));
  return p;
}

/// @brief The run's policy as a file of its own: its checkpoint's (`load_run_policy`) acting in
/// [low, high], its task's action box (any vector type with `size()` and `operator[]`). Throws as
/// `load_run_policy` does, and `std::invalid_argument` naming a bad bound.
template <SavableActor Actor = nn::actor<float>, class Vec>
[[nodiscard]] saved_policy<Actor> export_run_policy(const run_directory& dir, const Vec& low,
                                                    const Vec& high) {
  saved_policy<Actor> p = load_run_policy<Actor>(dir);
  p.set_action_box(low, high);
  return p;
}

/// @brief Writes the finished run's policy file (`dir.policy_path()`, atomically; `export_run_policy`),
/// from which a robot's program loads the policy with its box and no simulator (deploy/controller.hpp);
/// returns the bytes written. Throws as `export_run_policy` and `save_policy` do.
template <SavableActor Actor = nn::actor<float>, class Vec>
std::uint64_t write_run_policy(const run_directory& dir, const Vec& low, const Vec& high) {
  return save_policy(dir.policy_path(), export_run_policy<Actor>(dir, low, high));
}

/// @brief One row of a robustness table: a deterministic evaluation on one AMDP.
struct robustness_row {
  std::string kind;  ///< "omega" (A[ω] of the target) or "sync" (every channel read every step)
  double omega = 0;  ///< the AMDP's ω
  eval_result result;
};

/// @brief The ω a robustness table covers by default: the target's, then those of 0.3, 0.2, 0.1 and
/// 0.05 below it (Fig. 3).
[[nodiscard]] inline std::vector<double> default_omegas(double target_omega) {
  std::vector<double> w{target_omega};
  for (double x : {0.3, 0.2, 0.1, 0.05})
    if (x < target_omega) w.push_back(x);
  return w;
}

/// @brief Deterministic returns of `policy` on A[ω] of `target` for each ω (refused above the
/// target's, naming it), each from the same evaluation seed so that the rows differ only in the
/// sensors' readings.
template <class Policy, class Amdp>
[[nodiscard]] std::vector<robustness_row> evaluate_across_omega(const Policy& policy, const Amdp& target,
                                                                const std::vector<double>& omegas,
                                                                int episodes, std::uint64_t seed,
                                                                int max_frames) {
  if (episodes < 1)
    throw std::invalid_argument("--episodes = " + std::to_string(episodes) + " must be at least 1");
  std::vector<robustness_row> rows;
  for (double w : omegas) {
    auto noisier = at_omega(target, w);
    rng g(seed);
    const double got = noisier.omega();
    rows.push_back({"omega", got, evaluate(policy, noisier, episodes, max_frames, g)});
  }
  return rows;
}

/// @brief The row of `policy` on `amdp` under `kind` (e.g. "sync" for the synchronous task).
template <class Policy, class Amdp>
[[nodiscard]] robustness_row evaluate_row(std::string kind, const Policy& policy, Amdp& amdp, int episodes,
                                          std::uint64_t seed, int max_frames) {
  rng g(seed);
  const double w = amdp.omega();
  return {std::move(kind), w, evaluate(policy, amdp, episodes, max_frames, g)};
}

/// @brief `robustness.csv`: kind, omega, mean, std, stderr, episodes (9 significant digits).
[[nodiscard]] inline std::string robustness_csv(const std::vector<robustness_row>& rows) {
  std::string csv = "kind,omega,mean,std,stderr,episodes\n";
  for (const auto& r : rows) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s,%.9g,%.9g,%.9g,%.9g,%d\n", r.kind.c_str(), r.omega, r.result.mean,
                  r.result.stddev, r.result.stderr_mean, r.result.episodes);
    csv += buf;
  }
  return csv;
}

/// @brief What `diagnose_run` computes: the curvature (Sec. 5.3), Prop. 2's two sides, or both.
struct diagnose_options {
  std::string what = "both";      ///< curvature | prop2 | both
  int observations = 1000;        ///< recorded observations (Sec. 5.3 uses 1,000)
  double h = 0;                   ///< finite-difference step; 0: the actor scalar's default
  std::string coords = "values";  ///< values (the imputed readings) | all (the whole input)
  int samples = 200;              ///< Monte-Carlo draws per observation for Prop. 2
  std::uint64_t seed = 7;         ///< seed of the episodes and noise draws

  /// @brief Throws `std::invalid_argument` naming the first bad option.
  void validate() const {
    if (observations < 1)
      throw std::invalid_argument("--observations = " + std::to_string(observations) + " must be at least 1");
    if (what != "curvature" && what != "prop2" && what != "both")
      throw std::invalid_argument("--what = \"" + what + "\" is unknown; known: curvature, prop2, both");
    if (coords != "values" && coords != "all")
      throw std::invalid_argument("--coords = \"" + coords + "\" is unknown; known: values, all");
  }
};

/// @brief The diagnostics of a policy, the text `diagnostics.txt` holds and the same numbers as the
/// JSON of `diagnostics.json` (`diagnostics_format`).
struct diagnostics {
  std::optional<analysis::curvature_stats> curvature;  ///< when asked for
  std::optional<analysis::penalty_summary> prop2;      ///< when asked for
  std::string text;                                    ///< the report
  std::string json;                                    ///< the report's numbers, one JSON object
};

/// @brief The `format` of `diagnostics.json` and its `version` (1: observations, seed, curvature,
/// prop2).
inline constexpr std::string_view diagnostics_format = "lans-diagnostics";
/// @brief See `diagnostics_format`.
inline constexpr int diagnostics_version = 1;

namespace detail {
// A number as JSON with every digit of a double (%.17g reads back to the same value); a non-finite
// one as null, which JSON has instead of NaN and infinities.
[[nodiscard]] inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace detail

/// @brief Writes `d` into `dir`: `diagnostics.json`, then `diagnostics.txt`, each atomically, so that
/// a reader that finds the text (the file a sweep looks for) finds the JSON of the same diagnosis.
inline void write_diagnostics(const run_directory& dir, const diagnostics& d) {
  write_file_atomically(dir.path() / "diagnostics.json", d.json);
  write_file_atomically(dir.path() / "diagnostics.txt", d.text);
}

/// @brief Records `d.observations` steps of the deterministic `policy` (an `encoded_policy` over a
/// `sac::agent`'s actor) on `amdp`, then the curvature of tanh(μ) with respect to the readings or the
/// whole input and/or both sides of Prop. 2 for one-step LANS noise with factor `lans_c`.
template <class Policy, class Amdp>
[[nodiscard]] diagnostics diagnose_policy(const Policy& policy, Amdp& amdp, const diagnose_options& d,
                                          double lans_c, int max_frames, const std::string& name) {
  d.validate();
  const auto& pi = policy.actor();
  using T = typename Policy::actor_type::scalar;
  rng g(d.seed);
  const auto rec = analysis::record_inputs(policy, amdp, d.observations, max_frames, g);
  diagnostics out;
  std::ostringstream report;
  report << "diagnostics of " << name << ", " << rec.samples.size()
         << " observations of the deterministic policy\n";
  using detail::json_number;
  std::string json = "{\"format\": " + lans::json_string(diagnostics_format) +
                     ", \"version\": " + std::to_string(diagnostics_version) +
                     ", \"observations\": " + std::to_string(rec.samples.size()) +
                     ", \"seed\": " + std::to_string(d.seed);
  if (d.what != "prop2") {
    analysis::curvature_options co;
    if (d.coords == "values")
      for (int i = 0; i < Amdp::state_dim; ++i) co.coords.push_back(i);
    const double h = d.h > 0 ? d.h : analysis::default_hessian_step<T>();
    const auto c = analysis::policy_curvature(pi, rec.samples, h, co);
    report << "curvature (Sec. 5.3): mean ||Hessian of tanh(mu) w.r.t. the " << d.coords
           << "||_F = " << c.mean << " (std " << c.stddev << ", stderr " << c.stderr_mean << ", h = " << h
           << ")\n";
    json += ",\n \"curvature\": {\"coords\": " + lans::json_string(d.coords) +
            ", \"mean\": " + json_number(c.mean) + ", \"std\": " + json_number(c.stddev) +
            ", \"stderr\": " + json_number(c.stderr_mean) + ", \"h\": " + json_number(h) +
            ", \"count\": " + std::to_string(c.count) + "}";
    out.curvature = c;
  } else {
    json += ",\n \"curvature\": null";
  }
  if (d.what != "curvature") {
    analysis::penalty_options po;
    po.samples = d.samples;
    const auto p =
        analysis::lans_step_penalty(pi, rec.samples, rec.masked, lans_c, policy.encoding().groups(), g, po);
    report << "Prop. 2 (one-step LANS noise, c = " << lans_c << "): Var[pi(o*)] = " << p.variance << " ± "
           << p.variance_stderr << ", tr(J Sigma_G J^T) = " << p.trace_model << " (model), "
           << p.trace_sampled << " (sampled covariance); ratio " << p.ratio_model() << "\n";
    json += ",\n \"prop2\": {\"lans_c\": " + json_number(lans_c) +
            ", \"samples\": " + std::to_string(d.samples) + ", \"variance\": " + json_number(p.variance) +
            ", \"variance_stderr\": " + json_number(p.variance_stderr) +
            ", \"trace_model\": " + json_number(p.trace_model) +
            ", \"trace_sampled\": " + json_number(p.trace_sampled) +
            ", \"ratio_model\": " + json_number(p.ratio_model()) + ", \"count\": " + std::to_string(p.count) +
            "}";
    out.prop2 = p;
  } else {
    json += ",\n \"prop2\": null";
  }
  out.text = report.str();
  out.json = json + "}\n";
  return out;
}

}  // namespace lans::run
