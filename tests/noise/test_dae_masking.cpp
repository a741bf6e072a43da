#include "lans/noise/dae_masking.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <stdexcept>

#include "batch_fixture.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/discrete_gamma.hpp"

TEST_CASE_TEMPLATE("dae_masking: zeroes a fraction ν of value coordinates, time-unaware", T, float, double) {
  using env_t = lans::point_mass<T>;
  lans::async_env<env_t> amdp(env_t(2000), lans::renewal::discrete_gamma::paper());
  lans::rng g(41);
  const auto ep = lans_test::record_episode(amdp, g);
  const auto recorded = lans_test::cut_batch(ep, 32, 64, g);
  auto batch = recorded;
  lans::dae_masking(0.5, lans::dae_selection::independent).apply(batch, g);
  // δ and the received mask are untouched (docs/paper-readings.md §7).
  CHECK((batch.delta == recorded.delta).all());
  CHECK((batch.received == recorded.received).all());
  long zeroed = 0, changed_nonzero = 0;
  for (Eigen::Index c = 0; c < batch.imputed.cols(); ++c)
    for (Eigen::Index r = 0; r < batch.imputed.rows(); ++r) {
      if (batch.imputed(r, c) != recorded.imputed(r, c)) {
        ++zeroed;
        if (batch.imputed(r, c) != T(0)) ++changed_nonzero;
      }
    }
  CHECK(changed_nonzero == 0);
  const double n = double(batch.imputed.size());
  // Entries that were already 0 cannot be seen as masked; the recording has none (continuous states).
  CHECK(std::abs(zeroed / n - 0.5) < 5 * std::sqrt(0.25 / n));
  CHECK_THROWS_WITH_AS(lans::dae_masking(1.5), "lans::dae_masking: nu = 1.5 must lie in [0, 1]",
                       std::invalid_argument);
}

TEST_CASE_TEMPLATE("dae_masking: the fixed mode masks exactly round(ν·d) coordinates per step, uniformly", T,
                   float, double) {
  using env_t = lans::point_mass<T>;
  lans::async_env<env_t> amdp(env_t(2000), lans::renewal::discrete_gamma::paper());
  lans::rng g(43);
  const auto ep = lans_test::record_episode(amdp, g);
  auto recorded = lans_test::cut_batch(ep, 32, 64, g);
  // Shifted away from 0 (the velocity starts at 0), so that a 0 is a masked coordinate.
  recorded.imputed.array() += T(10);
  REQUIRE((recorded.imputed.array() != T(0)).all());
  for (double nu : {0.5, 0.34, 1.0}) {
    CAPTURE(nu);
    const lans::dae_masking dae(nu);
    CHECK(dae.mode() == lans::dae_selection::fixed);
    const int k = dae.masked_count(3);
    CHECK(k == static_cast<int>(std::lround(nu * 3)));
    auto batch = recorded;
    dae.apply(batch, g);
    std::array<long, 3> per_coordinate{};
    for (Eigen::Index c = 0; c < batch.imputed.cols(); ++c) {
      int zeros = 0;
      for (int r = 0; r < 3; ++r) {
        const bool z = batch.imputed(r, c) == T(0);
        zeros += z;
        per_coordinate[static_cast<std::size_t>(r)] += z;
        if (!z) CHECK(batch.imputed(r, c) == recorded.imputed(r, c));
      }
      CHECK(zeros == k);
    }
    // Uniform choice: each coordinate is masked with probability k/d at every step.
    const double n = double(batch.imputed.cols()), p = k / 3.0;
    for (long m : per_coordinate) CHECK(std::abs(m / n - p) <= 5 * std::sqrt(p * (1 - p) / n) + 1e-12);
    CHECK((batch.delta == recorded.delta).all());
  }
  lans::dae_selection m{};
  lans::parse_config_value("independent", m);
  CHECK(m == lans::dae_selection::independent);
  CHECK(lans::to_string(m) == "independent");
  CHECK_THROWS_WITH_AS(lans::parse_config_value("all", m), doctest::Contains("dae_mode = \"all\" is unknown"),
                       std::invalid_argument);
}
