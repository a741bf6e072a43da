#include "lans/data/observation.hpp"

#include <doctest/doctest.h>

TEST_CASE_TEMPLATE("async_observation: fixed sizes from the template arguments", T, float, double) {
  lans::async_observation<T, 5, 2, 3, 4> o;
  static_assert(decltype(o.values)::RowsAtCompileTime == 5);
  static_assert(decltype(o.received)::RowsAtCompileTime == 2);
  static_assert(decltype(o.actions)::RowsAtCompileTime == 3 && decltype(o.actions)::ColsAtCompileTime == 4);
  o.actions.setZero();
  o.actions(2, 3) = T(1);
  // Column-major: the newest action is the last block of the flattened history.
  CHECK(o.actions.data()[11] == T(1));
}
