#include "lans/renewal/from_string.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

using lans::renewal::from_string;

TEST_CASE("from_string: every built-in by name") {
  CHECK(from_string("always").rate() == 1.0);
  CHECK(from_string("bernoulli(0.25)").rate() == 0.25);
  CHECK(from_string(" periodic( 4 ) ").rate() == 0.25);
  CHECK(from_string("gamma").rate() == doctest::Approx(0.391696).epsilon(1e-5));
  CHECK(from_string("gamma(1,1,4)").rate() == doctest::Approx(0.391696).epsilon(1e-5));
  CHECK(from_string("gamma_conditioned(1,1,4)").rate() == doctest::Approx(0.398828).epsilon(1e-5));
  CHECK(from_string("empirical(0.5,0.5)").rate() == doctest::Approx(1.0 / 1.5));
  CHECK(from_string("thinned(0.5,gamma)").rate() == doctest::Approx(0.5 * 0.391696).epsilon(1e-5));
  CHECK(from_string("thinned(0.5, thinned(0.5, bernoulli(0.8)))").rate() == doctest::Approx(0.2));
  CHECK(from_string("bernoulli(0.25)").description() == "bernoulli(0.25)");
}

TEST_CASE("from_string: bad text names the text") {
  CHECK_THROWS_WITH_AS(from_string("poisson(2)"), doctest::Contains("unknown process \"poisson\""),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_string("bernoulli(0.5"), doctest::Contains("expected ')'"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_string("bernoulli(x)"), doctest::Contains("expected a number"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_string("periodic(2.5)"), doctest::Contains("must be an integer"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_string("gamma(1,1)"), doctest::Contains("three arguments"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_string("always always"), doctest::Contains("unexpected text"),
                       std::invalid_argument);
  // Parameter errors come from the process itself, naming the value.
  CHECK_THROWS_WITH_AS(from_string("bernoulli(2)"), doctest::Contains("rate = 2"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_string(""), doctest::Contains("expected a process name"), std::invalid_argument);
}
