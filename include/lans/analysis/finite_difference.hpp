/// @file finite_difference.hpp
/// @brief Central-difference Jacobians and Hessians of batched vector functions, evaluated in their own
/// scalar and combined in double.
///
/// A batched function maps an in x n matrix (one input per column) to an out x n matrix; all stencil
/// points are evaluated in chunks of at most `max_batch` columns. Steps are relative for large
/// coordinates: h_i = h · max(1, |x_i|). The perturbed coordinates x_i ± h_i are rounded to the
/// function's scalar and the differences use the steps actually taken, so float rounding of x_i ± h_i
/// does not bias the result.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lans/analysis/policy_eval.hpp"
#include "lans/core/error.hpp"

namespace lans::analysis {

/// @brief Default Hessian step ε^{1/4} of T (≈ 1.9e-2 for float, 1.2e-4 for double).
///
/// The central second difference has truncation error (h²/12) f'''' and rounding error ≈ 4 ε |f| / h²;
/// the two balance at h ≈ ε^{1/4}, where the total relative error is of order √ε (≈ 3e-4 for float).
template <class T>
[[nodiscard]] double default_hessian_step() {
  return std::pow(static_cast<double>(std::numeric_limits<T>::epsilon()), 0.25);
}

/// @brief Default Jacobian step ε^{1/3} of T (≈ 4.9e-3 for float, 6.1e-6 for double).
///
/// The central first difference has truncation error (h²/6) f''' and rounding error ≈ ε |f| / h.
template <class T>
[[nodiscard]] double default_jacobian_step() {
  return std::cbrt(static_cast<double>(std::numeric_limits<T>::epsilon()));
}

/// @brief Which coordinates to differentiate in and how many columns to evaluate per call.
struct fd_options {
  std::vector<index> coords;  ///< input coordinates to differentiate in, in order (empty: all)
  index max_batch = 4096;     ///< most columns passed to the function in one call
};

namespace detail {

// The coordinates of x that are differentiated, with their rounded forward/backward steps.
struct fd_stencil {
  std::vector<index> coords;
  std::vector<double> plus, minus;  // x_i⁺ = x_i + h_i and x_i⁻ = x_i − h_i, rounded to the scalar
  std::vector<double> fwd, bwd;     // a_i = x_i⁺ − x_i and b_i = x_i − x_i⁻, the steps actually taken
};

template <class Derived>
fd_stencil make_stencil(const Eigen::MatrixBase<Derived>& x, double h, const std::vector<index>& coords,
                        const char* where) {
  using T = typename Derived::Scalar;
  require_positive(where, "h", h);
  require_column(where, "x", x);
  fd_stencil s;
  if (coords.empty()) {
    for (index i = 0; i < x.rows(); ++i) s.coords.push_back(i);
  } else {
    s.coords = coords;
  }
  for (std::size_t a = 0; a < s.coords.size(); ++a) {
    const index i = s.coords[a];
    if (i < 0 || i >= x.rows()) {
      throw_invalid(where, "coords[" + std::to_string(a) + "]", i,
                    "must lie in [0, " + std::to_string(x.rows()) + ")");
    }
    for (std::size_t b = 0; b < a; ++b) {
      if (s.coords[b] == i) throw_invalid(where, "coords[" + std::to_string(a) + "]", i, "is repeated");
    }
    const double xi = static_cast<double>(x(i, 0));
    require_finite(where, "x[" + std::to_string(i) + "]", xi);
    const double hi = h * std::max(1.0, std::abs(xi));
    const double xp = static_cast<double>(static_cast<T>(xi + hi));
    const double xm = static_cast<double>(static_cast<T>(xi - hi));
    if (!(xp > xi && xm < xi)) {
      throw_invalid(where, "h", h,
                    "is below the resolution of the scalar type at x[" + std::to_string(i) + "]");
    }
    s.plus.push_back(xp);
    s.minus.push_back(xm);
    s.fwd.push_back(xp - xi);
    s.bwd.push_back(xi - xm);
  }
  return s;
}

}  // namespace detail

/// @brief Central-difference Jacobian (out x |coords|, double) of the batched function f at x.
///
/// Column a is (f(x + a_i e_i) − f(x − b_i e_i)) / (a_i + b_i), i = coords[a]: error O(h²).
/// @param f batched function, in x n -> out x n
/// @param x the point, one column
/// @param h relative step (h_i = h · max(1, |x_i|)), positive
/// @param opt coordinates and chunk size
template <class F, class Derived>
[[nodiscard]] Eigen::MatrixXd fd_jacobian(F&& f, const Eigen::MatrixBase<Derived>& x, double h,
                                          const fd_options& opt = {}) {
  using T = typename Derived::Scalar;
  constexpr const char* where = "lans::analysis::fd_jacobian";
  detail::check_max_batch(where, opt.max_batch);
  const detail::fd_stencil st = detail::make_stencil(x, h, opt.coords, where);
  const index k = static_cast<index>(st.coords.size());
  const nn::vector<T> x0 = x;
  nn::matrix<T> pts = x0.replicate(1, 2 * k);
  for (index a = 0; a < k; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    const index i = st.coords[ua];
    pts(i, 2 * a) = static_cast<T>(st.plus[ua]);
    pts(i, 2 * a + 1) = static_cast<T>(st.minus[ua]);
  }
  const nn::matrix<T> y = detail::evaluate_columns(f, pts, opt.max_batch, where);
  Eigen::MatrixXd jac(y.rows(), k);
  for (index a = 0; a < k; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    jac.col(a) = (y.col(2 * a).template cast<double>() - y.col(2 * a + 1).template cast<double>()) /
                 (st.fwd[ua] + st.bwd[ua]);
  }
  return jac;
}

/// @brief Central-difference Hessians of every output of f at x: element k is |coords| x |coords|.
///
/// Diagonal: the three-point second difference 2 [b f(x + a e_i) − (a + b) f(x) + a f(x − b e_i)] / (a b (a +
/// b)), off-diagonal: [f(++) − f(+−) − f(−+) + f(−−)] / ((a_i + b_i)(a_j + b_j)). Both are exact for
/// quadratics and have truncation error O(h²) for smooth f; 2 k² + 1 evaluations for k coordinates.
/// @param f batched function, in x n -> out x n
/// @param x the point, one column
/// @param h relative step (h_i = h · max(1, |x_i|)), positive
/// @param opt coordinates and chunk size
template <class F, class Derived>
[[nodiscard]] std::vector<Eigen::MatrixXd> fd_hessian(F&& f, const Eigen::MatrixBase<Derived>& x, double h,
                                                      const fd_options& opt = {}) {
  using T = typename Derived::Scalar;
  constexpr const char* where = "lans::analysis::fd_hessian";
  detail::check_max_batch(where, opt.max_batch);
  const detail::fd_stencil st = detail::make_stencil(x, h, opt.coords, where);
  const index k = static_cast<index>(st.coords.size());
  const nn::vector<T> x0 = x;
  // Columns: x; x + a_i e_i, x − b_i e_i for each i; then (++, +−, −+, −−) for each pair i < j.
  const index n_pts = 1 + 2 * k + 2 * k * (k - 1);
  nn::matrix<T> pts = x0.replicate(1, n_pts);
  std::vector<T> plus(static_cast<std::size_t>(k)), minus(static_cast<std::size_t>(k));
  for (index a = 0; a < k; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    plus[ua] = static_cast<T>(st.plus[ua]);
    minus[ua] = static_cast<T>(st.minus[ua]);
    pts(st.coords[ua], 1 + 2 * a) = plus[ua];
    pts(st.coords[ua], 2 + 2 * a) = minus[ua];
  }
  index col = 1 + 2 * k;
  for (index a = 0; a < k; ++a) {
    for (index b = a + 1; b < k; ++b) {
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      const index i = st.coords[ua], j = st.coords[ub];
      pts(i, col) = plus[ua], pts(j, col) = plus[ub];
      pts(i, col + 1) = plus[ua], pts(j, col + 1) = minus[ub];
      pts(i, col + 2) = minus[ua], pts(j, col + 2) = plus[ub];
      pts(i, col + 3) = minus[ua], pts(j, col + 3) = minus[ub];
      col += 4;
    }
  }
  const Eigen::MatrixXd y = detail::evaluate_columns(f, pts, opt.max_batch, where).template cast<double>();
  const index m = y.rows();
  std::vector<Eigen::MatrixXd> hess(static_cast<std::size_t>(m), Eigen::MatrixXd(k, k));
  for (index a = 0; a < k; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    const double fa = st.fwd[ua], ba = st.bwd[ua];
    const Eigen::VectorXd d2 =
        2.0 * (ba * y.col(1 + 2 * a) - (fa + ba) * y.col(0) + fa * y.col(2 + 2 * a)) / (fa * ba * (fa + ba));
    for (index o = 0; o < m; ++o) hess[static_cast<std::size_t>(o)](a, a) = d2(o);
  }
  col = 1 + 2 * k;
  for (index a = 0; a < k; ++a) {
    for (index b = a + 1; b < k; ++b) {
      const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
      const Eigen::VectorXd dij = (y.col(col) - y.col(col + 1) - y.col(col + 2) + y.col(col + 3)) /
                                  ((st.fwd[ua] + st.bwd[ua]) * (st.fwd[ub] + st.bwd[ub]));
      for (index o = 0; o < m; ++o) {
        hess[static_cast<std::size_t>(o)](a, b) = dij(o);
        hess[static_cast<std::size_t>(o)](b, a) = dij(o);
      }
      col += 4;
    }
  }
  return hess;
}

/// @brief sqrt(Σ_k ‖H_k‖_F²): the Frobenius norm of the out x k x k Hessian tensor.
/// @param hess one Hessian per output, as returned by fd_hessian
[[nodiscard]] inline double hessian_frobenius(const std::vector<Eigen::MatrixXd>& hess) {
  double sum = 0.0;
  for (const auto& h : hess) sum += h.squaredNorm();
  return std::sqrt(sum);
}

}  // namespace lans::analysis
