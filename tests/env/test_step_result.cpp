// step_result: a transition as the environment returns it; a value-initialised one is neither
// terminal nor truncated, so an environment that forgets the flags never ends episodes by accident.
#include "lans/env/step_result.hpp"

#include <doctest/doctest.h>

#include <type_traits>

static_assert(std::is_aggregate_v<lans::step_result<float, 3>>);
static_assert(std::is_same_v<decltype(lans::step_result<float, 3>{}.state), Eigen::Matrix<float, 3, 1>>);
static_assert(std::is_same_v<decltype(lans::step_result<double, 2>{}.reward), double>);

TEST_CASE_TEMPLATE("step_result defaults: zero reward, not terminated, not truncated", T, float, double) {
  const lans::step_result<T, 2> r{};
  CHECK(r.reward == T(0));
  CHECK_FALSE(r.terminated);
  CHECK_FALSE(r.truncated);
  const lans::step_result<T, 2> s{Eigen::Matrix<T, 2, 1>(T(1), T(-2)), T(0.5), true};
  CHECK(s.state(1) == T(-2));
  CHECK(s.reward == T(0.5));
  CHECK(s.terminated);
  CHECK_FALSE(s.truncated);
}
