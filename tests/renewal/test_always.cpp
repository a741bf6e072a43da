#include "lans/renewal/always.hpp"

#include <doctest/doctest.h>

#include "renewal_checks.hpp"

TEST_CASE("always: every step a reading") {
  const lans::renewal::always r;
  CHECK(r.rate() == 1.0);
  CHECK(r.max_interval() == 1);
  lans::rng g(1);
  for (int i = 0; i < 20; ++i) CHECK(r.sample_interval(g) == 1);
  lans_test::check_exact_identities(r);
  lans_test::check_stationary_start(r, 1000, 5, 2);
}
