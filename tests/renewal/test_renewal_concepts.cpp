#include "lans/renewal/renewal_concepts.hpp"

#include <doctest/doctest.h>

#include "lans/renewal/renewal.hpp"

namespace {
struct no_rate {
  double hazard(int) const { return 1; }
  double pmf(int) const { return 1; }
  double survival(int) const { return 0; }
  double mean_interval() const { return 1; }
  int max_interval() const { return 1; }
  int sample_interval(lans::rng&) const { return 1; }
};
struct not_copyable {
  not_copyable() = default;
  not_copyable(const not_copyable&) = delete;
  double hazard(int) const { return 1; }
  double pmf(int) const { return 1; }
  double survival(int) const { return 0; }
  double mean_interval() const { return 1; }
  double rate() const { return 1; }
  int max_interval() const { return 1; }
  int sample_interval(lans::rng&) const { return 1; }
};
}  // namespace

using namespace lans::renewal;
static_assert(lans::RenewalProcess<bernoulli>);
static_assert(lans::RenewalProcess<periodic>);
static_assert(lans::RenewalProcess<always>);
static_assert(lans::RenewalProcess<empirical>);
static_assert(lans::RenewalProcess<discrete_gamma>);
static_assert(lans::RenewalProcess<thinned<discrete_gamma>>);
static_assert(lans::RenewalProcess<thinned<any_process>>);
static_assert(lans::RenewalProcess<any_process>);
static_assert(lans::RenewalProcess<decltype(from_pmf([](int k) { return k == 1 ? 1.0 : 0.0; }))>);
static_assert(lans::RenewalProcess<decltype(from_hazard([](int) { return 0.5; }))>);
static_assert(lans::RenewalProcess<thinned<decltype(from_hazard([](int) { return 0.5; }))>>);
static_assert(!lans::RenewalProcess<no_rate>);
static_assert(!lans::RenewalProcess<not_copyable>);
static_assert(!lans::RenewalProcess<int>);

template <lans::RenewalProcess R>
double generic_rate(const R& r) {
  return r.rate();
}

TEST_CASE("RenewalProcess: constrained generic code accepts every built-in") {
  CHECK(generic_rate(bernoulli(0.5)) == 0.5);
  CHECK(generic_rate(thinned<periodic>(periodic(2), 0.5)) == doctest::Approx(0.25));
  CHECK(generic_rate(any_process(always{})) == 1.0);
}
