#include "lans/run/stop.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <csignal>
#include <stdexcept>
#include <string>

using lans::run::parse_duration;
using lans::run::stop_rule;

TEST_CASE("parse_duration reads seconds, units and their sums") {
  CHECK(parse_duration("3600") == 3600);
  CHECK(parse_duration("90s") == 90);
  CHECK(parse_duration("45m") == 2700);
  CHECK(parse_duration("2h") == 7200);
  CHECK(parse_duration("1h30m") == 5400);
  CHECK(parse_duration("1d") == 86400);
  CHECK(parse_duration("0.5m") == 30);
}

TEST_CASE("parse_duration refuses what is not a positive duration, naming it") {
  for (const char* bad : {"", "0", "0s", "1h30", "x", "1.2.3", "-5", "5y", "h", "1hm"}) {
    CAPTURE(bad);
    try {
      (void)parse_duration(bad, "--time-limit");
      FAIL("accepted");
    } catch (const std::invalid_argument& e) {
      CHECK(std::string(e.what()).find("--time-limit = \"" + std::string(bad) + "\"") == 0);
    }
  }
}

TEST_CASE("stop_rule stops on SIGTERM and SIGINT once the handlers are installed") {
  for (int sig : {SIGTERM, SIGINT}) {
    lans::run::clear_stop_request();
    lans::run::install_stop_handlers();
    stop_rule stop;
    CHECK_FALSE(stop());
    std::raise(sig);  // the handler only records it
    CHECK(lans::run::stop_requested() == sig);
    CHECK(stop());
    CHECK(stop.reason() == (sig == SIGINT ? "SIGINT" : "SIGTERM"));
  }
  lans::run::clear_stop_request();
  CHECK_FALSE(stop_rule()());
}

TEST_CASE("stop_rule stops before a time limit with room for a unit of work and a checkpoint") {
  using clock = std::chrono::steady_clock;
  lans::run::clear_stop_request();
  stop_rule far(100.0);
  CHECK_FALSE(far());
  far.checkpoint_took(60);  // two checkpoints no longer fit in what is left
  CHECK(far());
  CHECK(far.reason() == "the --time-limit");
  // Counted from the given start: 1 s of a 1.5 s limit is gone, and the reserve is one second.
  stop_rule late(1.5, clock::now() - std::chrono::seconds(1));
  CHECK(late());
  CHECK_FALSE(stop_rule(0, clock::now() - std::chrono::hours(1000))());  // 0: no limit
  CHECK_THROWS_AS(stop_rule(-1), std::invalid_argument);
}
