#include "lans/noise/lans_masking.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <vector>

#include "batch_fixture.hpp"
#include "lans/amdp/at_omega.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/noise/dae_masking.hpp"
#include "lans/noise/gaussian_noise.hpp"
#include "lans/noise/no_noise.hpp"
#include "lans/renewal/discrete_gamma.hpp"

namespace {
template <class T>
auto paper_episode(lans::rng& g) {
  using env_t = lans::point_mass<T>;
  lans::async_env<env_t> amdp(env_t(4000), lans::renewal::discrete_gamma::paper());
  return lans_test::record_episode(amdp, g);
}
}  // namespace

TEST_CASE_TEMPLATE("lans_masking: masked fraction of received readings is (1 − c)/2", T, float, double) {
  lans::rng g(17);
  const auto ep = paper_episode<T>(g);
  for (double c : {0.1, 0.5, 0.9}) {
    CAPTURE(c);
    const lans::lans_masking policy(c);
    long received = 0, masked = 0;
    const int batches = 200, B = 32, L = 64;
    for (int k = 0; k < batches; ++k) {
      auto batch = lans_test::cut_batch(ep, B, L, g);
      const long before = batch.received.count();
      policy.apply(batch, g);
      received += before;
      masked += before - batch.received.count();
    }
    // Each sub-trajectory's masking probability is 1 − c_b, c_b ~ U[c, 1]: the mean is (1 − c)/2. The
    // fraction's variance is Var(U[c,1])/(#sub-trajectories) plus the binomial part.
    const double expected = (1.0 - c) / 2.0;
    const double n_sub = double(batches) * B;
    const double sd = std::sqrt((1 - c) * (1 - c) / 12.0 / n_sub + 0.25 / double(received));
    const double frac = double(masked) / double(received);
    INFO("masked fraction " << frac << " expected " << expected << " sd " << sd);
    CHECK(std::abs(frac - expected) < 5 * sd);
  }
}

TEST_CASE_TEMPLATE("lans_masking: δ and imputed values equal a brute-force recomputation", T, float, double) {
  lans::rng g(23);
  const auto ep = paper_episode<T>(g);
  const auto recorded = lans_test::cut_batch(ep, 32, 64, g);
  auto batch = recorded;
  lans::lans_masking(0.3).apply(batch, g);
  // Masking only removes readings.
  CHECK((batch.received <= recorded.received).all());
  CHECK(batch.received.count() < recorded.received.count());
  lans_test::check_against_brute_force(recorded, batch);
}

TEST_CASE("lans_masking: c = 1 reproduces the target, bad c is rejected") {
  lans::rng g(29);
  const auto ep = paper_episode<double>(g);
  const auto recorded = lans_test::cut_batch(ep, 8, 32, g);
  auto batch = recorded;
  lans::lans_masking(1.0).apply(batch, g);
  CHECK((batch.received == recorded.received).all());
  CHECK(batch.imputed == recorded.imputed);
  CHECK((batch.delta == recorded.delta).all());
  CHECK_THROWS_WITH_AS(lans::lans_masking(0.0), "lans::lans_masking: c = 0 must lie in (0, 1]",
                       std::invalid_argument);
  CHECK_THROWS_AS(lans::lans_masking(1.5), std::invalid_argument);
}

TEST_CASE("lans_masking: same seed, same mask") {
  lans::rng g(31);
  const auto ep = paper_episode<double>(g);
  const auto recorded = lans_test::cut_batch(ep, 8, 32, g);
  auto a = recorded, b = recorded;
  lans::rng ga(5), gb(5);
  lans::lans_masking(0.5).apply(a, ga);
  lans::lans_masking(0.5).apply(b, gb);
  CHECK((a.received == b.received).all());
  CHECK(a.imputed == b.imputed);
}

namespace {
// A deterministic MDP whose two one-dimensional channels read t + 1 at step t: an imputed value names
// the step it was read at (0: before the episode), so (value, δ) pins down the reading history.
struct clock_env {
  using scalar_type = double;
  using space_type = lans::signaled_space<1, 1>;
  using state_type = Eigen::Matrix<double, 2, 1>;
  using action_type = Eigen::Matrix<double, 1, 1>;
  static constexpr int action_dim = 1;
  int t = 0;
  state_type reset(lans::rng&) {
    t = 0;
    return state_type::Constant(1.0);
  }
  lans::step_result<double, 2> step(const action_type&) {
    ++t;
    return {state_type::Constant(t + 1.0), 0.0, false, t >= 60};
  }
  [[nodiscard]] action_type action_low() const { return action_type::Constant(-1); }
  [[nodiscard]] action_type action_high() const { return action_type::Constant(1); }
};
using clock_amdp = lans::async_env<clock_env>;

lans_test::recorded_episode<clock_amdp> clock_episode(clock_amdp& a, lans::rng& g, int frames) {
  lans_test::recorded_episode<clock_amdp> ep;
  ep.obs.push_back(a.reset(g));
  for (int t = 0; t < frames; ++t) ep.obs.push_back(a.step(clock_amdp::action_type::Zero()).observation);
  return ep;
}

// Counts of (position, channel, value, δ) over many windows.
using law = std::map<std::array<int, 4>, long>;
}  // namespace

TEST_CASE("lans_masking with the history: a masked window is an exact sample of A[ω_b] from its first step") {
  const double c = 0.5;
  const int L = 8, N = 12000;
  for (auto start : {lans::episode_start::all_read, lans::episode_start::stationary}) {
    for (int w : {0, 1, 6}) {
      CAPTURE(static_cast<int>(start));
      CAPTURE(w);
      const clock_amdp target(clock_env{}, lans::renewal::discrete_gamma::paper(), {start});
      // LANS masking of windows cut from recorded episodes of the target...
      law masked, direct;
      lans::rng g(101);
      for (int n = 0; n < N; n += 50) {
        std::vector<lans_test::recorded_episode<clock_amdp>> eps;
        clock_amdp a = target;
        for (int k = 0; k < 50; ++k) eps.push_back(clock_episode(a, g, w + L));
        const std::vector<int> starts(50, w);
        auto batch = lans_test::cut_windows(eps, starts, L, a);
        lans::lans_masking(c).apply(batch, g, lans_test::history_of(eps, starts, a));
        for (int b = 0; b < 50; ++b)
          for (int t = 0; t < L; ++t)
            for (int i = 0; i < 2; ++i) {
              const auto col = batch.column(t, b);
              ++masked[{t, i, static_cast<int>(batch.imputed(i, col)), batch.delta(i, col)}];
            }
      }
      // ...against A[ω_b] itself, ω_b ~ U[c ω̃, ω̃], on the same (deterministic) state trajectory.
      lans::rng h(202);
      for (int n = 0; n < N; ++n) {
        auto thin = lans::at_omega(target, target.omega() * lans::random::uniform<double>(h, c, 1.0));
        auto o = thin.reset(h);
        for (int f = 0; f < w + L; ++f) {
          if (f >= w)
            for (int i = 0; i < 2; ++i) ++direct[{f - w, i, static_cast<int>(o.imputed[i]), o.delta[i]}];
          o = thin.step(clock_amdp::action_type::Zero()).observation;
        }
      }
      // Every outcome's frequency agrees within 5 standard errors of a difference of two proportions.
      law keys = masked;
      for (const auto& [k, v] : direct) keys[k] += 0;
      int checked = 0;
      for (const auto& entry : keys) {
        // Not a structured binding: INFO's lambda cannot name one before clang 16.
        const auto& k = entry.first;
        const double p1 = masked[k] / double(N), p2 = direct[k] / double(N);
        const double p = 0.5 * (p1 + p2);
        const double se = std::sqrt(std::max(p * (1 - p), 1.0 / N) * 2.0 / N);
        INFO("t " << k[0] << " channel " << k[1] << " value " << k[2] << " delta " << k[3] << ": masked "
                  << p1 << ", A[omega_b] " << p2);
        CHECK(std::abs(p1 - p2) < 5 * se);
        ++checked;
      }
      CHECK(checked > 4 * L);
    }
  }
}

TEST_CASE("every noise policy at c = 1 (ν = 0, σ = 0) is the identity on replayed windows, both starts") {
  for (auto start : {lans::episode_start::all_read, lans::episode_start::stationary}) {
    CAPTURE(static_cast<int>(start));
    using env_t = lans::point_mass<double>;
    using amdp_t = lans::async_env<env_t>;
    const amdp_t a(env_t(80), lans::renewal::discrete_gamma::paper(), {start});
    lans::rng g(7);
    std::vector<lans_test::recorded_episode<amdp_t>> eps;
    std::vector<int> starts;
    for (int k = 0; k < 40; ++k) {
      amdp_t copy = a;
      eps.push_back(lans_test::record_episode(copy, g));
      starts.push_back(k % 4 == 0 ? 0 : static_cast<int>(lans::random::uniform_index(g, 60)));
    }
    const auto recorded = lans_test::cut_windows(eps, starts, 16, a);
    const auto history = lans_test::history_of(eps, starts, a);
    auto lans_b = recorded, none_b = recorded, dae_b = recorded, gauss_b = recorded;
    lans::lans_masking(1.0).apply(lans_b, g, history);
    lans::no_noise{}.apply(none_b, g, history);
    lans::dae_masking(0.0).apply(dae_b, g, history);
    lans::gaussian_noise(0.0).apply(gauss_b, g, history);
    for (const auto* b : {&lans_b, &none_b, &dae_b, &gauss_b}) {
      CHECK((b->received == recorded.received).all());
      CHECK((b->delta == recorded.delta).all());
      CHECK(b->imputed == recorded.imputed);
    }
    // The stationary start's recorded ages survive recomputation at windows starting at frame 0.
    int aged = 0;
    for (int b = 0; b < 40; ++b)
      if (starts[static_cast<std::size_t>(b)] == 0)
        aged += (recorded.delta.col(recorded.column(0, b)) > 0).any();
    if (start == lans::episode_start::stationary) CHECK(aged > 0);
  }
}
