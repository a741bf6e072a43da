#include "lans/acting/evaluate.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/amdp/at_omega.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/renewal.hpp"
#include "small_actor.hpp"

namespace {
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t>;
using enc_t = lans::encoding_for<amdp_t>;

amdp_t target() { return amdp_t(env_t(40), lans::renewal::discrete_gamma::paper()); }

// The definition, written out: reset, then act on the encoded observation until the episode ends.
template <class A>
std::vector<double> reference_returns(const lans_test::small_actor& pi, A& amdp, int episodes, int max_frames,
                                      lans::rng& g) {
  std::vector<double> out;
  const lans::encoding_for<A> enc;
  Eigen::MatrixXf x(enc.dim, 1);
  for (int e = 0; e < episodes; ++e) {
    amdp.reset(g);
    auto st = pi.make_step_state();
    double ret = 0;
    for (int t = 0; t < max_frames; ++t) {
      enc.encode(amdp.observation(), x.col(0));
      const auto r = amdp.step(lans::to_env_action(pi.act_deterministic(x, st).col(0), amdp));
      ret += r.reward;
      if (r.terminated || r.truncated) break;
    }
    out.push_back(ret);
  }
  return out;
}
}  // namespace

TEST_CASE("evaluate: the definition's returns, on the target and on A[ω] in one call each") {
  const lans_test::small_actor actor(enc_t::dim, 1, 5);
  const lans::encoded_policy pi(actor, enc_t{});
  auto a = target();
  auto noisy = lans::at_omega(target(), 0.1);
  for (int max_frames : {40, 25}) {
    CAPTURE(max_frames);
    lans::rng g1(3), g2(3), g3(3), g4(3);
    const auto r = lans::evaluate(pi, a, 6, max_frames, g1);
    const auto ref = reference_returns(actor, a, 6, max_frames, g2);
    CHECK(r.returns == ref);
    CHECK(r.episodes == 6);
    double m = 0, v = 0;
    for (double x : ref) m += x / 6;
    for (double x : ref) v += (x - m) * (x - m) / 6;
    CHECK(r.mean == doctest::Approx(m).epsilon(1e-12));
    CHECK(r.stddev == doctest::Approx(std::sqrt(v)).epsilon(1e-9));
    CHECK(r.stderr_mean == doctest::Approx(std::sqrt(v * 6 / 5) / std::sqrt(6.0)).epsilon(1e-9));
    const auto rn = lans::evaluate(pi, noisy, 6, max_frames, g3);
    CHECK(rn.returns == reference_returns(actor, noisy, 6, max_frames, g4));
    CHECK(rn.returns != r.returns);  // other readings, other actions
  }
}

TEST_CASE("evaluate: the hook sees every observation before it is acted on, the last one included") {
  const lans_test::small_actor actor(enc_t::dim, 1, 6);
  const lans::encoded_policy pi(actor, enc_t{});
  auto a = target();
  lans::rng g(8);
  std::vector<int> per_episode(3, 0);
  int lasts = 0;
  bool inputs_match = true;
  const auto r =
      lans::evaluate(pi, a, 3, 30, g, [&](const lans::eval_step<amdp_t, lans_test::small_actor>& s) {
        CHECK(s.t == per_episode[static_cast<std::size_t>(s.episode)]);
        ++per_episode[static_cast<std::size_t>(s.episode)];
        lasts += s.last;
        Eigen::MatrixXf x(enc_t::dim, 1);
        pi.encoding().encode(s.observation, x.col(0));
        inputs_match = inputs_match && x == s.input;
        return true;
      });
  CHECK(r.episodes == 3);
  CHECK(per_episode == std::vector<int>{31, 31, 31});  // o_0 … o_30 (the point mass lasts 40 steps)
  CHECK(lasts == 3);
  CHECK(inputs_match);
  // Returning false stops the evaluation; it reports the episodes completed before.
  int seen = 0;
  lans::rng g2(8);
  const auto stopped = lans::evaluate(pi, a, 3, 30, g2, [&](const auto&) { return ++seen < 45; });
  CHECK(seen == 45);
  CHECK(stopped.episodes == 1);
  CHECK(stopped.returns[0] == r.returns[0]);
}

TEST_CASE("evaluate: the policy's own δ scale, not a default, shapes its input") {
  const lans_test::small_actor actor(enc_t::dim, 1, 5);
  auto a = target();
  lans::rng g1(3), g2(3);
  const auto r1 = lans::evaluate(lans::encoded_policy(actor, enc_t(0.25)), a, 4, 40, g1);
  const auto r2 = lans::evaluate(lans::encoded_policy(actor, enc_t(1.0)), a, 4, 40, g2);
  CHECK(r1.returns != r2.returns);
}

TEST_CASE("evaluate: bad counts are errors naming them") {
  const lans_test::small_actor actor(enc_t::dim, 1, 1);
  const lans::encoded_policy pi(actor, enc_t{});
  auto a = target();
  lans::rng g(1);
  CHECK_THROWS_WITH_AS(lans::evaluate(pi, a, 0, 10, g), "lans::evaluate: episodes = 0 must be at least 1",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::evaluate(pi, a, 1, 0, g), "lans::evaluate: max_frames = 0 must be at least 1",
                       std::invalid_argument);
}
