// Tests of the finite-difference core every diagnostic rests on: central Jacobians and Hessians of batched
// functions with known derivatives, the rounded steps, chunked evaluation, and the errors for bad input.
#include "lans/analysis/finite_difference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <doctest/doctest.h>

#include "analysis_fixtures.hpp"
#include "lans/analysis/policy_eval.hpp"

using lans::nn::matrix;
using lans::nn::vector;
namespace an = lans::analysis;

namespace {

using lans_test::eps;

double max_abs_diff(const std::vector<Eigen::MatrixXd>& a, const std::vector<Eigen::MatrixXd>& b) {
  double m = 0;
  for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return m;
}

double frob_diff(const std::vector<Eigen::MatrixXd>& a, const std::vector<Eigen::MatrixXd>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]).squaredNorm();
  return std::sqrt(s);
}

// f(x) = [½ xᵀAx + bᵀx + 1; ½ xᵀBx − x₀], Hessians A and B; computed in double, rounded to T.
struct quadratic {
  Eigen::Matrix3d A, B;
  Eigen::Vector3d b{0.5, -2.0, 1.0};
  quadratic() {
    A << 2, -1, 0.5, -1, 3, 0.25, 0.5, 0.25, -1.5;
    B << -1, 0.75, 0, 0.75, 0.5, -2, 0, -2, 4;
  }
  template <class T>
  vector<T> operator()(const vector<T>& x) const {
    const Eigen::Vector3d xd = x.template cast<double>();
    vector<T> y(2);
    y(0) = static_cast<T>(0.5 * xd.dot(A * xd) + b.dot(xd) + 1.0);
    y(1) = static_cast<T>(0.5 * xd.dot(B * xd) - xd(0));
    return y;
  }
};

// f(x) = [exp(aᵀx); sin x₀ cos x₁ x₂] and its exact Hessians.
const Eigen::Vector3d kA{0.3, -0.5, 0.2};
template <class T>
vector<T> analytic(const vector<T>& x) {
  const Eigen::Vector3d xd = x.template cast<double>();
  vector<T> y(2);
  y(0) = static_cast<T>(std::exp(kA.dot(xd)));
  y(1) = static_cast<T>(std::sin(xd(0)) * std::cos(xd(1)) * xd(2));
  return y;
}
std::vector<Eigen::MatrixXd> analytic_hessian(const Eigen::Vector3d& x) {
  const double s0 = std::sin(x(0)), c0 = std::cos(x(0)), s1 = std::sin(x(1)), c1 = std::cos(x(1));
  // As a dynamic matrix: GCC 12's AVX-512 code for the fixed-size outer product warns of a 64-byte load
  // from the 24-byte kA on a path it does not take (-Warray-bounds).
  const Eigen::MatrixXd a = kA;
  Eigen::MatrixXd h0 = a * a.transpose() * std::exp(kA.dot(x));
  Eigen::MatrixXd h1(3, 3);
  h1 << -s0 * c1 * x(2), -c0 * s1 * x(2), c0 * c1,  //
      -c0 * s1 * x(2), -s0 * c1 * x(2), -s0 * s1,   //
      c0 * c1, -s0 * s1, 0.0;
  return {h0, h1};
}

// The Jacobian of analytic(): row 0 is a·exp(aᵀx), row 1 the gradient of sin x₀ cos x₁ x₂.
Eigen::MatrixXd analytic_jacobian(const Eigen::Vector3d& x) {
  const double s0 = std::sin(x(0)), c0 = std::cos(x(0)), s1 = std::sin(x(1)), c1 = std::cos(x(1));
  Eigen::MatrixXd j(2, 3);
  j.row(0) = kA.transpose() * std::exp(kA.dot(x));
  j.row(1) << c0 * c1 * x(2), -s0 * s1 * x(2), s0 * c1;
  return j;
}

// f(x) = 2x: exact in binary floating point, so every error left is the step's.
template <class T>
auto doubling() {
  return [](const Eigen::Ref<const matrix<T>>& x) { return matrix<T>(T(2) * x); };
}

}  // namespace

TEST_CASE("default steps are ε^{1/4} (Hessian) and ε^{1/3} (Jacobian) of the scalar") {
  CHECK(an::default_hessian_step<float>() == doctest::Approx(0.018581).epsilon(1e-4));
  CHECK(an::default_hessian_step<double>() == doctest::Approx(1.2207e-4).epsilon(1e-4));
  CHECK(an::default_jacobian_step<float>() == doctest::Approx(4.9213e-3).epsilon(1e-4));
  CHECK(an::default_jacobian_step<double>() == doctest::Approx(6.0555e-6).epsilon(1e-4));
}

TEST_CASE_TEMPLATE("fd_hessian is exact on a quadratic up to rounding", T, float, double) {
  const quadratic q;
  const auto f = an::columnwise<T>([&](const vector<T>& x) { return q(x); });
  vector<T> x(3);
  x << T(0.3), T(-0.7), T(1.9);
  // Truncation is zero for a quadratic; only the rounding of f (|f| < 10) divided by the squared step
  // remains: 4 ε |f| / h² per entry, h = 0.25 (0.475 for the coordinate above 1).
  const double h = 0.25;
  const auto hess = an::fd_hessian(f, x, h);
  REQUIRE(hess.size() == 2);
  const double tol = 8 * eps<T>() * 10 / (h * h);
  CHECK((hess[0] - q.A).cwiseAbs().maxCoeff() <= tol);
  CHECK((hess[1] - q.B).cwiseAbs().maxCoeff() <= tol);
  CHECK(an::hessian_frobenius(hess) ==
        doctest::Approx(std::sqrt(q.A.squaredNorm() + q.B.squaredNorm())).epsilon(10 * tol));
}

TEST_CASE_TEMPLATE("fd_hessian on an analytic function: default step accuracy of order sqrt(ε)", T, float,
                   double) {
  const auto f = an::columnwise<T>([](const vector<T>& x) { return analytic<T>(x); });
  vector<T> x(3);
  x << T(0.4), T(-1.1), T(2.5);
  const auto exact = analytic_hessian(x.template cast<double>());
  const auto hess = an::fd_hessian(f, x, an::default_hessian_step<T>());
  // Total error ≈ h²/12 |f''''| + 4 ε |f| / h² ≈ a few sqrt(ε) at h = ε^{1/4} (|f|, |f''''| ≲ 3 here).
  const double tol = 20 * std::sqrt(eps<T>());
  CHECK(max_abs_diff(hess, exact) <= tol);
  CHECK(an::hessian_frobenius(hess) == doctest::Approx(an::hessian_frobenius(exact)).epsilon(tol));
}

TEST_CASE("fd_hessian truncation error is O(h²): halving h divides it by about 4") {
  const auto f = an::columnwise<double>([](const vector<double>& x) { return analytic<double>(x); });
  const Eigen::Vector3d x(0.4, -1.1, 2.5);
  const auto exact = analytic_hessian(x);
  const double e1 = frob_diff(an::fd_hessian(f, x, 0.04), exact);
  const double e2 = frob_diff(an::fd_hessian(f, x, 0.02), exact);
  const double e3 = frob_diff(an::fd_hessian(f, x, 0.01), exact);
  MESSAGE("analytic error at h = 0.04, 0.02, 0.01: " << e1 << ", " << e2 << ", " << e3);
  CHECK(e1 / e2 == doctest::Approx(4.0).epsilon(0.1));
  CHECK(e2 / e3 == doctest::Approx(4.0).epsilon(0.1));
}

TEST_CASE("fd_hessian over a subset of coordinates is the corresponding sub-block") {
  const auto f = an::columnwise<double>([](const vector<double>& x) { return analytic<double>(x); });
  const Eigen::Vector3d x(0.4, -1.1, 2.5);
  const auto full = an::fd_hessian(f, x, 1e-4);
  an::fd_options opt;
  opt.coords = {2, 0};
  const auto sub = an::fd_hessian(f, x, 1e-4, opt);
  for (std::size_t k = 0; k < 2; ++k) {
    REQUIRE(sub[k].rows() == 2);
    CHECK(sub[k](0, 0) == doctest::Approx(full[k](2, 2)));
    CHECK(sub[k](1, 1) == doctest::Approx(full[k](0, 0)));
    CHECK(sub[k](0, 1) == doctest::Approx(full[k](2, 0)));
  }
}

TEST_CASE_TEMPLATE("fd_jacobian on an analytic function: default step accuracy of order ε^{2/3}", T, float,
                   double) {
  const auto f = an::columnwise<T>([](const vector<T>& x) { return analytic<T>(x); });
  vector<T> x(3);
  x << T(0.4), T(-1.1), T(2.5);
  const Eigen::MatrixXd j = an::fd_jacobian(f, x, an::default_jacobian_step<T>());
  REQUIRE(j.rows() == 2);
  REQUIRE(j.cols() == 3);
  // Error ≈ h²/6 |f'''| + ε |f| / h at h = ε^{1/3}: a few ε^{2/3} (|f|, |f'''| ≲ 3 here).
  CHECK((j - analytic_jacobian(x.template cast<double>())).cwiseAbs().maxCoeff() <=
        20 * std::pow(eps<T>(), 2.0 / 3.0));
}

TEST_CASE("fd_jacobian truncation error is O(h²): halving h divides it by about 4") {
  const auto f = an::columnwise<double>([](const vector<double>& x) { return analytic<double>(x); });
  const Eigen::Vector3d x(0.4, -1.1, 2.5);
  const Eigen::MatrixXd exact = analytic_jacobian(x);
  const double e1 = (an::fd_jacobian(f, x, 0.04) - exact).norm();
  const double e2 = (an::fd_jacobian(f, x, 0.02) - exact).norm();
  const double e3 = (an::fd_jacobian(f, x, 0.01) - exact).norm();
  MESSAGE("Jacobian error at h = 0.04, 0.02, 0.01: " << e1 << ", " << e2 << ", " << e3);
  CHECK(e1 / e2 == doctest::Approx(4.0).epsilon(0.1));
  CHECK(e2 / e3 == doctest::Approx(4.0).epsilon(0.1));
}

TEST_CASE("fd_jacobian over a subset of coordinates gives those columns, in the order asked") {
  const auto f = an::columnwise<double>([](const vector<double>& x) { return analytic<double>(x); });
  const Eigen::Vector3d x(0.4, -1.1, 2.5);
  const Eigen::MatrixXd full = an::fd_jacobian(f, x, 1e-5);
  an::fd_options opt;
  opt.coords = {2, 0};
  const Eigen::MatrixXd sub = an::fd_jacobian(f, x, 1e-5, opt);
  REQUIRE(sub.cols() == 2);
  // The same stencil points, so the same numbers.
  CHECK(sub.col(0) == full.col(2));
  CHECK(sub.col(1) == full.col(0));
}

TEST_CASE("differences use the steps actually taken: exact on 2x in float, where x ± h rounds") {
  // At x = 3.3 a float step of 1e-3·3.3 is not representable; dividing by the nominal 2h would be off by
  // about ε |x| / h ≈ 1e-4 relative. With the rounded steps the quotient is exact.
  vector<float> x(2);
  x << 3.3f, -7.1f;
  const Eigen::MatrixXd j = an::fd_jacobian(doubling<float>(), x, 1e-3);
  CHECK(j == Eigen::MatrixXd(2.0 * Eigen::MatrixXd::Identity(2, 2)));
  const auto hess = an::fd_hessian(doubling<float>(), x, 1e-2);
  REQUIRE(hess.size() == 2);
  // The three-point formula's double arithmetic leaves a rounding of order ε_double |f| / h².
  CHECK(an::hessian_frobenius(hess) <= 1e-9);
}

TEST_CASE("chunked evaluation (max_batch) gives the same numbers as one call") {
  const auto f = an::columnwise<double>([](const vector<double>& x) { return analytic<double>(x); });
  const Eigen::Vector3d x(0.4, -1.1, 2.5);
  const Eigen::MatrixXd j = an::fd_jacobian(f, x, 1e-4);
  const auto hess = an::fd_hessian(f, x, 1e-3);
  int calls = 0;
  Eigen::Index widest = 0;
  const auto counted = [&](const Eigen::Ref<const matrix<double>>& pts) {
    ++calls;
    widest = std::max(widest, pts.cols());
    return f(pts);
  };
  an::fd_options opt;
  opt.max_batch = 4;
  CHECK(an::fd_jacobian(counted, x, 1e-4, opt) == j);
  CHECK(calls == 2);  // 2·3 stencil points in chunks of 4
  calls = 0;
  const auto chunked = an::fd_hessian(counted, x, 1e-3, opt);
  CHECK(calls == 5);  // 1 + 2·3 + 2·3·2 = 19 points
  CHECK(widest == 4);
  REQUIRE(chunked.size() == hess.size());
  for (std::size_t k = 0; k < hess.size(); ++k) CHECK(chunked[k] == hess[k]);
}

TEST_CASE("hessian_frobenius is the Frobenius norm over every output") {
  Eigen::MatrixXd a(2, 2), b(2, 2);
  a << 1, 2, 2, -1;
  b << 0, 3, 3, 0;
  CHECK(an::hessian_frobenius({a, b}) == doctest::Approx(std::sqrt(1.0 + 4 + 4 + 1 + 9 + 9)));
  CHECK(an::hessian_frobenius({}) == 0.0);
}

TEST_CASE("finite differences reject bad input, naming the value") {
  const auto f = an::columnwise<double>([](const vector<double>& x) { return analytic<double>(x); });
  const Eigen::Vector3d x(0.4, -1.1, 2.5);
  CHECK_THROWS_WITH_AS((void)an::fd_jacobian(f, Eigen::MatrixXd::Zero(3, 2), 1e-3),
                       "lans::analysis::fd_jacobian: x is 3 x 2, must be a non-empty column (d x 1)",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::fd_hessian(f, Eigen::VectorXd(0), 1e-3),
                       "lans::analysis::fd_hessian: x is 0 x 1, must be a non-empty column (d x 1)",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::fd_jacobian(f, x, 0.0), doctest::Contains("h = 0 must be positive"),
                       std::invalid_argument);
  an::fd_options opt;
  opt.coords = {0, 3};
  CHECK_THROWS_WITH_AS((void)an::fd_jacobian(f, x, 1e-3, opt),
                       doctest::Contains("coords[1] = 3 must lie in [0, 3)"), std::invalid_argument);
  opt.coords = {1, 1};
  CHECK_THROWS_WITH_AS((void)an::fd_hessian(f, x, 1e-3, opt), doctest::Contains("coords[1] = 1 is repeated"),
                       std::invalid_argument);
  opt.coords = {};
  opt.max_batch = 0;
  CHECK_THROWS_WITH_AS((void)an::fd_jacobian(f, x, 1e-3, opt),
                       doctest::Contains("max_batch = 0 must be positive"), std::invalid_argument);
  opt.max_batch = 4096;
  const Eigen::Vector3d inf_x(0.4, std::numeric_limits<double>::infinity(), 2.5);
  CHECK_THROWS_WITH_AS((void)an::fd_jacobian(f, inf_x, 1e-3), doctest::Contains("x[1] = inf must be finite"),
                       std::invalid_argument);
  // A step below float resolution at x = 1 cannot be taken.
  const auto ff = an::columnwise<float>([](const vector<float>& v) { return analytic<float>(v); });
  const vector<float> ones = vector<float>::Ones(3);
  CHECK_THROWS_WITH_AS((void)an::fd_hessian(ff, ones, 1e-9),
                       doctest::Contains("h = 1e-09 is below the resolution"), std::invalid_argument);
  // A function that drops a column, or changes its output height between chunks.
  const auto drops = [](const Eigen::Ref<const matrix<double>>& pts) {
    return matrix<double>(matrix<double>::Zero(2, pts.cols() - 1));
  };
  CHECK_THROWS_WITH_AS((void)an::fd_jacobian(drops, x, 1e-3),
                       doctest::Contains("f(x).cols() = 5 must equal x.cols()"), std::invalid_argument);
  int call = 0;
  const auto grows = [&](const Eigen::Ref<const matrix<double>>& pts) {
    return matrix<double>(matrix<double>::Zero(++call, pts.cols()));
  };
  opt.max_batch = 2;
  CHECK_THROWS_WITH_AS((void)an::fd_jacobian(grows, x, 1e-3, opt),
                       doctest::Contains("f(x).rows() = 2 must be the same for every call"),
                       std::invalid_argument);
}
