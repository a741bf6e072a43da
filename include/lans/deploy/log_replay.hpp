/// @file log_replay.hpp
/// @brief A sensor log replayed on a control clock: before each tick, the readings stamped up to it go
/// into a `stream_observer`, as the sensors would have delivered them (docs/sensor-logs.md).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/deploy/stream_observer.hpp"
#include "lans/logs/channel_feeds.hpp"
#include "lans/logs/sensor_log.hpp"
#include "lans/space/space_concepts.hpp"

namespace lans::deploy {

/// @brief The feeds of a log (`logs::feeds_of`) on the steps k = 1 … `steps` of `grid`: `push_until(obs,
/// t_k)` before the tick at t_k = t₀ + kΔ hands the observer every reading stamped in (t_{k−1}, t_k]
/// (the first call also those at or before t₀, of which a tick keeps the latest).
///
/// Readings stamped after the last step are never pushed. `capacity()` is the ring size with which no
/// reading is overwritten before its tick, so a replay through an observer of that capacity sees each
/// reading exactly as the AMDP's semantics place it (Def. 2).
template <SignaledSpace Space>
class log_replay {
 public:
  /// @brief The replay of `feeds` (one a channel of Space) over `steps` ≥ 1 steps of `grid`; throws
  /// `std::invalid_argument` for a feed count unlike the space's channels, a bad grid or step count.
  log_replay(std::vector<logs::channel_feed> feeds, logs::step_grid grid, std::int64_t steps)
      : feeds_(std::move(feeds)), grid_(grid), steps_(steps) {
    if (feeds_.size() != static_cast<std::size_t>(Space::n_channels))
      throw_invalid("lans::deploy::log_replay", "feeds.size()", feeds_.size(),
                    "must be the space's " + std::to_string(Space::n_channels) + " channels");
    if (grid.period_ns <= 0)
      throw_invalid("lans::deploy::log_replay", "period_ns", grid.period_ns, "must be positive");
    if (steps < 1) throw_invalid("lans::deploy::log_replay", "steps", steps, "must be at least 1");
    if (steps > (std::numeric_limits<std::int64_t>::max() - std::max<std::int64_t>(grid.start_ns, 0)) /
                    grid.period_ns)
      throw_invalid("lans::deploy::log_replay", "steps", steps, "overflows the clock of the grid");
    before_.assign(feeds_.size(), 0);
    after_.assign(feeds_.size(), 0);
    next_.assign(feeds_.size(), 0);
    for (std::size_t i = 0; i < feeds_.size(); ++i) {
      const auto& f = feeds_[i];
      if (f.values.size() !=
          f.times_ns.size() * static_cast<std::size_t>(Space::channel_dim(static_cast<int>(i))))
        throw_invalid("lans::deploy::log_replay", "values of channel " + std::to_string(i), f.values.size(),
                      "must be the channel's dimension per reading");
      // The ring must hold what one tick takes: the longest run of readings falling in one step.
      std::size_t run = 0;
      std::int64_t prev = 0;
      for (const std::int64_t t : f.times_ns) {
        const std::int64_t k = logs::step_of(t, grid_);
        if (k > steps_) {
          ++after_[i];
          continue;
        }
        if (k <= 0) ++before_[i];
        const std::int64_t step = std::max<std::int64_t>(k, 1);
        run = step == prev ? run + 1 : 1;
        prev = step;
        capacity_ = std::max(capacity_, run);
      }
    }
  }

  /// @brief The ring capacity (≥ 2) an observer needs so that no reading is displaced before its tick.
  [[nodiscard]] int capacity() const noexcept {
    return static_cast<int>(std::min<std::size_t>(capacity_, std::numeric_limits<int>::max()));
  }
  /// @brief Number of steps replayed.
  [[nodiscard]] std::int64_t steps() const noexcept { return steps_; }
  /// @brief The time of the tick closing step k (t₀ + kΔ).
  [[nodiscard]] std::int64_t time_of(std::int64_t k) const noexcept {
    return grid_.start_ns + k * grid_.period_ns;
  }
  /// @brief The grid the steps follow.
  [[nodiscard]] logs::step_grid grid() const noexcept { return grid_; }
  /// @brief Channel i's feed.
  [[nodiscard]] const logs::channel_feed& feed(int i) const { return feeds_.at(static_cast<std::size_t>(i)); }
  /// @brief Channel i's readings stamped at or before t₀ (the first step takes the latest).
  [[nodiscard]] std::size_t before_start(int i) const { return before_.at(static_cast<std::size_t>(i)); }
  /// @brief Channel i's readings stamped after the last step (never pushed).
  [[nodiscard]] std::size_t after_end(int i) const { return after_.at(static_cast<std::size_t>(i)); }

  /// @brief Pushes into `obs` every reading not pushed yet stamped ≤ `t_ns`; throws `std::logic_error`
  /// when the observer refuses one or stores it over an unread one (its capacity is below
  /// `capacity()`, or it was fed from elsewhere too).
  template <class Observer>
  void push_until(Observer& obs, std::int64_t t_ns) {
    for (std::size_t i = 0; i < feeds_.size(); ++i) {
      const auto& f = feeds_[i];
      const int dim = Space::channel_dim(static_cast<int>(i));
      for (std::size_t& n = next_[i]; n < f.times_ns.size() && f.times_ns[n] <= t_ns; ++n) {
        const Eigen::Map<const Eigen::VectorXd> v(f.values.data() + n * static_cast<std::size_t>(dim), dim);
        const push_status s = obs.push(static_cast<int>(i), f.times_ns[n], v);
        if (s != push_status::accepted)
          throw std::logic_error("lans::deploy::log_replay: channel " + std::to_string(i) +
                                 "'s reading stamped " + logs::format_seconds(f.times_ns[n]) +
                                 " s was refused or displaced an unread one (the observer's capacity " +
                                 std::to_string(obs.capacity()) + " must be at least " +
                                 std::to_string(capacity()) + ")");
      }
    }
  }

 private:
  std::vector<logs::channel_feed> feeds_;
  logs::step_grid grid_;
  std::int64_t steps_;
  std::size_t capacity_ = 2;
  std::vector<std::size_t> before_, after_, next_;
};

}  // namespace lans::deploy
