// What the run tests share: the checkpoint tests' tiny point mass (tests/sac/checkpoint_fixture.hpp),
// trained with any noise policy from a resolved run configuration.
#pragma once

#include "../sac/checkpoint_fixture.hpp"
#include "lans/noise/noise.hpp"
#include "lans/run/run_config.hpp"
#include "lans/sac/trainer.hpp"

namespace run_fixture {

using namespace checkpoint_fixture;
using trainer_t = lans::sac::trainer<amdp_t, lans::any_noise, quick>;

// The checkpoint tests' tiny schedule as a run configuration: rollouts of two gradient steps and an
// evaluation every four steps, about a second in all.
inline lans::run::run_config<quick> tiny_run(int rollouts = 4) {
  auto rc = lans::run::resolve_config<quick>({});
  rc.train = checkpoint_fixture::tiny();
  rc.train.rollouts = rollouts;
  return rc;
}

inline trainer_t trainer_for(const lans::run::run_config<quick>& rc) {
  return trainer_t(target(), target(), lans::make_noise(rc.noise), rc.train, rc.run.seed);
}

}  // namespace run_fixture
