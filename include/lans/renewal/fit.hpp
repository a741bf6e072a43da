/// @file fit.hpp
/// @brief A channel's renewal law fitted from its intervals: the empirical table and the paper's discrete
/// Gamma by maximum likelihood, with goodness of fit, λ with its interval and a renewal check.
///
/// Intervals are in control steps (`lans/logs/sensor_log.hpp` turns a log into them). docs/sensor-logs.md
/// states what each statistic assumes.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/detail/incomplete_gamma.hpp"
#include "lans/renewal/detail/nelder_mead.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/empirical.hpp"

namespace lans::renewal {

/// @brief A Pearson chi-square test: statistic, degrees of freedom and p-value (when it can be computed).
struct goodness_of_fit {
  bool available = false;                                       ///< false: too few bins (see `note`)
  double statistic = std::numeric_limits<double>::quiet_NaN();  ///< Σ (observed − expected)² / expected
  int df = 0;                                                   ///< degrees of freedom
  double p_value = std::numeric_limits<double>::quiet_NaN();    ///< P(χ²_df ≥ statistic)
  int bins = 0;                                                 ///< bins after merging to expected ≥ 5
  std::string note;                                             ///< why it is unavailable, if it is
};

/// @brief The empirical law of the intervals: P(Δ = k) = count(k)/n for k = 1 … max interval.
struct empirical_fit {
  /// The frequency table count(k)/n as a renewal process, each value between two observed ones that
  /// was never observed given 1/(2n) taken from its neighbours without moving the mean (so λ is the
  /// sample's, and the table has no hole inside its support).
  empirical law{std::vector<double>{1.0}};
  double log_likelihood = 0.0;  ///< Σ_k count(k) log p(k) of that table
  int parameters = 0;           ///< distinct interval values − 1 (the free probabilities)
  double aic = 0.0;             ///< 2·parameters − 2·log_likelihood
  /// @brief First half of the intervals against the second (2 × bins homogeneity test, df = bins − 1):
  /// whether the table measured on one part of the log describes the other.
  goodness_of_fit gof;
};

/// @brief The paper's discrete Gamma (Δ = 1 + N, N = ceil(X) truncated at `cap`) fitted by maximum
/// likelihood over shape and scale, cap = largest interval − 1.
struct gamma_fit {
  truncation mode = truncation::cap;  ///< capped (the paper's) or conditioned
  bool applicable = false;            ///< false: see `reason`; the other fields are then unset
  std::string reason;                 ///< why the family cannot describe the intervals
  double shape = std::numeric_limits<double>::quiet_NaN();  ///< maximum-likelihood shape k
  double scale = std::numeric_limits<double>::quiet_NaN();  ///< maximum-likelihood scale θ
  int cap = 0;                                              ///< largest null run (largest interval − 1)
  double shape_se =
      std::numeric_limits<double>::quiet_NaN();  ///< from the observed information; NaN if singular
  double scale_se =
      std::numeric_limits<double>::quiet_NaN();  ///< from the observed information; NaN if singular
  bool identifiable = false;  ///< false when cap < 3: fewer free probabilities than parameters
  bool converged = false;     ///< the simplex converged inside the parameter bounds
  std::string note;           ///< caveats (identifiability, boundary)
  double log_likelihood = -std::numeric_limits<double>::infinity();  ///< at the maximum
  int parameters = 2;                                                ///< shape and scale
  double aic = std::numeric_limits<double>::infinity();              ///< 2·parameters − 2·log_likelihood
  goodness_of_fit gof;  ///< Pearson chi-square on the support 2 … cap + 1, df = bins − 1 − 2
  std::optional<discrete_gamma> law;  ///< the fitted process, when applicable
};

/// @brief A channel read with probability p at every step (`bernoulli(p)`): geometric intervals,
/// P(Δ = k) = (1 − p)^{k−1} p on k ≥ 1, one parameter, p̂ = 1/μ̂ (its interval is λ's).
struct bernoulli_fit {
  double p = std::numeric_limits<double>::quiet_NaN();               ///< maximum-likelihood p
  double log_likelihood = -std::numeric_limits<double>::infinity();  ///< at p̂
  int parameters = 1;                                                ///< p
  double aic = std::numeric_limits<double>::infinity();              ///< 2·parameters − 2·log_likelihood
  /// @brief Pearson chi-square on 1 … max − 1 and the tail Δ ≥ max, df = bins − 1 − 1.
  goodness_of_fit gof;
};

/// @brief The candidate laws of `fit`, simplest first.
enum class fitted_law {
  periodic,   ///< every interval the same K (the empirical table with 0 free parameters)
  bernoulli,  ///< geometric intervals, 1 parameter
  gamma,      ///< the better applicable discrete Gamma, 2 parameters
  empirical,  ///< the frequency table, distinct values − 1 parameters
};

/// @brief A candidate law is preferred to a better-scoring one with more parameters when its AIC is
/// within this margin of the lowest (Burnham and Anderson's rule: such laws are not told apart by the
/// data, and the simpler one extrapolates better, e.g. to intervals longer than any observed).
inline constexpr double aic_margin = 2.0;

/// @brief The largest interval, in steps, up to which `fit` fits the discrete Gamma (its cost grows with
/// the cap); longer intervals leave the Gamma not applicable, with the reason.
inline constexpr int max_gamma_interval = 4'096;

/// @brief A rate with its standard error and confidence interval.
struct rate_estimate {
  double value = 0.0;  ///< point estimate
  double se = 0.0;     ///< standard error (delta method)
  double low = 0.0;    ///< lower end of the interval
  double high = 0.0;   ///< upper end of the interval
};

/// @brief Lag-1 autocorrelation of the intervals, the check that they are independent (renewal).
struct renewal_check {
  bool available = false;                                  ///< false below 3 intervals
  double lag1 = std::numeric_limits<double>::quiet_NaN();  ///< r₁ (0 when all intervals are equal)
  double se = std::numeric_limits<double>::quiet_NaN();    ///< 1/√n, its standard error under independence
  bool flagged = false;  ///< |r₁| > 3·se: the intervals are not independent
};

/// @brief Options of `fit`.
struct fit_options {
  double z = 1.959963984540054;  ///< normal quantile of the intervals (1.96: 95%)
  double min_expected = 5.0;     ///< chi-square bins are merged until each expects at least this
  bool fit_gamma = true;         ///< false: skip the discrete Gamma (faster)
};

/// @brief Everything `fit` measures about one channel's intervals.
struct fit_report {
  std::size_t n = 0;            ///< number of intervals
  double mean_interval = 0;     ///< μ̂, in steps
  double variance = 0;          ///< sample variance (n − 1)
  int max_interval = 0;         ///< largest interval
  std::vector<long> counts;     ///< counts[k − 1] = number of intervals equal to k
  empirical_fit empirical;      ///< the table
  bernoulli_fit bernoulli;      ///< geometric intervals
  gamma_fit gamma_capped;       ///< discrete Gamma, capped (the paper's)
  gamma_fit gamma_conditioned;  ///< discrete Gamma, conditioned on X < cap
  rate_estimate rate;           ///< λ̂ = 1/μ̂ with its interval
  renewal_check renewal;        ///< lag-1 autocorrelation

  /// @brief The law `to_spec` writes by default: the lowest AIC among periodic (when every interval is
  /// equal), Bernoulli, the better applicable Gamma and the empirical table, except that a law with fewer
  /// parameters whose AIC is within `aic_margin` of the lowest is preferred (the fewest parameters, then
  /// the lower AIC).
  [[nodiscard]] fitted_law chosen() const noexcept;

  /// @brief The applicable Gamma fit with the higher likelihood, or nullptr when neither applies.
  [[nodiscard]] const gamma_fit* best_gamma() const noexcept {
    const gamma_fit* best = nullptr;
    for (const gamma_fit* g : {&gamma_capped, &gamma_conditioned})
      if (g->applicable && (best == nullptr || g->log_likelihood > best->log_likelihood)) best = g;
    return best;
  }
};

inline fitted_law fit_report::chosen() const noexcept {
  if (empirical.parameters == 0) return fitted_law::periodic;
  struct candidate {
    fitted_law law;
    int parameters;
    double aic;
  };
  std::array<candidate, 3> c{{{fitted_law::bernoulli, bernoulli.parameters, bernoulli.aic},
                              {fitted_law::gamma, 2, std::numeric_limits<double>::infinity()},
                              {fitted_law::empirical, empirical.parameters, empirical.aic}}};
  if (const gamma_fit* g = best_gamma()) c[1].aic = g->aic;
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& k : c) lowest = std::min(lowest, k.aic);
  const candidate* pick = nullptr;
  for (const auto& k : c) {
    if (!(k.aic <= lowest + aic_margin)) continue;
    if (pick == nullptr || k.parameters < pick->parameters ||
        (k.parameters == pick->parameters && k.aic < pick->aic))
      pick = &k;
  }
  return pick != nullptr ? pick->law : fitted_law::empirical;
}

namespace detail {

// Gives each interval value that lies between two observed ones but was never observed (a hole of the
// frequency table) half an observation's mass, 1/(2n), taken from its nearest observed neighbours a < h
// < b in the proportions (b − h, h − a)/(b − a), which keep the total and the mean: the rate stays the
// sample's. A hole is sampling noise under any law with connected support, and a table with one can
// never draw that interval. When neighbours are thin, every hole's mass is scaled down so that no
// observed value gives more than half its own.
inline void fill_interior_holes(std::vector<double>& pmf, double n) {
  std::vector<std::size_t> seen;
  for (std::size_t k = 0; k < pmf.size(); ++k)
    if (pmf[k] > 0.0) seen.push_back(k);
  const double m = 0.5 / n;
  std::vector<double> draw(pmf.size(), 0.0);
  for (std::size_t j = 1; j < seen.size(); ++j) {
    const std::size_t a = seen[j - 1], b = seen[j];
    for (std::size_t h = a + 1; h < b; ++h) {
      draw[a] += m * static_cast<double>(b - h) / static_cast<double>(b - a);
      draw[b] += m * static_cast<double>(h - a) / static_cast<double>(b - a);
    }
  }
  double scale = 1.0;
  for (const std::size_t k : seen)
    if (draw[k] > 0.0) scale = std::min(scale, 0.5 * pmf[k] / draw[k]);
  for (std::size_t j = 1; j < seen.size(); ++j) {
    const std::size_t a = seen[j - 1], b = seen[j];
    for (std::size_t h = a + 1; h < b; ++h) {
      const double mass = scale * m;
      pmf[h] += mass;
      pmf[a] -= mass * static_cast<double>(b - h) / static_cast<double>(b - a);
      pmf[b] -= mass * static_cast<double>(h - a) / static_cast<double>(b - a);
    }
  }
}

// Chi-square upper tail P(χ²_df ≥ x) = Q(df/2, x/2).
[[nodiscard]] inline double chi_square_sf(double x, int df) {
  if (!(x > 0.0)) return 1.0;
  return std::max(0.0, 1.0 - regularized_gamma_p(0.5 * df, 0.5 * x));
}

// Adjacent bins merged left to right until each expects ≥ min_expected; a short last bin joins the one
// before it. Returns the bin index of every cell.
[[nodiscard]] inline std::vector<int> merge_bins(const std::vector<double>& expected, double min_expected,
                                                 int& bins) {
  std::vector<int> bin(expected.size(), 0);
  bins = 0;
  double acc = 0.0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    bin[i] = bins;
    acc += expected[i];
    if (acc >= min_expected) {
      ++bins;
      acc = 0.0;
    }
  }
  if (acc > 0.0 || bins == 0) {
    if (bins == 0) {
      bins = 1;
    } else {
      for (auto& b : bin)
        if (b == bins) b = bins - 1;
    }
  }
  return bin;
}

// Pearson's chi-square of `observed` against `expected` cells, merged to expected ≥ min_expected, with
// df = bins − 1 − `fitted` (the law's parameters estimated from the same counts); `what` names them.
[[nodiscard]] inline goodness_of_fit pearson(const std::vector<double>& expected,
                                             const std::vector<double>& observed, int fitted,
                                             const char* what, double min_expected) {
  goodness_of_fit g;
  const std::vector<int> bin = merge_bins(expected, min_expected, g.bins);
  std::vector<double> e(static_cast<std::size_t>(g.bins), 0.0), o(e);
  for (std::size_t i = 0; i < bin.size(); ++i) {
    e[static_cast<std::size_t>(bin[i])] += expected[i];
    o[static_cast<std::size_t>(bin[i])] += observed[i];
  }
  g.df = g.bins - 1 - fitted;
  if (g.df < 1) {
    g.note = std::to_string(g.bins) +
             " bin(s) after merging to expected >= " + lans::detail::format_value(min_expected) +
             ": no degrees of freedom left for " + what;
    g.df = 0;
    return g;
  }
  g.statistic = 0.0;
  for (std::size_t b = 0; b < e.size(); ++b) g.statistic += (o[b] - e[b]) * (o[b] - e[b]) / e[b];
  g.p_value = chi_square_sf(g.statistic, g.df);
  g.available = true;
  return g;
}

// Geometric intervals with parameter p against the counts: cells 1 … max − 1 and the tail Δ ≥ max.
[[nodiscard]] inline goodness_of_fit geometric_gof(const std::vector<long>& counts, double p, double n,
                                                   double min_expected) {
  std::vector<double> expected, observed;
  const int max = static_cast<int>(counts.size());
  for (int k = 1; k < max; ++k) {
    expected.push_back(n * p * std::pow(1.0 - p, k - 1));
    observed.push_back(static_cast<double>(counts[static_cast<std::size_t>(k - 1)]));
  }
  expected.push_back(n * std::pow(1.0 - p, max - 1));
  observed.push_back(static_cast<double>(counts.back()));
  return pearson(expected, observed, 1, "the fitted p", min_expected);
}

[[nodiscard]] inline goodness_of_fit gamma_gof(const std::vector<long>& counts, const discrete_gamma& law,
                                               double n, double min_expected) {
  // Cells are the support 2 … cap + 1 (counts[k − 1] holds interval k).
  std::vector<double> expected, observed;
  for (int k = 2; k <= law.max_interval(); ++k) {
    expected.push_back(n * law.pmf(k));
    observed.push_back(static_cast<double>(counts[static_cast<std::size_t>(k - 1)]));
  }
  return pearson(expected, observed, 2, "the 2 fitted parameters", min_expected);
}

[[nodiscard]] inline goodness_of_fit halves_gof(std::span<const int> x, int max_interval,
                                                double min_expected) {
  const std::size_t na = x.size() / 2, nb = x.size() - na;
  std::vector<double> a(static_cast<std::size_t>(max_interval), 0.0), b(a), pooled(a);
  for (std::size_t i = 0; i < x.size(); ++i) (i < na ? a : b)[static_cast<std::size_t>(x[i] - 1)] += 1.0;
  for (std::size_t k = 0; k < a.size(); ++k) pooled[k] = a[k] + b[k];
  // The smaller half's expected count decides the merging (both must reach min_expected).
  const double smaller = static_cast<double>(std::min(na, nb)) / static_cast<double>(x.size());
  std::vector<double> expected_small(pooled.size());
  for (std::size_t k = 0; k < pooled.size(); ++k) expected_small[k] = pooled[k] * smaller;
  goodness_of_fit g;
  const std::vector<int> bin = merge_bins(expected_small, min_expected, g.bins);
  if (g.bins < 2) {
    g.note = "one bin after merging to expected >= " + lans::detail::format_value(min_expected) +
             " in each half: nothing to compare";
    return g;
  }
  std::vector<double> ba(static_cast<std::size_t>(g.bins), 0.0), bb(ba), bp(ba);
  for (std::size_t k = 0; k < bin.size(); ++k) {
    const auto j = static_cast<std::size_t>(bin[k]);
    ba[j] += a[k];
    bb[j] += b[k];
    bp[j] += pooled[k];
  }
  const double n = static_cast<double>(x.size());
  g.statistic = 0.0;
  for (std::size_t j = 0; j < bp.size(); ++j) {
    const double ea = bp[j] * static_cast<double>(na) / n, eb = bp[j] * static_cast<double>(nb) / n;
    g.statistic += (ba[j] - ea) * (ba[j] - ea) / ea + (bb[j] - eb) * (bb[j] - eb) / eb;
  }
  g.df = g.bins - 1;
  g.p_value = chi_square_sf(g.statistic, g.df);
  g.available = true;
  return g;
}

[[nodiscard]] inline double gamma_log_likelihood(const std::vector<long>& counts, double shape, double scale,
                                                 int cap, truncation mode) {
  if (!(shape > 0.0) || !(scale > 0.0) || !std::isfinite(shape) || !std::isfinite(scale))
    return -std::numeric_limits<double>::infinity();
  std::optional<discrete_gamma> made;
  try {
    made.emplace(shape, scale, cap, mode);
  } catch (const std::invalid_argument&) {
    // Conditioning on X < cap needs P(X < cap) > 0: a point where it underflows (a Gamma of large shape
    // whose mass lies beyond the cap, which the search can step to) has no law, so no likelihood.
    return -std::numeric_limits<double>::infinity();
  }
  const discrete_gamma& law = *made;
  double ll = 0.0;
  for (int k = 2; k <= cap + 1; ++k) {
    const long c = counts[static_cast<std::size_t>(k - 1)];
    if (c == 0) continue;
    const double p = law.pmf(k);
    if (!(p > 0.0)) return -std::numeric_limits<double>::infinity();
    ll += static_cast<double>(c) * std::log(p);
  }
  return ll;
}

[[nodiscard]] inline gamma_fit fit_gamma(const std::vector<long>& counts, double n, double mean, double var,
                                         truncation mode, double min_expected) {
  gamma_fit g;
  g.mode = mode;
  const int max_interval = static_cast<int>(counts.size());
  if (counts[0] > 0) {
    g.reason =
        std::to_string(counts[0]) +
        " interval(s) of 1 step (read at consecutive steps): the discrete Gamma has Δ = 1 + ceil(X) >= 2";
    return g;
  }
  // Each likelihood evaluation builds the law's table up to the cap, so the search costs cap × its
  // evaluations: beyond this many steps the family is not fitted (a period near the sensors' rates gives
  // intervals of a few to a few hundred steps).
  if (max_interval > max_gamma_interval) {
    g.reason =
        "the largest interval is " + std::to_string(max_interval) + " steps, more than the " +
        std::to_string(max_gamma_interval) +
        " the discrete Gamma is fitted up to (a period near the sensors' rates gives shorter intervals)";
    return g;
  }
  int distinct = 0;
  for (long c : counts) distinct += c > 0;
  if (distinct == 1) {
    g.reason = "every interval is " + std::to_string(max_interval) +
               " (a periodic channel): no (shape, scale) maximises the likelihood of a one-point law";
    return g;
  }
  g.applicable = true;
  g.cap = max_interval - 1;
  g.identifiable = g.cap >= 3;
  // Parameters on the log scale (positivity for free), bounded so that a likelihood increasing towards a
  // boundary stops instead of running off.
  constexpr double bound = 18.0;
  auto objective = [&](const std::array<double, 2>& p) {
    if (std::abs(p[0]) > bound || std::abs(p[1]) > bound) return std::numeric_limits<double>::infinity();
    const double ll = gamma_log_likelihood(counts, std::exp(p[0]), std::exp(p[1]), g.cap, mode);
    return std::isfinite(ll) ? -ll : std::numeric_limits<double>::infinity();
  };
  // Starts: the moments of the continuous X ≈ N − 1/2 (Sheppard's correction on the variance) and the
  // paper's Gamma(1, 1); each result restarted once, since a simplex can stall on a ridge.
  const double mx = std::max(0.05, mean - 1.5), vx = std::max(0.05, var - 1.0 / 12.0);
  std::vector<std::array<double, 2>> starts = {{std::log(mx * mx / vx), std::log(vx / mx)}, {0.0, 0.0}};
  detail::nm_result<2> best;
  best.f = std::numeric_limits<double>::infinity();
  for (const auto& s : starts) {
    auto r = detail::nelder_mead(objective, s, 0.5);
    auto again = detail::nelder_mead(objective, r.x, 0.1);
    again.iterations += r.iterations;
    if (again.f < best.f) best = again;
  }
  g.shape = std::exp(best.x[0]);
  g.scale = std::exp(best.x[1]);
  g.log_likelihood = -best.f;
  const bool at_bound = std::abs(best.x[0]) > bound - 0.5 || std::abs(best.x[1]) > bound - 0.5;
  g.converged = best.converged && !at_bound;
  if (!g.identifiable)
    g.note =
        "cap " + std::to_string(g.cap) +
        " < 3: fewer free probabilities than parameters, (shape, scale) lie on a ridge of equal likelihood";
  if (at_bound) g.note += std::string(g.note.empty() ? "" : "; ") + "maximum at the parameter bound";
  g.aic = 2.0 * g.parameters - 2.0 * g.log_likelihood;
  g.law.emplace(g.shape, g.scale, g.cap, mode);
  g.gof = gamma_gof(counts, *g.law, n, min_expected);
  // Standard errors from the observed information: central second differences of −ℓ in (k, θ).
  if (g.identifiable) {
    const double hs = 1e-4 * g.shape, ht = 1e-4 * g.scale;
    auto nll = [&](double a, double s) { return -gamma_log_likelihood(counts, a, s, g.cap, mode); };
    const double f0 = nll(g.shape, g.scale);
    const double haa = (nll(g.shape + hs, g.scale) - 2 * f0 + nll(g.shape - hs, g.scale)) / (hs * hs);
    const double hbb = (nll(g.shape, g.scale + ht) - 2 * f0 + nll(g.shape, g.scale - ht)) / (ht * ht);
    const double hab = (nll(g.shape + hs, g.scale + ht) - nll(g.shape + hs, g.scale - ht) -
                        nll(g.shape - hs, g.scale + ht) + nll(g.shape - hs, g.scale - ht)) /
                       (4 * hs * ht);
    const double det = haa * hbb - hab * hab;
    if (haa > 0 && det > 0 && std::isfinite(det)) {
      g.shape_se = std::sqrt(hbb / det);
      g.scale_se = std::sqrt(haa / det);
    }
  }
  return g;
}

}  // namespace detail

/// @brief Fits a renewal law to `intervals` (control steps, each ≥ 1; in the order they occurred).
///
/// The cap of the discrete Gamma is the largest interval − 1: it is the maximum-likelihood cap in both
/// modes (a smaller one gives an observed interval probability 0, a larger one moves mass to intervals
/// never seen), and it is what the empirical table's support is too, so it is not counted as a
/// parameter. Throws `std::invalid_argument` for fewer than 2 intervals or an interval below 1.
[[nodiscard]] inline fit_report fit(std::span<const int> intervals, fit_options options = {}) {
  constexpr const char* where = "lans::renewal::fit";
  if (intervals.size() < 2)
    throw_invalid(where, "number of intervals", intervals.size(), "must be at least 2");
  if (!(options.z > 0.0)) throw_invalid(where, "options.z", options.z, "must be positive");
  fit_report r;
  r.n = intervals.size();
  const double n = static_cast<double>(r.n);
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    if (intervals[i] < 1)
      throw_invalid(where, "intervals[" + std::to_string(i) + "]", intervals[i], "must be at least 1");
    r.max_interval = std::max(r.max_interval, intervals[i]);
  }
  r.counts.assign(static_cast<std::size_t>(r.max_interval), 0);
  double sum = 0.0;
  for (int x : intervals) {
    ++r.counts[static_cast<std::size_t>(x - 1)];
    sum += x;
  }
  r.mean_interval = sum / n;
  double ss = 0.0;
  for (int x : intervals) ss += (x - r.mean_interval) * (x - r.mean_interval);
  r.variance = ss / (n - 1.0);

  // The empirical table: the frequencies (the saturated maximum-likelihood law), its interior holes
  // filled without moving the mean; the likelihood is the filled table's, the one to_spec writes.
  std::vector<double> pmf(r.counts.size());
  int distinct = 0;
  for (std::size_t k = 0; k < r.counts.size(); ++k) {
    pmf[k] = static_cast<double>(r.counts[k]) / n;
    distinct += r.counts[k] > 0;
  }
  detail::fill_interior_holes(pmf, n);
  double ll = 0.0;
  for (std::size_t k = 0; k < r.counts.size(); ++k)
    if (r.counts[k] > 0) ll += static_cast<double>(r.counts[k]) * std::log(pmf[k]);
  r.empirical.law = empirical(std::move(pmf));
  r.empirical.log_likelihood = ll;
  r.empirical.parameters = distinct - 1;
  r.empirical.aic = 2.0 * r.empirical.parameters - 2.0 * ll;
  r.empirical.gof = detail::halves_gof(intervals, r.max_interval, options.min_expected);

  // Bernoulli: ℓ(p) = n log p + (Σx − n) log(1 − p), maximised at p = n / Σx = 1/μ̂.
  r.bernoulli.p = 1.0 / r.mean_interval;
  r.bernoulli.log_likelihood =
      n * std::log(r.bernoulli.p) + (sum > n ? (sum - n) * std::log1p(-r.bernoulli.p) : 0.0);
  r.bernoulli.aic = 2.0 * r.bernoulli.parameters - 2.0 * r.bernoulli.log_likelihood;
  r.bernoulli.gof = detail::geometric_gof(r.counts, r.bernoulli.p, n, options.min_expected);

  if (options.fit_gamma) {
    r.gamma_capped =
        detail::fit_gamma(r.counts, n, r.mean_interval, r.variance, truncation::cap, options.min_expected);
    r.gamma_conditioned = detail::fit_gamma(r.counts, n, r.mean_interval, r.variance, truncation::condition,
                                            options.min_expected);
  } else {
    r.gamma_capped.reason = r.gamma_conditioned.reason = "not fitted (fit_options::fit_gamma = false)";
    r.gamma_conditioned.mode = truncation::condition;
  }

  // λ = 1/μ: the interval of μ (CLT for i.i.d. intervals) mapped through 1/μ, which keeps the coverage
  // of μ's interval exactly and respects λ ≤ 1; the standard error is the delta method's.
  const double se_mean = std::sqrt(r.variance / n);
  r.rate.value = 1.0 / r.mean_interval;
  r.rate.se = se_mean / (r.mean_interval * r.mean_interval);
  r.rate.low = 1.0 / (r.mean_interval + options.z * se_mean);
  r.rate.high = 1.0 / std::max(1.0, r.mean_interval - options.z * se_mean);

  if (r.n >= 3) {
    r.renewal.available = true;
    r.renewal.se = 1.0 / std::sqrt(n);
    double num = 0.0;
    for (std::size_t i = 0; i + 1 < intervals.size(); ++i)
      num += (intervals[i] - r.mean_interval) * (intervals[i + 1] - r.mean_interval);
    r.renewal.lag1 = ss > 0.0 ? num / ss : 0.0;
    r.renewal.flagged = std::abs(r.renewal.lag1) > 3.0 * r.renewal.se;
  }
  return r;
}

/// @brief ω = (1/n) Σ λ_i of independent channels: standard error √(Σ se_i²)/n, interval ω ± z·se
/// clipped to [0, 1]. Throws `std::invalid_argument` for no channels.
[[nodiscard]] inline rate_estimate omega_of(std::span<const rate_estimate> rates,
                                            double z = 1.959963984540054) {
  if (rates.empty()) throw_invalid("lans::renewal::omega_of", "number of channels", 0, "must be at least 1");
  rate_estimate w;
  double var = 0.0;
  for (const auto& r : rates) {
    w.value += r.value;
    var += r.se * r.se;
  }
  const double c = static_cast<double>(rates.size());
  w.value /= c;
  w.se = std::sqrt(var) / c;
  w.low = std::max(0.0, w.value - z * w.se);
  w.high = std::min(1.0, w.value + z * w.se);
  return w;
}

/// @brief Which law `to_spec` writes.
enum class law_choice {
  best,       ///< `fit_report::chosen()`: the lowest AIC, a simpler law within `aic_margin` preferred
  empirical,  ///< the empirical table
  gamma,      ///< the better applicable Gamma fit (throws when neither applies)
  bernoulli,  ///< Bernoulli(p̂), geometric intervals
};

/// @brief The fitted law as a `from_string` spec: `bernoulli(p)`, `gamma(k,θ,cap)`,
/// `gamma_conditioned(k,θ,cap)`, `empirical(p1,…,pK)` or, for a channel whose intervals are all K,
/// `periodic(K)`. Numbers carry 17
/// significant digits, so the spec parses back to the same law. Throws `std::invalid_argument` for
/// `law_choice::gamma` when no Gamma fit applies.
[[nodiscard]] inline std::string to_spec(const fit_report& r, law_choice choice = law_choice::best) {
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  auto gamma_spec = [&](const gamma_fit& g) {
    return std::string(g.mode == truncation::cap ? "gamma(" : "gamma_conditioned(") + num(g.shape) + "," +
           num(g.scale) + "," + std::to_string(g.cap) + ")";
  };
  auto table_spec = [&] {
    if (r.empirical.parameters == 0) return "periodic(" + std::to_string(r.max_interval) + ")";
    std::string s = "empirical(";
    for (int k = 1; k <= r.max_interval; ++k) {
      if (k > 1) s += ',';
      s += num(r.empirical.law.pmf(k));  // appended, not `"," + num(…)`: GCC 12 warns falsely there
    }
    return s + ")";
  };
  const gamma_fit* g = r.best_gamma();
  switch (choice) {
    case law_choice::empirical:
      return table_spec();
    case law_choice::gamma:
      if (g == nullptr)
        throw std::invalid_argument("lans::renewal::to_spec: no discrete Gamma applies: " +
                                    r.gamma_capped.reason);
      return gamma_spec(*g);
    case law_choice::bernoulli:
      return "bernoulli(" + num(r.bernoulli.p) + ")";
    case law_choice::best:
      break;
  }
  switch (r.chosen()) {
    case fitted_law::bernoulli:
      return "bernoulli(" + num(r.bernoulli.p) + ")";
    case fitted_law::gamma:
      return gamma_spec(*g);
    case fitted_law::periodic:
    case fitted_law::empirical:
      break;
  }
  return table_spec();
}

}  // namespace lans::renewal
