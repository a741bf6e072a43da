#include "lans/renewal/bernoulli.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <stdexcept>

#include "renewal_checks.hpp"

TEST_CASE("bernoulli: closed forms and Prop. 1") {
  for (double lambda : {0.05, 0.3917, 0.8, 1.0}) {
    CAPTURE(lambda);
    const lans::renewal::bernoulli r(lambda);
    CHECK(r.rate() == lambda);
    CHECK(r.hazard(1) == lambda);
    CHECK(r.hazard(7) == lambda);
    CHECK(r.mean_interval() == doctest::Approx(1.0 / lambda));
    lans_test::check_all(r, 11);
  }
}

TEST_CASE("bernoulli: bad rates name the value") {
  for (double bad : {0.0, -0.5, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    CAPTURE(bad);
    CHECK_THROWS_WITH_AS(lans::renewal::bernoulli{bad}, doctest::Contains("rate = "), std::invalid_argument);
  }
  CHECK_THROWS_WITH_AS(lans::renewal::bernoulli{1.5},
                       "lans::renewal::bernoulli: rate = 1.5 must lie in (0, 1]", std::invalid_argument);
}
