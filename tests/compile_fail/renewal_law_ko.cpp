// A law description must define pmf(int) or hazard(int); this one misnames it.
#include "lans/renewal/law.hpp"

struct description {
  double probability(int k) const { return k == 1 ? 1.0 : 0.0; }
};

int main() {
  const lans::renewal::law<description> r(description{}, {.support = 1});
  return r.max_interval() == 1 ? 0 : 1;
}
