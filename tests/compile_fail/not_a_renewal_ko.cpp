// The channel process must be a RenewalProcess (here: one without rate()).
#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/bernoulli.hpp"

struct no_rate {
  double hazard(int) const { return 1; }
  double pmf(int) const { return 1; }
  double survival(int) const { return 0; }
  double mean_interval() const { return 1; }
  int max_interval() const { return 1; }
  int sample_interval(lans::rng&) const { return 1; }
};

int main() {
  lans::async_env<lans::point_mass<double>, no_rate> a(lans::point_mass<double>{}, no_rate{});
  return a.omega() > 0 ? 0 : 1;
}
