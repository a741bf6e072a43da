#include "lans/logs/sensor_log.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/amdp/per_channel.hpp"
#include "lans/core/random.hpp"
#include "lans/data/rollout.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"

#include "../support/thrown_message.hpp"

using namespace lans::logs;
using lans::renewal::bernoulli;
using lans::renewal::discrete_gamma;

// A period the log check accepts never puts more steps between readings than a rollout's δ can hold.
static_assert(max_steps_between_readings == lans::rollout<1, 1, 1, 1>::max_delta,
              "check_period's bound is the replay's 16-bit delta");

namespace {

// The message of the std::invalid_argument that f throws ("" if it throws none).
template <class F>
std::string error_of(F&& f) {
  return lans_test::thrown_message<std::invalid_argument>(std::forward<F>(f));
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("sensor_log: decimal seconds are read exactly, to the nanosecond") {
  CHECK(seconds_to_ns("0.01") == 10'000'000);
  CHECK(seconds_to_ns("12") == 12'000'000'000);
  CHECK(seconds_to_ns(" -0.5 ") == -500'000'000);
  CHECK(seconds_to_ns("1.5e-3") == 1'500'000);
  CHECK(seconds_to_ns("2E+1") == 20'000'000'000);
  CHECK(seconds_to_ns(".25") == 250'000'000);
  // Below a nanosecond: half away from zero.
  CHECK(seconds_to_ns("1.0000000005") == 1'000'000'001);
  CHECK(seconds_to_ns("1.00000000049") == 1'000'000'000);
  CHECK(seconds_to_ns("0.0000000000001") == 0);
  CHECK(seconds_to_ns("-0.0000000015") == -2);
  // A real epoch stamp with nine decimals, which a double (53 bits) cannot hold to the nanosecond.
  CHECK(seconds_to_ns("1700000000.123456789") == 1'700'000'000'123'456'789);
  CHECK(format_seconds(1'700'000'000'123'456'789) == "1700000000.123456789");
  CHECK(format_seconds(-1'500'000'000) == "-1.500000000");
  CHECK(format_seconds(7) == "0.000000007");
  CHECK(error_of([] { (void)seconds_to_ns("nan", "--period"); }).find("--period = \"nan\" is not finite") !=
        std::string::npos);
  CHECK(error_of([] { (void)seconds_to_ns("-inf"); }).find("not finite") != std::string::npos);
  CHECK(error_of([] { (void)seconds_to_ns("1.2.3"); }).find("not a decimal number") != std::string::npos);
  CHECK(error_of([] { (void)seconds_to_ns("1e"); }).find("not a decimal number") != std::string::npos);
  CHECK(error_of([] { (void)seconds_to_ns("1e30"); }).find("out of range") != std::string::npos);
  CHECK(error_of([] { (void)seconds_to_ns(""); }).find("not a decimal number") != std::string::npos);
}

TEST_CASE("sensor_log: step k covers (t0 + (k-1) period, t0 + k period]") {
  const step_grid grid{10, 1000};
  CHECK(step_of(1000, grid) == 0);  // t0 itself belongs to no step k >= 1
  CHECK(step_of(1001, grid) == 1);
  CHECK(step_of(1010, grid) == 1);  // the closed right end
  CHECK(step_of(1011, grid) == 2);
  CHECK(step_of(995, grid) == 0);
  CHECK(step_of(989, grid) == -1);
  // Readings at t0, twice in step 1, once in steps 3 and 4, three times in step 7.
  const std::vector<std::int64_t> t = {1000, 1001, 1010, 1025, 1031, 1061, 1062, 1070};
  const channel_steps s = to_steps(t, grid);
  CHECK(s.readings == 8);
  CHECK(s.before_start == 1);
  CHECK(s.collapsed == 3);
  CHECK(s.read_steps == std::vector<std::int64_t>{1, 3, 4, 7});
  CHECK(s.intervals == std::vector<int>{2, 1, 3});
  CHECK(error_of([&] { (void)to_steps(t, {0, 0}); }).find("period_ns = 0") != std::string::npos);
  const std::vector<std::int64_t> unsorted = {5, 4};
  CHECK(error_of([&] { (void)to_steps(unsorted, grid); }).find("times_ns[1]") != std::string::npos);
}

TEST_CASE("sensor_log: the default start aligns the grid to multiples of the period") {
  sensor_log log;
  log.add("a", 1'234);
  log.add("b", 1'199);
  CHECK(default_start_ns(log, 100) == 1'100);  // 1199 lies in (1100, 1200]
  sensor_log exact;
  exact.add("a", 1'200);
  CHECK(default_start_ns(exact, 100) == 1'100);  // on a boundary: the step it closes
  sensor_log negative;
  negative.add("a", -250);
  CHECK(default_start_ns(negative, 100) == -300);
}

// The AMDP's own semantics: async_env reads channel i at step k when its renewal process fires. The read
// steps of an episode, written as timestamps jittered inside their steps (several per step, some on the
// step's closing boundary), must give back exactly the intervals the processes drew.
TEST_CASE_TEMPLATE("sensor_log: intervals recorded from an async_env run come back exactly", T, float,
                   double) {
  using env_t = lans::point_mass<T>;
  using amdp_t = lans::async_env<env_t, lans::per_channel<discrete_gamma, bernoulli>>;
  const int steps = 20000;
  amdp_t amdp(env_t(steps),
              lans::per_channel<discrete_gamma, bernoulli>(discrete_gamma::paper(), bernoulli(0.3)));
  lans::rng g(18);
  amdp.reset(g);
  // Env step j (0 = reset, every channel read) is log step j + 1.
  std::vector<std::vector<std::int64_t>> read_steps(2);
  for (int i = 0; i < 2; ++i) read_steps[static_cast<std::size_t>(i)].push_back(1);
  typename env_t::action_type u;
  for (int j = 1; j <= steps; ++j) {
    u << lans::random::uniform<T>(g, T(-1), T(1));
    const auto r = amdp.step(u);
    for (int i = 0; i < 2; ++i)
      if (r.observation.received[i]) read_steps[static_cast<std::size_t>(i)].push_back(j + 1);
  }
  std::vector<std::vector<int>> truth(2);
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t m = 1; m < read_steps[i].size(); ++m)
      truth[i].push_back(static_cast<int>(read_steps[i][m] - read_steps[i][m - 1]));
  // The recorded intervals are the processes' laws: the Gamma's are in {2, …, 5}, the Bernoulli's
  // include 1 (so both sides of the family's support are exercised).
  CHECK(*std::min_element(truth[0].begin(), truth[0].end()) == 2);
  CHECK(*std::max_element(truth[0].begin(), truth[0].end()) == 5);
  CHECK(*std::min_element(truth[1].begin(), truth[1].end()) == 1);

  const std::int64_t period = 10'000'000;        // 10 ms
  const std::int64_t t0 = 170'000'000 * period;  // a multiple of Δ near a real epoch
  const std::vector<std::string> names = {"imu", "joint"};
  std::ostringstream csv;
  csv << "channel,timestamp,value\n";
  sensor_log direct("direct");
  std::size_t extra = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    for (const std::int64_t k : read_steps[i]) {
      const int copies = 1 + static_cast<int>(lans::random::uniform01(g) * 3.0);  // 1–3 readings
      std::vector<std::int64_t> offsets;
      for (int c = 0; c < copies; ++c) {
        // Offsets in [1, Δ]: strictly after the step's start, at most its end; one in ten on the end.
        const bool on_end = lans::random::uniform01(g) < 0.1;
        offsets.push_back(on_end ? period
                                 : 1 + static_cast<std::int64_t>(lans::random::uniform01(g) * (period - 1)));
      }
      std::sort(offsets.begin(), offsets.end());
      extra += offsets.size() - 1;
      for (const std::int64_t o : offsets) {
        const std::int64_t t = t0 + (k - 1) * period + o;
        direct.add(names[i], t);
        csv << names[i] << "," << format_seconds(t) << "," << 0.5 << "\n";
      }
    }
  }
  std::istringstream in(csv.str());
  const sensor_log parsed = parse_csv(in, "episode.csv");
  REQUIRE(parsed.channel_count() == 2);
  CHECK(parsed.value_width(0) == 1);
  CHECK(default_start_ns(parsed, period) == t0);
  for (const sensor_log* log : std::vector<const sensor_log*>{&direct, &parsed}) {
    const auto steps_of = to_steps(*log, {period, t0});
    std::size_t collapsed = 0;
    for (std::size_t i = 0; i < 2; ++i) {
      INFO("channel " << names[i]);
      CHECK(steps_of[i].intervals == truth[i]);
      CHECK(steps_of[i].read_steps == read_steps[i]);
      CHECK(steps_of[i].before_start == 0);
      collapsed += steps_of[i].collapsed;
    }
    CHECK(collapsed == extra);
  }
}

TEST_CASE("sensor_log: integer nanoseconds, comments, blank lines and CRLF") {
  std::istringstream in("# written by a test\nchannel,timestamp_ns\r\n\nimu,100\r\nimu,250\ncam,90\n");
  const sensor_log log = parse_csv(in, "ns.csv");
  REQUIRE(log.channel_count() == 2);
  CHECK(log.channel_names() == std::vector<std::string>{"imu", "cam"});
  CHECK(std::vector<std::int64_t>(log.times_ns(0).begin(), log.times_ns(0).end()) ==
        std::vector<std::int64_t>{100, 250});
  CHECK(log.lines(0)[1] == 5);
  // An explicit unit wins over the header.
  std::istringstream forced("channel,stamp\nimu,1.5\n");
  CHECK(parse_csv(forced, "f.csv", {time_unit::seconds}).times_ns(0)[0] == 1'500'000'000);
}

TEST_CASE("sensor_log: every bad log names the file, the line and the value") {
  struct bad {
    const char* what;
    const char* text;
    std::vector<std::string> expected;
  };
  const std::vector<bad> cases = {
      {"unsorted within a channel",
       "channel,timestamp\na,1.0\nb,0.5\na,0.9\n",
       {":4:", "channel \"a\"", "0.900000000", "earlier", "line 2"}},
      {"non-finite time", "channel,timestamp\na,1.0\na,nan\n", {":3:", "\"nan\"", "not finite"}},
      {"infinite time", "channel,timestamp\na,inf\n", {":2:", "\"inf\"", "not finite"}},
      {"unparsable time", "channel,timestamp\na,1.0\na,12:30\n", {":3:", "\"12:30\"", "not a decimal"}},
      {"decimal in a nanosecond column", "channel,timestamp_ns\na,1.5\n", {":2:", "\"1.5\"", "integer"}},
      {"too few fields",
       "channel,timestamp,x\na,1.0,2\na,2.0\n",
       {":3:", "number of fields = 2", "header's 3"}},
      {"too many fields", "channel,timestamp\na,1.0,7\n", {":2:", "number of fields = 3"}},
      {"empty channel name", "channel,timestamp\n,1.0\n", {":2:", "channel = \"\"", "must not be empty"}},
      {"bad value", "channel,timestamp,x\na,1.0,abc\n", {":2:", "\"abc\"", "not a number"}},
      {"unknown time column", "channel,when\na,1\n", {":1:", "\"when\"", "timestamp_ns"}},
      {"no channel column", "topic,timestamp\na,1\n", {":1:", "channel,timestamp"}},
      {"header only", "channel,timestamp\n", {"bad.csv", "only a header"}},
      {"empty file", "", {"bad.csv", "no lines"}},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    const auto path = write_temp("lans_test_sensor_log_bad.csv", c.text);
    const std::string msg = error_of([&] { (void)read_csv(path.string()); });
    INFO(msg);
    CHECK(msg.find(path.string()) != std::string::npos);
    for (const auto& e : c.expected) CHECK(msg.find(e) != std::string::npos);
    std::filesystem::remove(path);
  }
  CHECK(error_of([] { (void)read_csv("/nonexistent/lans.csv"); }).find("cannot be opened") !=
        std::string::npos);
}

TEST_CASE("sensor_log: channel mappings merge, and refuse unknown and empty channels") {
  CHECK(glob_match("joint_*", "joint_3"));
  CHECK(glob_match("joint_*", "joint_"));
  CHECK(!glob_match("joint_*", "joints"));
  CHECK(glob_match("*imu*", "/robot/imu/data"));
  CHECK(glob_match("a?c", "abc"));
  CHECK(!glob_match("a?c", "ac"));
  CHECK(glob_match("*", ""));
  CHECK(!glob_match("a*b*c", "abca"));
  const auto rules = parse_channel_map("imu=0, joint_*=1");
  REQUIRE(rules.size() == 2);
  CHECK(rules[1].pattern == "joint_*");
  CHECK(rules[1].target == "1");
  CHECK(error_of([] { (void)parse_channel_map("imu"); }).find("pattern=channel") != std::string::npos);
  CHECK(error_of([] { (void)parse_channel_map("=1"); }).find("pattern=channel") != std::string::npos);

  std::istringstream in("channel,timestamp_ns\nimu,5\njoint_a,12\njoint_b,11\njoint_a,30\nimu,40\n");
  const sensor_log log = parse_csv(in, "m.csv");
  const sensor_log mapped = map_channels(log, rules);
  REQUIRE(mapped.channel_count() == 2);
  CHECK(mapped.channel_names() == std::vector<std::string>{"0", "1"});
  // The merged channel is time-sorted across its topics; lines still point into the file.
  CHECK(std::vector<std::int64_t>(mapped.times_ns(1).begin(), mapped.times_ns(1).end()) ==
        std::vector<std::int64_t>{11, 12, 30});
  CHECK(mapped.lines(1)[0] == 4);

  const auto only_imu = parse_channel_map("imu=0");
  const std::string unknown = error_of([&] { (void)map_channels(log, only_imu); });
  CHECK(unknown.find("m.csv:3") != std::string::npos);
  CHECK(unknown.find("\"joint_a\" is unknown") != std::string::npos);
  const auto with_empty = parse_channel_map("imu=0,joint_*=1,cam*=2");
  const std::string empty = error_of([&] { (void)map_channels(log, with_empty); });
  CHECK(empty.find("m.csv") != std::string::npos);
  CHECK(empty.find("\"2\" is empty") != std::string::npos);
  CHECK(empty.find("cam*") != std::string::npos);
}

TEST_CASE("sensor_log: a period far below or above the readings' intervals is refused, naming it") {
  // Channel a read every 10 ms for 1 s, channel b once at the start and once at the end.
  sensor_log log;
  for (int k = 0; k <= 100; ++k) log.add("a", 1'000'000'000LL + k * 10'000'000LL);
  log.add("b", 1'000'000'000LL);
  log.add("b", 2'000'000'000LL);
  CHECK_NOTHROW(check_period(log, 10'000'000, "--period", "0.01"));
  // b's gap of 1 s at a period of 15,260 ns is 65,530 steps, just inside the bound.
  CHECK_NOTHROW(check_period(log, 1'000'000'000LL / max_steps_between_readings + 1, "--period", "x"));
  CHECK_THROWS_WITH_AS(check_period(log, 1'000, "--period", "1e-6"),
                       doctest::Contains("--period = 1e-6 s puts about 1000000 steps between two readings of "
                                         "channel \"b\" (1.000000000 s and 2.000000000 s); an AMDP counts at "
                                         "most 65535 steps without a reading"),
                       std::invalid_argument);
  // a's 10 ms gaps are 1,000 steps at 10 us, b's 1 s gap 100,000: b is the one refused.
  CHECK_THROWS_WITH_AS(check_period(log, 10'000, "--period", "1e-5"),
                       doctest::Contains("puts about 100000 steps between two readings of channel \"b\""),
                       std::invalid_argument);
  CHECK_NOTHROW(check_period(log, 1'000'000'000, "--period", "1"));  // the log is exactly one period long
  CHECK_THROWS_WITH_AS(
      check_period(log, 1'500'000'000, "--period", "1.5"),
      doctest::Contains("--period = 1.5 s is longer than the whole log (1.000000000 s from its "
                        "first reading to its last)"),
      std::invalid_argument);
  sensor_log one;  // a single reading has no span to compare with: other checks speak for it
  one.add("a", 5);
  CHECK_NOTHROW(check_period(one, 1'000'000'000, "--period", "1"));
  CHECK_THROWS_WITH_AS(check_period(log, 0, "--period", "0"), doctest::Contains("must be positive"),
                       std::invalid_argument);
  // The text: exact nanoseconds, a positive period that rounds to 0 ns, and a non-positive one.
  CHECK(period_to_ns("0.02") == 20'000'000);
  CHECK(period_to_ns("1e-9") == 1);
  CHECK_THROWS_WITH_AS(period_to_ns("1e-12"), doctest::Contains("--period = 1e-12 s rounds to 0 ns"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(period_to_ns("0"), doctest::Contains("--period = 0 must be positive"),
                       std::invalid_argument);
}

TEST_CASE(
    "sensor_log: a directory, a bag or a binary file is refused before a line is read, naming what it is") {
  auto has = [](const std::string& msg, const std::string& part) {
    INFO(msg);
    return msg.find(part) != std::string::npos;
  };
  const auto dir = std::filesystem::temp_directory_path() / "lans_test_log_dir";
  std::filesystem::create_directories(dir);
  CHECK(has(error_of([&] { (void)read_csv(dir.string()); }), "is a directory, not a CSV log"));
  const std::string sqlite("SQLite format 3\0\x10\x00\x01\x01", 20);
  CHECK(has(error_of([&] { (void)read_csv(write_temp("lans_test.db3", sqlite).string()); }),
            "is a rosbag2 SQLite bag, not a CSV log: convert it first with scripts/lans-log2csv"));
  CHECK(
      has(error_of([&] { (void)read_csv(write_temp("lans_test.bag", "#ROSBAG V2.0\nE\x01\x02").string()); }),
          "is a ROS 1 bag"));
  CHECK(has(error_of([&] { (void)read_csv(write_temp("lans_test.mcap", "\x89MCAP0\r\n\x01").string()); }),
            "is an MCAP file"));
  // A binary byte is named by line and offset and never echoed.
  const std::string msg = error_of([&] {
    (void)read_csv(write_temp("lans_test_bin.csv", std::string("channel,t\nimu,0.1\x01\x02\n", 20)).string());
  });
  CHECK(has(msg, "lans_test_bin.csv:2: byte 8 = 0x01 is not text"));
  CHECK(msg.find('\x01') == std::string::npos);
  // A long text header is quoted cut to 80 characters.
  const std::string header = error_of(
      [] { (void)read_csv(write_temp("lans_test_long.csv", std::string(500, 'x') + "\n").string()); });
  CHECK(has(header, "header = \"" + std::string(77, 'x') + "...\""));
  // A byte order mark is not part of the header; tabs and UTF-8 names are text.
  const auto ok = read_csv(write_temp("lans_test_bom.csv",
                                      "\xEF\xBB\xBF"
                                      "channel,timestamp\n\xC3\xA9t\xC3\xA9,\t0.5\n")
                               .string());
  REQUIRE(ok.channel_count() == 1);
  CHECK(ok.channel_names()[0] == "\xC3\xA9t\xC3\xA9");
  CHECK(ok.times_ns(0)[0] == 500'000'000);
}
