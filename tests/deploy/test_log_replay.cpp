#include "lans/deploy/log_replay.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lans/deploy/stream_observer.hpp"
#include "lans/logs/channel_feeds.hpp"
#include "lans/space/signaled_space.hpp"

namespace {

using space = lans::signaled_space<2, 1>;
constexpr std::int64_t ms = 1'000'000;

std::vector<lans::logs::channel_feed> feeds_from(const std::string& text) {
  std::istringstream in(text);
  const auto log = lans::logs::parse_csv(in, "replay.csv");
  return lans::logs::feeds_of<space>(log, {}, std::vector<std::string>{"0", "1"});
}

// Channel 0 three times in step 2, channel 1 before the start and after the last of 3 steps.
const std::string text =
    "channel,timestamp,v0,v1\n"
    "1,-0.005,7,0\n"
    "1,0.000,8,0\n"
    "0,0.010,1,2\n"
    "0,0.011,3,4\n"
    "0,0.015,5,6\n"
    "0,0.020,9,10\n"
    "1,0.040,11,0\n";

}  // namespace

TEST_CASE_TEMPLATE("log_replay: each tick sees the readings of its step, as the AMDP places them", T, float,
                   double) {
  lans::deploy::log_replay<space> replay(feeds_from(text), {10 * ms, 0}, 3);
  CHECK(replay.steps() == 3);
  CHECK(replay.capacity() == 3);  // step 2 takes three readings of channel 0 (0.010 closes step 1)
  CHECK(replay.before_start(1) == 2);
  CHECK(replay.after_end(1) == 1);
  CHECK(replay.before_start(0) == 0);
  CHECK(replay.after_end(0) == 0);
  CHECK(replay.time_of(2) == 20 * ms);

  lans::deploy::stream_observer<space, 1, 1, T> obs(replay.capacity());
  std::vector<bool> got0, got1;
  std::vector<T> x;
  for (std::int64_t k = 1; k <= replay.steps(); ++k) {
    replay.push_until(obs, replay.time_of(k));
    const auto& o = obs.tick(replay.time_of(k));
    got0.push_back(o.received[0]);
    got1.push_back(o.received[1]);
    x.push_back(o.imputed[0]);
  }
  CHECK(got0 == std::vector<bool>{true, true, false});
  CHECK(got1 == std::vector<bool>{true, false, false});  // the reading at 0.040 is after step 3
  CHECK(x == std::vector<T>{T(1), T(9), T(9)});          // step 2 keeps the latest of its three
  CHECK(obs.counters(0).collapsed == 2);
  CHECK(obs.counters(1).collapsed == 1);  // the two before the start collapse into the first tick
}

TEST_CASE("log_replay: an observer smaller than capacity() is reported, not silently overwritten") {
  lans::deploy::log_replay<space> replay(feeds_from(text), {10 * ms, 0}, 3);
  lans::deploy::stream_observer<space, 1, 1> small(2);
  replay.push_until(small, replay.time_of(1));
  small.tick(replay.time_of(1));
  CHECK_THROWS_WITH_AS(replay.push_until(small, replay.time_of(2)),
                       doctest::Contains("capacity 2 must be at least 3"), std::logic_error);
}

TEST_CASE("log_replay: bad arguments are named") {
  CHECK_THROWS_WITH_AS(lans::deploy::log_replay<space>(feeds_from(text), {0, 0}, 3),
                       doctest::Contains("period_ns = 0 must be positive"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::deploy::log_replay<space>(feeds_from(text), {10 * ms, 0}, 0),
                       doctest::Contains("steps = 0 must be at least 1"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::deploy::log_replay<space>({}, {10 * ms, 0}, 1),
                       doctest::Contains("feeds.size() = 0"), std::invalid_argument);
  auto bad = feeds_from(text);
  bad[0].values.pop_back();
  CHECK_THROWS_WITH_AS(lans::deploy::log_replay<space>(bad, {10 * ms, 0}, 3),
                       doctest::Contains("values of channel 0"), std::invalid_argument);
}
