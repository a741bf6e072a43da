// `lans-train status`: where a run directory stands, from its files alone (config.txt, metrics.csv,
// checkpoint/), decided by the library's own rerun plan (lans::run::run_directory::report), so that a
// sweep asks the program instead of re-deriving the decision:
//
//   lans-train status --run runs/pm-lans
//   lans-train status --run runs/pm-lans --json
//
// done: the checkpoint holds config.txt's rollouts with no gradient step pending; partial: a checkpoint
// that rerunning the same command resumes; restart: stopped before its first checkpoint, a rerun starts
// it again; fresh: an empty directory. Included by lans_train.cpp only.
#pragma once

#include <CLI/CLI.hpp>

#include <lans/core/config.hpp>
#include <lans/run/exit_status.hpp>
#include <lans/run/run_directory.hpp>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace lans_train {

/// @brief The options of `lans-train status`.
struct status_options {
  std::string run_dir;  ///< --run
  bool json = false;    ///< --json: one JSON object instead of text
};

/// @brief The `format` and `version` of `lans-train status --json`.
inline constexpr std::string_view status_format = "lans-status";
/// @brief See `status_format`.
inline constexpr int status_version = 1;

/// @brief The `status` subcommand, registered on `app`.
inline CLI::App* add_status_command(CLI::App& app, status_options& o) {
  auto* c =
      app.add_subcommand("status",
                         "where a run directory stands (done, partial, restart, fresh): rollouts done "
                         "and planned, the checkpoint's counters, the evaluation and diagnostics files");
  c->add_option("--run", o.run_dir, "the run directory")->required();
  c->add_flag("--json", o.json, "print one JSON object (format lans-status, version 1)");
  return c;
}

namespace status_print {
namespace fs = std::filesystem;
using lans::json_string;

// The files beside the run's own that other subcommands write (evaluate, diagnose).
inline constexpr std::string_view result_files[] = {"robustness.csv", "diagnostics.txt", "diagnostics.json"};

inline std::string optional_number(const std::optional<std::int64_t>& v) {
  return v ? std::to_string(*v) : "null";
}

inline std::string json(const lans::run::run_directory& dir, const lans::run::run_report& r) {
  std::string out = "{\"format\": " + json_string(status_format) +
                    ", \"version\": " + std::to_string(status_version) +
                    ", \"run\": " + json_string(dir.path().string()) +
                    ",\n \"state\": " + json_string(lans::run::to_string(r.state)) +
                    ", \"rerun\": " + json_string(lans::run::to_string(r.rerun.kind)) +
                    ", \"rollouts_planned\": " + std::to_string(r.rollouts_planned) +
                    ", \"rollouts_done\": " + std::to_string(r.rollouts_done()) + ",\n \"checkpoint\": ";
  if (r.checkpoint) {
    const auto& c = *r.checkpoint;
    out += "{\"rollouts\": " + std::to_string(c.rollouts) +
           ", \"grad_steps\": " + std::to_string(c.grad_steps) +
           ", \"env_frames\": " + std::to_string(c.env_frames) +
           ", \"evaluations\": " + std::to_string(c.evaluations) +
           ", \"pending_steps\": " + std::to_string(c.pending_steps) + "}";
  } else {
    out += "null";
  }
  out += ",\n \"metrics\": {\"rows\": " + std::to_string(r.metrics_rows) +
         ", \"last_rollouts\": " + optional_number(r.last_row_rollouts) + "},\n \"files\": {";
  bool first = true;
  for (const auto name : result_files) {
    out += std::string(first ? "" : ", ") + json_string(name) + ": " +
           (fs::exists(dir.path() / name) ? "true" : "false");
    first = false;
  }
  return out + "}}\n";
}

inline std::string text(const lans::run::run_directory& dir, const lans::run::run_report& r) {
  using lans::run::run_state;
  std::string out = dir.path().string() + ": " + std::string(lans::run::to_string(r.state));
  switch (r.state) {
    case run_state::done:
      out += " (" + std::to_string(r.rollouts_done()) + " of " + std::to_string(r.rollouts_planned) +
             " rollouts; a rerun of the same command changes nothing)\n";
      break;
    case run_state::partial:
      out += " (" + std::to_string(r.rollouts_done()) + " of " + std::to_string(r.rollouts_planned) +
             " rollouts; rerun the same command to resume)\n";
      break;
    case run_state::restart:
      out += " (stopped before its first checkpoint; a rerun of the same command starts it again)\n";
      break;
    case run_state::fresh:
      out += " (empty; a run starts here)\n";
      break;
  }
  if (r.checkpoint) {
    const auto& c = *r.checkpoint;
    out += "  checkpoint: rollout " + std::to_string(c.rollouts) + ", gradient step " +
           std::to_string(c.grad_steps) + ", " + std::to_string(c.evaluations) + " evaluations" +
           (c.pending_steps > 0 ? ", " + std::to_string(c.pending_steps) + " gradient steps pending" : "") +
           "\n";
  } else {
    out += "  checkpoint: none\n";
  }
  out += "  metrics.csv: " + std::to_string(r.metrics_rows) + " rows" +
         (r.last_row_rollouts ? ", the last at rollout " + std::to_string(*r.last_row_rollouts) : "") + "\n";
  out += "  files:";
  for (const auto name : result_files)
    out += " " + std::string(name) + (fs::exists(dir.path() / name) ? " yes" : " no") + ",";
  out.back() = '\n';
  return out;
}
}  // namespace status_print

/// @brief Prints where `o.run_dir` stands and returns 0. With `--json`, a directory it cannot report
/// on is one JSON object too (`error`, `exit_status`) before the error reaches `main`, so that a reader
/// tells this program's refusal from an older lans-train that has no `status`.
inline int run_status(const status_options& o) {
  const lans::run::run_directory dir(o.run_dir);
  try {
    const auto r = dir.report();
    std::printf("%s", (o.json ? status_print::json(dir, r) : status_print::text(dir, r)).c_str());
    std::fflush(stdout);
    return 0;
  } catch (const std::exception& e) {
    if (o.json) {
      const auto f = lans::run::failure_of(e);
      std::printf("{\"format\": %s, \"version\": %d, \"run\": %s, \"error\": %s, \"exit_status\": %d}\n",
                  status_print::json_string(status_format).c_str(), status_version,
                  status_print::json_string(o.run_dir).c_str(), status_print::json_string(e.what()).c_str(),
                  lans::run::exit_code(f.status));
      std::fflush(stdout);
    }
    throw;
  }
}

}  // namespace lans_train
