#include "lans/renewal/stationary.hpp"

#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

#include "heavy_tail.hpp"
#include "lans/renewal/always.hpp"
#include "lans/renewal/any_process.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/empirical.hpp"
#include "lans/renewal/periodic.hpp"
#include "lans/renewal/thinned.hpp"
#include "legacy_reference.hpp"
#include "renewal_checks.hpp"

TEST_CASE("pmf_from_hazard is the product form of Eq. 11") {
  const lans::renewal::empirical r({0.2, 0.3, 0.5});
  CHECK(lans::renewal::pmf_from_hazard(r, 1) == doctest::Approx(0.2));
  CHECK(lans::renewal::pmf_from_hazard(r, 2) == doctest::Approx(0.3));
  CHECK(lans::renewal::pmf_from_hazard(r, 3) == doctest::Approx(0.5));
  CHECK(lans::renewal::pmf_from_hazard(r, 0) == 0.0);
}

TEST_CASE("sample_stationary_phase: age law is λ·P(Δ > a)") {
  const auto r = lans::renewal::discrete_gamma::paper();
  lans::rng g(9);
  const int n = 200000;
  std::vector<int> ages(8, 0);
  for (int i = 0; i < n; ++i) {
    const auto ph = lans::renewal::sample_stationary_phase(r, g);
    REQUIRE(ph.residual >= 1);
    REQUIRE(ph.age + ph.residual <= r.max_interval());
    ages[static_cast<std::size_t>(ph.age)]++;
  }
  for (int a = 0; a < 6; ++a) {
    const double p = r.rate() * r.survival(a);
    const double sd = std::sqrt(p * (1 - p) / n);
    CHECK(std::abs(double(ages[static_cast<std::size_t>(a)]) / n - p) < 5 * sd + 1e-12);
  }
  lans_test::check_stationary_start(lans::renewal::bernoulli(0.3), 40000, 10, 10);
}

namespace {
// Draws of sample_stationary_phase against the plain scans, value by value, and the generator state after.
template <class R>
void check_same_draws(const R& r, std::uint64_t seed) {
  lans::rng a(seed), b(seed);
  for (int i = 0; i < 20000; ++i) {
    const auto x = lans::renewal::sample_stationary_phase(r, a);
    const auto y = lans_test::legacy_stationary_phase(r, b);
    REQUIRE(x.age == y.age);
    REQUIRE(x.residual == y.residual);
  }
  CHECK(a == b);
}
}  // namespace

TEST_CASE("sample_stationary_phase: a consistent law draws exactly as before") {
  using namespace lans::renewal;
  check_same_draws(discrete_gamma::paper(), 1);
  check_same_draws(discrete_gamma(1.0, 1.0, 4, truncation::condition), 2);
  check_same_draws(bernoulli(0.3), 3);
  check_same_draws(bernoulli(1.0), 4);
  check_same_draws(periodic(3), 5);
  check_same_draws(always{}, 6);
  check_same_draws(empirical({0.1, 0.0, 0.5, 0.4}), 7);
  check_same_draws(thinned<discrete_gamma>(discrete_gamma::paper(), 0.39), 8);
  check_same_draws(any_process(thinned<periodic>(periodic(2), 0.5)), 9);
  check_same_draws(lans_test::heavy_tail{}, 10);
}

TEST_CASE("sample_stationary_phase: a rate() 1% low is an error, not δ₀ = 2^24") {
  using lans::renewal::sample_stationary_phase;
  // With rate() = 0.99/μ the age law sums to 0.99: about 1% of starts find no age. Bounded support
  // (the paper's law written by hand) and an unbounded tail that underflows to 0 (geometric) both stop.
  struct low_gamma {
    lans::renewal::discrete_gamma base = lans::renewal::discrete_gamma::paper();
    double hazard(int k) const { return base.hazard(k); }
    double pmf(int k) const { return base.pmf(k); }
    double survival(int k) const { return base.survival(k); }
    double mean_interval() const { return base.mean_interval(); }
    double rate() const { return 0.99 * base.rate(); }
    int max_interval() const { return base.max_interval(); }
    int sample_interval(lans::rng& g) const { return base.sample_interval(g); }
  };
  auto count_errors = [](const auto& r, int n) {
    lans::rng g(21);
    int errors = 0;
    for (int i = 0; i < n; ++i) {
      try {
        const auto ph = sample_stationary_phase(r, g);
        REQUIRE(ph.residual >= 1);
        REQUIRE(ph.age < 5000);
      } catch (const std::invalid_argument& e) {
        ++errors;
        CHECK(std::string(e.what()).find("lans::renewal::sample_stationary_phase: rate() = ") == 0);
      }
    }
    return errors;
  };
  // Binomial(20000, 0.01): mean 200, sd 14; 5 sd either side.
  const int bounded = count_errors(low_gamma{}, 20000);
  CHECK(bounded > 130);
  CHECK(bounded < 270);
  const int unbounded = count_errors(lans_test::hand_geometric{.q = 0.5, .rate_factor = 0.99}, 20000);
  CHECK(unbounded > 130);
  CHECK(unbounded < 270);
  // The correct laws never throw.
  CHECK(count_errors(lans::renewal::discrete_gamma::paper(), 20000) == 0);
  CHECK(count_errors(lans_test::hand_geometric{.q = 0.5}, 20000) == 0);
}

TEST_CASE("sample_stationary_phase: pmf that disagrees with survival is an error") {
  struct short_pmf {
    double hazard(int) const { return 0.5; }
    double pmf(int k) const { return k == 1 ? 0.5 : 0.0; }  // mass at 2 missing
    double survival(int k) const { return k < 1 ? 1.0 : k == 1 ? 0.5 : 0.0; }
    double mean_interval() const { return 1.5; }
    double rate() const { return 1.0 / 1.5; }
    int max_interval() const { return 2; }
    int sample_interval(lans::rng&) const { return 1; }
  };
  lans::rng g(5);
  bool thrown = false;
  for (int i = 0; i < 200 && !thrown; ++i) {
    try {
      (void)lans::renewal::sample_stationary_phase(short_pmf{}, g);
    } catch (const std::invalid_argument& e) {
      thrown = true;
      const std::string what = e.what();
      CHECK(what.find("lans::renewal::sample_stationary_phase: pmf() = 0.5 summed over the intervals longer "
                      "than age 0 disagrees with survival(age) = 1") == 0);
    }
  }
  CHECK(thrown);
}
