#include "lans/nn/concat.hpp"

#include <doctest/doctest.h>

#include "fd_check.hpp"

using lans::nn::concat;
using lans::nn::matrix;

TEST_CASE_TEMPLATE("concat stacks rows and splits gradients", T, float, double) {
  concat<T> c(2, 3);
  CHECK(c.out_dim() == 5);
  matrix<T> a = matrix<T>::Random(2, 4), b = matrix<T>::Random(3, 4), y(5, 4), da(2, 4), db(3, 4);
  c.forward(a, b, y);
  CHECK(y.topRows(2) == a);
  CHECK(y.bottomRows(3) == b);
  c.backward(y, da, db);
  CHECK(da == a);
  CHECK(db == b);
  CHECK_THROWS_AS(concat<T>(0, 1), std::invalid_argument);
}

TEST_CASE("concat gradients match finite differences") {
  concat<double> c(2, 3);
  matrix<double> a = matrix<double>::Random(2, 4), b = matrix<double>::Random(3, 4);
  const matrix<double> w = matrix<double>::Random(5, 4);
  matrix<double> da(2, 4), db(3, 4);
  c.backward(w, da, db);
  auto loss = [&] {
    matrix<double> y(5, 4);
    c.forward(a, b, y);
    return (y.array() * w.array()).sum();
  };
  Eigen::Map<lans::nn::vector<double>> af(a.data(), a.size()), bf(b.data(), b.size());
  Eigen::Map<const lans::nn::vector<double>> daf(da.data(), da.size()), dbf(db.data(), db.size());
  CHECK(lans_test::fd_max_rel_err(af, daf, loss) < 1e-6);
  CHECK(lans_test::fd_max_rel_err(bf, dbf, loss) < 1e-6);
}
