#include "lans/nn/critic.hpp"

#include <doctest/doctest.h>

#include "fd_check.hpp"

using namespace lans::nn;
using lans_test::tiny_spec;

static_assert(Network<critic<float>> && Network<critic<double, tiny_spec>>);

TEST_CASE("critic is the backbone on [obs; action] with one output") {
  critic<float> q(40, 6, 1);
  CHECK(q.net().in_dim() == 46);
  CHECK(q.net().out_dim() == 1);
  matrix<float> obs = matrix<float>::Random(40, 8), act = matrix<float>::Random(6, 8), x(46, 8);
  x << obs, act;
  const row_vector<float> v = q.forward(obs, act, 2);
  const matrix<float> ref = q.net().forward(x, 2);
  CHECK(v == ref.row(0));
  CHECK_THROWS_WITH_AS(q.forward(obs, matrix<float>(5, 8), 2), doctest::Contains("act.cols() = 8"),
                       std::invalid_argument);
  CHECK_THROWS_AS(critic<float>(0, 6), std::invalid_argument);
}

TEST_CASE("critic gradients (parameters, observation and action inputs) match finite differences") {
  const Eigen::Index O = 3, A = 2, L = 4, B = 3;
  critic<double, tiny_spec> q(O, A, 4);
  q.params() *= 2.0;
  matrix<double> obs = matrix<double>::Random(O, L * B), act = matrix<double>::Random(A, L * B);
  const row_vector<double> w = row_vector<double>::Random(L * B);
  const row_mask<double> mask = lans_test::test_mask(L, B);
  q.forward(obs, act, B, &mask);
  q.zero_grad();
  q.backward(w, grad_mode::both);
  const vector<double> g = q.grads();
  const matrix<double> da = q.action_grad(), dobs = q.obs_grad();
  auto loss = [&] { return q.forward(obs, act, B, &mask).dot(w); };
  CHECK(lans_test::fd_max_rel_err(q.params(), g, loss) < 1e-6);
  Eigen::Map<vector<double>> af(act.data(), act.size());
  Eigen::Map<const vector<double>> daf(da.data(), da.size());
  CHECK(lans_test::fd_max_rel_err(af, daf, loss) < 1e-6);
  Eigen::Map<vector<double>> of(obs.data(), obs.size());
  Eigen::Map<const vector<double>> dof(dobs.data(), dobs.size());
  CHECK(lans_test::fd_max_rel_err(of, dof, loss) < 1e-6);

  // Frozen critic: the action gradient alone, no parameter gradient.
  q.forward(obs, act, B, &mask);
  q.zero_grad();
  q.backward(w, grad_mode::input);
  CHECK(q.grads().isZero());
  CHECK((q.action_grad() - da).cwiseAbs().maxCoeff() < 1e-12);
}
