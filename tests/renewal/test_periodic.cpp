#include "lans/renewal/periodic.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

#include "renewal_checks.hpp"

TEST_CASE("periodic: deterministic interval, rate 1/k") {
  for (int k : {1, 2, 5}) {
    CAPTURE(k);
    const lans::renewal::periodic r(k);
    CHECK(r.rate() == doctest::Approx(1.0 / k));
    lans::rng g(3);
    for (int i = 0; i < 10; ++i) CHECK(r.sample_interval(g) == k);
    lans_test::check_exact_identities(r);
    lans_test::check_long_run_rate(r, 100000, 5);
    // Periodic processes are not aperiodic (App. A.1, Assumption 2), yet the equilibrium start
    // gives P(reading at t) = 1/k at every t.
    lans_test::check_stationary_start(r, 40000, 12, 6);
  }
}

TEST_CASE("periodic: bad period") {
  CHECK_THROWS_WITH_AS(lans::renewal::periodic{0}, "lans::renewal::periodic: period = 0 must be at least 1",
                       std::invalid_argument);
  CHECK_THROWS_AS(lans::renewal::periodic{-3}, std::invalid_argument);
}
