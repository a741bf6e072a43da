#include "lans/nn/nn.hpp"

#include <doctest/doctest.h>

#include "fd_check.hpp"

using namespace lans::nn;

// The usage sketch at the top of nn.hpp, on small networks: one SAC-shaped update end to end.
TEST_CASE("the umbrella header's usage sketch runs") {
  const Eigen::Index O = 4, A = 2, L = 5, B = 3;
  actor<float, lans_test::tiny_spec> pi(O, A, 1);
  critic<float, lans_test::tiny_spec> q1(O, A, 2);
  critic<float, lans_test::tiny_spec> q1_target = q1;
  adam<float> pi_opt(pi), q1_opt(q1);
  lans::rng gen(3);
  const matrix<float> obs = matrix<float>::Random(O, L * B), act = matrix<float>::Random(A, L * B);
  const row_mask<float> mask = row_mask<float>::Ones(L * B);
  pi.forward(obs, B, gen, &mask);
  const row_vector<float> q = q1.forward(obs, act, B, &mask);
  q1.zero_grad();
  q1.backward(2.0f * q / float(L * B));
  q1_opt.step(q1);
  q1.forward(obs, pi.action(), B, &mask);
  q1.backward(row_vector<float>::Constant(L * B, -1.0f / float(L * B)), grad_mode::input);
  pi.zero_grad();
  pi.backward(q1.action_grad(), row_vector<float>::Constant(L * B, 0.2f / float(L * B)));
  pi_opt.step(pi);
  polyak_update(q1_target, q1, 5e-3f);
  CHECK(pi.grads().allFinite());
  CHECK(q1.grads().allFinite());
  CHECK(q1_target.params() != q1.params());
  auto s = pi.make_step_state();
  CHECK(pi.act(obs.col(0), s, gen).allFinite());
}
