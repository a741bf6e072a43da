// Test-only helpers: central finite differences against analytic gradients, in double.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace lans_test {

// Relative error with a floor on the denominator: a gradient entry of size below `floor` is
// judged by its absolute error, since its relative error is dominated by the FD rounding noise.
inline double rel_err(double a, double n, double floor = 1e-4) {
  return std::abs(a - n) / std::max({std::abs(a), std::abs(n), floor});
}

// Max relative error over all entries of x: loss() must read x (by reference) and return a scalar.
// Five-point stencil (truncation O(h^4)): with h = 1e-4 both truncation and rounding stay far below
// 1e-6 relative, and the step is small enough not to cross ReLU kinks at the tests' fixed seeds.
template <class Vec, class Grad, class Loss>
double fd_max_rel_err(Vec& x, const Grad& analytic, Loss&& loss, double h = 1e-4) {
  double worst = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double x0 = x(i);
    auto at = [&](double v) {
      x(i) = v;
      return static_cast<double>(loss());
    };
    const double num = (-at(x0 + 2 * h) + 8 * at(x0 + h) - 8 * at(x0 - h) + at(x0 - 2 * h)) / (12 * h);
    x(i) = x0;
    worst = std::max(worst, rel_err(analytic(i), num));
  }
  return worst;
}

// Small sizes so that every parameter can be perturbed.
struct tiny_spec {
  static constexpr int embed = 3, gru_hidden = 4, mlp_hidden = 5, mlp_layers = 2;
};

// B = 3 sequences of L = 4 steps: sequence 1 padded after step 1, sequence 2 padded at step 2 only.
inline Eigen::Array<double, 1, Eigen::Dynamic> test_mask(Eigen::Index L = 4, Eigen::Index B = 3) {
  Eigen::Array<double, 1, Eigen::Dynamic> m = Eigen::Array<double, 1, Eigen::Dynamic>::Ones(L * B);
  for (Eigen::Index t = 2; t < L; ++t) m(t * B + 1) = 0;
  if (L > 2 && B > 2) m(2 * B + 2) = 0;
  return m;
}

}  // namespace lans_test
