/// @file exit_status.hpp
/// @brief The exit statuses of a training program and the failure each stands for, so that a
/// scheduler or sweep can tell "fix the input" from "fix the disk" from "rerun to resume".
#pragma once

#include <exception>
#include <stdexcept>
#include <string>

#include "lans/core/file_system.hpp"
#include "lans/core/record_io.hpp"
#include "lans/run/train_run.hpp"
#include "lans/sac/trainer.hpp"

namespace lans::run {

/// @brief A program's exit statuses (sysexits' 74 and 75 where they fit).
enum class exit_status : int {
  ok = 0,        ///< done
  usage = 2,     ///< bad input, named
  error = 3,     ///< any other failure: a checkpoint or record that cannot be read, a bug, a crash of a part
  diverged = 4,  ///< non-finite loss or parameter; the last finite checkpoint is kept
  storage = 74,  ///< a failing device (full, read-only, I/O error, quota); the last checkpoint is intact
  stopped = 75,  ///< stopped cleanly after a checkpoint: rerun the same command to resume
};

/// @brief The status as an `int` for `main`.
[[nodiscard]] constexpr int exit_code(exit_status s) noexcept { return static_cast<int>(s); }

/// @brief The status of a run that ended as `s`.
[[nodiscard]] constexpr exit_status exit_status_of(run_status s) noexcept {
  switch (s) {
    case run_status::finished:
      return exit_status::ok;
    case run_status::stopped:
      return exit_status::stopped;
    case run_status::diverged:
      return exit_status::diverged;
  }
  return exit_status::error;
}

/// @brief A failure's status and the message for people (with what to do for a storage failure).
struct failure {
  exit_status status;   ///< see exit_status
  std::string message;  ///< one or two lines, without the program's name
};

/// @brief Classifies an exception that ended a program: `std::invalid_argument` is bad input,
/// `storage_error` a failing device, `sac::divergence_error` a diverged run, anything else (a
/// `record_error` included) an unreadable checkpoint or another error.
[[nodiscard]] inline failure failure_of(const std::exception& e) {
  if (const auto* s = dynamic_cast<const storage_error*>(&e))
    return {exit_status::storage,
            "storage error: " + std::string(s->what()) +
                "\nfix the storage (free space, remount it writable, raise the quota) and rerun the same "
                "command; a training run resumes from its last checkpoint"};
  if (dynamic_cast<const std::invalid_argument*>(&e) != nullptr) return {exit_status::usage, e.what()};
  if (dynamic_cast<const sac::divergence_error*>(&e) != nullptr) return {exit_status::diverged, e.what()};
  return {exit_status::error, "error: " + std::string(e.what())};
}

}  // namespace lans::run
