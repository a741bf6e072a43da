#include "lans/amdp/async_env.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "../renewal/renewal_checks.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/renewal.hpp"

using lans::renewal::discrete_gamma;

TEST_CASE_TEMPLATE("async_env: the paper's setting, exact and measured ω (Prop. 1)", T, float, double) {
  using env_t = lans::point_mass<T>;
  const int steps = 200000;
  lans::async_env<env_t> amdp(env_t(steps), discrete_gamma::paper(), {lans::episode_start::stationary});
  CHECK(amdp.omega() == doctest::Approx(0.39170).epsilon(1e-4));
  lans::rng g(2024);
  amdp.reset(g);
  std::array<long, 2> hits{};
  typename env_t::action_type u;
  for (int t = 0; t < steps; ++t) {
    u << lans::random::uniform<T>(g, T(-1), T(1));
    const auto r = amdp.step(u);
    for (int i = 0; i < 2; ++i) {
      hits[static_cast<std::size_t>(i)] += r.observation.received[i];
      // The cap bounds δ (docs/paper-readings.md §2).
      CHECK(r.observation.delta[i] <= 4);
    }
  }
  // Renewal CLT: the fraction's sd is sqrt(σ²/(μ³ T)); channels are independent, 5 sd each.
  const auto r = discrete_gamma::paper();
  const double mu = r.mean_interval();
  const double sd = std::sqrt(lans_test::interval_variance(r) / (mu * mu * mu * steps));
  for (int i = 0; i < 2; ++i) {
    const double frac = double(hits[static_cast<std::size_t>(i)]) / steps;
    INFO("channel " << i << " fraction " << frac);
    CHECK(std::abs(frac - amdp.rates()[static_cast<std::size_t>(i)]) < 5 * sd);
  }
  const double omega_hat = double(hits[0] + hits[1]) / (2.0 * steps);
  CHECK(std::abs(omega_hat - amdp.omega()) < 5 * sd / std::sqrt(2.0));
}

TEST_CASE_TEMPLATE("async_env: Eq. 2 semantics of values, δ, imputation and history", T, float, double) {
  using env_t = lans::point_mass<T>;
  using amdp_t = lans::async_env<env_t, lans::renewal::bernoulli, 3>;
  amdp_t amdp(env_t(300), lans::renewal::bernoulli(0.4));
  using enc_t = lans::encoding_for<amdp_t>;
  static_assert(enc_t::dim == 3 + 2 + 3 * 1);
  const enc_t enc;
  lans::rng g(5);
  auto o = amdp.reset(g);
  // Default start: every channel read at t = 0.
  CHECK(o.received.all());
  CHECK((o.delta == 0).all());
  CHECK(o.actions.isZero());
  typename env_t::state_type last_reading = o.values;
  std::array<int, 2> delta{0, 0};
  typename env_t::action_type a1, a2, a3;
  a1 << T(0.1);
  a2 << T(-0.2);
  a3 << T(0.3);
  for (int t = 0; t < 300; ++t) {
    const auto& a = t % 3 == 0 ? a1 : (t % 3 == 1 ? a2 : a3);
    const auto r = amdp.step(a);
    const auto& ob = r.observation;
    CHECK(ob.actions.col(2) == a);
    for (int i = 0; i < 2; ++i) {
      const int off = env_t::space_type::offset(i), dim = env_t::space_type::channel_dim(i);
      if (ob.received[i]) {
        delta[static_cast<std::size_t>(i)] = 0;
        for (int j = off; j < off + dim; ++j) last_reading[j] = ob.values[j];
      } else {
        ++delta[static_cast<std::size_t>(i)];
        for (int j = off; j < off + dim; ++j) CHECK(ob.values[j] == T(0));
      }
      CHECK(ob.delta[i] == delta[static_cast<std::size_t>(i)]);
      for (int j = off; j < off + dim; ++j) CHECK(ob.imputed[j] == last_reading[j]);
    }
    Eigen::Matrix<T, enc_t::dim, 1> x;
    enc.encode(ob, x);
    CHECK(x.template head<3>() == ob.imputed);
    CHECK(x[3] == doctest::Approx(0.25 * ob.delta[0]));
    CHECK(x[4] == doctest::Approx(0.25 * ob.delta[1]));
    CHECK(x.template tail<3>() == Eigen::Map<const Eigen::Matrix<T, 3, 1>>(ob.actions.data()));
    if (t >= 2) CHECK(ob.actions(0, 0) == (t % 3 == 2 ? a1[0] : (t % 3 == 0 ? a2[0] : a3[0])));
  }
}

TEST_CASE("async_env: same seed, same observations; per_channel types") {
  using env_t = lans::point_mass<double>;
  using set = lans::per_channel<lans::renewal::bernoulli, lans::renewal::periodic>;
  lans::async_env<env_t, set> a(env_t(), set(lans::renewal::bernoulli(0.3), lans::renewal::periodic(3)));
  auto b = a;
  CHECK(a.omega() == doctest::Approx((0.3 + 1.0 / 3) / 2));
  lans::rng ga(77), gb(77);
  a.reset(ga);
  b.reset(gb);
  for (int t = 0; t < 100; ++t) {
    const auto ra = a.step(Eigen::Matrix<double, 1, 1>(0.5));
    const auto rb = b.step(Eigen::Matrix<double, 1, 1>(0.5));
    CHECK((ra.observation.received == rb.observation.received).all());
    CHECK(ra.observation.imputed == rb.observation.imputed);
    // The periodic channel reads exactly every third step.
    CHECK(ra.observation.received[1] == ((t + 1) % 3 == 0));
  }
}

TEST_CASE("async_env: stationary start gives P(reading at t) = λ from t = 0") {
  using env_t = lans::point_mass<double>;
  lans::async_env<env_t> amdp(env_t(3), discrete_gamma::paper(), {lans::episode_start::stationary});
  lans::rng g(8);
  const int episodes = 40000;
  std::array<int, 4> hits{};
  for (int e = 0; e < episodes; ++e) {
    hits[0] += amdp.reset(g).received[0];
    for (int t = 1; t <= 3; ++t)
      hits[static_cast<std::size_t>(t)] +=
          amdp.step(Eigen::Matrix<double, 1, 1>(0.0)).observation.received[0];
  }
  const double lambda = discrete_gamma::paper().rate();
  const double sd = std::sqrt(lambda * (1 - lambda) / episodes);
  for (int t = 0; t < 4; ++t)
    CHECK(std::abs(double(hits[static_cast<std::size_t>(t)]) / episodes - lambda) < 5 * sd);
}

TEST_CASE("async_env: per-channel parameters of one type") {
  using env_t = lans::point_mass<double>;
  lans::async_env<env_t, lans::renewal::bernoulli> amdp(
      env_t(), std::array{lans::renewal::bernoulli(0.2), lans::renewal::bernoulli(0.6)});
  CHECK(amdp.rates()[0] == 0.2);
  CHECK(amdp.rates()[1] == 0.6);
  CHECK(amdp.omega() == doctest::Approx(0.4));
}

namespace {
// Emits NaN in its second coordinate after a few steps: the wrapper must refuse it.
struct nan_env : lans::point_mass<double> {
  nan_env() : point_mass(100) {}
  int n = 0;
  lans::step_result<double, 3> step(const action_type& a) {
    auto r = point_mass::step(a);
    if (++n >= 3) r.state[1] = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
};
}  // namespace

TEST_CASE("async_env: non-finite states and actions are errors naming the coordinate") {
  lans::async_env<nan_env> amdp(nan_env{}, discrete_gamma::paper());
  lans::rng g(1);
  amdp.reset(g);
  amdp.step(Eigen::Matrix<double, 1, 1>(0.0));
  amdp.step(Eigen::Matrix<double, 1, 1>(0.0));
  CHECK_THROWS_WITH_AS(amdp.step(Eigen::Matrix<double, 1, 1>(0.0)),
                       doctest::Contains("state[1] (channel 0) = nan must be finite"), std::invalid_argument);
  lans::async_env<lans::point_mass<double>> ok(lans::point_mass<double>{}, discrete_gamma::paper());
  ok.reset(g);
  CHECK_THROWS_WITH_AS(ok.step(Eigen::Matrix<double, 1, 1>(std::numeric_limits<double>::infinity())),
                       doctest::Contains("action[0] = inf"), std::invalid_argument);
}
