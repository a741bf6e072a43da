#include "lans/nn/critic.hpp"
#include "lans/nn/parallel.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <tuple>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "lans/nn/actor.hpp"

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
  CHECK_THROWS_WITH_AS(q.forward(obs, matrix<float>(5, 8), 2),
                       doctest::Contains("act is 5 x 8, must be 6 x 8 (act_dim x obs.cols())"),
                       std::invalid_argument);
  // A wrong observation height is reported as such, not as a mismatch of the actions.
  CHECK_THROWS_WITH_AS(q.forward(matrix<float>(39, 8), act, 2),
                       doctest::Contains("obs is 39 x 8, must be 40 x 8"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(q.forward(obs, matrix<float>(6, 7), 2),
                       doctest::Contains("act is 6 x 7, must be 6 x 8"), std::invalid_argument);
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

namespace {
// Obs, replayed actions and evaluated actions of B sequences of L steps, in [-1, 1].
template <class T>
struct branch_data {
  matrix<T> obs, act, act_eval;
  branch_data(Eigen::Index O, Eigen::Index A, Eigen::Index n)
      : obs(matrix<T>::Random(O, n)), act(matrix<T>::Random(A, n)), act_eval(matrix<T>::Random(A, n)) {}
};
}  // namespace

TEST_CASE_TEMPLATE("critic branch with the replayed actions gives forward()'s Q", T, float, double) {
  // Even and odd batches (two halves, one shard), and widths that split the columns on two cores.
  for (const auto& shape : {std::pair<Eigen::Index, Eigen::Index>{6, 32}, {5, 32}, {3, 4}}) {
    // Named variables, not a structured binding: CAPTURE's lambda cannot name one before clang 16.
    const Eigen::Index B = shape.first, L = shape.second;
    critic<T> q(40, 6, 2);
    const branch_data<T> d(40, 6, L * B);
    const row_mask<T> mask = lans_test::test_mask(L, B).template cast<T>();
    const matrix<T> h0 = matrix<T>::Random(q.net().hidden, B);
    const row_vector<T> ref = q.forward(d.obs, d.act, B, &mask, &h0);
    q.forward_memory(d.obs, d.act, B, &mask, &h0);
    const row_vector<T> v = q.forward_branch(d.obs, d.act);
    // The branch runs the same kernels on the same column ranges as forward(), so the values agree to
    // the last bit on the builds tested; 8 ulp (relative to 1 + |Q|) admits a compiler contracting a
    // multiply-add of the gate arithmetic differently in its two instantiations.
    const T tol = T(8) * std::numeric_limits<T>::epsilon();
    const T err = ((v - ref).array().abs() / (T(1) + ref.array().abs())).maxCoeff();
    CAPTURE(B);
    INFO("max relative difference " << err);
    CHECK(err <= tol);
    CHECK(q.branch_q() == v);
    // The memory states are forward()'s GRU states.
    const matrix<T> hs = q.net().memory_states();
    q.forward(d.obs, d.act, B, &mask, &h0);
    CHECK((hs - q.net().gru_output()).cwiseAbs().maxCoeff() <= tol);
  }
}

TEST_CASE_TEMPLATE("critic branch at step t is forward() on the replayed actions with step t replaced", T,
                   float, double) {
  const Eigen::Index O = 7, A = 3, B = 4, L = 6;
  critic<T> q(O, A, 5);
  const branch_data<T> d(O, A, L * B);
  q.forward_memory(d.obs, d.act, B);
  const row_vector<T> v = q.forward_branch(d.obs, d.act_eval);
  const T tol = T(8) * std::numeric_limits<T>::epsilon();  // as in the test above
  for (Eigen::Index t = 0; t < L; ++t) {
    matrix<T> a = d.act;
    a.middleCols(t * B, B) = d.act_eval.middleCols(t * B, B);
    const row_vector<T> ref = q.forward(d.obs, a, B).segment(t * B, B);
    CAPTURE(t);
    CHECK(((v.segment(t * B, B) - ref).array().abs() / (T(1) + ref.array().abs())).maxCoeff() <= tol);
  }
}

TEST_CASE_TEMPLATE("perturbing the evaluated action at step t changes Q at step t only and no hidden state",
                   T, float, double) {
  const Eigen::Index O = 7, A = 3, B = 4, L = 6;
  critic<T> q(O, A, 6);
  branch_data<T> d(O, A, L * B);
  q.forward_memory(d.obs, d.act, B);
  const matrix<T> h_before = q.net().memory_states();
  const row_vector<T> v0 = q.forward_branch(d.obs, d.act_eval);
  for (const Eigen::Index c : {Eigen::Index{1}, 3 * B + 2, (L - 1) * B}) {
    matrix<T> a = d.act_eval;
    a(0, c) += T(0.5);
    const row_vector<T> v1 = q.forward_branch(d.obs, a);
    CAPTURE(c);
    CHECK(v1(c) != v0(c));
    row_vector<T> others = v1 - v0;
    others(c) = 0;
    CHECK(others.isZero(0));
    CHECK(q.net().memory_states() == h_before);
    // The ordinary forward on the same perturbation moves the later steps of the sequence too.
    if (c + B < L * B) {
      matrix<T> seq = d.act_eval;
      const row_vector<T> f0 = q.forward(d.obs, seq, B);
      seq(0, c) += T(0.5);
      const row_vector<T> f1 = q.forward(d.obs, seq, B);
      CHECK(f1(c + B) != f0(c + B));
    }
  }
}

TEST_CASE("critic branch gradients (parameters, evaluated observation and action) match finite differences") {
  const Eigen::Index O = 3, A = 2, L = 4;
  for (const Eigen::Index B : {3, 4}) {
    critic<double, tiny_spec> q(O, A, 4);
    q.params() *= 2.0;
    branch_data<double> d(O, A, L * B);
    matrix<double> obs_b = d.obs;
    const row_vector<double> w = row_vector<double>::Random(L * B);
    const row_mask<double> mask = lans_test::test_mask(L, B);
    const matrix<double> h0 = matrix<double>::Random(tiny_spec::gru_hidden, B);
    q.forward_memory(d.obs, d.act, B, &mask, &h0);
    q.forward_branch(obs_b, d.act_eval);
    q.zero_grad();
    q.backward_branch(w, grad_mode::both);
    const vector<double> g = q.grads();
    const matrix<double> da = q.branch_action_grad(), dobs = q.branch_obs_grad();
    CAPTURE(B);
    // Parameters: both passes depend on them, so both are rerun.
    auto loss_params = [&] {
      q.forward_memory(d.obs, d.act, B, &mask, &h0);
      return q.forward_branch(obs_b, d.act_eval).dot(w);
    };
    CHECK(lans_test::fd_max_rel_err(q.params(), g, loss_params) < 1e-6);
    // The branch inputs: the memory pass is held fixed.
    q.forward_memory(d.obs, d.act, B, &mask, &h0);
    auto loss_inputs = [&] { return q.forward_branch(obs_b, d.act_eval).dot(w); };
    Eigen::Map<vector<double>> af(d.act_eval.data(), d.act_eval.size());
    Eigen::Map<const vector<double>> daf(da.data(), da.size());
    CHECK(lans_test::fd_max_rel_err(af, daf, loss_inputs) < 1e-6);
    Eigen::Map<vector<double>> of(obs_b.data(), obs_b.size());
    Eigen::Map<const vector<double>> dof(dobs.data(), dobs.size());
    CHECK(lans_test::fd_max_rel_err(of, dof, loss_inputs) < 1e-6);
    // Input mode: the same action gradient, no parameter gradient.
    q.forward_branch(obs_b, d.act_eval);
    q.zero_grad();
    q.backward_branch(w, grad_mode::input);
    CHECK(q.grads().isZero(0));
    CHECK((q.branch_action_grad() - da).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("the actor's gradient through the critic branch matches finite differences") {
  // L(theta) = sum_c w_c Q_c(o_c, a~_c(theta), h_{t-1}) + sum_c u_c log pi_c: the actor loss's form.
  const Eigen::Index O = 3, A = 2, L = 4, B = 4;
  actor<double, tiny_spec> pi(O, A, 8);
  critic<double, tiny_spec> q(O, A, 9);
  q.params() *= 2.0;
  const branch_data<double> d(O, A, L * B);
  const matrix<double> eps = matrix<double>::Random(A, L * B);
  const row_vector<double> w = row_vector<double>::Random(L * B), u = row_vector<double>::Random(L * B);
  q.forward_memory(d.obs, d.act, B);
  pi.forward_with_noise(d.obs, B, eps);
  q.forward_branch(d.obs, pi.action());
  q.backward_branch(w, grad_mode::input);
  pi.zero_grad();
  pi.backward(q.branch_action_grad(), u);
  const vector<double> g = pi.grads();
  auto loss = [&] {
    pi.forward_with_noise(d.obs, B, eps);
    return q.forward_branch(d.obs, pi.action()).dot(w) + pi.log_prob().dot(u);
  };
  CHECK(lans_test::fd_max_rel_err(pi.params(), g, loss) < 1e-6);
}

TEST_CASE("critic branch rejects calls out of order and inputs of the wrong shape") {
  critic<float, tiny_spec> q(3, 2, 1);
  const matrix<float> obs = matrix<float>::Random(3, 8), act = matrix<float>::Random(2, 8);
  CHECK_THROWS_WITH_AS(q.forward_branch(obs, act), doctest::Contains("forward_memory calls = 0"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(static_cast<void>(q.net().memory_states()),
                       doctest::Contains("forward_memory calls = 0"), std::invalid_argument);
  q.forward_memory(obs, act, 2);
  CHECK_THROWS_WITH_AS(q.backward_branch(row_vector<float>::Zero(8)),
                       doctest::Contains("forward_branch calls since the last forward_memory = 0"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(q.forward_branch(matrix<float>::Random(3, 6), matrix<float>::Random(2, 6)),
                       doctest::Contains("x.cols() = 6"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(q.forward_branch(obs, matrix<float>::Random(2, 6)),
                       doctest::Contains("act is 2 x 6, must be 2 x 8"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(q.forward_memory(obs, act, 3), doctest::Contains("x.cols() = 8"),
                       std::invalid_argument);
  q.forward_memory(obs, act, 2);
  q.forward_branch(obs, act);
  CHECK_THROWS_WITH_AS(
      q.backward_branch(row_vector<float>::Zero(6)),
      doctest::Contains("dy is 1 x 6, must be 1 x 8 (the output of the last forward_branch())"),
      std::invalid_argument);
}

#ifdef _OPENMP
TEST_CASE("critic memory pass and branch do not depend on the number of OpenMP threads") {
  for (const Eigen::Index B : {6, 3}) {
    const Eigen::Index L = 32;
    critic<float> q(40, 6, 3);
    const branch_data<float> d(40, 6, L * B);
    const row_vector<float> w = row_vector<float>::Random(L * B);
    auto run = [&](int threads) {
      // As every training binary runs (lans-train): OpenMP threads for lans's own split, Eigen's products
      // on one thread. Eigen's threaded product blocks by other depths, which on a 48 KiB L1 changed the
      // sums between one and two threads (the Zen 5 machine of 2026-12-18).
      lans::nn::use_network_level_threading(threads);
      q.forward_memory(d.obs, d.act, B);
      const row_vector<float> v = q.forward_branch(d.obs, d.act_eval);
      q.zero_grad();
      q.backward_branch(w, grad_mode::both);
      return std::make_tuple(v, vector<float>(q.grads()), matrix<float>(q.net().branch_input_grad()));
    };
    const auto [v1, g1, dx1] = run(1);
    const auto [v2, g2, dx2] = run(2);
    CAPTURE(B);
    CHECK(v1 == v2);
    CHECK(g1 == g2);
    CHECK(dx1 == dx2);
  }
}
#endif
