#include "lans/data/imputation.hpp"

#include <doctest/doctest.h>

#include "batch_fixture.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/bernoulli.hpp"

TEST_CASE_TEMPLATE("recompute_imputation: equals the hold-last definition after arbitrary masking", T, float,
                   double) {
  using env_t = lans::point_mass<T>;
  lans::async_env<env_t, lans::renewal::bernoulli> amdp(env_t(400), lans::renewal::bernoulli(0.5));
  lans::rng g(3);
  const auto ep = lans_test::record_episode(amdp, g);
  auto batch = lans_test::cut_batch(ep, 16, 40, g);
  // Recorded data is already consistent: recomputation is the identity.
  const auto recorded = batch;
  lans::recompute_imputation(batch);
  CHECK(batch.imputed == recorded.imputed);
  CHECK((batch.delta == recorded.delta).all());
  lans_test::check_against_brute_force(recorded, batch);
  // Mask at random, then compare with a backwards search for every entry.
  for (Eigen::Index c = 0; c < batch.received.cols(); ++c)
    for (int i = 0; i < 2; ++i)
      if (lans::random::bernoulli(g, 0.5)) batch.received(i, c) = false;
  lans::recompute_imputation(batch);
  lans_test::check_against_brute_force(recorded, batch);
}
