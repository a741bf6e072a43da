#include "lans/renewal/any_process.hpp"

#include <doctest/doctest.h>

#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/thinned.hpp"
#include "renewal_checks.hpp"

namespace {
// A user-defined process written against the concept only: two-point law on {1, 3}.
struct two_point {
  double hazard(int k) const { return k == 1 ? 0.5 : (k >= 3 ? 1.0 : 0.0); }
  double pmf(int k) const { return (k == 1 || k == 3) ? 0.5 : 0.0; }
  double survival(int k) const { return k < 1 ? 1.0 : (k < 3 ? 0.5 : 0.0); }
  double mean_interval() const { return 2.0; }
  double rate() const { return 0.5; }
  int max_interval() const { return 3; }
  template <class G>
  int sample_interval(G& g) const {
    return lans::random::bernoulli(g, 0.5) ? 1 : 3;
  }
};
}  // namespace

static_assert(lans::RenewalProcess<two_point>);

TEST_CASE("any_process: forwards to the wrapped process, including user types") {
  const lans::renewal::any_process a(lans::renewal::discrete_gamma::paper(), "gamma");
  CHECK(a.rate() == lans::renewal::discrete_gamma::paper().rate());
  CHECK(a.description() == "gamma");
  lans_test::check_all(a, 81);

  const lans::renewal::any_process u(two_point{});
  CHECK(u.description() == "custom");
  lans_test::check_all(u, 82);
  // A user process plugs into the library's own combinators.
  const lans::renewal::thinned<two_point> t(two_point{}, 0.5);
  CHECK(t.rate() == doctest::Approx(0.25));
  lans_test::check_all(t, 83);
}

TEST_CASE("any_process: copies share the process and give the same draws") {
  const lans::renewal::any_process a(lans::renewal::discrete_gamma::paper());
  const lans::renewal::any_process b = a;
  lans::rng g1(5), g2(5);
  for (int i = 0; i < 100; ++i) CHECK(a.sample_interval(g1) == b.sample_interval(g2));
}
