// The thinned table (the plain exact recursion) and the stationary scans (plain inverse CDFs, without
// checks), the reference of the bit-identity tests: learning curves depend on these values and draws.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "lans/core/random.hpp"
#include "lans/renewal/stationary.hpp"

namespace lans_test {

// The exact O(K²) recursion up to a tail below 1e-15, with no work budget: what thinned<R> must give
// to the last bit wherever it stays within exact_work.
template <class R>
std::vector<double> legacy_thinned_pmf(const R& inner, double keep) {
  constexpr double tail = 1e-15;
  constexpr std::size_t max_len = std::size_t{1} << 20;
  std::vector<double> g;
  for (int k = 1; g.size() < max_len; ++k) {
    g.push_back(inner.pmf(k));
    const int bound = inner.max_interval();
    if ((bound > 0 && k >= bound) || (bound == 0 && inner.survival(k) < tail)) break;
  }
  std::vector<double> f;
  double remaining = 1.0;
  for (std::size_t k = 1; k <= max_len; ++k) {
    double v = k <= g.size() ? keep * g[k - 1] : 0.0;
    const std::size_t jmax = std::min(k - 1, g.size());
    double conv = 0.0;
    for (std::size_t j = 1; j <= jmax; ++j) conv += g[j - 1] * f[k - j - 1];
    v += (1.0 - keep) * conv;
    f.push_back(v);
    remaining -= v;
    if (remaining < tail) break;
  }
  return f;
}

// sample_stationary_phase's two scans, without its checks on the law.
template <class R, class G>
lans::renewal::stationary_phase legacy_stationary_phase(const R& r, G& g) {
  const double lambda = r.rate();
  const double u = lans::random::uniform01(g);
  double acc = 0.0;
  int age = 0;
  constexpr int guard = 1 << 24;
  for (;; ++age) {
    acc += lambda * r.survival(age);
    if (u < acc || age >= guard) break;
  }
  const double alive = r.survival(age);
  const double v = lans::random::uniform01(g) * alive;
  double acc2 = 0.0;
  int residual = 1;
  for (;; ++residual) {
    acc2 += r.pmf(age + residual);
    if (v < acc2 || residual >= guard) break;
  }
  return {age, residual};
}

}  // namespace lans_test
