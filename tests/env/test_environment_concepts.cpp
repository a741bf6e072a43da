#include "lans/env/environment_concepts.hpp"

#include <doctest/doctest.h>

#include "lans/env/point_mass.hpp"

namespace {
// The smallest user environment: one 1-D channel, one action.
struct tiny {
  using scalar_type = float;
  using space_type = lans::signaled_space<1>;
  using state_type = Eigen::Matrix<float, 1, 1>;
  using action_type = Eigen::Matrix<float, 1, 1>;
  static constexpr int action_dim = 1;
  state_type reset(lans::rng&) { return state_type::Zero(); }
  lans::step_result<float, 1> step(const action_type& a) { return {a, 0.f, false, false}; }
  action_type action_low() const { return action_type::Constant(-1); }
  action_type action_high() const { return action_type::Constant(1); }
};
// State type of the wrong size for its space.
struct wrong_state : tiny {
  using state_type = Eigen::Matrix<float, 2, 1>;
};
// Integer scalars are not an MDP lans can learn on.
struct int_scalar : tiny {
  using scalar_type = int;
};
struct no_reset {
  using scalar_type = float;
  using space_type = lans::signaled_space<1>;
  using state_type = Eigen::Matrix<float, 1, 1>;
  using action_type = Eigen::Matrix<float, 1, 1>;
  static constexpr int action_dim = 1;
  lans::step_result<float, 1> step(const action_type& a) { return {a, 0.f, false, false}; }
  action_type action_low() const { return action_type::Constant(-1); }
  action_type action_high() const { return action_type::Constant(1); }
};
}  // namespace

static_assert(lans::Environment<tiny>);
static_assert(lans::Environment<lans::point_mass<double>>);
static_assert(!lans::Environment<wrong_state>);
static_assert(!lans::Environment<int_scalar>);
static_assert(!lans::Environment<no_reset>);
static_assert(lans::env_state_dim_v<lans::point_mass<float>> == 3);
static_assert(lans::env_channels_v<lans::point_mass<float>> == 2);

template <lans::Environment E>
double one_step_reward(E& e) {
  lans::rng g(0);
  e.reset(g);
  return e.step(E::action_type::Zero()).reward;
}

TEST_CASE("Environment: constrained code runs on user and library environments") {
  tiny t;
  CHECK(one_step_reward(t) == 0.0);
  lans::point_mass<double> p;
  CHECK(one_step_reward(p) < 0.0);
}
