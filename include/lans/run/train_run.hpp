/// @file train_run.hpp
/// @brief A training run's lifecycle in its directory: start, restart, resume or extend it, train
/// with checkpoints, stop cleanly on a signal or before a time limit, keep the last finite checkpoint
/// when training diverges, and say how it ended.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

#include "lans/core/file_system.hpp"
#include "lans/run/run_directory.hpp"
#include "lans/run/stop.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/sac/trainer.hpp"

namespace lans::run {

/// @brief How a run is driven.
struct run_options {
  int checkpoint_every = 1;  ///< rollouts between checkpoints (and always after the last one)
  double time_limit_s = 0;   ///< stop cleanly before this much wall time (0: none)
  /// When the time limit counts from (a scheduler counts from the process's start).
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
};

/// @brief How a run ended.
enum class run_status {
  finished,  ///< every rollout done, checkpoint written
  stopped,   ///< stopped cleanly (signal or time limit), checkpoint written: rerun to resume
  diverged,  ///< a non-finite loss or parameter: nothing saved after it
};

/// @brief What `train_in_directory` reports: the status, a message for people and where the run stands.
struct run_outcome {
  run_status status = run_status::finished;  ///< see run_status
  std::string message;                       ///< what happened and what to do next
  std::int64_t rollouts = 0;                 ///< rollouts done
  std::int64_t saved_at = -1;                ///< rollouts in the last checkpoint (-1: none)
  double last_return = std::nan("");         ///< the last evaluation's mean return (NaN: none yet)
};

/// @brief Receives a run's events; every member is optional (a program's progress output).
///
///     struct printer {
///       void opened(const run_plan&, std::int64_t rollouts, std::int64_t grad_steps);
///       void evaluated(const sac::eval_record&);
///       void rollout_done(std::int64_t rollouts, double last_return);
///       void warning(const std::string&);
///     };
struct no_events {};

namespace detail {
template <class E>
void warn(E& ev, const std::string& text) {
  if constexpr (requires { ev.warning(text); }) ev.warning(text);
}
}  // namespace detail

/// @brief Runs `tr` (a `sac::trainer` built from the configuration `resolved`) in `dir` to its last
/// rollout or to a clean stop, as `plan` (from `dir.plan(resolved, rollouts)`) decided: loads the
/// checkpoint or starts the directory, appends each evaluation to `metrics.csv` (durable before the
/// checkpoint that counts it), checkpoints every `o.checkpoint_every` rollouts and at the end, and
/// stops cleanly on SIGTERM/SIGINT (see `install_stop_handlers`) or before `o.time_limit_s`.
///
/// Storage failures propagate as `storage_error` with the last checkpoint intact; an unreadable
/// checkpoint as `record_error`; bad configurations as `std::invalid_argument`.
template <class Trainer, class Events = no_events>
run_outcome train_in_directory(const run_directory& dir, const run_plan& plan, const std::string& resolved,
                               Trainer& tr, const run_options& o = {}, Events&& ev = {}) {
  if (o.checkpoint_every < 1)
    throw std::invalid_argument("--checkpoint-every = " + std::to_string(o.checkpoint_every) +
                                " must be at least 1");
  dir.open(plan, resolved, tr);
  if (!tr.done() && std::filesystem::exists(dir.policy_path())) {
    // The policy file is the finished run's; an extended run trains past it, and until it finishes
    // again its policy is the checkpoint's.
    std::error_code ec;
    posix_file_system::remove(dir.policy_path(), ec);
    if (ec)
      throw storage_error(storage_op::remove, dir.policy_path(), ec,
                          "the policy file of the rollouts this run is extended beyond");
  }
  if constexpr (requires { ev.opened(plan, tr.rollouts(), tr.grad_steps()); })
    ev.opened(plan, tr.rollouts(), tr.grad_steps());
  stop_rule stop(o.time_limit_s, o.start);
  run_outcome out;
  const bool resumed = plan.kind == start_kind::resume || plan.kind == start_kind::extend;
  out.saved_at = resumed ? tr.rollouts() : -1;
  bool warned_space = false;
  const auto ckpt = dir.checkpoint_path();
  const auto checkpoint = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    if (!warned_space) {
      // Once per run, before the save that may not fit: a full disk then fails the save with a
      // storage_error and the last checkpoint stays intact.
      const auto space = check_space(dir.path(), sac::checkpoint_bytes_needed(ckpt, tr));
      if (!space.enough()) {
        warned_space = true;
        detail::warn(ev,
                     space.warning("the next checkpoint") +
                         "; if it does not fit, the run stops with a storage error and its last checkpoint "
                         "stays intact");
      }
    }
    for (const auto& left : sac::save_checkpoint(ckpt, tr).leftovers) detail::warn(ev, left.what());
    out.saved_at = tr.rollouts();
    stop.checkpoint_took(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  bool stopped = false;
  try {
    while (!tr.done()) {
      if (tr.pending_steps() == 0 && stop()) {
        stopped = true;
        break;
      }
      const auto evals = tr.run_rollout(stop);
      if (!evals.empty()) {
        std::string rows;
        for (const auto& e : evals) {
          rows += metrics_row(e);
          if constexpr (requires { ev.evaluated(e); }) ev.evaluated(e);
          out.last_return = e.return_mean;
        }
        dir.append_metrics(rows);
      }
      if (tr.pending_steps() > 0) {
        stopped = true;
        break;
      }
      if (tr.rollouts() % o.checkpoint_every == 0 || tr.done()) checkpoint();
      if constexpr (requires { ev.rollout_done(tr.rollouts(), out.last_return); })
        ev.rollout_done(tr.rollouts(), out.last_return);
    }
  } catch (const sac::divergence_error& e) {
    // The trainer holds non-finite state: never save it; the last checkpoint is the last finite one.
    out.status = run_status::diverged;
    out.rollouts = tr.rollouts();
    out.message =
        std::string(e.what()) +
        (out.saved_at >= 0
             ? "; nothing was saved after it: " + ckpt.string() + " still holds the state after rollout " +
                   std::to_string(out.saved_at) + ", the last one before the divergence"
             : std::string("; no checkpoint had been written yet"));
    return out;
  }
  out.rollouts = tr.rollouts();
  if (stopped) {
    checkpoint();
    out.status = run_status::stopped;
    out.message = "stopped cleanly on " + stop.reason() + " after rollout " + std::to_string(tr.rollouts()) +
                  " of " + std::to_string(tr.config().rollouts) + ", gradient step " +
                  std::to_string(tr.grad_steps()) + " (" + std::to_string(tr.pending_steps()) +
                  " pending in this rollout); checkpoint written to " + ckpt.string() +
                  "; rerun the same command to resume";
    return out;
  }
  out.message = "finished " + std::to_string(tr.rollouts()) + " rollouts (" +
                std::to_string(tr.grad_steps()) + " gradient steps) in " + dir.path().string();
  return out;
}

}  // namespace lans::run
