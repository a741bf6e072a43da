#include "lans/logs/channel_feeds.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lans/space/signaled_space.hpp"

#include "../support/thrown_message.hpp"

namespace {

using space = lans::signaled_space<2, 1>;  // the point mass's: [x, v], [g]
const std::vector<std::string> names{"body", "goal"};

lans::logs::sensor_log log_of(const std::string& text) {
  std::istringstream in(text);
  return lans::logs::parse_csv(in, "test.csv");
}

// The message of the std::invalid_argument that f throws ("" if it throws none).
template <class F>
std::string error_of(F&& f) {
  return lans_test::thrown_message<std::invalid_argument>(std::forward<F>(f));
}

bool has(const std::string& msg, const std::string& part) { return msg.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("feeds_of: each channel's readings in stamp order, its own values only") {
  const auto log = log_of(
      "channel,timestamp,v0,v1\n"
      "body,0.02,1.5,-2\n"
      "goal,0.01,0.25,nan\n"
      "body,0.03,3,4\n"
      "goal,0.05,0.5,0\n");
  const auto feeds = lans::logs::feeds_of<space>(log, {}, names);
  REQUIRE(feeds.size() == 2);
  CHECK(feeds[0].sources == std::vector<std::string>{"body"});
  CHECK(feeds[0].times_ns == std::vector<std::int64_t>{20'000'000, 30'000'000});
  CHECK(feeds[0].values == std::vector<double>{1.5, -2, 3, 4});
  CHECK(feeds[1].times_ns == std::vector<std::int64_t>{10'000'000, 50'000'000});
  CHECK(feeds[1].values == std::vector<double>{0.25, 0.5});  // padding dropped
}

TEST_CASE("feeds_of: channel rules merge log channels onto one channel; equal stamps keep the log's order") {
  const auto log = log_of(
      "channel,timestamp,v0,v1\n"
      "enc_left,0.02,1,1\n"
      "cam,0.01,9,0\n"
      "enc_right,0.01,2,2\n"
      "enc_right,0.02,3,3\n"
      "enc_left,0.03,4,4\n");
  const std::vector<lans::logs::channel_rule> rules{{"enc*", "body"}, {"cam", "1"}};
  const auto feeds = lans::logs::feeds_of<space>(log, rules, names);
  CHECK(feeds[0].sources == std::vector<std::string>{"enc_left", "enc_right"});
  CHECK(feeds[0].times_ns == std::vector<std::int64_t>{10'000'000, 20'000'000, 20'000'000, 30'000'000});
  // At 0.02 enc_left comes first: its channel appears first in the log.
  CHECK(feeds[0].values == std::vector<double>{2, 2, 1, 1, 3, 3, 4, 4});
  CHECK(feeds[1].sources == std::vector<std::string>{"cam"});
  CHECK(feeds[1].values == std::vector<double>{9});
}

TEST_CASE("feeds_of: bad logs are refused, naming the line and the value") {
  using lans::logs::feeds_of;
  CHECK(has(error_of([] {
              (void)feeds_of<space>(log_of("channel,timestamp,v0,v1\ngoal,0.01,0.3,0.5\nbody,0.01,0.5,0\n"),
                                    {}, names);
            }),
            "test.csv:2: value 2 of channel \"goal\" = 0.5 is not padding"));
  CHECK(has(error_of([] {
              (void)feeds_of<space>(log_of("channel,timestamp,v0,v1\nbody,0.01,inf,0\ngoal,0.01,1,0\n"), {},
                                    names);
            }),
            "test.csv:2: value 1 of channel \"body\" = inf is not finite"));
  CHECK(has(error_of([] {
              (void)feeds_of<space>(log_of("channel,timestamp,v0,v1\nbody,0.01,1,0\ncam,0.01,1,0\n"), {},
                                    names);
            }),
            "test.csv:3: channel = \"cam\" is not a channel of the task; its channels: body, goal"));
  const std::vector<lans::logs::channel_rule> rules{{"enc*", "body"}};
  CHECK(has(error_of([&] {
              (void)feeds_of<space>(log_of("channel,timestamp,v0,v1\nenc1,0.01,1,0\nimu,0.01,1,0\n"), rules,
                                    names);
            }),
            "test.csv:3: channel = \"imu\" is unknown: it matches none of the patterns enc*"));
  CHECK(has(
      error_of([] { (void)feeds_of<space>(log_of("channel,timestamp\nbody,0.01\ngoal,0.01\n"), {}, names); }),
      "the log has no value columns"));
  CHECK(has(error_of([] {
              (void)feeds_of<space>(log_of("channel,timestamp,v0\nbody,0.01,0.5\ngoal,0.01,0.3\n"), {},
                                    names);
            }),
            "channel \"body\" has 2 values, the log only 1 value column(s)"));
  CHECK(has(error_of([] {
              (void)feeds_of<space>(log_of("channel,timestamp,v0,v1\nbody,0.01,0.5,0\n"), {}, names);
            }),
            "channel \"goal\" of the task receives no reading"));
  CHECK(has(error_of([] {
              (void)feeds_of<space>(log_of("channel,timestamp,v0,v1\nbody,0.01,0.5,0\n"), {},
                                    std::vector<std::string>{"a"});
            }),
            "names.size() = 1 must be the space's 2 channels"));
}

TEST_CASE("target_of: the first matching rule, or the channel's own name without rules") {
  const auto log = log_of("channel,timestamp\njoint_1,0.01\nimu,0.02\n");
  CHECK(lans::logs::target_of(log, 0, {}) == "joint_1");
  const std::vector<lans::logs::channel_rule> rules{{"joint_*", "legs"}, {"*", "rest"}};
  CHECK(lans::logs::target_of(log, 0, rules) == "legs");
  CHECK(lans::logs::target_of(log, 1, rules) == "rest");
}
