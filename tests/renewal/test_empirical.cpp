#include "lans/renewal/empirical.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <stdexcept>

#include "renewal_checks.hpp"

TEST_CASE("empirical: a table law") {
  const lans::renewal::empirical r({0.1, 0.0, 0.5, 0.25, 0.15});
  CHECK(r.max_interval() == 5);
  CHECK(r.mean_interval() == doctest::Approx(0.1 + 1.5 + 1.0 + 0.75));
  CHECK(r.pmf(2) == 0.0);
  CHECK(r.hazard(1) == doctest::Approx(0.1));
  CHECK(r.hazard(3) == doctest::Approx(0.5 / 0.9));
  CHECK(r.hazard(5) == doctest::Approx(1.0));
  lans_test::check_all(r, 21);
}

TEST_CASE("empirical: invalid tables are rejected with the offending value") {
  using lans::renewal::empirical;
  CHECK_THROWS_WITH_AS(empirical({}), doctest::Contains("pmf.size() = 0"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(empirical({0.5, -0.1, 0.6}), doctest::Contains("pmf[1] (P(interval = 2)) = -0.1"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(empirical({0.5, 0.4}), doctest::Contains("sum of pmf = 0.9"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(empirical({0.5, std::numeric_limits<double>::quiet_NaN()}),
                       doctest::Contains("must be finite"), std::invalid_argument);
}
