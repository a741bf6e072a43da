#include "lans/acting/action_map.hpp"

#include <doctest/doctest.h>

#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/always.hpp"

TEST_CASE_TEMPLATE("to_env_action: [-1, 1] maps affinely onto the AMDP's action box", T, float, double) {
  using env_t = lans::point_mass<T>;
  lans::async_env<env_t, lans::renewal::always> a(env_t(10), lans::renewal::always{});
  const auto lo = a.action_low(), hi = a.action_high();
  REQUIRE(lo[0] < hi[0]);
  CHECK(lans::to_env_action(Eigen::Matrix<float, 1, 1>(-1.f), a)[0] == lo[0]);
  CHECK(lans::to_env_action(Eigen::Matrix<float, 1, 1>(1.f), a)[0] == hi[0]);
  CHECK(lans::to_env_action(Eigen::Matrix<float, 1, 1>(0.f), a)[0] == doctest::Approx(0.5 * (lo[0] + hi[0])));
  CHECK(lans::to_env_action(Eigen::Matrix<float, 1, 1>(0.5f), a)[0] ==
        doctest::Approx(lo[0] + 0.75 * (hi[0] - lo[0])));
}
