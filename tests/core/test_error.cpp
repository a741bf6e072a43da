#include "lans/core/error.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <stdexcept>
#include <string>

TEST_CASE("error helpers name the parameter and its value") {
  CHECK_THROWS_WITH_AS(lans::require_positive("f", "x", -2.5), "f: x = -2.5 must be positive and finite",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::require_in_closed("f", "p", 1.5, 0.0, 1.0), "f: p = 1.5 must lie in [0, 1]",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::require_in_open_closed("f", "c", 0.0, 0.0, 1.0), "f: c = 0 must lie in (0, 1]",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::require_finite("f", "s", std::numeric_limits<double>::quiet_NaN()),
                       "f: s = nan must be finite", std::invalid_argument);
  CHECK_NOTHROW(lans::require_in_closed("f", "p", 1.0, 0.0, 1.0));
  CHECK_NOTHROW(lans::require_positive("f", "x", 1e-300));
}

TEST_CASE("numbers in messages read as the user wrote them: the shortest form that reads back exactly") {
  CHECK(lans::detail::format_value(0.9) == "0.9");
  CHECK(lans::detail::format_value(0.1f) == "0.1");
  CHECK(lans::detail::format_value(1e30) == "1e+30");
  CHECK(lans::detail::format_value(-3) == "-3");
  CHECK(lans::detail::format_value(std::string("abc")) == "abc");
  // Exact round trip, however many digits that takes.
  const double third = 1.0 / 3.0;
  CHECK(std::stod(lans::detail::format_value(third)) == third);
  CHECK(lans::detail::format_significant(0.39169576881208701, 4) == "0.3917");
  CHECK_THROWS_WITH_AS(lans::require_in_closed("f", "omega", 0.9, 0.0, 0.5),
                       "f: omega = 0.9 must lie in [0, 0.5]", std::invalid_argument);
}
