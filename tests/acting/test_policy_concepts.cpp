#include "lans/acting/policy_concepts.hpp"

#include <doctest/doctest.h>

#include "small_actor.hpp"

namespace {
// Acts deterministically only.
struct greedy {
  using scalar = float;
  struct step_state {
    void reset() {}
  };
  [[nodiscard]] step_state make_step_state() const { return {}; }
  [[nodiscard]] Eigen::MatrixXf act_deterministic(const Eigen::MatrixXf& x, step_state&) const {
    return x.topRows(1).array().tanh();
  }
};
struct stateless {
  using scalar = float;
  [[nodiscard]] Eigen::MatrixXf act_deterministic(const Eigen::MatrixXf& x) const { return x; }
};
}  // namespace

static_assert(lans::DeterministicPolicy<lans_test::small_actor>);
static_assert(lans::StochasticPolicy<lans_test::small_actor>);
static_assert(lans::StochasticPolicy<lans::nn::actor<double>>);
static_assert(lans::DeterministicPolicy<greedy>);
static_assert(!lans::StochasticPolicy<greedy>, "no act(x, state, g): cannot collect rollouts");
static_assert(!lans::DeterministicPolicy<stateless>, "a recurrent policy carries a step_state");
static_assert(!lans::DeterministicPolicy<int>);

TEST_CASE("DeterministicPolicy: a user's policy acts through the concept's members") {
  const greedy p;
  auto s = p.make_step_state();
  s.reset();
  Eigen::MatrixXf x(2, 1);
  x << 0.5f, 2.f;
  CHECK(p.act_deterministic(x, s)(0, 0) == doctest::Approx(std::tanh(0.5f)));
}
