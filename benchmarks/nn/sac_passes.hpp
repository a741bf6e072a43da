// Where the time of one SAC gradient step goes, pass by pass, against the FMA peak measured in the same
// process (benchmarks/peak_flops.hpp).
//
// * FLOP counts per pass from the App. B shapes (embedding 32, GRU 128, MLP 256, 256; 2 FLOPs per
//   multiply-add; matrix products only: biases, activations and the GRU's gate arithmetic are not counted).
// * replayed_step_passes: lans::sac::agent::update (include/lans/sac/agent.hpp, critic_memory = replayed,
//   the default spec's constants) call for call through the public lans::nn API, with a clock between the
//   passes; benchmarks/sac/check_sac_passes.cpp checks that it computes the agent's parameters to the bit.
//   Where the agent runs a critic's forward, backward and Adam in one parallel region, the replica runs three
//   (one per pass), so that each can be timed; bench_sac_update reports the replica's total against
//   agent::update's in the same run, the price of those extra joins.
// * gru_recurrence: the serial part alone, the 64 dependent W_hh products (with the gate arithmetic
//   between them) of one half batch (B/2 = 16 columns), forward and BPTT.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <benchmark/benchmark.h>

#include "../peak_flops.hpp"
#include "lans/nn/detail/gemm.hpp"
#include "lans/nn/nn.hpp"
#include "lans/sac/sac_spec.hpp"

namespace lans_bench {

using namespace lans::nn;

// Multiply-adds per frame of the backbone's parts (App. B widths).
struct backbone_macs {
  double in, out;
  static constexpr double E = 32, H = 128, M = 256;
  [[nodiscard]] double emb() const { return in * E; }      // one input embedding
  [[nodiscard]] static double wih() { return 3 * H * E; }  // GRU input projection
  [[nodiscard]] static double whh() { return 3 * H * H; }  // GRU recurrent product (serial)
  [[nodiscard]] double mlp() const { return (H + E) * M + M * M + M * out; }
  // forward(): both embeddings, the GRU, the MLP.
  [[nodiscard]] double forward() const { return 2 * emb() + wih() + whh() + mlp(); }
  // forward_memory(): embedding 1 and the GRU.
  [[nodiscard]] double memory() const { return emb() + wih() + whh(); }
  // forward_branch(): both embeddings, W_ih x' (W_hh h reused from the memory pass), the MLP.
  [[nodiscard]] double branch() const { return 2 * emb() + wih() + mlp(); }
  // backward(grad_mode::params): MLP dX and dW, BPTT's W_hh^T dgh, dW_hh, W_ih^T dgx, dW_ih, both dW_emb.
  [[nodiscard]] double backward_params() const { return 2 * mlp() + 2 * whh() + 2 * wih() + 2 * emb(); }
  // backward_branch(grad_mode::input): MLP dX, W_ih^T dgx, both embeddings' dX.
  [[nodiscard]] double branch_backward_input() const { return mlp() + wih() + 2 * emb(); }
};

// Adam's arithmetic per parameter (moments, bias-corrected step; not FMA work: it streams 4 arrays).
constexpr double adam_flops_per_param = 12;

enum pass : int {
  p_actor_fwd,
  p_target_memory,
  p_target_branch,
  p_critic_fwd,
  p_critic_bwd,
  p_critic_adam,
  p_loss_memory,
  p_loss_branch,
  p_loss_branch_bwd,
  p_actor_bwd,
  p_actor_adam,
  p_rest,
  n_passes
};

inline constexpr std::array<const char*, n_passes> pass_names = {"actor forward",
                                                                 "target critics: memory",
                                                                 "target critics: branch",
                                                                 "critics: forward",
                                                                 "critics: backward",
                                                                 "critics: Adam",
                                                                 "actor loss: critic memory",
                                                                 "actor loss: critic branch",
                                                                 "actor loss: branch bwd",
                                                                 "actor backward (BPTT)",
                                                                 "actor Adam",
                                                                 "targets, alpha, Polyak"};
inline constexpr std::array<const char*, n_passes> pass_keys = {
    "actor_fwd", "tgt_mem",     "tgt_branch", "q_fwd",     "q_bwd",      "q_adam",
    "loss_mem",  "loss_branch", "loss_bbwd",  "actor_bwd", "actor_adam", "rest"};

// FLOPs of each pass of the replayed step (twin passes count both critics).
inline std::array<double, n_passes> replayed_pass_flops(double obs, double act, double frames,
                                                        double actor_params, double critic_params) {
  const backbone_macs a{obs, 2 * act}, c{obs + act, 1};
  const double f = 2 * frames;  // FLOPs per multiply-add per frame
  std::array<double, n_passes> r{};
  r[p_actor_fwd] = f * a.forward();
  r[p_target_memory] = 2 * f * c.memory();
  r[p_target_branch] = 2 * f * c.branch();
  r[p_critic_fwd] = 2 * f * c.forward();
  r[p_critic_bwd] = 2 * f * c.backward_params();
  r[p_critic_adam] = 2 * adam_flops_per_param * critic_params;
  r[p_loss_memory] = 2 * f * c.memory();
  r[p_loss_branch] = 2 * f * c.branch();
  r[p_loss_branch_bwd] = 2 * f * c.branch_backward_input();
  r[p_actor_bwd] = f * a.backward_params();
  r[p_actor_adam] = adam_flops_per_param * actor_params;
  r[p_rest] = 0;
  return r;
}

// The W_hh products of the replayed step's GRU recurrences: 7 forward (actor, 2 targets' memory, 2 critic
// forwards, 2 memory passes of the actor loss) and 3 BPTT (2 critics, the actor), each 64 dependent steps.
constexpr int step_forward_recurrences = 7, step_backward_recurrences = 3;
inline double step_serial_flops(double frames) {
  return (step_forward_recurrences + step_backward_recurrences) * 2 * frames * backbone_macs::whh();
}

// The replayed step of lans::sac::agent::update, pass by pass (see the top of this file).
struct replayed_step_passes {
  using clock = std::chrono::steady_clock;
  using spec = lans::sac::default_spec;
  static constexpr adam_config adam_cfg{spec::lr, 0.9, 0.999, 1e-8, spec::max_grad_norm};
  Eigen::Index B;
  actor<float> pi;
  critic<float> q1, q2, q1t, q2t;
  adam<float> pi_opt, q1_opt, q2_opt;
  adam<float> alpha_opt{lans::nn::index{1}, adam_config{spec::lr, 0.9, 0.999, 1e-8, 0.0}};
  vector<float> log_alpha_v = vector<float>::Constant(1, static_cast<float>(std::log(spec::initial_alpha)));
  vector<float> d_log_alpha = vector<float>::Zero(1);
  lans::rng gen{3};
  matrix<float> obs, actions;
  Eigen::Array<float, 1, Eigen::Dynamic> rewards, terminated, mask;
  row_vector<float> y, qt1, qt2, qa1, qa2, dq1, dq2, d1, d2, d_logp;
  matrix<float> d_action;
  std::array<double, n_passes> seconds{};
  clock::time_point t_;

  replayed_step_passes(Eigen::Index obs_dim, Eigen::Index act_dim, Eigen::Index batch, Eigen::Index len)
      : B(batch),
        pi(obs_dim, act_dim, 7),
        q1(obs_dim, act_dim, 8),
        q2(obs_dim, act_dim, 9),
        q1t(q1),
        q2t(q2),
        pi_opt(pi, adam_cfg),
        q1_opt(q1, adam_cfg),
        q2_opt(q2, adam_cfg) {
    const Eigen::Index n = batch * len;
    lans::rng g(1);
    obs.resize(obs_dim, n);
    actions.resize(act_dim, n);
    for (Eigen::Index c = 0; c < n; ++c) {
      for (Eigen::Index r = 0; r < obs_dim; ++r) obs(r, c) = lans::random::normal<float>(g);
      for (Eigen::Index r = 0; r < act_dim; ++r) actions(r, c) = lans::random::uniform<float>(g, -1.f, 1.f);
    }
    rewards = Eigen::Array<float, 1, Eigen::Dynamic>::Random(n);
    terminated.setZero(n);
    mask.setOnes(n);
    mask.tail(batch) = 0.f;
  }

  void lap(int p) {
    const auto now = clock::now();
    if (p >= 0) seconds[static_cast<std::size_t>(p)] += std::chrono::duration<double>(now - t_).count();
    t_ = now;
  }

  void step() {
    const Eigen::Index n = obs.cols();
    const auto bi = static_cast<lans::nn::index>(B);
    const double valid = std::max(1.0, static_cast<double>(mask.sum()));
    const float alpha = std::exp(log_alpha_v[0]);
    lap(-1);
    pi.forward(obs, bi, gen);
    const matrix<float>& a_pi = pi.action();
    const row_vector<float>& logp = pi.log_prob();
    lap(p_actor_fwd);
    parallel_invoke([&] { q1t.forward_memory(obs, actions, bi); },
                    [&] { q2t.forward_memory(obs, actions, bi); });
    lap(p_target_memory);
    parallel_invoke([&] { qt1 = q1t.forward_branch(obs, a_pi); },
                    [&] { qt2 = q2t.forward_branch(obs, a_pi); });
    lap(p_target_branch);
    y.setZero(n);
    for (Eigen::Index c = 0; c + B < n; ++c) {
      if (mask(c) == 0.f) continue;
      const float soft = std::min(qt1(c + B), qt2(c + B)) - alpha * logp(c + B);
      y(c) = static_cast<float>(spec::reward_scale) * rewards(c) +
             static_cast<float>(spec::gamma) * (1.f - terminated(c)) * soft;
    }
    lap(p_rest);
    auto fwd = [&](critic<float>& q, row_vector<float>& dq) {
      const row_vector<float>& qv = q.forward(obs, actions, bi);
      dq = (qv.array() - y.array()) * mask;
      dq *= static_cast<float>(2.0 / valid);
    };
    parallel_invoke([&] { fwd(q1, dq1); }, [&] { fwd(q2, dq2); });
    lap(p_critic_fwd);
    auto bwd = [&](critic<float>& q, const row_vector<float>& dq) {
      q.zero_grad();
      q.backward(dq, grad_mode::params);
    };
    parallel_invoke([&] { bwd(q1, dq1); }, [&] { bwd(q2, dq2); });
    lap(p_critic_bwd);
    parallel_invoke([&] { q1_opt.step(q1); }, [&] { q2_opt.step(q2); });
    lap(p_critic_adam);
    parallel_invoke([&] { q1.forward_memory(obs, actions, bi); },
                    [&] { q2.forward_memory(obs, actions, bi); });
    lap(p_loss_memory);
    parallel_invoke([&] { qa1 = q1.forward_branch(obs, a_pi); }, [&] { qa2 = q2.forward_branch(obs, a_pi); });
    lap(p_loss_branch);
    d1.setZero(n);
    d2.setZero(n);
    double logp_sum = 0;
    for (Eigen::Index c = 0; c < n; ++c) {
      if (mask(c) == 0.f) continue;
      (qa1(c) <= qa2(c) ? d1 : d2)(c) = static_cast<float>(-1.0 / valid);
      logp_sum += logp(c);
    }
    lap(p_rest);
    parallel_invoke([&] { q1.backward_branch(d1, grad_mode::input); },
                    [&] { q2.backward_branch(d2, grad_mode::input); });
    lap(p_loss_branch_bwd);
    d_action = q1.branch_action_grad() + q2.branch_action_grad();
    d_logp = (mask * static_cast<float>(alpha / valid)).matrix();
    pi.zero_grad();
    pi.backward(d_action, d_logp);
    lap(p_actor_bwd);
    pi_opt.step(pi);
    lap(p_actor_adam);
    d_log_alpha[0] = static_cast<float>(-(logp_sum / valid - static_cast<double>(actions.rows())));
    alpha_opt.step(log_alpha_v, d_log_alpha);
    polyak_update(q1t, q1, static_cast<float>(spec::tau));
    polyak_update(q2t, q2, static_cast<float>(spec::tau));
    lap(p_rest);
  }

  [[nodiscard]] std::array<double, n_passes> flops() const {
    return replayed_pass_flops(static_cast<double>(obs.rows()), static_cast<double>(actions.rows()),
                               static_cast<double>(obs.cols()), static_cast<double>(pi.param_count()),
                               static_cast<double>(q1.param_count()));
  }
};

// One GRU recurrence of half a batch (the columns one core carries through the 64 steps).
struct gru_recurrence {
  gru<float> cell{32, 128};
  vector<float> p, g;
  matrix<float> x, out, dout;
  gru<float>::tape tp;
  explicit gru_recurrence(Eigen::Index batch = 16, Eigen::Index len = 64) {
    lans::rng r(5);
    p.resize(cell.param_count());
    cell.init(p.data(), r);
    g.setZero(cell.param_count());
    x = matrix<float>::Random(32, batch * len);
    out.resize(128, batch * len);
    dout = matrix<float>::Random(128, batch * len);
    cell.forward_begin(x, batch, nullptr, nullptr, tp, 128, batch * len);
    cell.project_input(p.data(), x, tp, 0, batch * len);
    cell.forward_recurrent(p.data(), tp, out);
    h_start = matrix<float>::Random(128, batch);
    gh.resize(384, batch);
  }
  void forward() { cell.forward_recurrent(p.data(), tp, out); }
  void backward() { cell.backward_recurrent(p.data(), out, dout, tp); }
  // The 64 dependent W_hh products alone (the library's gemm, no gates): h_t = top rows of W_hh h_{t-1}.
  // From the same start each call; the values shrink but stay far from denormals in 64 steps.
  void products() {
    const Eigen::Index b = tp.batch, steps = x.cols() / b;
    h = h_start;
    for (Eigen::Index t = 0; t < steps; ++t) {
      lans::nn::detail::gemm<float>(gh, cell.w_hh(p.data()), h, false);
      h = gh.topRows(128);
    }
  }
  matrix<float> h, h_start, gh;
  // FLOPs of the W_hh products of one recurrence.
  [[nodiscard]] double flops() const { return 2.0 * static_cast<double>(x.cols()) * backbone_macs::whh(); }
};

// What a benchmark run leaves for the table printed after the run.
struct pass_report {
  int threads = 0;
  double frames = 0;
  double step_ms = 0;  // replica step, wall
  std::array<double, n_passes> ms{}, flops{};
  bool filled = false;
};
inline std::array<pass_report, 3>& pass_reports() {
  static std::array<pass_report, 3> r;
  return r;
}
// ms of one half-batch recurrence (forward, backward, products alone) with `threads` halves side by side;
// 0 if not run.
inline std::array<std::array<double, 3>, 3>& recurrence_ms() {
  static std::array<std::array<double, 3>, 3> r{};
  return r;
}
// ms per agent::update (critic_memory = replayed), 0 if not run.
inline double& agent_step_ms() {
  static double ms = 0;
  return ms;
}

// The measured peak of this process (set by main before the benchmarks run).
inline peak_flops& process_peak() {
  static peak_flops p;
  return p;
}

// Benchmark body: the replayed step pass by pass, argument = threads (the paper's shape). Counters per pass:
// ms, GFLOP/s and the fraction of the peak for that many threads; the table after the run repeats them.
inline void bm_step_passes(benchmark::State& st) {
  const int threads = static_cast<int>(st.range(0));
  use_network_level_threading(threads);
  replayed_step_passes w(40, 6, 32, 64);
  for (int k = 0; k < 2; ++k) w.step();
  w.seconds = {};
  for (auto _ : st) {
    w.step();
    benchmark::ClobberMemory();
  }
  use_network_level_threading();
  const double it = static_cast<double>(st.iterations()), pk = process_peak().for_threads(threads);
  pass_report& r = pass_reports()[static_cast<std::size_t>(std::min(threads, 2))];
  r.threads = threads;
  r.frames = static_cast<double>(w.obs.cols());
  r.flops = w.flops();
  r.step_ms = 0;
  double total = 0;
  for (std::size_t k = 0; k < n_passes; ++k) {
    r.ms[k] = 1e3 * w.seconds[k] / it;
    r.step_ms += r.ms[k];
    total += r.flops[k];
    st.counters[std::string("ms_") + pass_keys[k]] = r.ms[k];
    if (r.flops[k] > 0 && pk > 0)
      st.counters[std::string("pk_") + pass_keys[k]] = r.flops[k] / (r.ms[k] * 1e6) / pk;
  }
  r.filled = true;
  st.counters["GFLOP/s"] = benchmark::Counter(total * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  if (pk > 0) st.counters["of_peak"] = total / (r.step_ms * 1e6) / pk;
}

// Benchmark body: the serial part, one half batch's GRU recurrence (16 columns x 64 steps): forward, BPTT or
// the 64 W_hh products alone (range(1) = 0, 1, 2), `threads` = range(0) halves side by side (one per core, as
// in the step).
inline void bm_gru_recurrence(benchmark::State& st) {
  const int threads = static_cast<int>(st.range(0));
  const int what = static_cast<int>(st.range(1));
  use_network_level_threading(threads);
  gru_recurrence a, b;
  auto run = [&](gru_recurrence& r) {
    if (what == 0) r.forward();
    if (what == 1) r.backward();
    if (what == 2) r.products();
  };
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) {
    if (threads > 1) {
      parallel_invoke([&] { run(a); }, [&] { run(b); });
    } else {
      run(a);
    }
    benchmark::ClobberMemory();
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
                    static_cast<double>(st.iterations());
  use_network_level_threading();
  const double flops = a.flops() * threads, pk = process_peak().for_threads(threads);
  recurrence_ms()[static_cast<std::size_t>(std::min(threads, 2))][static_cast<std::size_t>(what)] = ms;
  st.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  if (pk > 0) st.counters["of_peak"] = flops / (ms * 1e6) / pk;
  st.SetLabel(what == 0   ? "forward (W_hh products + gates)"
              : what == 1 ? "BPTT (W_hh^T products + gates)"
                          : "the W_hh products alone");
}

// Registers both under the given names: the step pass by pass (1 and 2 threads) and one half batch's
// GRU recurrence {threads, 0 forward / 1 BPTT / 2 the W_hh products alone}; the value initialises a
// namespace-scope constant of the benchmark's file, as BENCHMARK does.
inline bool register_pass_benchmarks(const char* passes, const char* recurrence) {
  benchmark::RegisterBenchmark(passes, bm_step_passes)
      ->Arg(2)
      ->Arg(1)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MinTime(3.0);
  auto* r = benchmark::RegisterBenchmark(recurrence, bm_gru_recurrence);
  for (int threads : {1, 2})
    for (int what : {0, 1, 2}) r->Args({threads, what});
  r->Unit(benchmark::kMicrosecond)->UseRealTime();
  return true;
}

// The table: pass, GFLOP, ms, GFLOP/s, fraction of the peak for the run's threads, share of the step.
inline void print_pass_table(const peak_flops& peak) {
  for (const pass_report& r : pass_reports()) {
    if (!r.filled) continue;
    const double pk = peak.for_threads(r.threads);
    std::printf(
        "\nwhere the time goes: replayed SAC step, %d thread%s, fractions of the %.1f GFLOP/s peak measured "
        "above\n",
        r.threads, r.threads > 1 ? "s" : "", pk);
    std::printf("  %-28s %8s %9s %9s %8s %8s\n", "pass", "GFLOP", "ms", "GFLOP/s", "of peak", "of step");
    double total_flops = 0;
    for (int k = 0; k < n_passes; ++k) {
      const auto i = static_cast<std::size_t>(k);
      total_flops += r.flops[i];
      const double gfs = r.ms[i] > 0 ? r.flops[i] / (r.ms[i] * 1e6) : 0;
      std::printf("  %-28s %8.3f %9.2f %9.1f %7.1f%% %7.1f%%\n", pass_names[i], r.flops[i] * 1e-9, r.ms[i],
                  gfs, 100 * gfs / pk, 100 * r.ms[i] / r.step_ms);
    }
    const double gfs = total_flops / (r.step_ms * 1e6);
    std::printf("  %-28s %8.3f %9.2f %9.1f %7.1f%% %7.1f%%\n", "whole step (replica)", total_flops * 1e-9,
                r.step_ms, gfs, 100 * gfs / pk, 100.0);
    const auto& rec = recurrence_ms()[static_cast<std::size_t>(r.threads)];
    if (rec[0] > 0 && rec[1] > 0) {
      // Per core: 2 threads carry the 7 forward + 3 backward recurrences' halves side by side, 1 thread all
      // 20 halves in turn.
      const double halves = r.threads > 1 ? 1 : 2;
      const double est = halves * (step_forward_recurrences * rec[0] + step_backward_recurrences * rec[1]);
      const double sf = step_serial_flops(r.frames);
      std::printf(
          "  %-28s %8.3f %9.2f %9.1f %7.1f%% %7.1f%%   (inside the passes above, from gru_recurrence)\n",
          "serial: 10 GRU recurrences", sf * 1e-9, est, sf / (est * 1e6), 100 * sf / (est * 1e6) / pk,
          100 * est / r.step_ms);
      if (rec[2] > 0) {
        const double prod = halves * (step_forward_recurrences + step_backward_recurrences) * rec[2];
        std::printf("  %-28s %8.3f %9.2f %9.1f %7.1f%% %7.1f%%   (the same products without the gates)\n",
                    "  of which W_hh products", sf * 1e-9, prod, sf / (prod * 1e6),
                    100 * sf / (prod * 1e6) / pk, 100 * prod / r.step_ms);
      }
    }
    if (r.threads > 1 && agent_step_ms() > 0) {
      const double g = total_flops / (agent_step_ms() * 1e6);
      std::printf("  %-28s %8.3f %9.2f %9.1f %7.1f%%           (goal: >= 75%% of the 2-thread peak)\n",
                  "agent::update (sac_update)", total_flops * 1e-9, agent_step_ms(), g, 100 * g / pk);
      std::printf("  replica / agent::update = %.3f (the replica's extra joins between passes)\n",
                  r.step_ms / agent_step_ms());
    }
  }
  std::fflush(stdout);
}

}  // namespace lans_bench
