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

TEST_CASE(
    "rollout: delta is stored in 16 bits, exactly up to max_delta, and a larger one is refused by name") {
  lans::rollout<3, 2, 1, 1> r;
  r.delta.resize(2, 4);
  r.store_delta(1, Eigen::Array2i(0, lans::rollout<3, 2, 1, 1>::max_delta));
  CHECK(r.delta(0, 1) == 0);
  CHECK(static_cast<int>(r.delta(1, 1)) == 65535);
  CHECK_THROWS_WITH_AS(r.store_delta(2, Eigen::Array2i(3, 70000)),
                       doctest::Contains("delta = 70000 (channel 1, frame 2) must lie in [0, 65535]"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(r.store_delta(3, Eigen::Array2i(-1, 0)),
                       doctest::Contains("delta = -1 (channel 0, frame 3)"), std::invalid_argument);
}

TEST_CASE("rollout: bytes per frame are the members' real widths") {
  // 3 floats, 2 one-byte flags, 2 two-byte deltas, 2 history floats (k = 2, |A| = 1), 1 action, 1 reward.
  CHECK(lans::rollout<3, 2, 1, 2>::bytes_per_frame == 12 + 2 + 4 + 8 + 4 + 4);
  static_assert(sizeof(lans::rollout<3, 2, 1, 2>::delta_type) == 2);
}
