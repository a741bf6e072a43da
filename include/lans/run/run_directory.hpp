/// @file run_directory.hpp
/// @brief A training run's directory: `config.txt` (the resolved configuration), `metrics.csv` (one
/// row per evaluation) and `checkpoint/`; whether a run there starts, restarts, resumes or extends.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>

#include "lans/core/config.hpp"
#include "lans/core/file_system.hpp"
#include "lans/core/record_io.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/sac/trainer.hpp"

namespace lans::run {

/// @brief The header of `metrics.csv`.
inline constexpr const char* metrics_header =
    "env_frames,learning_frames,grad_steps,rollouts,eval_return_mean,eval_return_std,critic_loss,actor_loss,"
    "alpha,wall_time_s\n";

/// @brief One `metrics.csv` row (9 significant digits; the wall time in milliseconds).
[[nodiscard]] inline std::string metrics_row(const sac::eval_record& e) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%lld,%lld,%lld,%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.3f\n",
                static_cast<long long>(e.env_frames), static_cast<long long>(e.learning_frames),
                static_cast<long long>(e.grad_steps), static_cast<long long>(e.rollouts), e.return_mean,
                e.return_std, e.critic_loss, e.actor_loss, e.alpha, e.wall_time);
  return buf;
}

/// @brief How a run begins in its directory.
enum class start_kind {
  fresh,    ///< an empty or missing directory
  restart,  ///< this configuration stopped before its first checkpoint: its files are replaced
  resume,   ///< a checkpoint of this configuration: training goes on from it
  extend,   ///< as resume, with more rollouts than the stored configuration asked for
};

/// @brief The decision `run_directory::plan` takes, and the stored rollouts it was taken against.
struct run_plan {
  start_kind kind = start_kind::fresh;  ///< see start_kind
  int stored_rollouts = 0;              ///< the stored configuration's (resume, extend)
};

/// @brief A run directory: its layout and the start / resume / extend decision.
class run_directory {
 public:
  /// @brief The directory at `root` (not touched until `plan`/`open`).
  explicit run_directory(std::filesystem::path root) : root_(std::move(root)) {}

  /// @brief The directory.
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return root_; }
  /// @brief The resolved configuration, `key = value` lines.
  [[nodiscard]] std::filesystem::path config_path() const { return root_ / "config.txt"; }
  /// @brief One row per evaluation, durable before the checkpoint that counts it.
  [[nodiscard]] std::filesystem::path metrics_path() const { return root_ / "metrics.csv"; }
  /// @brief The checkpoint directory (sac/checkpoint.hpp).
  [[nodiscard]] std::filesystem::path checkpoint_path() const { return root_ / "checkpoint"; }
  /// @brief True when a complete checkpoint is there.
  [[nodiscard]] bool has_checkpoint() const { return sac::checkpoint_exists(checkpoint_path()); }

  /// @brief Decides how the configuration `resolved` (asking for `rollouts`) begins here. Throws
  /// `std::invalid_argument` when the directory holds another configuration, asks for fewer rollouts
  /// than a stored run (a run can be extended, never shortened), or holds files this configuration
  /// did not write; `record_error` for a one-file checkpoint.bin (checkpoint version 2).
  [[nodiscard]] run_plan plan(const std::string& resolved, int rollouts) const {
    namespace fs = std::filesystem;
    if (fs::exists(root_ / "checkpoint.bin"))
      throw record_error(
          (root_ / "checkpoint.bin").string() +
          ": a one-file checkpoint of an earlier lans (version 2); this build writes checkpoint "
          "directories (version " +
          std::to_string(sac::checkpoint_version) +
          ") and cannot resume it: rerun with a new --out, or finish it with the lans that wrote it");
    if (has_checkpoint()) {
      const std::string stored = fs::exists(config_path()) ? read_file(config_path()) : std::string();
      const int old_r = stored_rollouts(stored, resolved);
      if (rollouts < old_r)
        throw std::invalid_argument("rollouts = " + std::to_string(rollouts) + " is smaller than the " +
                                    std::to_string(old_r) + " of the run in " + root_.string() +
                                    "; a run can be extended, never shortened");
      return {old_r == rollouts ? start_kind::resume : start_kind::extend, old_r};
    }
    if (!fs::exists(root_) || fs::is_empty(root_)) return {start_kind::fresh, 0};
    if (!only_this_runs_first_files(resolved))
      throw std::invalid_argument("run directory " + root_.string() +
                                  " is not empty and holds no checkpoint; refusing to overwrite it");
    return {start_kind::restart, 0};
  }

  /// @brief Prepares the directory as `p` says: a fresh or restarted run gets `config.txt` and the
  /// metrics header (a restart first drops its partial checkpoint); a resumed or extended one loads
  /// the checkpoint into `tr`, drops the metrics rows written after it, and (extend) stores the new
  /// configuration, only once the checkpoint has loaded so that a refused resume changes nothing.
  template <class Trainer>
  void open(const run_plan& p, const std::string& resolved, Trainer& tr) const {
    namespace fs = std::filesystem;
    if (p.kind == start_kind::fresh || p.kind == start_kind::restart) {
      // Killed before its first checkpoint: nothing to resume, nothing but this run's files to lose.
      if (p.kind == start_kind::restart) fs::remove_all(checkpoint_path());
      create_directories(root_);
      write_file_atomically(config_path(), resolved);
      write_file_atomically(metrics_path(), metrics_header);
      return;
    }
    sac::load_checkpoint(checkpoint_path(), tr);
    keep_metrics_rows(tr.evaluations());
    if (p.kind == start_kind::extend) write_file_atomically(config_path(), resolved);
  }

  /// @brief Appends rows to `metrics.csv`, durable (fsynced) on return.
  void append_metrics(const std::string& rows) const { append_file(metrics_path(), rows, true); }

  /// @brief Keeps the first `rows` data rows of `metrics.csv`: rows written after the checkpoint are
  /// produced again by the resumed run.
  void keep_metrics_rows(std::int64_t rows) const {
    if (!std::filesystem::exists(metrics_path())) return;
    const std::string text = read_file(metrics_path());
    std::size_t at = 0;
    for (std::int64_t k = -1; k < rows && at < text.size(); ++k) {
      const auto nl = text.find('\n', at);
      at = nl == std::string::npos ? text.size() : nl + 1;
    }
    std::string kept = text.substr(0, at);
    if (!kept.empty() && kept.back() != '\n') kept += '\n';
    write_file_atomically(metrics_path(), kept);
  }

 private:
  // The stored configuration must equal the resolved one but for `rollouts`; returns its rollouts.
  [[nodiscard]] int stored_rollouts(const std::string& stored, const std::string& resolved) const {
    const auto without_rollouts = [](const std::string& text, int& rollouts) {
      std::string rest;
      for (const auto& e : parse_key_values(text, "config.txt")) {
        if (e.key == "rollouts") {
          lans::detail::parse_config_value("config.txt", "rollouts", e.value, rollouts);
        } else {
          rest += e.key + " = " + e.value + "\n";
        }
      }
      return rest;
    };
    int old_r = -1, new_r = -1;
    if (stored.empty() || without_rollouts(stored, old_r) != without_rollouts(resolved, new_r) || old_r < 0)
      throw std::invalid_argument("run directory " + root_.string() +
                                  " holds a run with another configuration; use a new --out (stored:\n" +
                                  stored + ")");
    return old_r;
  }

  // True when the directory holds only what `resolved` writes before its first checkpoint is durable:
  // config.txt equal to it, metrics.csv, and in checkpoint/ at most segments and temporaries of an
  // interrupted first save.
  [[nodiscard]] bool only_this_runs_first_files(const std::string& resolved) const {
    namespace fs = std::filesystem;
    for (const auto& f : fs::directory_iterator(root_)) {
      const std::string name = f.path().filename().string();
      if (name == "config.txt") {
        if (read_file(f.path()) != resolved) return false;
      } else if (name == "checkpoint" && f.is_directory()) {
        for (const auto& g : fs::directory_iterator(f.path())) {
          const std::string n = g.path().filename().string();
          const bool tmp = n.size() > 4 && n.compare(n.size() - 4, 4, ".tmp") == 0;
          if (!tmp && !sac::detail::segment_number(n)) return false;
        }
      } else if (name != "metrics.csv") {
        return false;
      }
    }
    return fs::exists(config_path());
  }

  std::filesystem::path root_;
};

}  // namespace lans::run
