/// @file channel_feeds.hpp
/// @brief A sensor log's readings, values included, gathered per channel of a signaled space: what a
/// replay pushes into a deployed observer (`lans::deploy::log_replay`).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/env/channel_names.hpp"
#include "lans/logs/sensor_log.hpp"
#include "lans/space/space_concepts.hpp"

namespace lans::logs {

/// @brief One channel's readings, gathered from the log channels mapped onto it, in stamp order.
struct channel_feed {
  std::vector<std::string> sources;    ///< the log channels read as this channel, in log order
  std::vector<std::int64_t> times_ns;  ///< stamps, non-decreasing (equal stamps keep the log's order)
  std::vector<double> values;  ///< the channel's dimension of values per reading, reading after reading
};

/// @brief The log's readings per channel of `Space`, whose channels are called `names` (a channel is
/// also picked by its index): each log channel goes to `target_of` it, readings of log channels with one
/// target are merged in stamp order.
///
/// Every value is checked: a channel's own values (the first `Space::channel_dim(i)` columns) must be
/// finite and the columns after them padding (0 or nan). Throws `std::invalid_argument` naming the file,
/// the line and the value for a bad value, a target that is no channel, a log without value columns or
/// with fewer columns than a channel's dimension, and a channel that receives no reading.
template <SignaledSpace Space>
[[nodiscard]] std::vector<channel_feed> feeds_of(const sensor_log& log, std::span<const channel_rule> rules,
                                                 std::span<const std::string> names) {
  if (names.size() != static_cast<std::size_t>(Space::n_channels))
    throw_invalid("lans::logs::feeds_of", "names.size()", names.size(),
                  "must be the space's " + std::to_string(Space::n_channels) + " channels");
  struct entry {
    std::int64_t t;
    int log_channel;
    std::size_t reading;
  };
  std::vector<channel_feed> feeds(names.size());
  std::vector<std::vector<entry>> merged(names.size());
  for (int c = 0; c < log.channel_count(); ++c) {
    const std::string& name = log.channel_names()[static_cast<std::size_t>(c)];
    const std::string target = target_of(log, c, rules);
    const int i = channel_index(target, names);
    if (i < 0)
      throw std::invalid_argument(log.where(log.lines(c).front()) + ": channel = " + lans::quoted(target) +
                                  (target == name ? "" : " (log channel " + lans::quoted(name) + ")") +
                                  " is not a channel of the task; its channels: " + joined_names(names) +
                                  (rules.empty() ? " (map other names onto them with channel rules)" : ""));
    const auto width = log.value_width(c);
    const int dim = Space::channel_dim(i);
    if (width == 0)
      throw std::invalid_argument(log.where(0) +
                                  ": the log has no value columns: a replay needs each reading's values "
                                  "(header channel,timestamp,v1,...)");
    if (width < static_cast<std::size_t>(dim))
      throw std::invalid_argument(
          log.where(0) + ": channel " + lans::quoted(names[static_cast<std::size_t>(i)]) + " has " +
          std::to_string(dim) + " values, the log only " + std::to_string(width) + " value column(s)");
    const auto values = log.values(c);
    for (std::size_t r = 0; r < log.times_ns(c).size(); ++r) {
      for (std::size_t j = 0; j < width; ++j) {
        const double v = values[r * width + j];
        const bool own = j < static_cast<std::size_t>(dim);
        if (own ? std::isfinite(v) : (v == 0.0 || std::isnan(v))) continue;
        const std::string at = log.where(log.lines(c)[r]) + ": value " + std::to_string(j + 1) +
                               " of channel " + lans::quoted(name) + " = " + lans::detail::format_value(v);
        throw std::invalid_argument(at +
                                    (own ? " is not finite"
                                         : " is not padding: the channel has " + std::to_string(dim) +
                                               " value(s), and the columns after them must be 0 or nan"));
      }
      merged[static_cast<std::size_t>(i)].push_back({log.times_ns(c)[r], c, r});
    }
    feeds[static_cast<std::size_t>(i)].sources.push_back(name);
  }
  for (std::size_t i = 0; i < feeds.size(); ++i) {
    if (merged[i].empty())
      throw std::invalid_argument(log.where(0) + ": channel " + lans::quoted(names[i]) +
                                  " of the task receives no reading from the log");
    // Stable: readings of one log channel keep their order, also at equal stamps.
    std::stable_sort(merged[i].begin(), merged[i].end(),
                     [](const entry& a, const entry& b) { return a.t < b.t; });
    const int dim = Space::channel_dim(static_cast<int>(i));
    for (const auto& e : merged[i]) {
      feeds[i].times_ns.push_back(e.t);
      const auto w = log.value_width(e.log_channel);
      for (int j = 0; j < dim; ++j) feeds[i].values.push_back(log.values(e.log_channel)[e.reading * w + j]);
    }
  }
  return feeds;
}

}  // namespace lans::logs
