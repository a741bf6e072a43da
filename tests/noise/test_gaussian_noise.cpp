#include "lans/noise/gaussian_noise.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "batch_fixture.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/discrete_gamma.hpp"

TEST_CASE_TEMPLATE("gaussian_noise: additive N(0, σ²) on values only", T, float, double) {
  using env_t = lans::point_mass<T>;
  lans::async_env<env_t> amdp(env_t(2000), lans::renewal::discrete_gamma::paper());
  lans::rng g(43);
  const auto ep = lans_test::record_episode(amdp, g);
  const auto recorded = lans_test::cut_batch(ep, 32, 64, g);
  auto batch = recorded;
  const double sigma = 0.3;
  lans::gaussian_noise(sigma).apply(batch, g);
  CHECK((batch.delta == recorded.delta).all());
  const Eigen::ArrayXXd diff = (batch.imputed - recorded.imputed).template cast<double>().array();
  const double n = double(diff.size());
  const double mean = diff.mean();
  const double var = (diff - mean).square().sum() / (n - 1);
  CHECK(std::abs(mean) < 5 * sigma / std::sqrt(n));
  // Var of the sample variance of a normal is 2σ⁴/(n − 1).
  CHECK(std::abs(var - sigma * sigma) < 5 * std::sqrt(2.0 / (n - 1)) * sigma * sigma);
  CHECK_THROWS_WITH_AS(lans::gaussian_noise(-1.0), "lans::gaussian_noise: sigma = -1 must be non-negative",
                       std::invalid_argument);
  CHECK_THROWS_AS(lans::gaussian_noise(std::numeric_limits<double>::infinity()), std::invalid_argument);
}
