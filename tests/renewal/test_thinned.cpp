#include "lans/renewal/thinned.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/periodic.hpp"
#include "renewal_checks.hpp"

using namespace lans::renewal;

TEST_CASE("thinned: rate is exactly c·λ and the law matches sampling") {
  for (double c : {0.25, 0.5, 0.9}) {
    CAPTURE(c);
    const thinned<discrete_gamma> r(discrete_gamma::paper(), c);
    CHECK(r.rate() == doctest::Approx(c * discrete_gamma::paper().rate()).epsilon(1e-15));
    lans_test::check_all(r, 61);
  }
}

TEST_CASE("thinned: bernoulli stays bernoulli, periodic becomes a lattice law") {
  const thinned<bernoulli> tb(bernoulli(0.4), 0.5);
  CHECK(tb.hazard(3) == doctest::Approx(0.2));
  CHECK(tb.pmf(2) == doctest::Approx(0.2 * 0.8));
  lans_test::check_all(tb, 71);

  const thinned<periodic> tp(periodic(3), 0.5);
  CHECK(tp.pmf(3) == doctest::Approx(0.5));
  CHECK(tp.pmf(4) == doctest::Approx(0.0));
  CHECK(tp.pmf(6) == doctest::Approx(0.25));
  lans_test::check_exact_identities(tp);
  lans_test::check_interval_histogram(tp, 100000, 72);
}

TEST_CASE("thinned: thinning composes multiplicatively") {
  const thinned<thinned<discrete_gamma>> twice(thinned<discrete_gamma>(discrete_gamma::paper(), 0.5), 0.5);
  const thinned<discrete_gamma> once(discrete_gamma::paper(), 0.25);
  CHECK(twice.rate() == doctest::Approx(once.rate()).epsilon(1e-15));
  for (int k = 1; k < 30; ++k) CHECK(twice.pmf(k) == doctest::Approx(once.pmf(k)).epsilon(1e-9));
}

TEST_CASE("thinned: c = 1 is the identity") {
  const thinned<discrete_gamma> r(discrete_gamma::paper(), 1.0);
  for (int k = 1; k < 8; ++k) CHECK(r.pmf(k) == discrete_gamma::paper().pmf(k));
  CHECK(r.max_interval() == 5);
}

TEST_CASE("thinned: keep probability outside (0, 1]") {
  CHECK_THROWS_WITH_AS(thinned<bernoulli>(bernoulli(0.5), 0.0),
                       "lans::renewal::thinned: keep probability c = 0 must lie in (0, 1]",
                       std::invalid_argument);
  CHECK_THROWS_AS(thinned<bernoulli>(bernoulli(0.5), 1.2), std::invalid_argument);
}
