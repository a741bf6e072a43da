#include "lans/amdp/amdp_concepts.hpp"

#include <doctest/doctest.h>

#include "delegating_amdp.hpp"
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
using minimal_inner = lans::async_env<lans::point_mass<float>, lans::renewal::bernoulli, 0>;
struct minimal : lans_test::delegating_amdp<minimal_inner> {
  minimal() : delegating_amdp{minimal_inner(lans::point_mass<float>(10), lans::renewal::bernoulli(0.5))} {}
};
struct no_start_mode : minimal {
  void start_mode() const {}
};
// An observation of another action history than the AMDP declares is not an AMDP's.
struct wrong_history : minimal {
  static constexpr int history = 2;
};
}  // namespace

static_assert(lans::AsyncMdp<amdp_t>);
static_assert(lans::AsyncMdp<thinned_t>, "A[omega] must be trainable and evaluable like its target");
static_assert(!std::is_same_v<thinned_t, amdp_t>);
static_assert(lans::AsyncMdp<mixed_t>);
static_assert(lans::AsyncMdp<minimal>);
static_assert(!lans::AsyncMdp<no_start_mode>);
static_assert(!lans::AsyncMdp<wrong_history>);
static_assert(!lans::AsyncMdp<pm>, "a fully observed MDP is not an AMDP");
static_assert(!lans::AsyncMdp<int>);

// The policy's input for any AMDP: encoding_for reads its observations.
template <lans::AsyncMdp A>
int input_rows(const A&) {
  return static_cast<int>(lans::encoding_for<A>().groups().size());
}

TEST_CASE("AsyncMdp: a constrained function takes the target, A[ω] and a user's AMDP") {
  const amdp_t a(pm(10), lans::renewal::discrete_gamma::paper());
  constexpr int rows = 3 + 2 + 1;  // the point mass's values, one δ per channel, k = 1 action
  CHECK(input_rows(a) == rows);
  CHECK(input_rows(lans::at_omega(a, 0.2)) == rows);
  CHECK(input_rows(minimal{}) == 3 + 2);
  CHECK(lans::omega(lans::at_omega(a, 0.2)) == doctest::Approx(0.2).epsilon(1e-12));
  static_assert(std::is_same_v<lans::encoding_for<amdp_t>, lans::encoding_for<thinned_t>>,
                "A[omega] reads like its target: one policy acts on both");
}
