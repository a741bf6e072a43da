#include "lans/nn/relu.hpp"

#include <cmath>

#include <doctest/doctest.h>

#include "fd_check.hpp"

using lans::nn::matrix;
using lans::nn::relu;
using lans::nn::vector;

static_assert(lans::nn::ColumnLayer<relu<float>> && lans::nn::ColumnLayer<relu<double>>);
static_assert(relu<float>::param_count() == 0);

TEST_CASE_TEMPLATE("relu forward and backward", T, float, double) {
  relu<T> r(2);
  matrix<T> x(2, 2), y(2, 2), dy = matrix<T>::Constant(2, 2, T(3)), dx(2, 2);
  x << T(-1), T(2), T(0.5), T(-0.25);
  r.forward(nullptr, x, y);
  CHECK(y(0, 0) == T(0));
  CHECK(y(0, 1) == T(2));
  CHECK(y(1, 0) == T(0.5));
  CHECK(y(1, 1) == T(0));
  r.backward(nullptr, nullptr, x, y, dy, dx);
  CHECK(dx(0, 0) == T(0));
  CHECK(dx(0, 1) == T(3));
  CHECK(dx(1, 0) == T(3));
  CHECK(dx(1, 1) == T(0));
  r.forward(nullptr, x, x);  // in place
  CHECK(x == y);
}

TEST_CASE("relu rejects a non-positive size") {
  CHECK_THROWS_WITH_AS(relu<double>(0), doctest::Contains("dim = 0"), std::invalid_argument);
}

TEST_CASE("relu input gradient matches finite differences away from the kink") {
  relu<double> r(3);
  matrix<double> x = matrix<double>::Random(3, 5), y(3, 5), dx(3, 5);
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    if (std::abs(x(k)) < 0.05) x(k) = 0.3;
  }
  const matrix<double> w = matrix<double>::Random(3, 5);
  r.forward(nullptr, x, y);
  r.backward(nullptr, nullptr, x, y, w, dx);
  auto loss = [&] {
    matrix<double> yy(3, 5);
    r.forward(nullptr, x, yy);
    return (yy.array() * w.array()).sum();
  };
  Eigen::Map<vector<double>> xf(x.data(), x.size());
  Eigen::Map<const vector<double>> dxf(dx.data(), dx.size());
  CHECK(lans_test::fd_max_rel_err(xf, dxf, loss) < 1e-6);
}
