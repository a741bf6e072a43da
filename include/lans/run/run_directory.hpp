/// @file run_directory.hpp
/// @brief A training run's directory: `config.txt` (the resolved configuration), `metrics.csv` (one
/// row per evaluation, its columns `metrics_columns`) and `checkpoint/`; whether a run there starts,
/// restarts, resumes or extends, and where it stands (`run_directory::report`).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "lans/core/archive.hpp"
#include "lans/core/config.hpp"
#include "lans/core/file_system.hpp"
#include "lans/core/record_io.hpp"
#include "lans/policy/policy_file.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/sac/trainer.hpp"

namespace lans::run {

/// @brief The columns of `metrics.csv`, in order: what `metrics_row` writes and `lans-train
/// --config-schema` lists as `metrics_columns` for the tools that read the file.
inline constexpr std::array<std::string_view, 10> metrics_columns = {
    "env_frames",      "learning_frames", "grad_steps", "rollouts", "eval_return_mean",
    "eval_return_std", "critic_loss",     "actor_loss", "alpha",    "wall_time_s"};

namespace detail {
// metrics_columns joined by commas and ended by a newline, built at compile time so that the header
// is a constant spelled nowhere else.
inline constexpr auto metrics_header_chars = [] {
  constexpr std::size_t n = [] {
    std::size_t size = 1;  // the terminating NUL
    for (const auto c : metrics_columns) size += c.size() + 1;
    return size;
  }();
  std::array<char, n> out{};
  std::size_t at = 0;
  for (std::size_t k = 0; k < metrics_columns.size(); ++k) {
    for (const char ch : metrics_columns[k]) out[at++] = ch;
    out[at++] = k + 1 < metrics_columns.size() ? ',' : '\n';
  }
  return out;
}();
}  // namespace detail

/// @brief The header of `metrics.csv`: `metrics_columns`, comma-separated, and a newline.
inline constexpr const char* metrics_header = detail::metrics_header_chars.data();

/// @brief `metrics_columns` as a JSON array of strings (the schema's `metrics_columns`).
[[nodiscard]] inline std::string metrics_columns_json() {
  std::string out = "[";
  for (std::size_t k = 0; k < metrics_columns.size(); ++k)
    out += (k ? ", " : "") + lans::json_string(metrics_columns[k]);
  return out + "]";
}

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

/// @brief The name of `k`: "fresh", "restart", "resume" or "extend".
[[nodiscard]] constexpr std::string_view to_string(start_kind k) noexcept {
  switch (k) {
    case start_kind::fresh:
      return "fresh";
    case start_kind::restart:
      return "restart";
    case start_kind::resume:
      return "resume";
    case start_kind::extend:
      return "extend";
  }
  return "?";
}

/// @brief The counters of a checkpoint (its state file's TRNR record), read without a trainer.
struct checkpoint_progress {
  std::int64_t rollouts = 0;       ///< rollouts collected
  std::int64_t grad_steps = 0;     ///< gradient steps taken
  std::int64_t env_frames = 0;     ///< environment steps taken while collecting
  std::int64_t evaluations = 0;    ///< evaluations written, the metrics.csv rows a resume keeps
  std::int64_t pending_steps = 0;  ///< gradient steps of the last rollout still to take (a stop inside it)
};

/// @brief Where a run directory stands, from its files alone.
enum class run_state {
  fresh,    ///< empty: a run starts there
  restart,  ///< stopped before its first checkpoint: a rerun starts it again (start_kind::restart)
  partial,  ///< a checkpoint short of the configuration's rollouts: a rerun resumes it
  done,     ///< a checkpoint at the configuration's rollouts with no step pending: the run finished
};

/// @brief The name of `s`: "fresh", "restart", "partial" or "done".
[[nodiscard]] constexpr std::string_view to_string(run_state s) noexcept {
  switch (s) {
    case run_state::fresh:
      return "fresh";
    case run_state::restart:
      return "restart";
    case run_state::partial:
      return "partial";
    case run_state::done:
      return "done";
  }
  return "?";
}

/// @brief What `run_directory::report` finds: the state, the decision a rerun takes, the rollouts.
struct run_report {
  run_state state = run_state::fresh;             ///< see run_state
  run_plan rerun;                                 ///< what rerunning the command that wrote config.txt does
  int rollouts_planned = 0;                       ///< config.txt's `rollouts` (0 without config.txt)
  std::optional<checkpoint_progress> checkpoint;  ///< the checkpoint's counters, when there is one
  std::int64_t metrics_rows = 0;                  ///< data rows of metrics.csv
  std::optional<std::int64_t> last_row_rollouts;  ///< the `rollouts` of its last row, when there is one

  /// @brief Rollouts of the checkpoint whose gradient steps are all taken (one stopped inside its
  /// steps is collected but not counted).
  [[nodiscard]] std::int64_t rollouts_done() const noexcept {
    if (!checkpoint) return 0;
    return checkpoint->rollouts - (checkpoint->pending_steps > 0 ? 1 : 0);
  }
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
  /// @brief The policy file a finished run leaves (`lans::run_policy_file_name`; `write_run_policy`).
  [[nodiscard]] std::filesystem::path policy_path() const { return root_ / run_policy_file_name; }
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

  /// @brief The plan of rerunning, here, the command whose resolved configuration is the stored
  /// `config.txt` (same configuration, same rollouts): `plan(config.txt, its rollouts)`, so that it
  /// is fresh, restart or resume, never extend. Throws `std::invalid_argument` naming the directory
  /// when it does not exist, is not a directory, or holds a checkpoint without `config.txt`, and
  /// whatever `plan` throws (foreign files without a checkpoint; a one-file checkpoint.bin).
  [[nodiscard]] run_plan plan_rerun() const {
    namespace fs = std::filesystem;
    if (!fs::exists(root_))
      throw std::invalid_argument("run directory " + root_.string() + " does not exist");
    if (!fs::is_directory(root_))
      throw std::invalid_argument("run directory " + root_.string() + " is not a directory");
    if (!fs::exists(config_path())) {
      if (has_checkpoint())
        throw std::invalid_argument("run directory " + root_.string() +
                                    " holds a checkpoint but no config.txt; lans cannot resume it");
      return plan("", 0);  // empty: fresh; anything else is refused as plan refuses it
    }
    const std::string stored = read_file(config_path());
    return plan(stored, config_rollouts(stored));
  }

  /// @brief The counters of the checkpoint here (rollouts, gradient steps, evaluations, pending
  /// steps), read from its state file without loading the agent or the replay. Throws `record_error`
  /// naming the file when it is missing, of another version or damaged.
  [[nodiscard]] checkpoint_progress checkpoint_counters() const {
    const auto sp = sac::state_path(checkpoint_path());
    sac::detail::trainer_progress p;
    sac::detail::errors_name_file(sp, [&] {
      sac::detail::require_file(sp);
      input_file<> f(sp);
      sac::detail::check_state(f, nullptr);
      read_archive_record(f.stream(), make_tag("TRNR"), sac::trainer_state_version, "", p);
    });
    return {p.rollouts, p.grad_steps, p.env_frames, p.evaluations, p.pending_steps};
  }

  /// @brief Where the run here stands, from config.txt, metrics.csv and checkpoint/ alone, without
  /// starting it: `plan_rerun` decides fresh / restart / resume, and a resumable checkpoint is done
  /// when it holds the configuration's rollouts with no gradient step pending, else partial. Throws as
  /// `plan_rerun` and `checkpoint_counters` do.
  [[nodiscard]] run_report report() const {
    run_report r;
    r.rerun = plan_rerun();
    if (std::filesystem::exists(config_path()))
      r.rollouts_planned = config_rollouts(read_file(config_path()));
    if (std::filesystem::exists(metrics_path())) {
      const std::string text = read_file(metrics_path());
      std::size_t at = text.find('\n');
      while (at != std::string::npos && at + 1 < text.size()) {
        const auto end = text.find('\n', at + 1);
        const std::string row =
            text.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1);
        if (!row.empty()) {
          ++r.metrics_rows;
          r.last_row_rollouts = row_rollouts(row);
        }
        at = end;
      }
    }
    switch (r.rerun.kind) {
      case start_kind::fresh:
        r.state = run_state::fresh;
        break;
      case start_kind::restart:
        r.state = run_state::restart;
        break;
      case start_kind::resume:
      case start_kind::extend: {
        r.checkpoint = checkpoint_counters();
        const bool finished =
            r.checkpoint->rollouts >= r.rollouts_planned && r.checkpoint->pending_steps == 0;
        r.state = finished ? run_state::done : run_state::partial;
        break;
      }
    }
    return r;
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
  // The `rollouts` of configuration text; throws std::invalid_argument naming config.txt without one.
  [[nodiscard]] int config_rollouts(const std::string& text) const {
    int rollouts = -1;
    for (const auto& e : parse_key_values(text, config_path().string()))
      if (e.key == "rollouts")
        lans::detail::parse_config_value(config_path().string(), "rollouts", e.value, rollouts);
    if (rollouts < 0) throw std::invalid_argument(config_path().string() + " has no key \"rollouts\"");
    return rollouts;
  }

  // The `rollouts` field of a metrics.csv data row (nullopt when it is not an integer).
  [[nodiscard]] static std::optional<std::int64_t> row_rollouts(const std::string& row) {
    std::size_t at = 0;
    for (std::size_t k = 0; k < metrics_rollouts_column; ++k) {
      at = row.find(',', at);
      if (at == std::string::npos) return std::nullopt;
      ++at;
    }
    const std::string field = row.substr(at, row.find(',', at) - at);
    try {
      std::size_t used = 0;
      const long long v = std::stoll(field, &used);
      if (used != field.size()) return std::nullopt;
      return v;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }

  static constexpr std::size_t metrics_rollouts_column = [] {
    for (std::size_t k = 0; k < metrics_columns.size(); ++k)
      if (metrics_columns[k] == "rollouts") return k;
    return metrics_columns.size();
  }();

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
  // config.txt equal to it, metrics.csv, the temporaries of either (a run killed while a restart
  // rewrote them), and in checkpoint/ at most segments and temporaries of an interrupted first save.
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
      } else if (name != "metrics.csv" && name != "config.txt.tmp" && name != "metrics.csv.tmp") {
        return false;
      }
    }
    return fs::exists(config_path());
  }

  std::filesystem::path root_;
};

}  // namespace lans::run
