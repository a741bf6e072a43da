#include "lans/renewal/thinned.hpp"

#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "heavy_tail.hpp"
#include "lans/renewal/always.hpp"
#include "lans/renewal/any_process.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/detail/pmf_table.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/empirical.hpp"
#include "lans/renewal/law.hpp"
#include "lans/renewal/periodic.hpp"
#include "lans/renewal/verify.hpp"
#include "legacy_reference.hpp"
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

namespace {
std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// pmf, survival and hazard of thinned<R> against the plain exact recursion, bit for bit.
template <class R>
void check_bit_identical(const R& inner, double c) {
  CAPTURE(c);
  const thinned<R> t(inner, c);
  const lans::renewal::detail::pmf_table ref(lans_test::legacy_thinned_pmf(inner, c));
  REQUIRE(ref.size() > 0);
  // One CHECK for the whole table: a table can hold 2^20 entries.
  int first_difference = -1;
  for (int k = 0; k <= ref.size() + 3 && first_difference < 0; ++k) {
    if (bits(t.pmf(k)) != bits(ref.pmf(k)) || bits(t.survival(k)) != bits(ref.survival(k)) ||
        bits(t.hazard(k)) != bits(ref.hazard(std::min(k, ref.size())))) {
      first_difference = k;
    }
  }
  CHECK(first_difference == -1);
  // Either the exact recursion's 1 − Σ f, or (its 1e-15 stop unreachable, e.g. an inner tail cut at
  // 1e-15 thinned) the truncated bound, whose continuation past the exact prefix is all zeros here.
  CHECK(t.table_error() <= 2e-12);
}
}  // namespace

TEST_CASE("thinned: tables of the built-in laws are those of the exact recursion, bit for bit") {
  for (double c : {0.05, 0.25, 0.39, 0.5, 0.9}) {
    check_bit_identical(discrete_gamma::paper(), c);
    check_bit_identical(discrete_gamma(1.0, 1.0, 4, truncation::condition), c);
    // A cap far past where the Gamma mass underflows: trailing zeros are skipped, to the same bits.
    check_bit_identical(discrete_gamma(1.0, 1.0, 3000), c);
    check_bit_identical(periodic(3), c);
    check_bit_identical(always{}, c);
    check_bit_identical(empirical({0.1, 0.0, 0.5, 0.4}), c);
    check_bit_identical(any_process(bernoulli(0.2)), c);
    check_bit_identical(thinned<discrete_gamma>(discrete_gamma::paper(), 0.5), c);
  }
}

TEST_CASE("thinned: always thins to the geometric law") {
  const thinned<always> t(always{}, 0.3);
  for (int k = 1; k < 40; ++k) CHECK(t.pmf(k) == doctest::Approx(bernoulli(0.3).pmf(k)).epsilon(1e-13));
  CHECK(t.rate() == 0.3);
}

TEST_CASE("thinned: the truncated recursion is a lower bound within table_error() of the exact one") {
  // The heavy tail capped at K ≈ 1000 so that the exact recursion is cheap; exact_work = 0 forces the
  // truncated one from the start, with ε = 1e-6 so that g is cut early (L ≈ 125).
  const auto inner =
      from_pmf([](int k) { return std::pow(k, -3.0) - std::pow(k + 1.0, -3.0); }, {.tail = 1e-9});
  const double c = 0.5;
  const thinned<decltype(inner)> exact(inner, c, {.exact_work = 1LL << 40});
  const thinned<decltype(inner)> cut(inner, c, {.tail = 1e-6, .exact_work = 0});
  REQUIRE(exact.table_error() < 1e-15);
  double missing = 0.0;
  for (int k = 1; k <= 1200; ++k) {
    CAPTURE(k);
    const double d = exact.pmf(k) - cut.pmf(k);
    // A lower bound up to the rounding of two summation orders.
    CHECK(d >= -1e-13 * exact.pmf(k));
    missing += d;
  }
  INFO("missing mass " << missing << " bound " << cut.table_error());
  CHECK(missing <= cut.table_error() + 1e-14);
  // The bound is not vacuous: it is close to what is missing, and about P(Δ > L)/c ≤ ε.
  CHECK(missing >= 0.5 * cut.table_error());
  CHECK(cut.table_error() <= 2e-6);
  CHECK(cut.table_error() > 1e-7);
  CHECK(cut.rate() == exact.rate());
}

TEST_CASE("thinned: a (k + 1)^-3 tail is tabulated by the truncated recursion with its bound") {
  // 66 s with the plain exact recursion; its speed is bench_renewal's business, not this test's.
  const thinned<lans_test::heavy_tail> t(lans_test::heavy_tail{}, 0.5);
  CHECK(t.rate() == 0.5 * lans_test::heavy_tail{}.rate());
  CHECK(t.table_error() > 1e-15);  // the exact recursion would report below 1e-15
  CHECK(t.table_error() <= 2e-12);
  // Early values agree with the closed forms: f(1) = c·g(1), f(2) = c·g(2) + (1 − c)·g(1)·f(1).
  const lans_test::heavy_tail h;
  CHECK(t.pmf(1) == doctest::Approx(0.5 * h.pmf(1)).epsilon(1e-15));
  CHECK(t.pmf(2) == doctest::Approx(0.5 * h.pmf(2) + 0.5 * h.pmf(1) * 0.5 * h.pmf(1)).epsilon(1e-15));
  CHECK(lans::renewal::check_law(t, {.samples = 100000, .seed = 4}).ok());
  lans_test::check_stationary_start(t, 40000, 12, 91);
}

TEST_CASE("thinned: thinning options out of range") {
  CHECK_THROWS_WITH_AS(thinned<periodic>(periodic(2), 0.5, {.tail = 0.0}),
                       "lans::renewal::thinned: options.tail = 0 must lie in (0, 1]", std::invalid_argument);
  CHECK_THROWS_WITH_AS(thinned<periodic>(periodic(2), 0.5, {.exact_work = -1}),
                       doctest::Contains("options.exact_work = -1"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(thinned<periodic>(periodic(2), 0.5, {.max_inner = 0}),
                       doctest::Contains("options.max_inner = 0 must be at least 1"), std::invalid_argument);
}
