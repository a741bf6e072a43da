#include "lans/amdp/at_omega.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "../renewal/renewal_checks.hpp"
#include "delegating_amdp.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/renewal.hpp"

using lans::renewal::discrete_gamma;

TEST_CASE("at_omega: A[ω] has exactly ω, by thinning every channel with c = ω/ω̃ (Eq. 5)") {
  using env_t = lans::point_mass<double>;
  lans::async_env<env_t> target(env_t(200000), discrete_gamma::paper(), {lans::episode_start::stationary});
  for (double w : {0.05, 0.2, 0.3, target.omega()}) {
    CAPTURE(w);
    auto noisy = lans::at_omega(target, w);
    CHECK(lans::omega(noisy) == doctest::Approx(w).epsilon(1e-14));
    for (double l : noisy.rates()) CHECK(l == doctest::Approx(w).epsilon(1e-14));
  }
  // Measured: a long rollout of A[0.2] receives 20% of the readings (renewal CLT tolerance).
  auto noisy = lans::at_omega(target, 0.2);
  lans::rng g(99);
  noisy.reset(g);
  long hits = 0;
  const int steps = 200000;
  for (int t = 0; t < steps; ++t)
    hits += noisy.step(Eigen::Matrix<double, 1, 1>(0.0)).observation.received.count();
  const auto& proc = noisy.renewals()[0];
  const double mu = proc.mean_interval();
  const double sd = std::sqrt(lans_test::interval_variance(proc) / (mu * mu * mu * steps)) / std::sqrt(2.0);
  CHECK(std::abs(double(hits) / (2.0 * steps) - 0.2) < 5 * sd);
}

TEST_CASE("at_omega: heterogeneous channels keep their own types") {
  using env_t = lans::point_mass<double>;
  using set = lans::per_channel<lans::renewal::bernoulli, lans::renewal::periodic>;
  lans::async_env<env_t, set, 2> a(env_t(), set(lans::renewal::bernoulli(0.6), lans::renewal::periodic(2)));
  auto b = lans::at_omega(a, 0.11);
  CHECK(b.omega() == doctest::Approx(0.11));
  CHECK(b.rates()[0] / b.rates()[1] == doctest::Approx(0.6 / 0.5));
  static_assert(decltype(b)::history == 2);
}

TEST_CASE("at_omega: ω outside (0, ω̃] is an error naming ω") {
  using env_t = lans::point_mass<double>;
  lans::async_env<env_t> target(env_t(), discrete_gamma::paper());
  CHECK_THROWS_WITH_AS(lans::at_omega(target, 0.5),
                       doctest::Contains("omega = 0.5 exceeds the target's omega = 0.3917:"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::at_omega(target, 1.5), "lans::at_omega: omega = 1.5 must lie in [0, 1]",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::at_omega(target, -0.1), doctest::Contains("omega = -0.1"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(lans::at_omega(target, 0.0), doctest::Contains("must be positive"),
                       std::invalid_argument);
}

namespace {
// W1 between two laws on the two points {s, ⊥} by solving the transport LP: the coupling has one free
// entry γ_ss, bounded by the marginals; the cost is linear in it, so its minimum is at a vertex, and
// we also scan the interior to confirm no cheaper coupling exists.
double w1_two_point(double p_s, double q_s, double d) {
  const double lo = std::max(0.0, p_s + q_s - 1.0), hi = std::min(p_s, q_s);
  auto cost = [&](double g_ss) {
    const double g_sb = p_s - g_ss, g_bs = q_s - g_ss;  // mass moved between s and ⊥
    return (g_sb + g_bs) * d;
  };
  double best = std::min(cost(lo), cost(hi));
  for (int k = 0; k <= 1000; ++k) best = std::min(best, cost(lo + (hi - lo) * k / 1000.0));
  return best;
}
}  // namespace

TEST_CASE("Prop. 4: W1(O_{ω+h}(·|s), O_ω(·|s)) = |h|·d(s, ⊥)") {
  using env_t = lans::point_mass<double>;
  lans::async_env<env_t> target(env_t(), discrete_gamma::paper());
  const Eigen::Vector3d s(0.7, -0.2, 0.4);
  const double d = s.norm();  // ⊥ = 0 (App. A.2)
  for (double w : {0.1, 0.2, 0.3}) {
    for (double h : {-0.05, -1e-3, 1e-3, 0.05}) {
      CAPTURE(w);
      CAPTURE(h);
      // O_ω(s | s) is the channel rate of A[ω] (Prop. 3); each channel of A[ω] has rate ω here.
      const double p = lans::at_omega(target, w).rates()[0];
      const double q = lans::at_omega(target, w + h).rates()[0];
      CHECK(w1_two_point(p, q, d) == doctest::Approx(std::abs(h) * d).epsilon(1e-9));
    }
  }
}

namespace {
// A user's AMDP that is not an async_env: it delegates to one and thins through its own member, so that
// at_omega works on it as the concept promises.
using wrapped_inner = lans::async_env<lans::point_mass<double>, lans::renewal::bernoulli>;
struct wrapped_amdp : lans_test::delegating_amdp<wrapped_inner> {
  wrapped_amdp()
      : delegating_amdp{wrapped_inner(lans::point_mass<double>(100), lans::renewal::bernoulli(0.6))} {}
  int* thinned_calls = nullptr;
  [[nodiscard]] auto thinned(double c) const {
    if (thinned_calls != nullptr) ++*thinned_calls;
    return a.thinned(c);
  }
};
struct unthinnable : wrapped_amdp {
  void thinned(double) const = delete;
};
}  // namespace

static_assert(lans::AsyncMdp<wrapped_amdp> && lans::ThinnableAsyncMdp<wrapped_amdp>);
static_assert(lans::ThinnableAsyncMdp<lans::async_env<lans::point_mass<double>>>);
static_assert(lans::AsyncMdp<unthinnable> && !lans::ThinnableAsyncMdp<unthinnable>,
              "an AMDP without thinned(c) has no A[omega]");

TEST_CASE("at_omega: any ThinnableAsyncMdp, not only async_env, through its thinned(c)") {
  int calls = 0;
  wrapped_amdp w;
  w.thinned_calls = &calls;
  const auto noisy = lans::at_omega(w, 0.3);
  CHECK(calls == 1);
  CHECK(noisy.omega() == doctest::Approx(0.3).epsilon(1e-14));
  CHECK_THROWS_WITH_AS((void)lans::at_omega(w, 0.75), doctest::Contains("omega = 0.75 exceeds"),
                       std::invalid_argument);
}
