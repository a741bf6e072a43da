#include "lans/data/rollout.hpp"

#include <doctest/doctest.h>

TEST_CASE("rollout: T transitions hold T + 1 observations") {
  lans::rollout<3, 2, 1, 1> r;
  r.imputed.resize(3, 6);
  r.actions.resize(1, 5);
  CHECK(r.transitions() == 5);
  CHECK_FALSE(r.terminated);
  static_assert(decltype(r.history)::RowsAtCompileTime == 1, "one action of one dimension per observation");
}
