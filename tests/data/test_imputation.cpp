#include "lans/data/imputation.hpp"

#include <doctest/doctest.h>

#include "batch_fixture.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/bernoulli.hpp"

TEST_CASE_TEMPLATE("recompute_imputation: equals the hold-last definition after arbitrary masking", T, float,
                   double) {
  using env_t = lans::point_mass<T>;
  lans::async_env<env_t, lans::renewal::bernoulli> amdp(env_t(400), lans::renewal::bernoulli(0.5));
  lans::rng g(3);
  const auto ep = lans_test::record_episode(amdp, g);
  auto batch = lans_test::cut_batch(ep, 16, 40, g);
  // Recorded data is already consistent: recomputation is the identity.
  const auto recorded = batch;
  lans::recompute_imputation(batch);
  CHECK(batch.imputed == recorded.imputed);
  CHECK((batch.delta == recorded.delta).all());
  lans_test::check_against_brute_force(recorded, batch);
  // Mask at random, then compare with a backwards search for every entry.
  for (Eigen::Index c = 0; c < batch.received.cols(); ++c)
    for (int i = 0; i < 2; ++i)
      if (lans::random::bernoulli(g, 0.5)) batch.received(i, c) = false;
  lans::recompute_imputation(batch);
  lans_test::check_against_brute_force(recorded, batch);
}

static_assert(
    lans::WindowHistory<lans_test::episode_history<lans::async_env<lans::point_mass<double>>>, double>);
static_assert(!lans::WindowHistory<lans::no_window_history, double>, "no history is not a history");
namespace {
struct without_law {  // everything but the interval law before an episode
  static constexpr bool available = true;
  int delta(int, int, int) const;
  double value(int, int, int) const;
  lans::episode_start start(int) const;
  int window_start(int) const;
};
}  // namespace
static_assert(!lans::WindowHistory<without_law, double>, "a history must say what lies before an episode");

TEST_CASE("thin_prefix: keep = 1 reproduces the recorded prefix") {
  for (auto start : {lans::episode_start::all_read, lans::episode_start::stationary}) {
    using env_t = lans::point_mass<double>;
    using amdp_t = lans::async_env<env_t, lans::renewal::bernoulli>;
    const amdp_t a(env_t(50), lans::renewal::bernoulli(0.4), {start});
    lans::rng g(3);
    std::vector<lans_test::recorded_episode<amdp_t>> eps;
    for (int k = 0; k < 12; ++k) {
      amdp_t copy = a;
      eps.push_back(lans_test::record_episode(copy, g));
    }
    const std::vector<int> starts{0, 0, 0, 1, 2, 3, 5, 8, 13, 21, 30, 40};
    const auto recorded = lans_test::cut_windows(eps, starts, 5, a);
    const auto history = lans_test::history_of(eps, starts, a);
    auto thinned = recorded;
    for (int b = 0; b < 12; ++b) lans::thin_prefix(thinned, history, b, 1.0, g);
    CHECK((thinned.prefix_delta == recorded.prefix_delta).all());
    CHECK(thinned.prefix_imputed == recorded.prefix_imputed);
    // Recomputing from that prefix gives the recording back.
    auto again = recorded;
    lans::recompute_imputation(again);
    CHECK((again.delta == recorded.delta).all());
    CHECK(again.imputed == recorded.imputed);

    auto bad = history;
    bad.starts[0] = -1;
    CHECK_THROWS_WITH_AS(lans::thin_prefix(thinned, bad, 0, 0.5, g), doctest::Contains("window_start = -1"),
                         std::invalid_argument);
  }
}
