// A downstream project's first program: include the umbrella header, wrap an environment, check ω.
#include <lans/lans.hpp>

#include <cmath>
#include <cstdio>

int main() {
  lans::async_env<lans::point_mass<float>> amdp(lans::point_mass<float>{},
                                                lans::renewal::discrete_gamma::paper());
  lans::rng g(1);
  amdp.reset(g);
  amdp.step(lans::point_mass<float>::action_type::Zero());
  std::printf("omega = %.5f\n", amdp.omega());
  return std::abs(amdp.omega() - 0.39170) < 1e-4 ? 0 : 1;
}
