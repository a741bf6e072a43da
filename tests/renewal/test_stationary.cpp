#include "lans/renewal/stationary.hpp"

#include <doctest/doctest.h>

#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/empirical.hpp"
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
