#include "lans/space/signaled_space.hpp"

#include <doctest/doctest.h>

using space = lans::signaled_space<2, 1, 3>;
static_assert(space::n_channels == 3);
static_assert(space::dim == 6);
static_assert(space::offset(0) == 0 && space::offset(1) == 2 && space::offset(2) == 3);
static_assert(space::channel_dim(2) == 3);
static_assert(space::channel_of_coordinate[0] == 0 && space::channel_of_coordinate[2] == 1 &&
              space::channel_of_coordinate[5] == 2);

TEST_CASE_TEMPLATE("signaled_space: channel views read and write the right coordinates", T, float, double) {
  Eigen::Matrix<T, 6, 1> x;
  x << 0, 1, 2, 3, 4, 5;
  auto c2 = space::channel<2>(x);
  static_assert(decltype(c2)::RowsAtCompileTime == 3);
  CHECK(c2(0) == T(3));
  c2.setZero();
  CHECK(x(5) == T(0));
  CHECK(x(2) == T(2));
  const auto& cx = x;
  CHECK(space::channel(cx, 0)(1) == T(1));
  CHECK(space::channel(cx, 1).size() == 1);
}
