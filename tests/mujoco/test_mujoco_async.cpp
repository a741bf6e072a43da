// Received fraction of long asynchronous rollouts against the exact ω of the renewal configuration.
//
// With `episode_start::stationary` every channel is in its renewal equilibrium at every step, so
// P(channel i received at t) = λ_i exactly, episode boundaries included. Episodes are independent
// (each reset draws fresh phases), so each is one batch: the fraction Σ_e h_e / Σ_e L_e (h_e readings
// in an episode of L_e observations) has standard error sqrt(Σ_e (h_e − λ L_e)²) / Σ_e L_e. A few long
// episodes estimate that poorly, so the renewal-theory value is a floor: over T steps the count has
// variance ≈ T·σ²/μ³ (σ², μ the interval variance and mean). The tolerance is 5 standard errors.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "lans_mujoco/tasks.hpp"

namespace lm = lans_mujoco;

namespace {

// σ²/μ³ of a renewal process, from its interval pmf (summed until the tail is negligible).
template <class R>
double count_variance_rate(const R& r) {
  const int kmax = r.max_interval() > 0 ? r.max_interval() : 100000;
  double m1 = 0.0;
  double m2 = 0.0;
  for (int k = 1; k <= kmax; ++k) {
    const double p = r.pmf(k);
    m1 += k * p;
    m2 += static_cast<double>(k) * k * p;
    if (r.max_interval() == 0 && r.survival(k) < 1e-15) break;
  }
  return (m2 - m1 * m1) / (m1 * m1 * m1);
}

template <class Async>
void check_received_fraction(Async& w, int steps, std::uint64_t seed) {
  constexpr int n = Async::n_channels;
  const auto rates = w.rates();
  lans::rng g(seed);
  std::array<long, n> hits{};
  std::array<long, n> episode_hits{};
  std::array<double, n> batch_var{};  // Σ_e (h_e − λ L_e)²
  double mean_batch_var = 0.0;        // the same for the channel mean
  long observations = 0;
  long episode_length = 0;
  auto count = [&](const auto& obs) {
    for (int i = 0; i < n; ++i) episode_hits[static_cast<std::size_t>(i)] += obs.received[i] ? 1 : 0;
    ++episode_length;
  };
  auto close_episode = [&] {
    double mean_dev = 0.0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      const double dev =
          static_cast<double>(episode_hits[i]) - rates[i] * static_cast<double>(episode_length);
      batch_var[i] += dev * dev;
      mean_dev += dev / n;
      hits[i] += episode_hits[i];
      episode_hits[i] = 0;
    }
    mean_batch_var += mean_dev * mean_dev;
    observations += episode_length;
    episode_length = 0;
  };
  count(w.reset(g));
  for (int t = 0; t < steps; ++t) {
    typename Async::action_type a;
    for (int i = 0; i < Async::action_dim; ++i) a[i] = lans::random::uniform(g, -1.0, 1.0);
    const auto r = w.step(a);
    count(r.observation);
    if (r.terminated || r.truncated) {
      close_episode();
      count(w.reset(g));
    }
  }
  close_episode();
  const auto T = static_cast<double>(observations);
  double total = 0.0;
  double asym_var_sum = 0.0;
  w.for_each_renewal([&](int i, const auto& proc) {
    const auto ui = static_cast<std::size_t>(i);
    const double frac = static_cast<double>(hits[ui]) / T;
    const double v = count_variance_rate(proc);
    asym_var_sum += v;
    total += frac;
    const double tol = 5.0 * std::sqrt(std::max(v * T, batch_var[ui])) / T + 1e-12;
    CHECK_MESSAGE(std::abs(frac - rates[ui]) <= tol,
                  "channel " << i << ": received " << frac << ", λ " << rates[ui] << ", tolerance " << tol);
  });
  const double measured = total / n;
  const double tol = 5.0 * std::sqrt(std::max(asym_var_sum * T / (n * n), mean_batch_var)) / T;
  MESSAGE(std::string(Async::env_type::name)
          << ": received fraction " << measured << " vs ω " << w.omega() << " (tolerance " << tol << ", "
          << observations << " observations × " << n << " channels)");
  CHECK(std::abs(measured - w.omega()) <= tol);
}

constexpr lans::async_options stationary{lans::episode_start::stationary};

}  // namespace

TEST_CASE_TEMPLATE("paper renewal: measured received fraction matches ω = 0.39170", T, lm::half_cheetah,
                   lm::hopper, lm::walker2d, lm::ant, lm::reacher) {
  auto w = lm::make_paper_async<T>(T{}, stationary);
  CHECK(w.omega() == doctest::Approx(0.39170).epsilon(1e-4));
  check_received_fraction(w, 20000, 77);
}

TEST_CASE("mixed per-channel processes chosen by name: fraction matches the exact mean rate") {
  auto w = lm::make_async<lm::hopper>(
      "gamma; rootx=always; rootz=bernoulli(0.5); foot_joint=periodic(3); "
      "thigh_joint=gamma_conditioned(2,1,6)",
      lm::hopper{}, stationary);
  const double g = lans::renewal::discrete_gamma::paper().rate();
  const double gc = lans::renewal::discrete_gamma(2, 1, 6, lans::renewal::truncation::condition).rate();
  CHECK(w.omega() == doctest::Approx((1.0 + 0.5 + g + gc + g + 1.0 / 3.0) / 6.0));
  check_received_fraction(w, 40000, 78);
}

TEST_CASE("compile-time per-channel processes (lans::per_channel) on Reacher") {
  using namespace lans::renewal;
  using R = lans::per_channel<discrete_gamma, bernoulli, always, periodic>;
  lans::async_env<lm::reacher, R> w(
      lm::reacher{}, R(discrete_gamma::paper(), bernoulli(0.25), always{}, periodic(4)), stationary);
  CHECK(w.omega() == doctest::Approx((discrete_gamma::paper().rate() + 0.25 + 1.0 + 0.25) / 4.0));
  check_received_fraction(w, 40000, 79);
}

TEST_CASE("default start (all channels read at reset): long HalfCheetah episodes still give ω") {
  // Each reset restarts every channel's renewal clock; over 1000-step episodes that shifts the
  // fraction by O(1/1000), well inside the tolerance below (10× the stationary standard error).
  auto w = lm::make_paper_async<lm::half_cheetah>();
  lans::rng g(80);
  long hits = 0;
  long total = 0;
  w.reset(g);
  for (int t = 0; t < 20000; ++t) {
    typename lm::half_cheetah::action_type a;
    for (int i = 0; i < 6; ++i) a[i] = lans::random::uniform(g, -1.0, 1.0);
    const auto r = w.step(a);
    hits += r.observation.received.count();
    total += w.n_channels;
    if (r.truncated) w.reset(g);
  }
  const double frac = static_cast<double>(hits) / static_cast<double>(total);
  const double se =
      std::sqrt(9 * count_variance_rate(lans::renewal::discrete_gamma::paper())) / (9 * std::sqrt(20000.0));
  MESSAGE("HalfCheetah, all-read start: received fraction " << frac << " vs ω " << w.omega());
  CHECK(std::abs(frac - w.omega()) <= 10 * se);
}
