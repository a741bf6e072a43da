// Tests of the actor seen as a function of its current input: recording (input, state) pairs, evaluation
// from a held state that never advances, the three outputs, and batched helpers.
#include "lans/analysis/policy_eval.hpp"

#include <limits>
#include <stdexcept>
#include <vector>

#include <doctest/doctest.h>

#include "analysis_fixtures.hpp"
#include "lans/core/random.hpp"
#include "lans/nn/actor.hpp"
#include "lans/nn/critic.hpp"

using lans::nn::matrix;
using lans::nn::vector;
namespace an = lans::analysis;

namespace {

using small_spec = lans_test::analysis_spec;
template <class T>
using small_actor = lans_test::analysis_actor<T>;

// Inputs with uniform entries in [-1, 1], one per column.
template <class T>
matrix<T> draw(lans::rng& g, Eigen::Index rows, Eigen::Index cols = 1) {
  matrix<T> x(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) x(i, j) = lans::random::uniform<T>(g, T(-1), T(1));
  return x;
}

}  // namespace

static_assert(an::RecurrentActor<small_actor<float>> && an::RecurrentActor<lans::nn::actor<double>>);
static_assert(!an::RecurrentActor<lans::nn::critic<float>>, "a critic has no acting interface");
static_assert(!an::RecurrentActor<int>);

TEST_CASE_TEMPLATE("capture takes the input and the state before the step, for the stream asked", T, float,
                   double) {
  const small_actor<T> pi(3, 2, 5);
  lans::rng g(7);
  auto s = pi.make_step_state(2);
  // Two steps, so the state is no longer zero.
  for (int t = 0; t < 2; ++t) (void)pi.act_deterministic(draw<T>(g, 3, 2), s);
  const matrix<T> x = draw<T>(g, 3);
  const auto sample = an::capture(x.col(0), s, 1);
  CHECK(sample.input == vector<T>(x.col(0)));
  CHECK(sample.hidden == vector<T>(s.hidden().col(1)));
  CHECK_FALSE(sample.hidden.isZero());
  CHECK_THROWS_WITH_AS((void)an::capture(matrix<T>::Zero(3, 2), s),
                       doctest::Contains("x.cols() = 2 must be 1"), std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::capture(x.col(0), s, 2),
                       doctest::Contains("b = 2 must index a column of the state's hidden() (2 columns)"),
                       std::invalid_argument);
  CHECK_THROWS_AS((void)an::capture(x.col(0), s, -1), std::invalid_argument);
}

TEST_CASE_TEMPLATE("actor_function is one step from the held state, which never advances", T, float, double) {
  const small_actor<T> pi(3, 2, 9);
  lans::rng g(11);
  auto s = pi.make_step_state();
  for (int t = 0; t < 3; ++t) (void)pi.act_deterministic(draw<T>(g, 3), s);
  const matrix<T> x = draw<T>(g, 3);
  const auto sample = an::capture(x.col(0), s);

  an::actor_function<small_actor<T>> f(pi);
  CHECK(f.in_dim() == 3);
  CHECK(f.out_dim() == 2);
  CHECK(f.hidden_dim() == small_spec::gru_hidden);
  f.set_hidden(sample.hidden);
  const matrix<T> first = f(x);
  // The acting path from a copy of the state gives the same action, bit for bit.
  auto copy = s;
  CHECK(first == pi.act_deterministic(x, copy));
  CHECK(f(x) == first);
  CHECK(f(x) == first);
  // Called again (and after a batch), it starts from the same state. A batch may take another product
  // kernel, so its columns agree to rounding (|tanh| ≤ 1).
  const matrix<T> batch(x.replicate(1, 4));
  const matrix<T> many = f(batch);
  const T tol = T(64) * std::numeric_limits<T>::epsilon();
  for (Eigen::Index c = 0; c < 4; ++c) CHECK((many.col(c) - first.col(0)).cwiseAbs().maxCoeff() <= tol);
  CHECK(f(x) == first);
  // Another state gives another answer: the state is used, not ignored.
  f.set_hidden(vector<T>::Zero(small_spec::gru_hidden));
  CHECK((f(x) - first).cwiseAbs().maxCoeff() > tol);
}

TEST_CASE("actor_function's outputs: tanh(μ), μ, or [μ; clamped log σ]") {
  const small_actor<double> pi(3, 2, 8);
  lans::rng g(1);
  auto s = pi.make_step_state();
  (void)pi.act_deterministic(draw<double>(g, 3), s);
  const matrix<double> x = draw<double>(g, 3);
  const auto sample = an::capture(x.col(0), s);
  an::actor_function<small_actor<double>> fa(pi, an::policy_output::action), fm(pi, an::policy_output::mean),
      fp(pi, an::policy_output::parameters);
  for (auto* f : {&fa, &fm, &fp}) f->set_hidden(sample.hidden);
  const matrix<double> ya = fa(x), ym = fm(x), yp = fp(x);
  CHECK(fm.out_dim() == 2);
  CHECK(fp.out_dim() == 4);
  CHECK((ya - ym.array().tanh().matrix()).norm() <= 1e-14);
  CHECK(yp.topRows(2) == ym);
  // The raw log σ rows of one step from the same state, clamped.
  auto st = pi.make_step_state();
  st.net.h = sample.hidden;
  const matrix<double> raw = pi.net().step(x, st.net);
  CHECK(yp.bottomRows(2) == raw.bottomRows(2).cwiseMax(pi.log_std_min()).cwiseMin(pi.log_std_max()));
}

TEST_CASE("actor_function rejects a state or an input of the wrong size") {
  const small_actor<double> pi(3, 1, 2);
  an::actor_function<small_actor<double>> f(pi);
  CHECK_THROWS_WITH_AS(f.set_hidden(vector<double>::Zero(3)),
                       doctest::Contains("h.size() = 3 must equal the actor's hidden size 5"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)f(matrix<double>::Zero(2, 1)),
                       doctest::Contains("x.rows() = 2 must equal the actor's obs_dim 3"),
                       std::invalid_argument);
}

TEST_CASE("columnwise applies a per-point function to every column") {
  const auto f = an::columnwise<double>([](const vector<double>& x) {
    vector<double> y(2);
    y << x.sum(), x.prod();
    return y;
  });
  matrix<double> x(3, 2);
  x << 1, 4, 2, 5, 3, 6;
  const matrix<double> y = f(x);
  REQUIRE(y.rows() == 2);
  REQUIRE(y.cols() == 2);
  CHECK(y(0, 0) == 6.0);
  CHECK(y(1, 0) == 6.0);
  CHECK(y(0, 1) == 15.0);
  CHECK(y(1, 1) == 120.0);
}
