#include "lans/renewal/from_string.hpp"

#include <doctest/doctest.h>

#include <stdexcept>
#include <string>
#include <vector>

using lans::renewal::from_string;
using lans::renewal::index_names;
using lans::renewal::per_channel_from_string;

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

TEST_CASE("per_channel_from_string: one process for all, then channels by name or index; later wins") {
  const std::vector<std::string> names{"x", "v", "goal"};
  const auto all = per_channel_from_string("bernoulli(0.5)", names);
  REQUIRE(all.size() == 3);
  for (const auto& p : all) CHECK(p.rate() == doctest::Approx(0.5));
  const auto mixed =
      per_channel_from_string(" bernoulli(0.5) ; goal = always; 1=periodic(4); 1 = periodic(2)", names);
  CHECK(mixed[0].rate() == doctest::Approx(0.5));
  CHECK(mixed[1].rate() == doctest::Approx(0.5));  // the last entry for channel 1
  CHECK(mixed[2].rate() == doctest::Approx(1.0));
  // A channel no entry reaches: the paper's gamma.
  const auto paper = per_channel_from_string("goal=always", names);
  CHECK(paper[0].rate() == doctest::Approx(from_string("gamma").rate()));
  CHECK(paper[0].description() == from_string("gamma").description());
  CHECK(per_channel_from_string("", names)[1].rate() == doctest::Approx(from_string("gamma").rate()));
  // The array form for an AMDP's N channels, with the indices as names.
  const auto two = per_channel_from_string<2>("gamma; 1=always", index_names<2>());
  CHECK(two[1].rate() == 1.0);
  CHECK(index_names<3>()[2] == "2");
}

TEST_CASE("per_channel_from_string: an unknown channel is named with the known ones; a bad process too") {
  const std::vector<std::string> names{"x", "v"};
  CHECK_THROWS_WITH_AS(
      per_channel_from_string("gamma; knee=always", names),
      doctest::Contains("channel \"knee\" is unknown; the channels: x, v (or their indices 0 to 1)"),
      std::invalid_argument);
  CHECK_THROWS_WITH_AS(per_channel_from_string("2=always", names),
                       doctest::Contains("channel \"2\" is unknown"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(per_channel_from_string("x=sometimes", names),
                       doctest::Contains("unknown process \"sometimes\""), std::invalid_argument);
  try {
    (void)per_channel_from_string<2>("3=always", index_names<2>());
    FAIL("must throw");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).ends_with("the channels: 0, 1"));  // indices as names: said once
  }
  CHECK_THROWS_WITH_AS((per_channel_from_string<3>("gamma", index_names<2>())),
                       doctest::Contains("2 channel names for 3 channels"), std::invalid_argument);
}
