#include "lans/env/point_mass.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "lans/env/environment_concepts.hpp"

static_assert(lans::Environment<lans::point_mass<float>>);
static_assert(lans::Environment<lans::point_mass<double>>);

TEST_CASE_TEMPLATE("point_mass: deterministic per seed, truncates at max_steps", T, float, double) {
  using env_t = lans::point_mass<T>;
  env_t a(50), b(50);
  lans::rng ga(4), gb(4);
  auto sa = a.reset(ga);
  auto sb = b.reset(gb);
  CHECK(sa == sb);
  typename env_t::action_type u;
  u << T(0.5);
  for (int t = 1; t <= 50; ++t) {
    const auto ra = a.step(u);
    const auto rb = b.step(u);
    CHECK(ra.state == rb.state);
    CHECK(ra.reward == rb.reward);
    CHECK(ra.truncated == (t == 50));
    CHECK_FALSE(ra.terminated);
    CHECK(std::abs(double(ra.state[0])) <= 2.0);
  }
}

TEST_CASE("point_mass: a goal-seeking controller beats random actions") {
  lans::point_mass<double> env;
  lans::rng g(12);
  auto run = [&](auto policy) {
    double total = 0;
    const int episodes = 200;
    for (int e = 0; e < episodes; ++e) {
      auto s = env.reset(g);
      for (bool done = false; !done;) {
        const auto r = env.step(policy(s));
        total += r.reward;
        s = r.state;
        done = r.truncated || r.terminated;
      }
    }
    return total / episodes;
  };
  const double random_return = run(
      [&](const auto&) { return Eigen::Matrix<double, 1, 1>(lans::random::uniform<double>(g, -1.0, 1.0)); });
  const double pd_return = run([](const auto& s) {
    return Eigen::Matrix<double, 1, 1>(std::clamp(2.0 * (s[2] - s[0]) - 1.5 * s[1], -1.0, 1.0));
  });
  INFO("random " << random_return << " pd " << pd_return);
  CHECK(random_return < -50.0);
  CHECK(pd_return > -25.0);
}

TEST_CASE("point_mass: bad input") {
  CHECK_THROWS_WITH_AS(lans::point_mass<double>(0), "lans::point_mass: max_steps = 0 must be at least 1",
                       std::invalid_argument);
  lans::point_mass<double> env;
  lans::rng g(1);
  env.reset(g);
  CHECK_THROWS_WITH_AS(env.step(Eigen::Matrix<double, 1, 1>(std::numeric_limits<double>::quiet_NaN())),
                       doctest::Contains("action[0] = nan"), std::invalid_argument);
}
