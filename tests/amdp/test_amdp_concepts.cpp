#include "lans/amdp/amdp_concepts.hpp"

#include <doctest/doctest.h>

#include "lans/amdp/async_env.hpp"
#include "lans/amdp/at_omega.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/renewal.hpp"

namespace {
using pm = lans::point_mass<double>;
using amdp_t = lans::async_env<pm>;
using thinned_t = decltype(lans::at_omega(std::declval<const amdp_t&>(), 0.2));
using mixed_t = lans::async_env<pm, lans::per_channel<lans::renewal::bernoulli, lans::renewal::periodic>, 3>;

// An AMDP written by hand on top of async_env: everything the concept asks, nothing more.
struct minimal {
  using inner = lans::async_env<lans::point_mass<float>, lans::renewal::bernoulli, 0>;
  using scalar_type = inner::scalar_type;
  using space_type = inner::space_type;
  using action_type = inner::action_type;
  using observation_type = inner::observation_type;
  using encoding_type = inner::encoding_type;
  using step_type = inner::step_type;
  static constexpr int action_dim = inner::action_dim, history = 0, input_dim = inner::input_dim;
  inner a{lans::point_mass<float>(10), lans::renewal::bernoulli(0.5)};
  const observation_type& reset(lans::rng& g) { return a.reset(g); }
  step_type step(const action_type& u) { return a.step(u); }
  [[nodiscard]] const observation_type& observation() const { return a.observation(); }
  [[nodiscard]] const encoding_type& encoding() const { return a.encoding(); }
  [[nodiscard]] double omega() const { return a.omega(); }
  [[nodiscard]] lans::episode_start start_mode() const { return a.start_mode(); }
  [[nodiscard]] int sample_interval(int i, lans::rng& g) const { return a.sample_interval(i, g); }
  [[nodiscard]] action_type action_low() const { return a.action_low(); }
  [[nodiscard]] action_type action_high() const { return a.action_high(); }
};
struct no_encoding : minimal {
  void encoding() const {}
};
}  // namespace

static_assert(lans::AsyncMdp<amdp_t>);
static_assert(lans::AsyncMdp<thinned_t>, "A[omega] must be trainable and evaluable like its target");
static_assert(!std::is_same_v<thinned_t, amdp_t>);
static_assert(lans::AsyncMdp<mixed_t>);
static_assert(lans::AsyncMdp<minimal>);
static_assert(!lans::AsyncMdp<no_encoding>);
static_assert(!lans::AsyncMdp<pm>, "a fully observed MDP is not an AMDP");
static_assert(!lans::AsyncMdp<int>);

template <lans::AsyncMdp A>
int input_rows(const A& a) {
  return static_cast<int>(a.encoding().groups().size());
}

TEST_CASE("AsyncMdp: a constrained function takes the target, A[ω] and a user's AMDP") {
  const amdp_t a(pm(10), lans::renewal::discrete_gamma::paper());
  CHECK(input_rows(a) == amdp_t::input_dim);
  CHECK(input_rows(lans::at_omega(a, 0.2)) == amdp_t::input_dim);
  CHECK(input_rows(minimal{}) == minimal::input_dim);
  CHECK(lans::omega(lans::at_omega(a, 0.2)) == doctest::Approx(0.2).epsilon(1e-12));
}
