#include "lans/renewal/fit.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lans/core/random.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/empirical.hpp"
#include "lans/renewal/from_string.hpp"

using namespace lans::renewal;

namespace {

template <class R>
std::vector<int> sample(const R& law, int n, lans::rng& g) {
  std::vector<int> x(static_cast<std::size_t>(n));
  for (auto& v : x) v = law.sample_interval(g);
  return x;
}

double log_likelihood(const std::vector<int>& x, const discrete_gamma& law) {
  double ll = 0.0;
  for (int v : x) ll += std::log(law.pmf(v));
  return ll;
}

// Standard deviations of the shape and scale estimates from the expected Fisher information of n
// intervals, I = n Σ_k ∇p_k ∇p_kᵀ / p_k, the gradients by central differences of discrete_gamma's pmf:
// the asymptotic spread of the MLE, computed here independently of fit.hpp.
std::array<double, 2> fisher_sd(double shape, double scale, int cap, truncation mode, int n) {
  const double hs = 1e-5 * shape, ht = 1e-5 * scale;
  const discrete_gamma law(shape, scale, cap, mode);
  const discrete_gamma sp(shape + hs, scale, cap, mode), sm(shape - hs, scale, cap, mode);
  const discrete_gamma tp(shape, scale + ht, cap, mode), tm(shape, scale - ht, cap, mode);
  double iaa = 0, ibb = 0, iab = 0;
  for (int k = 2; k <= cap + 1; ++k) {
    const double p = law.pmf(k);
    const double da = (sp.pmf(k) - sm.pmf(k)) / (2 * hs), db = (tp.pmf(k) - tm.pmf(k)) / (2 * ht);
    iaa += da * da / p;
    ibb += db * db / p;
    iab += da * db / p;
  }
  const double det = (iaa * ibb - iab * iab) * n;
  return {std::sqrt(ibb / det), std::sqrt(iaa / det)};
}

const gamma_fit& of_mode(const fit_report& r, truncation mode) {
  return mode == truncation::cap ? r.gamma_capped : r.gamma_conditioned;
}

}  // namespace

TEST_CASE("fit: the maximum-likelihood discrete Gamma recovers known (shape, scale)") {
  struct known {
    double shape, scale;
    int cap;
    truncation mode;
  };
  // Each law puts enough mass on its largest interval (≥ 1% here) that n = 5000 draws reach it, so the
  // data's cap is the law's; the paper's law is the first.
  const std::vector<known> laws = {{1.0, 1.0, 4, truncation::cap},
                                   {2.0, 0.8, 6, truncation::cap},
                                   {1.5, 1.0, 5, truncation::condition},
                                   {0.7, 2.0, 5, truncation::condition}};
  lans::rng g(1818);
  const int n = 5000;
  for (const auto& k : laws) {
    INFO("shape " << k.shape << " scale " << k.scale << " cap " << k.cap);
    const discrete_gamma truth(k.shape, k.scale, k.cap, k.mode);
    const auto x = sample(truth, n, g);
    const fit_report r = fit(x);
    const gamma_fit& gf = of_mode(r, k.mode);
    REQUIRE(gf.applicable);
    CHECK(gf.converged);
    CHECK(gf.identifiable);
    CHECK(gf.cap == k.cap);
    // The MLE is asymptotically normal with the inverse Fisher information as covariance: 4 sd bounds
    // fail with probability < 1e-4 per coordinate.
    const auto sd = fisher_sd(k.shape, k.scale, k.cap, k.mode, n);
    CHECK(std::abs(gf.shape - k.shape) < 4 * sd[0]);
    CHECK(std::abs(gf.scale - k.scale) < 4 * sd[1]);
    // Observed and expected information agree to O(1/√n) relative: within 25% at n = 5000.
    CHECK(gf.shape_se == doctest::Approx(sd[0]).epsilon(0.25));
    CHECK(gf.scale_se == doctest::Approx(sd[1]).epsilon(0.25));
    // A maximum: at least the truth's likelihood, and above every nearby point.
    const double ll = log_likelihood(x, discrete_gamma(gf.shape, gf.scale, gf.cap, k.mode));
    CHECK(gf.log_likelihood == doctest::Approx(ll).epsilon(1e-12));
    CHECK(ll >= log_likelihood(x, truth) - 1e-9);
    for (const auto& [da, db] :
         std::vector<std::array<double, 2>>{{1.02, 1}, {0.98, 1}, {1, 1.02}, {1, 0.98}})
      CHECK(log_likelihood(x, discrete_gamma(gf.shape * da, gf.scale * db, gf.cap, k.mode)) < ll);
    CHECK(gf.aic == doctest::Approx(4.0 - 2.0 * ll));
    // Data from the family: its chi-square p-value is uniform, below 1e-3 one time in a thousand.
    REQUIRE(gf.gof.available);
    CHECK(gf.gof.df == gf.gof.bins - 3);
    CHECK(gf.gof.p_value > 1e-3);
    // λ's interval at z = 4 (coverage 1 − 6e-5) covers the true rate and holds the 95% one (the 95%
    // coverage itself is measured by the next test cases).
    const fit_report wide = fit(x, {.z = 4.0, .fit_gamma = false});
    CHECK(wide.rate.low <= truth.rate());
    CHECK(truth.rate() <= wide.rate.high);
    CHECK(wide.rate.low < r.rate.low);
    CHECK(r.rate.high < wide.rate.high);
  }
}

TEST_CASE("fit: the estimates' spread over repeated samples is the Fisher information's") {
  // 40 samples of n = 800 from the capped Gamma(2, 0.8), cap 6. The sample sd of 40 estimates has a
  // relative standard error ≈ 1/√(2·39) ≈ 11%; 4 of those (plus the O(1/n) bias) give [0.55, 1.45].
  const discrete_gamma truth(2.0, 0.8, 6);
  const int n = 800, reps = 40;
  lans::rng g(99);
  std::vector<double> shapes;
  for (int i = 0; i < reps; ++i) {
    const fit_report r = fit(sample(truth, n, g));
    if (r.gamma_capped.cap == 6) shapes.push_back(r.gamma_capped.shape);
  }
  REQUIRE(shapes.size() >= 35);  // P(a sample misses interval 7) = (1 − 0.014)^800 ≈ 1e-5
  double mean = 0, ss = 0;
  for (double s : shapes) mean += s / static_cast<double>(shapes.size());
  for (double s : shapes) ss += (s - mean) * (s - mean);
  const double spread = std::sqrt(ss / static_cast<double>(shapes.size() - 1));
  const double sd = fisher_sd(2.0, 0.8, 6, truncation::cap, n)[0];
  CHECK(spread / sd > 0.55);
  CHECK(spread / sd < 1.45);
  // Their mean is within 4 standard errors of the truth.
  CHECK(std::abs(mean - 2.0) < 4 * sd / std::sqrt(static_cast<double>(shapes.size())) + 0.05);
}

TEST_CASE("fit: lambda's 95% interval covers the true rate about 95% of the time") {
  // 400 samples of n = 300 from the paper's law: the coverage count is Binomial(400, 0.95) if the
  // interval is right, sd √(0.95·0.05/400) ≈ 0.011; 4 sd gives [0.906, 0.994].
  const auto truth = discrete_gamma::paper();
  lans::rng g(7);
  int covered = 0;
  const int reps = 400;
  for (int i = 0; i < reps; ++i) {
    const fit_report r = fit(sample(truth, 300, g), {.fit_gamma = false});
    covered += r.rate.low <= truth.rate() && truth.rate() <= r.rate.high;
    // The point estimate is n / Σ intervals, and the interval holds it.
    CHECK(r.rate.low < r.rate.value);
    CHECK(r.rate.value < r.rate.high);
  }
  const double coverage = static_cast<double>(covered) / reps;
  CHECK(coverage > 0.906);
  CHECK(coverage < 0.994);
}

TEST_CASE("fit: the empirical law is the frequency table, its holes filled, with its likelihood and AIC") {
  const std::vector<int> x = {2, 3, 3, 5, 2, 3, 7, 3};
  const fit_report r = fit(x, {.fit_gamma = false});
  CHECK(r.n == 8);
  CHECK(r.max_interval == 7);
  CHECK(r.mean_interval == doctest::Approx(28.0 / 8));
  const auto& law = r.empirical.law;
  CHECK(law.max_interval() == 7);
  CHECK(law.pmf(1) == 0.0);      // below the smallest interval: not a hole
  CHECK(law.pmf(2) == 2.0 / 8);  // no hole beside it
  // Holes 4 (between 3 and 5) and 6 (between 5 and 7) get 1/(2n) = 1/16 each, taken half and half.
  CHECK(law.pmf(4) == doctest::Approx(1.0 / 16).epsilon(1e-14));
  CHECK(law.pmf(6) == doctest::Approx(1.0 / 16).epsilon(1e-14));
  CHECK(law.pmf(3) == doctest::Approx(4.0 / 8 - 1.0 / 32).epsilon(1e-14));
  CHECK(law.pmf(5) == doctest::Approx(1.0 / 8 - 2.0 / 32).epsilon(1e-14));
  CHECK(law.pmf(7) == doctest::Approx(1.0 / 8 - 1.0 / 32).epsilon(1e-14));
  double total = 0, mean = 0;
  for (int k = 1; k <= 7; ++k) {
    total += law.pmf(k);
    mean += k * law.pmf(k);
  }
  CHECK(total == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(mean == doctest::Approx(28.0 / 8).epsilon(1e-15));  // the rate is the sample's
  CHECK(law.rate() == doctest::Approx(8.0 / 28).epsilon(1e-14));
  const double ll = 2 * std::log(2.0 / 8) + 4 * std::log(15.0 / 32) + std::log(2.0 / 32) + std::log(3.0 / 32);
  CHECK(r.empirical.log_likelihood == doctest::Approx(ll).epsilon(1e-14));
  CHECK(r.empirical.parameters == 3);
  CHECK(r.empirical.aic == doctest::Approx(6 - 2 * ll).epsilon(1e-14));
  // Eight intervals cannot fill two bins of 5 in each half.
  CHECK_FALSE(r.empirical.gof.available);
  CHECK(!r.empirical.gof.note.empty());
  CHECK_FALSE(r.gamma_capped.applicable);
}

TEST_CASE(
    "fit: holes beside a thin neighbour take at most half of its mass, and a Bernoulli log's table has "
    "none") {
  // One interval of 40 among 1s and 2s: 37 holes between 2 and 40 would take more than its 1/n.
  std::vector<int> x(30, 1);
  x.insert(x.end(), 9, 2);
  x.push_back(40);
  const fit_report r = fit(x, {.fit_gamma = false});
  const auto& law = r.empirical.law;
  const double n = 40;
  CHECK(law.pmf(40) == doctest::Approx(0.5 / n).epsilon(1e-12));  // gave exactly half: the binding one
  double mean = 0;
  for (int k = 3; k < 40; ++k) CHECK(law.pmf(k) > 0.0);
  for (int k = 1; k <= 40; ++k) mean += k * law.pmf(k);
  CHECK(mean == doctest::Approx(r.mean_interval).epsilon(1e-14));
  CHECK(law.pmf(1) > 0.5 * 30 / n);
  // Geometric intervals of p = 0.25: a long log has holes in its tail; none remains.
  lans::rng g(8);
  const fit_report rb = fit(sample(bernoulli(0.25), 3000, g), {.fit_gamma = false});
  for (int k = 1; k <= rb.max_interval; ++k) CHECK(rb.empirical.law.pmf(k) > 0.0);
  CHECK(rb.empirical.law.rate() == doctest::Approx(1.0 / rb.mean_interval).epsilon(1e-12));
}

TEST_CASE("fit: the empirical law's halves test accepts a stationary log and rejects a drifting one") {
  lans::rng g(31);
  const auto a = discrete_gamma::paper();
  const discrete_gamma b(3.0, 1.0, 4);
  const auto steady = sample(a, 4000, g);
  const fit_report rs = fit(steady, {.fit_gamma = false});
  REQUIRE(rs.empirical.gof.available);
  CHECK(rs.empirical.gof.df == rs.empirical.gof.bins - 1);
  CHECK(rs.empirical.gof.p_value > 1e-3);  // uniform under stationarity
  auto drifting = sample(a, 2000, g);
  const auto later = sample(b, 2000, g);
  drifting.insert(drifting.end(), later.begin(), later.end());
  const fit_report rd = fit(drifting, {.fit_gamma = false});
  REQUIRE(rd.empirical.gof.available);
  // The two laws' means differ by ~1 step (paper: 2.55; Gamma(3,1): ~4.3): the statistic is in the
  // hundreds, so p is far below any level.
  CHECK(rd.empirical.gof.p_value < 1e-6);
}

TEST_CASE("fit: a law outside the family is rejected by the Gamma's test and preferred by AIC") {
  // Intervals 2 and 5 only: no Gamma puts no mass on 3 and 4.
  const empirical bimodal({0.0, 0.5, 0.0, 0.0, 0.5});
  lans::rng g(5);
  const fit_report r = fit(sample(bimodal, 2000, g));
  REQUIRE(r.gamma_capped.applicable);
  REQUIRE(r.gamma_capped.gof.available);
  CHECK(r.gamma_capped.gof.p_value < 1e-6);
  CHECK(r.empirical.aic < r.gamma_capped.aic);
  CHECK(to_spec(r).rfind("empirical(", 0) == 0);
  // And a law from the family is written as a Gamma.
  const fit_report rg = fit(sample(discrete_gamma(2.0, 0.8, 6), 2000, g));
  CHECK(to_spec(rg).rfind("gamma", 0) == 0);
}

TEST_CASE("fit: intervals of 1 and one-point laws are reported as outside the Gamma family") {
  const std::vector<int> ones = {1, 2, 1, 3, 2, 1};
  const fit_report r = fit(ones);
  CHECK_FALSE(r.gamma_capped.applicable);
  CHECK_FALSE(r.gamma_conditioned.applicable);
  CHECK(r.gamma_capped.reason.find("3 interval(s) of 1 step") != std::string::npos);
  CHECK_FALSE(r.gamma_capped.law.has_value());
  CHECK(r.best_gamma() == nullptr);
  // Bernoulli(0.6), AIC 2 − 2(6 log 0.6 + 4 log 0.4) = 15.46, beats the table, 4 − 2ℓ = 16.14.
  CHECK(r.bernoulli.aic == doctest::Approx(2 - 2 * (6 * std::log(0.6) + 4 * std::log(0.4))));
  CHECK(r.bernoulli.aic < r.empirical.aic);
  CHECK(to_spec(r).rfind("bernoulli(", 0) == 0);
  CHECK(to_spec(r, law_choice::empirical).rfind("empirical(", 0) == 0);
  CHECK_THROWS_AS((void)to_spec(r, law_choice::gamma), std::invalid_argument);
  const std::vector<int> periodic_three(50, 3);
  const fit_report p = fit(periodic_three);
  CHECK_FALSE(p.gamma_capped.applicable);
  CHECK(p.gamma_capped.reason.find("periodic") != std::string::npos);
  CHECK(to_spec(p) == "periodic(3)");
  CHECK(p.rate.value == doctest::Approx(1.0 / 3));
  CHECK(p.rate.low == doctest::Approx(1.0 / 3));  // no spread, no width
  CHECK(p.renewal.lag1 == 0.0);
  CHECK_FALSE(p.renewal.flagged);
}

TEST_CASE("fit: with cap below 3 the law is fitted but (shape, scale) are flagged unidentifiable") {
  // Intervals 2 and 3: cap 2, one free probability for two parameters; the fitted law still matches
  // the frequencies (the likelihood's maximum is the saturated one).
  std::vector<int> x(300, 2);
  for (int i = 0; i < 100; ++i) x[static_cast<std::size_t>(3 * i)] = 3;
  const fit_report r = fit(x);
  REQUIRE(r.gamma_capped.applicable);
  CHECK_FALSE(r.gamma_capped.identifiable);
  CHECK(r.gamma_capped.note.find("ridge") != std::string::npos);
  REQUIRE(r.gamma_capped.law.has_value());
  CHECK(r.gamma_capped.law->pmf(3) == doctest::Approx(1.0 / 3).epsilon(1e-6));
  CHECK(r.gamma_capped.log_likelihood == doctest::Approx(r.empirical.log_likelihood).epsilon(1e-9));
}

TEST_CASE("fit: the lag-1 autocorrelation flags dependent intervals") {
  lans::rng g(11);
  const auto law = discrete_gamma::paper();
  const auto iid = sample(law, 3000, g);
  const fit_report r = fit(iid, {.fit_gamma = false});
  REQUIRE(r.renewal.available);
  CHECK(r.renewal.se == doctest::Approx(1.0 / std::sqrt(3000.0)));
  CHECK(std::abs(r.renewal.lag1) < 3 * r.renewal.se);  // P(|z| > 3) = 0.27% under independence
  CHECK_FALSE(r.renewal.flagged);
  // A sticky chain: each interval repeats the previous one with probability 0.8, so r1 ≈ 0.8.
  std::vector<int> sticky = {law.sample_interval(g)};
  for (int i = 1; i < 3000; ++i)
    sticky.push_back(lans::random::bernoulli(g, 0.8) ? sticky.back() : law.sample_interval(g));
  const fit_report s = fit(sticky, {.fit_gamma = false});
  CHECK(s.renewal.lag1 > 0.7);
  CHECK(s.renewal.flagged);
  // Alternation: r1 ≈ −1 is flagged too.
  std::vector<int> alternating;
  for (int i = 0; i < 100; ++i) alternating.push_back(i % 2 == 0 ? 2 : 4);
  const fit_report a = fit(alternating, {.fit_gamma = false});
  CHECK(a.renewal.lag1 < -0.9);
  CHECK(a.renewal.flagged);
  CHECK_FALSE(fit(std::vector<int>{2, 3}).renewal.available);
}

TEST_CASE("fit: omega of a log is the channels' mean rate, its interval covering the truth") {
  lans::rng g(3);
  const discrete_gamma a = discrete_gamma::paper(), b(2.0, 1.5, 8);
  const std::vector<rate_estimate> rates = {fit(sample(a, 3000, g), {.fit_gamma = false}).rate,
                                            fit(sample(b, 3000, g), {.fit_gamma = false}).rate};
  const rate_estimate w = omega_of(rates);
  CHECK(w.value == doctest::Approx((rates[0].value + rates[1].value) / 2));
  const double truth = (a.rate() + b.rate()) / 2;
  // At z = 4 the interval misses the truth with probability 6e-5 if its standard error is right.
  const rate_estimate w4 = omega_of(rates, 4.0);
  CHECK(w4.low <= truth);
  CHECK(truth <= w4.high);
  CHECK(w4.high - w4.low == doctest::Approx((w.high - w.low) * 4.0 / 1.959963984540054));
  // Averaging two independent channels halves the variance of one: se below either channel's.
  CHECK(w.se < std::max(rates[0].se, rates[1].se));
  CHECK_THROWS_AS((void)omega_of(std::vector<rate_estimate>{}), std::invalid_argument);
}

TEST_CASE("fit: the spec parses back to the same law") {
  lans::rng g(17);
  const fit_report rg = fit(sample(discrete_gamma(1.5, 1.0, 5, truncation::condition), 3000, g));
  for (const law_choice c : {law_choice::gamma, law_choice::empirical, law_choice::best}) {
    const std::string spec = to_spec(rg, c);
    INFO(spec);
    const any_process p = from_string(spec);
    const double expected =
        c == law_choice::empirical ? rg.empirical.law.rate() : rg.best_gamma()->law->rate();
    CHECK(p.rate() == expected);
    for (int k = 1; k <= 6; ++k)
      CHECK(p.pmf(k) ==
            (c == law_choice::empirical ? rg.empirical.law.pmf(k) : rg.best_gamma()->law->pmf(k)));
  }
  // The conditioned data are fitted better by the conditioned law.
  CHECK(rg.best_gamma()->mode == truncation::condition);
  CHECK(to_spec(rg, law_choice::gamma).rfind("gamma_conditioned(", 0) == 0);
}

TEST_CASE("fit: refuses too few intervals and intervals below 1") {
  CHECK_THROWS_WITH_AS((void)fit(std::vector<int>{3}), doctest::Contains("at least 2"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)fit(std::vector<int>{3, 0}), doctest::Contains("intervals[1] = 0"),
                       std::invalid_argument);
}

TEST_CASE("fit: the Bernoulli law's likelihood, AIC and spec") {
  // Intervals 1, 3, 2, 1: Σx = 7, p̂ = 4/7, ℓ = 4 log(4/7) + 3 log(3/7).
  const std::vector<int> x = {1, 3, 2, 1};
  const fit_report r = fit(x, {.fit_gamma = false});
  CHECK(r.bernoulli.p == doctest::Approx(4.0 / 7));
  const double ll = 4 * std::log(4.0 / 7) + 3 * std::log(3.0 / 7);
  CHECK(r.bernoulli.log_likelihood == doctest::Approx(ll));
  CHECK(r.bernoulli.aic == doctest::Approx(2 - 2 * ll));
  const std::string spec = to_spec(r, law_choice::bernoulli);
  CHECK(spec.rfind("bernoulli(", 0) == 0);
  CHECK(from_string(spec).rate() == r.bernoulli.p);  // 17 digits: the same double
  // Every interval 3: periodic, whatever AIC says of the others (the table has no free parameter).
  const fit_report p = fit(std::vector<int>{3, 3, 3, 3});
  CHECK(p.chosen() == fitted_law::periodic);
  CHECK(to_spec(p) == "periodic(3)");
}

TEST_CASE("fit: a law with fewer parameters within the AIC margin is chosen") {
  fit_report r;  // the rule alone, on made-up scores: empirical with 3 parameters, Bernoulli with 1
  r.empirical.parameters = 3;
  r.empirical.aic = 100.0;
  r.bernoulli.aic = 100.0 + aic_margin - 0.5;
  CHECK(r.chosen() == fitted_law::bernoulli);
  r.bernoulli.aic = 100.0 + aic_margin + 0.5;
  CHECK(r.chosen() == fitted_law::empirical);
  // A Gamma (2 parameters) within the margin of the empirical table, Bernoulli far off: the Gamma.
  r.gamma_capped.applicable = true;
  r.gamma_capped.log_likelihood = -49.0;
  r.gamma_capped.aic = 101.0;
  r.bernoulli.aic = 150.0;
  CHECK(r.chosen() == fitted_law::gamma);
  // The lowest AIC wins outright when no simpler law is within the margin.
  r.gamma_capped.aic = 103.0;
  CHECK(r.chosen() == fitted_law::empirical);
}

TEST_CASE("fit: logs of a Bernoulli sensor are fitted back to Bernoulli, p inside its interval at 95%") {
  // 200 logs of 1,000 intervals from bernoulli(0.25). What is required: AIC keeps Bernoulli in at least
  // 90% of such logs (the table's sparse tail can win it a few); the count is then at least Binomial(200,
  // 0.9), mean 180, sd 4.24, and 4 sd below is 163. The interval's coverage count is Binomial(200, 0.95):
  // 4 sd (3.08 each) below 190 is 177.7.
  // The chi-square test's rejections at 5% are Binomial(200, 0.05): mean 10, 4 sd above is 22.3.
  const bernoulli truth(0.25);
  lans::rng g(31);
  int chosen = 0, covered = 0, rejected = 0;
  const int reps = 200;
  for (int i = 0; i < reps; ++i) {
    const fit_report r = fit(sample(truth, 1000, g));
    chosen += r.chosen() == fitted_law::bernoulli;
    covered += r.rate.low <= truth.rate() && truth.rate() <= r.rate.high;
    REQUIRE(r.bernoulli.gof.available);
    rejected += r.bernoulli.gof.p_value < 0.05;
    CHECK_FALSE(r.gamma_capped.applicable);  // intervals of 1: outside the paper's family
  }
  CHECK(chosen >= 163);
  CHECK(covered >= 178);
  CHECK(rejected <= 22);
  // The log of the shape (a channel read with probability 0.25, 4,000 intervals): Bernoulli, not a
  // table with holes and a largest interval.
  const fit_report big = fit(sample(truth, 4000, g));
  CHECK(to_spec(big).rfind("bernoulli(", 0) == 0);
  CHECK(big.bernoulli.aic < big.empirical.aic);
}

TEST_CASE("fit: logs of the paper's law and of a table are not taken for Bernoulli") {
  // 40 logs of the paper's law: the table (3 parameters) beats the Gamma (2) by more than the margin only
  // when twice their log-likelihood gap, about χ²₁, exceeds 4: P ≈ 0.046, so Binomial(40, 0.954) logs
  // choose the Gamma, mean 38.2, sd 1.3; 4 sd below is 32.9. None may choose Bernoulli.
  lans::rng g(32);
  int gamma = 0;
  for (int i = 0; i < 40; ++i) {
    const fit_report r = fit(sample(discrete_gamma::paper(), 2000, g));
    gamma += r.chosen() == fitted_law::gamma;
    CHECK(r.chosen() != fitted_law::bernoulli);
    CHECK(r.bernoulli.gof.p_value < 1e-6);
  }
  CHECK(gamma >= 33);
  const empirical table({0.0, 0.2, 0.6, 0.2});
  const fit_report t = fit(sample(table, 2000, g));
  CHECK(t.chosen() != fitted_law::bernoulli);
  CHECK(t.bernoulli.gof.p_value < 1e-6);
}

TEST_CASE("fit: a nearly periodic channel fits without throwing, and its string reads back") {
  // 18 intervals of 10 steps and one of 9 (a 5 Hz sensor at 50 Hz, one reading early): the Gamma search
  // steps to (shape, scale) whose mass lies beyond the cap, where the conditioned law does not exist.
  std::vector<int> intervals(18, 10);
  intervals.insert(intervals.begin() + 7, 9);
  const auto f = lans::renewal::fit(intervals);
  for (const auto* g : {&f.gamma_capped, &f.gamma_conditioned}) {
    REQUIRE(g->applicable);
    CHECK(std::isfinite(g->log_likelihood));
    CHECK(g->law.has_value());
  }
  const auto p = lans::renewal::from_string(lans::renewal::to_spec(f));
  CHECK(p.rate() == doctest::Approx(19.0 / (18 * 10 + 9)).epsilon(1e-12));
}
