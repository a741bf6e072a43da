// Shared statistical checks for renewal processes: every built-in runs the same battery, so a
// user-defined process can be checked the same way.
#pragma once

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "lans/core/random.hpp"
#include "lans/renewal/renewal_concepts.hpp"
#include "lans/renewal/stationary.hpp"

namespace lans_test {

// Largest interval worth tabulating: the bound, or where the tail drops below 1e-12.
template <class R>
int support_end(const R& r) {
  if (r.max_interval() > 0) return r.max_interval();
  int k = 1;
  while (r.survival(k) > 1e-12 && k < 100000) ++k;
  return k;
}

// Exact identities between hazard, pmf, survival, mean and rate.
template <class R>
void check_exact_identities(const R& r) {
  const int kmax = support_end(r);
  double total = 0.0, mean = 0.0;
  for (int k = 1; k <= kmax; ++k) {
    const double p = r.pmf(k);
    CHECK(p >= 0.0);
    // Product form of Eq. 11 (docs/paper-readings.md §1).
    CHECK(lans::renewal::pmf_from_hazard(r, k) == doctest::Approx(p).epsilon(1e-9));
    CHECK(r.survival(k) == doctest::Approx(r.survival(k - 1) - p).epsilon(1e-9).scale(1.0));
    total += p;
    mean += k * p;
  }
  CHECK(total == doctest::Approx(1.0).epsilon(1e-10));
  CHECK(mean == doctest::Approx(r.mean_interval()).epsilon(1e-8));
  CHECK(r.rate() == doctest::Approx(1.0 / r.mean_interval()).epsilon(1e-12));
}

// Var(Δ) from the pmf, for the renewal CLT below.
template <class R>
double interval_variance(const R& r) {
  const int kmax = support_end(r);
  double m = 0.0, m2 = 0.0;
  for (int k = 1; k <= kmax; ++k) {
    m += k * r.pmf(k);
    m2 += double(k) * k * r.pmf(k);
  }
  return m2 - m * m;
}

// Interval histogram against the pmf: Pearson chi-square over bins with expected count ≥ 20, the rest
// pooled. The threshold is the χ² quantile at p ≈ 1e-6 by the Wilson–Hilferty approximation, so a
// correct sampler fails once in a million runs and a wrong law of a few percent fails surely.
template <class R>
void check_interval_histogram(const R& r, int n, std::uint64_t seed) {
  lans::rng g(seed);
  const int kmax = support_end(r);
  std::vector<int> counts(static_cast<std::size_t>(kmax) + 2, 0);
  for (int s = 0; s < n; ++s) {
    const int d = r.sample_interval(g);
    REQUIRE(d >= 1);
    if (r.max_interval() > 0) REQUIRE(d <= r.max_interval());
    counts[static_cast<std::size_t>(std::min(d, kmax + 1))]++;
  }
  double chi2 = 0.0, pooled_obs = 0.0, pooled_exp = 0.0;
  int bins = 0;
  for (int k = 1; k <= kmax + 1; ++k) {
    const double e = n * (k <= kmax ? r.pmf(k) : r.survival(kmax));
    const double o = counts[static_cast<std::size_t>(k)];
    if (e >= 20.0) {
      chi2 += (o - e) * (o - e) / e;
      ++bins;
    } else {
      pooled_obs += o;
      pooled_exp += e;
    }
  }
  if (pooled_exp > 0.0) {
    chi2 += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / std::max(pooled_exp, 1e-300);
    ++bins;
  }
  const int dof = std::max(1, bins - 1);
  const double z = 4.753;  // standard normal quantile at 1 − 1e-6
  const double a = 2.0 / (9.0 * dof);
  const double threshold = dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
  INFO("chi2 = " << chi2 << " dof = " << dof << " threshold = " << threshold);
  CHECK(chi2 < threshold);
}

// Prop. 1: over a long run the fraction of steps with a reading converges to λ. The renewal CLT gives
// Var(N(T)) ≈ T σ²/μ³, so the fraction's standard deviation is sqrt(σ² / (μ³ T)); allow 5 of them.
template <class R>
void check_long_run_rate(const R& r, int steps, std::uint64_t seed) {
  lans::rng g(seed);
  long readings = 0;
  long t = 0;
  while (true) {
    t += r.sample_interval(g);
    if (t > steps) break;
    ++readings;
  }
  const double frac = double(readings) / steps;
  const double mu = r.mean_interval();
  const double sd = std::sqrt(std::max(interval_variance(r), 1e-12) / (mu * mu * mu * steps));
  INFO("fraction " << frac << " rate " << r.rate() << " sd " << sd);
  CHECK(std::abs(frac - r.rate()) < 5.0 * sd + 1.0 / steps);
}

// Stationary start (docs/paper-readings.md §3): P(reading at t) = λ for every t, not only asymptotically.
// Each of `episodes` independent starts gives one Bernoulli(λ) per t; 5 binomial standard deviations.
template <class R>
void check_stationary_start(const R& r, int episodes, int horizon, std::uint64_t seed) {
  lans::rng g(seed);
  std::vector<int> hits(static_cast<std::size_t>(horizon), 0);
  for (int e = 0; e < episodes; ++e) {
    const auto phase = lans::renewal::sample_stationary_phase(r, g);
    if (phase.age == 0) hits[0]++;
    long next = phase.residual;
    while (next < horizon) {
      hits[static_cast<std::size_t>(next)]++;
      next += r.sample_interval(g);
    }
  }
  const double lambda = r.rate();
  const double sd = std::sqrt(lambda * (1.0 - lambda) / episodes);
  for (int t = 0; t < horizon; ++t) {
    const double p = double(hits[static_cast<std::size_t>(t)]) / episodes;
    INFO("t = " << t << " P(reading) = " << p << " lambda = " << lambda);
    CHECK(std::abs(p - lambda) <= 5.0 * sd + 1e-12);
  }
}

template <class R>
void check_all(const R& r, std::uint64_t seed) {
  check_exact_identities(r);
  check_interval_histogram(r, 200000, seed);
  check_long_run_rate(r, 400000, seed + 1);
  check_stationary_start(r, 40000, 12, seed + 2);
}

}  // namespace lans_test
