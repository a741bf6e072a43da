#include "lans/noise/any_noise.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

#include "lans/noise/noise_concepts.hpp"

#include "batch_fixture.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/discrete_gamma.hpp"

static_assert(lans::NoisePolicy<lans::any_noise>);

TEST_CASE("make_noise: the configured policy with its parameter, applied like the policy itself") {
  lans::noise_config cfg;
  for (const char* m : {"lans", "gru_sac", "dae", "gauss"}) {
    cfg.method = m;
    CHECK(lans::make_noise(cfg).method() == m);
  }
  cfg.method = "lans";
  cfg.lans_c = 0.3;
  CHECK(std::get<lans::lans_masking>(lans::make_noise(cfg).get()).c() == 0.3);
  cfg.method = "dae";
  cfg.dae_nu = 0.7;
  CHECK(std::get<lans::dae_masking>(lans::make_noise(cfg).get()).nu() == 0.7);

  using env_t = lans::point_mass<float>;
  lans::async_env<env_t> amdp(env_t(80), lans::renewal::discrete_gamma::paper());
  lans::rng g(3);
  const auto ep = lans_test::record_episode(amdp, g);
  auto a = lans_test::cut_batch(ep, 4, 20, g), b = a;
  lans::rng g1(9), g2(9);
  cfg.method = "lans";
  lans::make_noise(cfg).apply(a, g1);
  lans::lans_masking(0.3).apply(b, g2);
  CHECK((a.received == b.received).all());
  CHECK(a.imputed == b.imputed);

  cfg.method = "ppo";
  CHECK_THROWS_WITH_AS((void)lans::make_noise(cfg), doctest::Contains("method = \"ppo\" is unknown"),
                       std::invalid_argument);
}
