#include "lans/acting/collect.hpp"

#include <doctest/doctest.h>

#include <stdexcept>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/renewal.hpp"
#include "small_actor.hpp"

namespace {
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t, lans::renewal::discrete_gamma, 2>;
using enc_t = lans::encoding_for<amdp_t>;
amdp_t target(int steps) { return amdp_t(env_t(steps), lans::renewal::discrete_gamma::paper()); }
}  // namespace

TEST_CASE("collect_rollout: records the observations, actions and rewards the AMDP produced") {
  const lans_test::small_actor actor(enc_t::dim, 1, 2);
  const lans::encoded_policy pi(actor, enc_t{});
  auto a = target(50);
  lans::rng g(4);
  const auto r = lans::collect_rollout(a, pi, g, 30);
  REQUIRE(r.transitions() == 30);
  CHECK(r.imputed.cols() == 31);
  CHECK_FALSE(r.terminated);
  // Replaying the recorded actions on a copy seeded alike reproduces every recorded observation.
  auto b = target(50);
  lans::rng h(4);
  auto o = b.reset(h);
  for (int t = 0; t <= 30; ++t) {
    CHECK(r.imputed.col(t) == o.imputed.cast<float>());
    CHECK((r.received.col(t) == o.received).all());
    CHECK((r.delta.col(t).cast<int>() == o.delta).all());
    Eigen::Matrix<float, 2, 1> hist;
    pi.encoding().encode_history(o, hist);
    CHECK(r.history.col(t) == hist);
    if (t == 30) break;
    CHECK(std::abs(r.actions(0, t)) <= 1.f);
    const auto s = b.step(lans::to_env_action(r.actions.col(t), b));
    CHECK(r.rewards(t) == static_cast<float>(s.reward));
    o = s.observation;
  }
}

TEST_CASE("collect_rollout: same seed, same rollout; random mode; early end at the time limit") {
  const lans_test::small_actor actor(enc_t::dim, 1, 2);
  const lans::encoded_policy pi(actor, enc_t{});
  auto a = target(12);
  lans::rng g1(7), g2(7), g3(7);
  const auto r1 = lans::collect_rollout(a, pi, g1, 100);
  const auto r2 = lans::collect_rollout(a, pi, g2, 100);
  CHECK(r1.transitions() == 12);  // truncated by the point mass's own limit
  CHECK(r1.actions == r2.actions);
  CHECK(r1.imputed == r2.imputed);
  const auto rr = lans::collect_rollout(a, pi, g3, 100, lans::collect_mode::random);
  CHECK(rr.actions != r1.actions);
  CHECK((rr.actions.array().abs() <= 1.f).all());
  lans::rng g(1);
  CHECK_THROWS_WITH_AS((void)lans::collect_rollout(a, pi, g, 0),
                       "lans::collect_rollout: max_frames = 0 must be at least 1", std::invalid_argument);
}
