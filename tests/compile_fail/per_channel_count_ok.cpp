// The point mass has 2 channels; the _ko lists 3 processes.
#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/bernoulli.hpp"

int main() {
  using set = lans::per_channel<lans::renewal::bernoulli, lans::renewal::bernoulli>;
  lans::async_env<lans::point_mass<double>, set> a(
      lans::point_mass<double>{}, set(lans::renewal::bernoulli(0.5), lans::renewal::bernoulli(0.5)));
  return a.omega() > 0 ? 0 : 1;
}
