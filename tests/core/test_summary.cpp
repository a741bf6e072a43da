#include "lans/core/summary.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "lans/core/random.hpp"

TEST_CASE("summarize: mean, sample standard deviation (n - 1) and standard error") {
  const std::vector<double> v{2, 4, 4, 4, 5, 5, 7, 9};
  const auto s = lans::summarize(v);
  CHECK(s.count == 8);
  CHECK(s.mean == 5.0);
  // Sum of squares 32 over n - 1 = 7.
  CHECK(s.stddev == doctest::Approx(std::sqrt(32.0 / 7.0)).epsilon(1e-15));
  CHECK(s.stderr_mean == doctest::Approx(std::sqrt(32.0 / 7.0) / std::sqrt(8.0)).epsilon(1e-15));
}

TEST_CASE("summarize: one value has no spread; none is refused") {
  const std::vector<double> one{3.5};
  const auto s = lans::summarize(one);
  CHECK(s.count == 1);
  CHECK(s.mean == 3.5);
  CHECK(s.stddev == 0.0);
  CHECK(s.stderr_mean == 0.0);
  CHECK_THROWS_WITH_AS(lans::summarize(std::vector<double>{}),
                       "lans::summarize: values.size() = 0 must be positive", std::invalid_argument);
}

TEST_CASE("summarize: the standard error shrinks as 1/sqrt(n) on draws of one law") {
  // 4,096 standard uniform draws: mean 1/2 within 4 standard errors (sd 1/sqrt(12), n = 4096).
  lans::rng g(21);
  std::vector<double> v(4096);
  for (auto& x : v) x = lans::random::uniform01(g);
  const auto s = lans::summarize(v);
  const double se = 1.0 / std::sqrt(12.0 * 4096.0);
  CHECK(std::abs(s.mean - 0.5) < 4 * se);
  CHECK(s.stderr_mean == doctest::Approx(se).epsilon(0.05));
}
