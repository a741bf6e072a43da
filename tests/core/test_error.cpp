#include "lans/core/error.hpp"

#include <doctest/doctest.h>

#include <cstddef>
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

namespace {
struct shaped {
  std::ptrdiff_t r, c;
  [[nodiscard]] std::ptrdiff_t rows() const { return r; }
  [[nodiscard]] std::ptrdiff_t cols() const { return c; }
};
}  // namespace

TEST_CASE("require_shape gives both dimensions, so a wrong row count reads as one") {
  CHECK_THROWS_WITH_AS(lans::require_shape("f", "obs", shaped{6, 8}, 5, 8, "obs_dim x N"),
                       "f: obs is 6 x 8, must be 5 x 8 (obs_dim x N)", std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::require_shape("f", "h0", shaped{4, 3}, 4, 2, "hidden x batch"),
                       "f: h0 is 4 x 3, must be 4 x 2 (hidden x batch)", std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::require_shape("f", "x", shaped{0, 1}, 2, 1, ""), "f: x is 0 x 1, must be 2 x 1",
                       std::invalid_argument);
  CHECK_NOTHROW(lans::require_shape("f", "x", shaped{2, 1}, 2, 1, "d x 1"));
}

TEST_CASE("require_column names the shape of what is not a non-empty column") {
  CHECK_THROWS_WITH_AS(lans::require_column("f", "o", shaped{4, 2}),
                       "f: o is 4 x 2, must be a non-empty column (d x 1)", std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::require_column("f", "o", shaped{0, 1}),
                       "f: o is 0 x 1, must be a non-empty column (d x 1)", std::invalid_argument);
  CHECK_NOTHROW(lans::require_column("f", "o", shaped{3, 1}));
}
