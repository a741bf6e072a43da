/// @file nelder_mead.hpp
/// @brief Derivative-free minimiser (Nelder–Mead simplex) for the maximum-likelihood fits of fit.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace lans::renewal::detail {

/// Result of `nelder_mead`.
template <std::size_t N>
struct nm_result {
  std::array<double, N> x{};
  double f = 0.0;
  int iterations = 0;
  bool converged = false;
};

/// Minimises f over R^N from x0 with the standard coefficients (reflection 1, expansion 2, contraction
/// 1/2, shrink 1/2), initial simplex x0 + step·e_i. Stops when the simplex's spread of values is below
/// `ftol`·(|f_best| + ftol) and its diameter below `xtol`, or after `max_iterations`. f may return +inf
/// outside its domain; the simplex then shrinks away from it.
template <std::size_t N, class F>
[[nodiscard]] nm_result<N> nelder_mead(F&& f, std::array<double, N> x0, double step,
                                       int max_iterations = 5000, double ftol = 1e-13, double xtol = 1e-9) {
  using point = std::array<double, N>;
  std::array<point, N + 1> p;
  std::array<double, N + 1> v;
  p[0] = x0;
  for (std::size_t i = 0; i < N; ++i) {
    p[i + 1] = x0;
    p[i + 1][i] += step;
  }
  for (std::size_t i = 0; i <= N; ++i) v[i] = f(p[i]);
  auto along = [](const point& from, const point& to, double t) {
    point r;
    for (std::size_t j = 0; j < N; ++j) r[j] = from[j] + t * (to[j] - from[j]);
    return r;
  };
  nm_result<N> out;
  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    std::array<std::size_t, N + 1> order;
    for (std::size_t i = 0; i <= N; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    const std::size_t best = order[0], worst = order[N], second = order[N - 1];
    double diameter = 0.0;
    for (std::size_t i = 1; i <= N; ++i)
      for (std::size_t j = 0; j < N; ++j)
        diameter = std::max(diameter, std::abs(p[order[i]][j] - p[best][j]));
    if (std::isfinite(v[worst]) && v[worst] - v[best] <= ftol * (std::abs(v[best]) + ftol) &&
        diameter <= xtol) {
      out.converged = true;
      break;
    }
    point centroid{};
    for (std::size_t i = 0; i <= N; ++i) {
      if (i == worst) continue;
      for (std::size_t j = 0; j < N; ++j) centroid[j] += p[i][j] / static_cast<double>(N);
    }
    const point reflected = along(centroid, p[worst], -1.0);
    const double fr = f(reflected);
    if (fr < v[best]) {
      const point expanded = along(centroid, p[worst], -2.0);
      const double fe = f(expanded);
      if (fe < fr) {
        p[worst] = expanded;
        v[worst] = fe;
      } else {
        p[worst] = reflected;
        v[worst] = fr;
      }
      continue;
    }
    if (fr < v[second]) {
      p[worst] = reflected;
      v[worst] = fr;
      continue;
    }
    // Contraction: outside when the reflection improved on the worst point, inside otherwise.
    const bool outside = fr < v[worst];
    const point contracted = along(centroid, outside ? reflected : p[worst], 0.5);
    const double fc = f(contracted);
    if (fc < (outside ? fr : v[worst])) {
      p[worst] = contracted;
      v[worst] = fc;
      continue;
    }
    for (std::size_t i = 0; i <= N; ++i) {
      if (i == best) continue;
      p[i] = along(p[best], p[i], 0.5);
      v[i] = f(p[i]);
    }
  }
  const std::size_t best = static_cast<std::size_t>(std::min_element(v.begin(), v.end()) - v.begin());
  out.x = p[best];
  out.f = v[best];
  return out;
}

}  // namespace lans::renewal::detail
