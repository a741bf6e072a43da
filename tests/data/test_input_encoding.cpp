#include "lans/data/input_encoding.hpp"

#include <doctest/doctest.h>

#include <stdexcept>
#include <vector>

#include "batch_fixture.hpp"
#include "lans/data/imputation.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"

namespace {
template <class T>
using mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
}  // namespace

TEST_CASE_TEMPLATE("input_encoding: a recorded episode encoded as a batch equals its per-step encodings", T,
                   float, double) {
  using env_t = lans::point_mass<T>;
  using amdp_t = lans::async_env<env_t, lans::renewal::bernoulli, 2>;
  amdp_t amdp(env_t(60), lans::renewal::bernoulli(0.5));
  using enc_t = lans::encoding_for<amdp_t>;
  const enc_t enc(0.3);
  static_assert(enc_t::dim == 3 + 2 + 2 * 1);
  CHECK(enc.delta_scale() == 0.3);
  lans::rng g(4);
  const auto ep = lans_test::record_episode(amdp, g);
  const int L = static_cast<int>(ep.obs.size());
  // The whole episode as one window (B = 1) with its recorded history rows...
  lans::sequence_batch<T, typename env_t::space_type> batch;
  batch.resize(1, L);
  batch.prefix_imputed.setZero();
  batch.prefix_delta.setZero();
  mat<T> hist(enc.history_dim, L);
  for (int t = 0; t < L; ++t) {
    const auto& o = ep.obs[static_cast<std::size_t>(t)];
    batch.values.col(t) = o.values;
    batch.received.col(t) = o.received;
    batch.delta.col(t) = o.delta;
    batch.imputed.col(t) = o.imputed;
    enc.encode_history(o, hist.col(t));
  }
  mat<T> out(enc.dim, L);
  enc.encode(batch, hist, out);
  // ...equals each observation encoded alone, column for column, and so does a float encoding of it.
  int nonzero_delta = 0;
  for (int t = 0; t < L; ++t) {
    const auto& o = ep.obs[static_cast<std::size_t>(t)];
    Eigen::Matrix<T, enc_t::dim, 1> x;
    enc.encode(o, x);
    CHECK(out.col(t) == x);
    Eigen::Matrix<float, enc_t::dim, 1> xf;
    enc.encode(o, xf);
    CHECK(xf == x.template cast<float>());
    CHECK(x.template head<3>() == o.imputed);
    CHECK(x(3) == T(o.delta[0]) * T(0.3));
    CHECK(x(6) == o.actions(0, 1));
    nonzero_delta += o.delta[0] > 0;
  }
  CHECK(nonzero_delta > 5);
}

TEST_CASE_TEMPLATE(
    "input_encoding::encode_masked is LANS masking of the current readings (recompute_imputation)", T, float,
    double) {
  using env_t = lans::point_mass<T>;
  using space = typename env_t::space_type;
  lans::async_env<env_t, lans::renewal::discrete_gamma, 2> amdp(env_t(300),
                                                                lans::renewal::discrete_gamma::paper());
  const lans::encoding_for<decltype(amdp)> enc;
  CHECK(enc.groups() == std::vector<Eigen::Index>{0, 0, 1, 0, 1, 2, 3});
  lans::rng g(7);
  auto prev = amdp.reset(g);
  int masked = 0;
  typename env_t::action_type u;
  for (int t = 0; t < 200; ++t) {
    u << lans::random::uniform<T>(g, T(-1), T(1));
    const auto cur = amdp.step(u).observation;
    mat<T> x(7, 1);
    enc.encode_masked(prev, cur, x);
    // Reference: the two-step sequence [prev, cur] with every reading at the second step masked,
    // imputation recomputed as LANS does; the prefix reproduces prev's own imputation.
    lans::sequence_batch<T, space> b;
    b.resize(1, 2);
    b.values.col(0) = prev.values;
    b.received.col(0) = prev.received;
    b.delta.col(0) = prev.delta;
    b.imputed.col(0) = prev.imputed;
    b.values.col(1) = cur.values;
    b.received.col(1).setConstant(false);
    b.delta.col(1) = cur.delta;
    b.imputed.col(1) = cur.imputed;
    b.prefix_imputed.col(0) = prev.imputed;
    b.prefix_delta.col(0) = prev.delta - 1;
    lans::recompute_imputation(b);
    mat<T> hist(2, 2);
    enc.encode_history(prev, hist.col(0));
    enc.encode_history(cur, hist.col(1));
    mat<T> ref(7, 2);
    enc.encode(b, hist, ref);
    CHECK(x.col(0) == ref.col(1));
    masked += static_cast<int>(cur.received.count());
    prev = cur;
  }
  CHECK(masked > 50);
}

TEST_CASE("input_encoding: bad sizes and scales are errors naming them") {
  using space = lans::signaled_space<2, 1>;
  using enc_t = lans::input_encoding<space, 1, 1>;
  CHECK_THROWS_WITH_AS(enc_t(0.0), "lans::input_encoding: delta_scale = 0 must be positive and finite",
                       std::invalid_argument);
  const lans::input_encoding<space, 1, 1> enc;
  lans::sequence_batch<double, space> b;
  b.resize(2, 3);
  b.imputed.setZero();
  b.delta.setZero();
  mat<double> hist(1, 6), out(6, 6), wrong(7, 6), short_hist(1, 5);
  hist.setZero();
  CHECK_NOTHROW(enc.encode(b, hist, out));
  CHECK_THROWS_WITH_AS(enc.encode(b, hist, wrong), doctest::Contains("out is 7 x 6, must be 6 x 6"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(enc.encode(b, short_hist, out), doctest::Contains("history is 1 x 5, must be 1 x 6"),
                       std::invalid_argument);
  lans::async_observation<double, 3, 2, 1, 1> o;
  o.imputed.setZero();
  o.delta.setZero();
  o.actions.setZero();
  mat<double> x(4, 1);
  CHECK_THROWS_WITH_AS(enc.encode(o, x), doctest::Contains("out is 4 x 1, must be 6 x 1 (dim x 1)"),
                       std::invalid_argument);
}
