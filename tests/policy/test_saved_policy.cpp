// Tests of saved_policy: a policy holds its actor, its layout, its action box and its source, checks
// each on the way in, and round-trips through its archive; a forged record is refused naming the field.
#include "lans/policy/saved_policy.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/core/archive.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "tiny_actor.hpp"

namespace {
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t>;
using enc_t = lans::encoding_for<amdp_t>;

amdp_t make_amdp() { return amdp_t(env_t(20), lans::renewal::discrete_gamma::paper()); }

// The PLCY fields in their order, with values a saved_policy would never write.
template <class Actor>
struct forged {
  lans::input_layout layout;
  std::vector<double> low, high;
  std::string source;
  Actor actor;
  template <lans::Archive Ar>
  void serialize(Ar& ar) {
    ar(lans::field("layout", layout), lans::field("low", low), lans::field("high", high),
       lans::field("source", source), lans::field("actor", actor));
  }
};
}  // namespace

TEST_CASE_TEMPLATE("saved_policy: built from a layout or an actor of its sizes; other sizes are refused", T,
                   float, double) {
  using actor_t = lans_test::tiny_actor<T>;
  const lans::input_layout l = enc_t(0.5).layout();
  const lans::saved_policy<actor_t> p(l);
  CHECK(p.layout() == l);
  CHECK(p.actor().obs_dim() == l.dim());
  CHECK(p.actor().act_dim() == l.action_dim);
  CHECK_FALSE(p.has_action_box());
  CHECK(p.source().empty());
  const actor_t trained(l.dim(), 1, 9);
  CHECK(lans::saved_policy<actor_t>(trained, l).actor().params() == trained.params());
  const std::string wrong = "the actor reads " + std::to_string(l.dim() + 1) + " inputs";
  CHECK_THROWS_WITH_AS(lans::saved_policy<actor_t>(actor_t(l.dim() + 1, 1), l),
                       doctest::Contains(wrong.c_str()), std::invalid_argument);
  lans::input_layout none = l;
  none.channel_dims.clear();
  CHECK_THROWS_WITH_AS(lans::saved_policy<actor_t>{none}, doctest::Contains("no channels"),
                       std::invalid_argument);
  lans::input_layout zero_scale = l;
  zero_scale.delta_scale = 0;
  CHECK_THROWS_WITH_AS(lans::saved_policy<actor_t>{zero_scale}, doctest::Contains("delta_scale = 0"),
                       std::invalid_argument);
}

TEST_CASE_TEMPLATE("saved_policy: the action box is checked when set and compared with an AMDP's", T, float,
                   double) {
  using actor_t = lans_test::tiny_actor<T>;
  lans::saved_policy<actor_t> p(enc_t().layout());
  const auto amdp = make_amdp();
  p.require_action_box(amdp.action_low(), amdp.action_high(), "who");  // unknown box: nothing to compare
  p.set_action_box(amdp.action_low(), amdp.action_high());
  REQUIRE(p.has_action_box());
  CHECK(p.action_low() == std::vector<double>{-1.0});
  CHECK(p.action_high() == std::vector<double>{1.0});
  p.require_action_box(amdp.action_low(), amdp.action_high(), "who");
  const std::vector<double> lo{-0.5}, hi{1.0}, two{-1.0, -1.0}, inf{std::numeric_limits<double>::infinity()};
  CHECK_THROWS_WITH_AS(
      p.require_action_box(lo, hi, "who"),
      doctest::Contains("who: action 0 is in [-1, 1] for the policy, in [-0.5, 1] for the AMDP"),
      std::invalid_argument);
  CHECK_THROWS_WITH_AS(p.require_action_box(two, two, "who"),
                       doctest::Contains("the policy acts in 1 dimensions, the AMDP in 2"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(p.set_action_box(hi, lo), doctest::Contains("action 0 has bounds [1, -0.5]"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(p.set_action_box(two, two), doctest::Contains("2 lower and 2 upper bounds for 1"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(p.set_action_box(lo, inf), doctest::Contains("[-0.5, inf]"), std::invalid_argument);
  CHECK(p.action_low() == std::vector<double>{-1.0});  // a refused box leaves the one set before
}

TEST_CASE_TEMPLATE("saved_policy: its archive round-trips every field", T, float, double) {
  using actor_t = lans_test::tiny_actor<T>;
  const auto l = enc_t(0.75).layout();
  lans::saved_policy<actor_t> p(actor_t(l.dim(), 1, 4), l);
  const auto amdp = make_amdp();
  p.set_action_box(amdp.action_low(), amdp.action_high());
  p.set_source("env = point-mass\nseed = 4\n");
  const std::string bytes = lans::to_archive_bytes(p);
  lans::saved_policy<actor_t> q(lans::input_layout::flat(2, 1));
  lans::from_archive_bytes(bytes, "test", q);
  CHECK(q.layout() == l);
  CHECK(q.actor().params() == p.actor().params());
  CHECK(q.action_low() == p.action_low());
  CHECK(q.action_high() == p.action_high());
  CHECK(q.source() == p.source());
  CHECK(lans::to_archive_bytes(q) == bytes);
}

TEST_CASE_TEMPLATE("saved_policy: a forged record is refused naming the field", T, float, double) {
  using actor_t = lans_test::tiny_actor<T>;
  const auto l = enc_t().layout();
  auto read = [](const auto& f) {
    lans::saved_policy<actor_t> q(lans::input_layout::flat(2, 1));
    lans::from_archive_bytes(lans::to_archive_bytes(f), "PLCY", q);
  };
  forged<actor_t> f{l, {-1.0}, {1.0}, "", actor_t(l.dim(), 1)};
  CHECK_NOTHROW(read(f));
  auto bad_scale = f;
  bad_scale.layout.delta_scale = -2;
  CHECK_THROWS_WITH_AS(read(bad_scale), doctest::Contains("PLCY: layout: delta_scale = -2 (must be positive"),
                       lans::record_error);
  auto bad_box = f;
  bad_box.low = {1.0};
  bad_box.high = {-1.0};
  CHECK_THROWS_WITH_AS(read(bad_box), doctest::Contains("action box: action 0 has bounds [1, -1]"),
                       lans::record_error);
  auto one_bound = f;
  one_bound.high.clear();
  CHECK_THROWS_WITH_AS(read(one_bound), doctest::Contains("1 lower and 0 upper bounds"), lans::record_error);
  auto no_box = f;
  no_box.low.clear();
  no_box.high.clear();
  CHECK_NOTHROW(read(no_box));
  // The paper's networks where the record holds tiny ones: the shapes are named.
  lans::saved_policy<lans::nn::actor<T>> big(lans::input_layout::flat(2, 1));
  CHECK_THROWS_WITH_AS(lans::from_archive_bytes(lans::to_archive_bytes(f), "PLCY", big),
                       doctest::Contains("field actor: shape mismatch"), lans::record_error);
}

TEST_CASE("policy_for: a saved policy acts on the AMDP of its layout and box, and only there") {
  using actor_t = lans_test::tiny_actor<float>;
  lans::saved_policy<actor_t> p(enc_t(0.5).layout());
  const auto amdp = make_amdp();
  const auto e = lans::policy_for(p, amdp);
  CHECK(&e.actor() == &p.actor());
  CHECK(e.encoding().delta_scale() == 0.5);
  const std::vector<double> lo{-2.0}, hi{2.0};
  p.set_action_box(lo, hi);
  CHECK_THROWS_WITH_AS((void)lans::policy_for(p, amdp), doctest::Contains("lans::policy_for: action 0"),
                       std::invalid_argument);
  using k2_t = lans::async_env<env_t, lans::renewal::discrete_gamma, 2>;
  const k2_t k2(env_t(20), lans::renewal::discrete_gamma::paper());
  lans::saved_policy<actor_t> k1(enc_t().layout());
  CHECK_THROWS_WITH_AS((void)lans::policy_for(k1, k2),
                       doctest::Contains("the policy reads the last 1 actions"), std::invalid_argument);
}
