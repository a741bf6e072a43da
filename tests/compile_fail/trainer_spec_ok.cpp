// A trainer takes the configuration of its own spec only (here: its own spec's); the spec is given once, by
// type.
#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/noise/noise.hpp"
#include "lans/sac/presets.hpp"
#include "lans/sac/trainer.hpp"

using quick = lans::sac::small_spec;
using amdp_t = lans::async_env<lans::point_mass<double>>;

int main() {
  auto cfg = lans::sac::train_config::from_spec<quick>();
  cfg.rollouts = 0;
  lans::sac::trainer<amdp_t, lans::no_noise, quick> tr(
      amdp_t(lans::point_mass<double>(10), lans::renewal::discrete_gamma::paper()),
      amdp_t(lans::point_mass<double>(10), lans::renewal::discrete_gamma::paper()), lans::no_noise{}, cfg, 1);
  return tr.done() ? 0 : 1;
}
