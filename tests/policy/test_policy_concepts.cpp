// Tests of SavableActor: the library's actor of any spec and scalar is one; a policy that cannot be
// archived or rebuilt from its sizes is not.
#include "lans/policy/policy_concepts.hpp"

#include <doctest/doctest.h>

#include <Eigen/Core>

#include "lans/nn/actor.hpp"
#include "lans/nn/critic.hpp"
#include "tiny_actor.hpp"

namespace {
// A deterministic policy with no parameters to archive (a scripted controller).
struct scripted {
  using scalar = float;
  struct step_state {
    void reset() {}
  };
  [[nodiscard]] step_state make_step_state() const { return {}; }
  [[nodiscard]] Eigen::MatrixXf act_deterministic(const Eigen::MatrixXf& x, step_state&) const {
    return x.topRows(1).array().tanh().matrix();
  }
};
}  // namespace

static_assert(lans::SavableActor<lans::nn::actor<float>>);
static_assert(lans::SavableActor<lans::nn::actor<double>>);
static_assert(lans::SavableActor<lans_test::tiny_actor<float>>);
static_assert(lans::DeterministicPolicy<scripted> && !lans::SavableActor<scripted>,
              "a policy without network parameters cannot be saved");
static_assert(!lans::SavableActor<lans::nn::critic<float>>, "a critic is a network but does not act");
static_assert(!lans::SavableActor<int>);

TEST_CASE("SavableActor: an actor built from its sizes says them back") {
  const lans_test::tiny_actor<float> a(7, 2);
  CHECK(a.obs_dim() == 7);
  CHECK(a.act_dim() == 2);
}
