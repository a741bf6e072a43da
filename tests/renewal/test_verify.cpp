#include "lans/renewal/verify.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "heavy_tail.hpp"
#include "lans/renewal/renewal.hpp"

using namespace lans::renewal;

namespace {
// The paper's law written out by hand with one member scaled: what a user's slip looks like.
struct hand_gamma {
  discrete_gamma base = discrete_gamma::paper();
  double rate_factor = 1.0, mean_factor = 1.0, survival_shift = 0.0, hazard_factor = 1.0;
  int bound_shift = 0;
  double hazard(int k) const { return std::min(1.0, hazard_factor * base.hazard(k)); }
  double pmf(int k) const { return base.pmf(k); }
  double survival(int k) const { return base.survival(k) + (k == 3 ? survival_shift : 0.0); }
  double mean_interval() const { return mean_factor * base.mean_interval(); }
  double rate() const { return rate_factor / mean_interval(); }
  int max_interval() const { return base.max_interval() + bound_shift; }
  template <class G>
  int sample_interval(G& g) const {
    return base.sample_interval(g);
  }
};
// Correct members, but the sampler draws from another law (Gamma(2, 1) instead of Gamma(1, 1)).
struct wrong_sampler : hand_gamma {
  discrete_gamma other{2.0, 1.0, 4};
  template <class G>
  int sample_interval(G& g) const {
    return other.sample_interval(g);
  }
};
}  // namespace

TEST_CASE("check_law: every built-in law's members agree") {
  const law_check_options o{.samples = 100000, .seed = 3};
  CHECK(check_law(bernoulli(0.39), o).ok());
  CHECK(check_law(bernoulli(1.0), o).ok());
  CHECK(check_law(periodic(3), o).ok());
  CHECK(check_law(always{}, o).ok());
  CHECK(check_law(discrete_gamma::paper(), o).ok());
  CHECK(check_law(discrete_gamma(1.0, 1.0, 4, truncation::condition), o).ok());
  CHECK(check_law(discrete_gamma(2.0, 1.5, 12), o).ok());
  CHECK(check_law(empirical({0.1, 0.0, 0.5, 0.4}), o).ok());
  CHECK(check_law(thinned<discrete_gamma>(discrete_gamma::paper(), 0.5), o).ok());
  CHECK(check_law(thinned<periodic>(periodic(2), 0.3), o).ok());
  CHECK(check_law(thinned<bernoulli>(bernoulli(0.4), 0.5), o).ok());
  CHECK(check_law(from_string("thinned(0.7,gamma_conditioned(1,1,4))"), o).ok());
  CHECK(check_law(any_process(always{}), o).ok());
  CHECK(check_law(lans_test::heavy_tail{}, o).ok());
  CHECK(check_law(lans_test::hand_geometric{}, o).ok());
  CHECK(check_law(hand_gamma{}, o).ok());
  const law_report r = check_law(discrete_gamma::paper());
  CHECK(r.scanned_to == 5);
  CHECK(r.summary().empty());
}

TEST_CASE("verify_law: a rate() 1% off is caught, naming the member and both values") {
  const hand_gamma bad{.rate_factor = 1.01};
  const law_report r = check_law(bad);
  REQUIRE(r.mismatches.size() == 1);
  CHECK(r.mismatches[0].member == "rate()");
  CHECK(r.mismatches[0].value == bad.rate());
  CHECK(r.mismatches[0].expected == 1.0 / bad.mean_interval());
  CHECK_THROWS_WITH_AS(verify_law(bad),
                       doctest::Contains("lans::renewal::verify_law: rate() = 0.39561"
                                         "" /* 1.01 × 0.39170 */),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(verify_law(bad), doctest::Contains("disagrees with 1/mean_interval() = 0.39169"),
                       std::invalid_argument);
  // The same slip in an unbounded hand-written law.
  CHECK_THROWS_WITH_AS(verify_law(lans_test::hand_geometric{.q = 0.3, .rate_factor = 0.99}),
                       doctest::Contains("rate() = 0.297 disagrees"), std::invalid_argument);
  // 1e-6 is still caught at the default tolerance.
  CHECK_FALSE(check_law(hand_gamma{.rate_factor = 1.0 + 1e-6}).ok());
}

TEST_CASE("check_law: each member's slip is named") {
  auto first = [](const auto& r) {
    const law_report rep = check_law(r);
    return rep.ok() ? std::string("ok") : rep.mismatches[0].message();
  };
  // rate() and mean_interval() 1% off together: rate·mean = 1 but the mean disagrees with Σ k pmf(k).
  CHECK(first(hand_gamma{.mean_factor = 1.01}).find("mean_interval() = 2.578") == 0);
  CHECK(first(hand_gamma{.survival_shift = 1e-3}).find("survival(3) = ") == 0);
  const law_report h = check_law(hand_gamma{.hazard_factor = 0.9});
  REQUIRE_FALSE(h.ok());
  CHECK(h.summary().find("(Eq. 11)") != std::string::npos);
  // max_interval() one too small: the mass at 5 is past the claimed bound.
  const law_report b = check_law(hand_gamma{.bound_shift = -1});
  CAPTURE(b.summary());
  CHECK(b.summary().find("survival(4) = ") != std::string::npos);
  CHECK(b.summary().find("must vanish at and past max_interval() = 4") != std::string::npos);
  const law_report unbounded = check_law(lans_test::hand_geometric{.q = 0.5, .rate_factor = 1.0});
  CHECK(unbounded.ok());
  // The first k with 2^-k ≤ 1e-12.
  CHECK(unbounded.scanned_to == 40);
}

TEST_CASE("check_law: the sampling histogram catches a sampler of another law") {
  // The χ² threshold is the p ≈ 1e-6 quantile, so the correct sampler fails with probability 1e-6;
  // Gamma(2, 1) against Gamma(1, 1) is off by tens of percent per bin, far beyond 20000 draws' noise.
  const law_check_options o{.samples = 20000, .seed = 11};
  CHECK(check_law(hand_gamma{}, o).ok());
  const law_report r = check_law(wrong_sampler{}, o);
  REQUIRE_FALSE(r.ok());
  CHECK(r.mismatches[0].member == "sample_interval() histogram χ²");
  CHECK(r.mismatches[0].value > r.mismatches[0].expected);
}

TEST_CASE("check_law: options out of range") {
  CHECK_THROWS_WITH_AS((void)check_law(always{}, {.tolerance = 0.0}),
                       "lans::renewal::check_law: options.tolerance = 0 must be positive and finite",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)check_law(always{}, {.samples = -1}), doctest::Contains("options.samples = -1"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)check_law(always{}, {.max_k = 0}), doctest::Contains("options.max_k = 0"),
                       std::invalid_argument);
}
