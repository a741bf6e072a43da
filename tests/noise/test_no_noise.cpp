#include "lans/noise/no_noise.hpp"

#include <doctest/doctest.h>

#include "batch_fixture.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/discrete_gamma.hpp"

TEST_CASE("no_noise: the batch is used as recorded") {
  using env_t = lans::point_mass<double>;
  lans::async_env<env_t> amdp(env_t(500), lans::renewal::discrete_gamma::paper());
  lans::rng g(47);
  const auto ep = lans_test::record_episode(amdp, g);
  const auto recorded = lans_test::cut_batch(ep, 4, 16, g);
  auto batch = recorded;
  const auto before = g;
  lans::no_noise{}.apply(batch, g);
  CHECK(batch.imputed == recorded.imputed);
  CHECK((batch.received == recorded.received).all());
  // It draws nothing, so the training stream is identical with and without it.
  CHECK(g == before);
}
