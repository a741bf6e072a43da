// Tests of record_inputs: the pairs the Prop. 2 and curvature measurements read from an AMDP, checked
// against the definition written out (act on the encoded observation; õ_t is o_t with the readings of step
// t lost: each channel read at t falls back to its previous hold-last values, its δ to δ_{t−1} + 1).
#include "lans/analysis/async_input.hpp"

#include <stdexcept>
#include <vector>

#include <doctest/doctest.h>

#include "../acting/small_actor.hpp"
#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/renewal.hpp"

namespace {
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t>;
using enc_t = lans::encoding_for<amdp_t>;
namespace an = lans::analysis;

amdp_t target() { return amdp_t(env_t(30), lans::renewal::discrete_gamma::paper()); }

struct reference {
  std::vector<an::policy_sample<float>> samples;
  std::vector<lans::nn::vector<float>> masked;
  int episodes = 0;
  int lost_readings = 0;  // channel readings that õ drops, over all recorded steps
};

// The definition: episodes from g, deterministic actions, o_t recorded for 1 ≤ t < max_frames.
reference by_definition(const lans_test::small_actor& pi, amdp_t& amdp, int observations, int max_frames,
                        lans::rng& g) {
  reference ref;
  const enc_t enc;
  Eigen::MatrixXf x(enc_t::dim, 1);
  while (static_cast<int>(ref.samples.size()) < observations) {
    amdp.reset(g);
    ++ref.episodes;
    auto st = pi.make_step_state();
    amdp_t::observation_type prev = amdp.observation();
    bool ended = false;
    for (int t = 0;; ++t) {
      // The final observation (the episode ended, or the step limit) is seen too, before stopping.
      const bool last = ended || t == max_frames;
      const auto o = amdp.observation();
      enc.encode(o, x.col(0));
      if (t >= 1 && t < max_frames && static_cast<int>(ref.samples.size()) < observations) {
        ref.samples.push_back(
            {lans::nn::vector<float>(x.col(0)), lans::nn::vector<float>(st.hidden().col(0))});
        auto lost = o;
        for (int i = 0; i < amdp_t::n_channels; ++i) {
          if (!o.received[i]) continue;
          ++ref.lost_readings;
          const int off = amdp_t::space_type::offset(i), d = amdp_t::space_type::channel_dim(i);
          lost.imputed.segment(off, d) = prev.imputed.segment(off, d);
          lost.delta[i] = prev.delta[i] + 1;
        }
        lans::nn::vector<float> xm(enc_t::dim);
        enc.encode(lost, xm);
        ref.masked.push_back(xm);
      }
      if (last) break;
      const auto r = amdp.step(lans::to_env_action(pi.act_deterministic(x, st).col(0), amdp));
      prev = o;
      ended = r.terminated || r.truncated;
    }
  }
  return ref;
}
}  // namespace

TEST_CASE("record_inputs gives the definition's pairs, across episodes, o_0 left out") {
  const lans_test::small_actor actor(enc_t::dim, 1, 4);
  const lans::encoded_policy pi(actor, enc_t{});
  // 30-step episodes record o_1 … o_30 (the final observation too): 70 observations take three.
  auto a = target(), b = target();
  lans::rng g1(5), g2(5);
  const auto rec = an::record_inputs(pi, a, 70, 1000, g1);
  const auto ref = by_definition(actor, b, 70, 1000, g2);
  REQUIRE(rec.samples.size() == 70);
  REQUIRE(rec.masked.size() == 70);
  CHECK(ref.episodes == 3);
  // Readings arrive at rate ω̃ ≈ 0.39 per channel, so over 70 steps many are lost in õ.
  CHECK(ref.lost_readings > 20);
  for (std::size_t k = 0; k < rec.samples.size(); ++k) {
    CAPTURE(k);
    CHECK(rec.samples[k].input == ref.samples[k].input);
    CHECK(rec.samples[k].hidden == ref.samples[k].hidden);
    CHECK(rec.masked[k] == ref.masked[k]);
  }
}

TEST_CASE("record_inputs stops each episode's recording at max_frames") {
  const lans_test::small_actor actor(enc_t::dim, 1, 2);
  const lans::encoded_policy pi(actor, enc_t{});
  auto a = target(), b = target();
  lans::rng g1(8), g2(8);
  // Frames 1..9 of each episode: 20 observations take three episodes.
  const auto rec = an::record_inputs(pi, a, 20, 10, g1);
  const auto ref = by_definition(actor, b, 20, 10, g2);
  CHECK(ref.episodes == 3);
  REQUIRE(rec.samples.size() == 20);
  for (std::size_t k = 0; k < rec.samples.size(); ++k) {
    CAPTURE(k);
    CHECK(rec.samples[k].input == ref.samples[k].input);
    CHECK(rec.masked[k] == ref.masked[k]);
  }
  // Each episode's first recorded state is h_0, one step in: not the zero state.
  CHECK_FALSE(rec.samples[0].hidden.isZero());
}

TEST_CASE("record_inputs rejects a count below one, naming it") {
  const lans_test::small_actor actor(enc_t::dim, 1, 2);
  const lans::encoded_policy pi(actor, enc_t{});
  auto a = target();
  lans::rng g(1);
  CHECK_THROWS_WITH_AS((void)an::record_inputs(pi, a, 0, 10, g),
                       "lans::analysis::record_inputs: observations = 0 must be at least 1",
                       std::invalid_argument);
}
