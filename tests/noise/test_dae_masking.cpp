#include "lans/noise/dae_masking.hpp"

#include <doctest/doctest.h>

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
  lans::dae_masking(0.5).apply(batch, g);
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
