#include "lans/renewal/law.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "lans/renewal/any_process.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/empirical.hpp"
#include "lans/renewal/verify.hpp"
#include "renewal_checks.hpp"

using namespace lans::renewal;

namespace {
// A user's law in a handful of lines: the heavy tail P(Δ > k) = (k + 1)^-3, pmf only.
struct heavy_pmf {
  double pmf(int k) const { return std::pow(k, -3.0) - std::pow(k + 1.0, -3.0); }
};
// A sensor that usually answers within 3 steps and then retries with hazard 0.6: hazard only.
struct retrying_sensor {
  double hazard(int k) const { return k < 3 ? 0.1 : 0.6; }
};
// A bounded table in the caller's scalar type (values exact in float, so both types sum to 1).
template <class T>
struct three_steps {
  T pmf(int k) const { return k == 1 ? T(0.125) : k == 2 ? T(0.375) : k == 3 ? T(0.5) : T(0); }
  int max_interval() const { return 3; }
};
struct no_law_members {
  double probability(int) const { return 1.0; }
};
}  // namespace

static_assert(lans::RenewalProcess<law<heavy_pmf>>);
static_assert(lans::RenewalProcess<law<retrying_sensor>>);
static_assert(lans::RenewalProcess<law<three_steps<float>>>);
static_assert(lans::RenewalProcess<decltype(from_pmf([](int k) { return k == 1 ? 1.0 : 0.0; }))>);
static_assert(lans::RenewalProcess<decltype(from_hazard([](int) { return 0.5; }))>);
static_assert(detail::defines_pmf<heavy_pmf> && !detail::defines_hazard<heavy_pmf>);
static_assert(!detail::defines_pmf<no_law_members> && !detail::defines_hazard<no_law_members>);

TEST_CASE_TEMPLATE("law: a bounded pmf-defined law is exact", T, float, double) {
  const law<three_steps<T>> r(three_steps<T>{});
  const empirical same({0.125, 0.375, 0.5});
  CHECK_FALSE(r.capped());
  CHECK(r.tail_mass() == 0.0);
  CHECK(r.max_interval() == 3);
  for (int k = 0; k <= 5; ++k) {
    CAPTURE(k);
    CHECK(r.pmf(k) == static_cast<double>(three_steps<T>{}.pmf(k)));
    CHECK(r.survival(k) == same.survival(k));
    CHECK(r.hazard(k) == doctest::Approx(same.hazard(k)).epsilon(1e-15));
  }
  CHECK(r.mean_interval() == 0.125 + 2 * 0.375 + 3 * 0.5);
  CHECK(r.rate() == 1.0 / r.mean_interval());
  CHECK_NOTHROW(verify_law(r, {.samples = 100000}));
  lans_test::check_all(r, 81);
}

TEST_CASE("law: a bounded hazard-defined law follows Eq. 11's product form") {
  // p = (0.2, 0.5, 1): P(Δ = k) = p(k) ∏_{j<k}(1 − p(j)) = (0.2, 0.4, 0.4).
  const auto r = from_hazard([](int k) { return k == 1 ? 0.2 : k == 2 ? 0.5 : 1.0; }, {.support = 3});
  CHECK(r.hazard(1) == 0.2);
  CHECK(r.hazard(2) == 0.5);
  CHECK(r.hazard(3) == 1.0);
  CHECK(r.pmf(1) == doctest::Approx(0.2).epsilon(1e-15));
  CHECK(r.pmf(2) == doctest::Approx(0.4).epsilon(1e-15));
  CHECK(r.pmf(3) == doctest::Approx(0.4).epsilon(1e-15));
  CHECK(r.survival(3) == 0.0);
  CHECK(r.mean_interval() == doctest::Approx(0.2 + 0.8 + 1.2).epsilon(1e-15));
  lans_test::check_all(r, 82);
}

TEST_CASE("law: an unbounded pmf is capped where its tail falls below ε") {
  const law<heavy_pmf> r(heavy_pmf{});
  REQUIRE(r.capped());
  const int K = r.max_interval() - 1;
  // K is the first k with P(Δ > k) = (k + 1)^-3 ≤ 1e-12, i.e. K + 1 = 10^4 up to the pmf sums' rounding.
  CHECK(K >= 9990);
  CHECK(K <= 10010);
  CHECK(r.survival(K) <= 1e-12);
  CHECK(r.survival(K - 1) > 1e-12);
  for (int k : {1, 2, 3, 10, 100, 1000, K}) CHECK(r.pmf(k) == heavy_pmf{}.pmf(k));
  CHECK(r.pmf(K + 1) == r.tail_mass());
  CHECK(r.tail_mass() == doctest::Approx(std::pow(K + 1.0, -3.0)).epsilon(1e-3));
  CHECK(r.survival(100) == doctest::Approx(std::pow(101.0, -3.0)).epsilon(1e-9));
  CHECK(r.hazard(K + 1) == 1.0);
  // The documented mean gap: ζ(3) − μ' = Σ_{k>K} (k + 1)^-3 ≤ K·ε/(α − 1) with α = 3.
  const double gap = 1.2020569031595942 - r.mean_interval();
  CHECK(gap > 0.0);
  CHECK(gap <= K * r.tail_mass() / 2.0 * 1.01);
  CHECK(gap >= 0.9 * std::pow(K + 2.0, -2.0) / 2.0);
  CHECK_NOTHROW(verify_law(r));
  lans_test::check_interval_histogram(r, 200000, 83);
  lans_test::check_stationary_start(r, 40000, 12, 84);
}

TEST_CASE("law: an unbounded hazard-defined law keeps its own hazard and an exact survival") {
  const law<retrying_sensor> r(retrying_sensor{}, {.tail = 1e-14});
  REQUIRE(r.capped());
  for (int k = 1; k < r.max_interval(); ++k) CHECK(r.hazard(k) == retrying_sensor{}.hazard(k));
  CHECK(r.survival(2) == doctest::Approx(0.81).epsilon(1e-15));
  CHECK(r.survival(10) == doctest::Approx(0.81 * std::pow(0.4, 8)).epsilon(1e-13));
  // μ = 1 + 0.9 + 0.81 / 0.6 = 3.25, missing only Σ_{k>K} P(Δ > k) ≤ 1e-14 / 0.6.
  CHECK(r.mean_interval() == doctest::Approx(3.25).epsilon(1e-13));
  lans_test::check_all(r, 85);
}

TEST_CASE("law: pmf-defined and hazard-defined forms of the geometric law agree with bernoulli") {
  const bernoulli b(0.3);
  const auto by_hazard = from_hazard([](int) { return 0.3; });
  const auto by_pmf = from_pmf([](int k) { return 0.3 * std::pow(0.7, k - 1); });
  for (int k = 1; k < 60; ++k) {
    CAPTURE(k);
    CHECK(by_hazard.pmf(k) == doctest::Approx(b.pmf(k)).epsilon(1e-13));
    // Without a survival member the tail comes from 1 − Σ pmf: absolute accuracy, as documented.
    CHECK(std::abs(by_pmf.survival(k) - b.survival(k)) <= 1e-15);
    CHECK(by_hazard.survival(k) == doctest::Approx(b.survival(k)).epsilon(1e-13));
  }
  CHECK(by_hazard.rate() == doctest::Approx(0.3).epsilon(1e-12));
  CHECK(by_pmf.rate() == doctest::Approx(0.3).epsilon(1e-11));
}

TEST_CASE("law: sampling draws one uniform, through any_process as well") {
  const law<heavy_pmf> r(heavy_pmf{});
  lans::rng g(7), h(7);
  (void)r.sample_interval(g);
  (void)h();
  CHECK(g == h);
  const any_process erased(r, "heavy");
  lans::rng a(8), b(8);
  for (int i = 0; i < 1000; ++i) CHECK(erased.sample_interval(a) == r.sample_interval(b));
}

TEST_CASE("law: invalid descriptions and options are rejected naming the member and value") {
  CHECK_THROWS_WITH_AS(from_pmf([](int k) { return k == 2 ? -0.1 : 0.5; }, {.support = 3}),
                       "lans::renewal::law: pmf(2) = -0.1 must be finite and non-negative",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_pmf([](int) { return std::numeric_limits<double>::quiet_NaN(); }),
                       doctest::Contains("pmf(1) = nan must be finite"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_hazard([](int) { return 1.5; }),
                       "lans::renewal::law: hazard(1) = 1.5 must lie in [0, 1]", std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_pmf([](int) { return 0.25; }, {.support = 3}),
                       doctest::Contains("sum of pmf(1 … 3) = 0.75 must equal 1 within 1e-9"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(
      law<three_steps<double>>(three_steps<double>{}, {.support = 4}),
      doctest::Contains("options.support = 4 disagrees with the description's max_interval() = 3"),
      std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_pmf([](int) { return 0.5; }, {.support = -1}),
                       doctest::Contains("options.support = -1"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(from_pmf([](int k) { return 0.5 * std::pow(0.5, k - 1); }, {.tail = 0.0}),
                       doctest::Contains("options.tail = 0 must lie in (0, 1)"), std::invalid_argument);
  // P(Δ > k) ~ k^-0.5 is still far above ε at the table limit.
  CHECK_THROWS_WITH_AS(
      from_pmf([](int k) { return std::pow(k, -0.5) - std::pow(k + 1.0, -0.5); }, {.max_table = 1000}),
      doctest::Contains("survival(1000) = 0.031"), std::invalid_argument);
  // A pmf whose mass exceeds 1 cannot be capped.
  CHECK_THROWS_WITH_AS(from_pmf([](int k) { return k <= 3 ? 0.4 : 0.0; }),
                       doctest::Contains("sum of pmf = 1.2"), std::invalid_argument);
}
