#include "lans/core/error.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <stdexcept>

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
