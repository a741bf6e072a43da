#include "lans/nn/concat.hpp"

#include <doctest/doctest.h>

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
