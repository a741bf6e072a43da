/// @file stop.hpp
/// @brief When a run stops early: on SIGTERM or SIGINT, or before a wall-time limit, always between
/// two units of work so that the checkpoint written then resumes the run exactly.
#pragma once

#include <signal.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <stdexcept>
#include <string>
#include <string_view>

namespace lans::run {

/// @brief Seconds in a duration such as "3600", "90s", "45m", "2h", "1h30m" or "1d"; throws
/// `std::invalid_argument` naming `text` (and `what`, e.g. "--time-limit") unless it is a positive,
/// finite duration. A bare number is seconds; "1h30" (a unit-less tail) is ambiguous and refused.
[[nodiscard]] inline double parse_duration(std::string_view text, std::string_view what = "duration") {
  const auto bad = [&] {
    return std::invalid_argument(std::string(what) + " = \"" + std::string(text) +
                                 "\" is not a positive duration (e.g. 3600, 90s, 45m, 2h30m, 1d)");
  };
  double total = 0;
  std::size_t i = 0;
  if (text.empty()) throw bad();
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.')) ++j;
    if (j == i) throw bad();
    double v = 0;
    try {
      std::size_t used = 0;
      v = std::stod(std::string(text.substr(i, j - i)), &used);
      if (used != j - i) throw bad();
    } catch (const std::logic_error&) {
      throw bad();
    }
    double unit = 1;
    if (j < text.size()) {
      switch (text[j]) {
        case 's':
          unit = 1;
          break;
        case 'm':
          unit = 60;
          break;
        case 'h':
          unit = 3600;
          break;
        case 'd':
          unit = 86400;
          break;
        default:
          throw bad();
      }
      ++j;
    } else if (i != 0) {
      throw bad();
    }
    total += v * unit;
    i = j;
  }
  if (!(total > 0) || !std::isfinite(total)) throw bad();
  return total;
}

namespace detail {
// Set by the handlers; read between units of work (sigaction handlers may only touch such a flag).
inline volatile std::sig_atomic_t stop_signal = 0;
// C linkage, as POSIX expects of a handler; the name is unique because C names have no namespace.
extern "C" inline void lans_run_on_stop_signal(int sig) { stop_signal = sig; }
}  // namespace detail

/// @brief Makes SIGTERM and SIGINT request a clean stop (see `stop_rule`); a second signal of the same
/// kind takes the default action, so Ctrl-C twice still kills at once.
inline void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = detail::lans_run_on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

/// @brief The signal that requested a stop since the handlers were installed (0: none).
[[nodiscard]] inline int stop_requested() noexcept { return detail::stop_signal; }

/// @brief Forgets a requested stop (tests; a program that goes on after a stop).
inline void clear_stop_request() noexcept { detail::stop_signal = 0; }

/// @brief The stop predicate a trainer calls between units of work: true on a requested signal, or
/// when the time left before the limit no longer covers twice the longest unit seen (a gradient step,
/// a collection, an evaluation) plus twice the longest checkpoint and a second.
class stop_rule {
 public:
  using clock = std::chrono::steady_clock;

  /// @brief A limit of `limit_s` seconds (0: none) counted from `start` (a scheduler counts from the
  /// start of the process, so a program passes its own start time).
  explicit stop_rule(double limit_s = 0, clock::time_point start = clock::now())
      : limit_(limit_s), start_(start), last_(clock::now()) {
    if (!(limit_s >= 0) || !std::isfinite(limit_s))
      throw std::invalid_argument("lans::run::stop_rule: limit = " + std::to_string(limit_s) +
                                  " s must be finite and non-negative");
  }

  /// @brief True when the run should stop now; records the time since the previous call as a unit.
  bool operator()() {
    const auto now = clock::now();
    if (called_) longest_ = std::max(longest_, seconds(now - last_));
    called_ = true;
    last_ = now;
    if (const int sig = stop_requested(); sig != 0) {
      reason_ = sig == SIGINT ? "SIGINT" : "SIGTERM";
      return true;
    }
    if (limit_ > 0 && seconds(now - start_) + 2 * longest_ + 2 * checkpoint_s_ + 1.0 >= limit_) {
      reason_ = "the --time-limit";
      return true;
    }
    return false;
  }
  /// @brief Records how long a checkpoint took (the reserve before the limit covers two).
  void checkpoint_took(double s) { checkpoint_s_ = std::max(checkpoint_s_, s); }
  /// @brief Why the last true answer was given: "SIGTERM", "SIGINT" or "the --time-limit".
  [[nodiscard]] const std::string& reason() const noexcept { return reason_; }

 private:
  static double seconds(clock::duration d) { return std::chrono::duration<double>(d).count(); }
  double limit_, longest_ = 0, checkpoint_s_ = 0;
  bool called_ = false;
  clock::time_point start_, last_;
  std::string reason_;
};

}  // namespace lans::run
