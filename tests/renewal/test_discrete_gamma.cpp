#include "lans/renewal/discrete_gamma.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "renewal_checks.hpp"

using lans::renewal::discrete_gamma;
using lans::renewal::truncation;

TEST_CASE("discrete_gamma: the paper's setting gives the docs/paper-readings.md §2 rates") {
  const auto capped = discrete_gamma::paper();
  // E[Δ] = 2 + e^-1 + e^-2 + e^-3 exactly for Gamma(1,1) = Exp(1).
  const double mu = 2.0 + std::exp(-1.0) + std::exp(-2.0) + std::exp(-3.0);
  CHECK(capped.mean_interval() == doctest::Approx(mu).epsilon(1e-13));
  CHECK(capped.rate() == doctest::Approx(0.39170).epsilon(5e-6 / 0.39170));
  const discrete_gamma conditioned(1.0, 1.0, 4, truncation::condition);
  CHECK(conditioned.rate() == doctest::Approx(0.39883).epsilon(5e-6 / 0.39883));
  // δ never exceeds the cap: Δ ∈ {2, …, 5}.
  CHECK(capped.pmf(1) == 0.0);
  CHECK(capped.max_interval() == 5);
  CHECK(capped.pmf(6) == 0.0);
}

TEST_CASE("discrete_gamma: incomplete gamma against closed forms") {
  // Shape 2: P(2, x) = 1 − e^{−x}(1 + x).
  const discrete_gamma r(2.0, 0.5, 6);
  auto F = [](double x) { return 1.0 - std::exp(-x) * (1.0 + x); };
  for (int m = 1; m < 6; ++m)
    CHECK(r.pmf(m + 1) == doctest::Approx(F(m / 0.5) - F((m - 1) / 0.5)).epsilon(1e-12));
  // Large arguments go through the continued fraction.
  const discrete_gamma wide(2.0, 1.0, 20);
  CHECK(wide.pmf(11) == doctest::Approx(F(10.0) - F(9.0)).epsilon(1e-11));
}

TEST_CASE("discrete_gamma: both truncation modes pass the Prop. 1 battery") {
  lans_test::check_all(discrete_gamma::paper(), 31);
  lans_test::check_all(discrete_gamma(1.0, 1.0, 4, truncation::condition), 41);
  lans_test::check_all(discrete_gamma(2.5, 0.7, 6, truncation::cap), 51);
}

TEST_CASE("discrete_gamma: bad parameters") {
  CHECK_THROWS_WITH_AS(discrete_gamma(0.0, 1.0, 4),
                       "lans::renewal::discrete_gamma: shape = 0 must be positive and finite",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(discrete_gamma(-1.0, 1.0, 4), doctest::Contains("shape = -1"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(discrete_gamma(1.0, 0.0, 4), doctest::Contains("scale = 0"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(discrete_gamma(1.0, 1.0, 0), doctest::Contains("cap = 0"), std::invalid_argument);
}
