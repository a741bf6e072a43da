// Tests of encoded_policy: a policy carries the input encoding it was trained with, acts only on the AMDPs
// that encoding reads, and is rebuilt from its saved layout or refused with the difference named.
#include "lans/acting/encoded_policy.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/renewal.hpp"
#include "small_actor.hpp"

namespace {
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t>;
using enc_t = lans::encoding_for<amdp_t>;
// The same MDP observed with two actions of history: another input shape.
using k2_t = lans::async_env<env_t, lans::renewal::discrete_gamma, 2>;
using policy_t = lans::encoded_policy<lans_test::small_actor, enc_t>;
}  // namespace

static_assert(lans::PolicyFor<policy_t, amdp_t>);
static_assert(!lans::PolicyFor<policy_t, k2_t>, "an encoding reads only its own AMDP's observations");
static_assert(lans::PolicyFor<lans::encoded_policy<lans_test::small_actor, lans::encoding_for<k2_t>>, k2_t>);
static_assert(!lans::PolicyFor<lans_test::small_actor, amdp_t>,
              "a bare actor does not say how it reads its input");
static_assert(!lans::PolicyFor<policy_t, env_t>, "an MDP without channels is not an AMDP");
static_assert(policy_t::input_dim == enc_t::dim && policy_t::action_dim == 1);

TEST_CASE("encoded_policy holds the actor by reference and its encoding by value") {
  const lans_test::small_actor actor(enc_t::dim, 1, 3);
  const policy_t p(actor, enc_t(0.75));
  CHECK(&p.actor() == &actor);
  CHECK(p.encoding().delta_scale() == 0.75);
  CHECK(p.layout() == enc_t(0.75).layout());
  CHECK(p.layout().dim() == enc_t::dim);
}

TEST_CASE("policy_for: a policy is rebuilt from its layout, and refused for an AMDP of another shape") {
  const lans_test::small_actor actor(enc_t::dim, 1, 5);
  const lans::input_layout saved = enc_t(0.5).layout();
  const auto p = lans::policy_for<amdp_t>(actor, saved);
  CHECK(p.encoding().delta_scale() == 0.5);
  CHECK(p.layout() == saved);
  CHECK_THROWS_WITH_AS(
      (void)lans::policy_for<k2_t>(actor, saved),
      "lans::policy_for: the policy's input does not fit this AMDP: the policy reads the last 1 "
      "actions (k), the AMDP's observation 2",
      std::invalid_argument);
  lans::input_layout wide = saved;
  wide.channel_dims[1] = 3;
  CHECK_THROWS_WITH_AS(
      (void)lans::policy_for<amdp_t>(actor, wide),
      "lans::policy_for: the policy's input does not fit this AMDP: channel 1 has dimension 3 in "
      "the policy, 1 in the AMDP",
      std::invalid_argument);
  lans::input_layout fewer = saved;
  fewer.channel_dims.pop_back();
  CHECK_THROWS_WITH_AS((void)lans::policy_for<amdp_t>(actor, fewer),
                       doctest::Contains("the policy reads 1 channels, the AMDP has 2"),
                       std::invalid_argument);
}
