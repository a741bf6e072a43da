// The matrix work of one recurrent SAC gradient step at the paper's shape, as the PyTorch reference
// performs it (its gru_sac_step.py is outside material, not in this repository: benchmarks/nn/README.md
// and compare_torch.py say how to run it): actor forward, twin target critics, twin critic
// forward+backward and Adam, twin frozen critics (input gradient only) for the actor loss, actor
// backward and Adam, the entropy temperature, Polyak averaging. The loss arithmetic is the real SAC
// arithmetic; the production step is lans::sac::agent::update (include/lans/sac/agent.hpp).
#pragma once

#include <array>
#include <chrono>
#include <cmath>

#include "lans/nn/nn.hpp"

namespace lans_bench {

using namespace lans::nn;

// Matmul multiply-accumulates per frame of one network (as counted by the reference's net_macs()).
inline double net_macs(double in, double out) {
  const double E = 32, H = 128, M = 256;
  return in * E * 2 + 3 * H * E + 3 * H * H + (H + E) * M + M * M + M * out;
}

// FLOPs of one step by the reference's "matched" count: 3x actor forward, 2x target forward,
// 2 x 3x critic forward (dX and dW), 2 x 2x critic forward (dX only).
inline double step_flops(double obs, double act, double frames) {
  const double fa = 2 * net_macs(obs, 2 * act) * frames, fc = 2 * net_macs(obs + act, 1) * frames;
  return 3 * fa + 2 * fc + 6 * fc + 4 * fc;
}

// The same count split over sac_step_work's six phases: actor forward (1x actor), target critics (2x
// critic), critic updates (2 x (forward + dX + dW) plus the forward on the actor's actions), frozen
// critics (2x dX), actor backward (dX + dW), temperature and Polyak (no matrix work).
inline std::array<double, 6> phase_flops(double obs, double act, double frames) {
  const double fa = 2 * net_macs(obs, 2 * act) * frames, fc = 2 * net_macs(obs + act, 1) * frames;
  return {fa, 2 * fc, 8 * fc, 2 * fc, 2 * fa, 0.0};
}

struct sac_step_work {
  Eigen::Index O, A, B, L, N;
  actor<float> pi;
  critic<float> q1, q2, q1t, q2t;
  adam<float> pi_opt, q1_opt, q2_opt;
  float log_alpha = 0, m_alpha = 0, v_alpha = 0;
  std::uint64_t t_alpha = 0;
  lans::rng gen{123};
  matrix<float> obs, act;
  row_vector<float> rew, done, y, dq1, dq2, dlogp, dqa;
  matrix<float> da;
  row_mask<float> mask;
  bool parallel = true;
  // Accumulated wall time per phase: actor fwd, targets, critic update, frozen critics bwd, actor bwd+Adam,
  // rest.
  std::array<double, 6> phase_s{};
  std::chrono::steady_clock::time_point tick_;
  void tick(int phase) {
    const auto now = std::chrono::steady_clock::now();
    if (phase >= 0)
      phase_s[static_cast<std::size_t>(phase)] += std::chrono::duration<double>(now - tick_).count();
    tick_ = now;
  }

  sac_step_work(Eigen::Index obs_dim, Eigen::Index act_dim, Eigen::Index batch, Eigen::Index len)
      : O(obs_dim),
        A(act_dim),
        B(batch),
        L(len),
        N(batch * len),
        pi(O, A, 1),
        q1(O, A, 2),
        q2(O, A, 3),
        q1t(q1),
        q2t(q2),
        pi_opt(pi),
        q1_opt(q1),
        q2_opt(q2) {
    obs = matrix<float>::Random(O, N);
    act = matrix<float>::Random(A, N);
    rew = row_vector<float>::Random(N);
    done = row_vector<float>::Zero(N);
    mask = row_mask<float>::Ones(N);
  }

  // SAC targets y_t = rs r_t + g (1 - d_t) (min Q'_{t+1} - alpha logp_{t+1}), t < L-1 (App. B,
  // docs/paper-readings.md §11).
  void targets(float alpha) {
    y.setZero(N);
    const Eigen::Index M = N - B;
    y.head(M) = 5.0f * rew.head(M).array() + 0.99f * (1.0f - done.head(M).array()) *
                                                 (q1t.q().tail(M).array().min(q2t.q().tail(M).array()) -
                                                  alpha * pi.log_prob().tail(M).array());
  }

  void critic_grad(critic<float>& q, row_vector<float>& dq) {
    const Eigen::Index M = N - B;
    const float scale = 2.0f / static_cast<float>(M);
    dq.setZero(N);
    dq.head(M) = scale * (q.q().head(M) - y.head(M));
  }

  // The passes in the reference's order; independent networks run on the two cores (phase by phase,
  // no cross-thread waiting inside a phase, so a preempted core delays only its own lane).
  void step() {
    const float alpha = std::exp(log_alpha);
    tick(-1);
    // 1: actor forward (column-wise layers split over the two cores inside the backbone).
    pi.forward(obs, B, gen, &mask);
    tick(0);
    // 2: the twin target critics, one per core.
    run([&] { q1t.forward(obs, pi.action(), B, &mask); }, [&] { q2t.forward(obs, pi.action(), B, &mask); });
    targets(alpha);
    tick(1);
    // 3: critic forward on the replay actions, backward, Adam; 4a: the updated critics on the actor's
    // actions. One critic per core.
    run([&] { critic_lane(q1, q1_opt, dq1); }, [&] { critic_lane(q2, q2_opt, dq2); });
    tick(2);
    // 4b: actor loss mean(alpha logp - min(Q1, Q2)); the gradient reaches the smaller critic per
    // column; the critics are frozen (input gradient only).
    const float inv_n = 1.0f / static_cast<float>(N);
    dq1 = (q1.q().array() <= q2.q().array()).cast<float>() * -inv_n;
    dq2 = (q1.q().array() > q2.q().array()).cast<float>() * -inv_n;
    run([&] { q1.backward(dq1, grad_mode::input); }, [&] { q2.backward(dq2, grad_mode::input); });
    da = q1.action_grad() + q2.action_grad();
    tick(3);
    dlogp.setConstant(N, alpha * inv_n);
    pi.zero_grad();
    pi.backward(da, dlogp, grad_mode::params);  // splits its MLP dW from its BPTT over the two cores
    pi_opt.step(pi);
    tick(4);
    // 5: temperature, loss -(log_alpha (logp + target_entropy)).mean(), one scalar Adam step.
    const float ga = -(pi.log_prob().array() - static_cast<float>(A)).mean();
    ++t_alpha;
    m_alpha = 0.9f * m_alpha + 0.1f * ga;
    v_alpha = 0.999f * v_alpha + 0.001f * ga * ga;
    log_alpha -= 3e-4f * (m_alpha / (1 - std::pow(0.9f, float(t_alpha)))) /
                 (std::sqrt(v_alpha / (1 - std::pow(0.999f, float(t_alpha)))) + 1e-8f);
    // 6: Polyak.
    polyak_update(q1t, q1, 5e-3f);
    polyak_update(q2t, q2, 5e-3f);
    tick(5);
  }

  void critic_lane(critic<float>& q, adam<float>& opt, row_vector<float>& dq) {
    q.forward(obs, act, B, &mask);
    critic_grad(q, dq);
    q.zero_grad();
    q.backward(dq, grad_mode::params);
    opt.step(q);
    q.forward(obs, pi.action(), B, &mask);
  }

  template <class F, class G>
  void run(F&& f, G&& g) {
    if (parallel) {
      parallel_invoke(f, g);
    } else {
      f();
      g();
    }
  }
};

}  // namespace lans_bench
