#include "lans/noise/lans_masking.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "batch_fixture.hpp"
#include "lans/env/point_mass.hpp"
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
