#include "lans/nn/dense.hpp"

#include <doctest/doctest.h>

#include "fd_check.hpp"

using lans::nn::dense;
using lans::nn::matrix;
using lans::nn::vector;

static_assert(lans::nn::ColumnLayer<dense<float>>);
static_assert(lans::nn::ColumnLayer<dense<double>>);
static_assert(!lans::nn::ColumnLayer<int>);
static_assert(!lans::nn::NnScalar<int> && !lans::nn::NnScalar<long double>);

TEST_CASE_TEMPLATE("dense forward is W x + b and init is deterministic", T, float, double) {
  dense<T> d(3, 2);
  CHECK(d.param_count() == 8);
  vector<T> p(8), p2(8);
  lans::rng g(7), g2(7);
  d.init(p.data(), g);
  d.init(p2.data(), g2);
  CHECK(p == p2);
  CHECK(p.cwiseAbs().maxCoeff() <= T(1) / std::sqrt(T(3)));
  matrix<T> x = matrix<T>::Random(3, 5), y(2, 5);
  d.forward(p.data(), x, y);
  const matrix<T> ref = (d.weight(p.data()) * x).colwise() + d.bias(p.data());
  CHECK((y - ref).cwiseAbs().maxCoeff() <= T(1e-6));
}

TEST_CASE("dense gradients match finite differences") {
  dense<double> d(4, 3);
  vector<double> p(d.param_count()), g = vector<double>::Zero(d.param_count());
  lans::rng gen(1);
  d.init(p.data(), gen);
  matrix<double> x = matrix<double>::Random(4, 6), w = matrix<double>::Random(3, 6), y(3, 6), dx(4, 6);
  d.forward(p.data(), x, y);
  d.backward(p.data(), g.data(), x, y, w, dx);
  auto loss = [&] {
    matrix<double> yy(3, 6);
    d.forward(p.data(), x, yy);
    return (yy.array() * w.array()).sum();
  };
  CHECK(lans_test::fd_max_rel_err(p, g, loss) < 1e-6);
  Eigen::Map<vector<double>> xf(x.data(), x.size());
  Eigen::Map<vector<double>> dxf(dx.data(), dx.size());
  CHECK(lans_test::fd_max_rel_err(xf, dxf, loss) < 1e-6);
}

TEST_CASE("dense rejects non-positive sizes, naming the value") {
  CHECK_THROWS_WITH_AS(dense<float>(0, 3), doctest::Contains("in = 0"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(dense<float>(3, -1), doctest::Contains("out = -1"), std::invalid_argument);
}
