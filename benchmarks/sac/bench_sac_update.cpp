// lans::sac::agent::update at the paper's shape (B = 32 windows of 64 steps, obs 40, act 6, App. B
// networks): actor forward, target critics, twin critic regression with Adam, actor update through the
// frozen critics, α update, Polyak; with critic_memory = replayed (default) against sampled, as a ratio
// (target: replayed at most 1.15x sampled). Also the data path of a gradient step (replay sampling, LANS
// masking, input building) on an Ant-sized AMDP batch, and the step's share of it.
//
// Against the hardware: main measures this CPU's fp32 FMA peak first (benchmarks/peak_flops.hpp,
// 1 and 2 threads, same process); sac_update reports the step's GFLOP/s and fraction of the 2-thread peak
// (of_peak_2t), sac_update_passes/{1,2} the step pass by pass (nn/sac_passes.hpp: FLOPs, ms, GFLOP/s and
// fraction of peak of each), gru_recurrence the serial part; a table after the run says where the time goes.
#include <benchmark/benchmark.h>

#include <chrono>

#include "lans/data/input_encoding.hpp"
#include "lans/noise/lans_masking.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/sac/agent.hpp"
#include "lans/sac/replay.hpp"
#include "lans/space/signaled_space.hpp"
#include "nn/sac_passes.hpp"
#include "peak_flops.hpp"
#include "ratio_main.hpp"

namespace {
constexpr int obs_dim = 40, act_dim = 6, B = 32, Lw = 64;

struct batch_data {
  lans::nn::matrix<float> obs, actions;
  Eigen::Array<float, 1, Eigen::Dynamic> rewards, terminated, mask;
  batch_data() {
    const Eigen::Index n = static_cast<Eigen::Index>(B) * Lw;
    lans::rng g(1);
    obs.resize(obs_dim, n);
    actions.resize(act_dim, n);
    for (Eigen::Index c = 0; c < n; ++c) {
      for (int r = 0; r < obs_dim; ++r) obs(r, c) = lans::random::normal<float>(g);
      for (int r = 0; r < act_dim; ++r) actions(r, c) = lans::random::uniform<float>(g, -1.f, 1.f);
    }
    rewards = Eigen::Array<float, 1, Eigen::Dynamic>::Random(n);
    terminated.setZero(n);
    mask.setOnes(n);
    mask.tail(B) = 0.f;  // the last step of a window has no successor
  }
};

lans::sac::train_config config(lans::sac::critic_memory_mode m) {
  auto cfg = lans::sac::train_config::from_spec<lans::sac::default_spec>();
  cfg.critic_memory = m;
  return cfg;
}

// Returns ms per step.
double run_updates(benchmark::State& state, lans::sac::critic_memory_mode m) {
  const batch_data d;
  lans::sac::agent<> a(lans::input_layout::flat(obs_dim, act_dim), 7, config(m));
  lans::rng g(3);
  for (int k = 0; k < 2; ++k) a.update(d.obs, d.actions, d.rewards, d.terminated, d.mask, B, g);  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const auto s = a.update(d.obs, d.actions, d.rewards, d.terminated, d.mask, B, g);
    benchmark::DoNotOptimize(s);
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
                    static_cast<double>(state.iterations());
  state.counters["steps_per_s"] = benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
  if (m == lans::sac::critic_memory_mode::replayed) {
    // The replayed step's matrix work, pass by pass from the App. B shapes (nn/sac_passes.hpp).
    const auto& ac = a.actor();
    const auto f = lans_bench::replayed_pass_flops(obs_dim, act_dim, static_cast<double>(B * Lw),
                                                   static_cast<double>(ac.param_count()),
                                                   static_cast<double>(a.critic1().param_count()));
    double flops = 0;
    for (double x : f) flops += x;
    lans_bench::agent_step_ms() = ms;
    state.counters["GFLOP_per_s"] =
        benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
    const double pk = lans_bench::process_peak().gflops_2t;
    if (pk > 0) state.counters["of_peak_2t"] = flops / (ms * 1e6) / pk;
  }
  return ms;
}

// The default, critic_memory = replayed (the paper's critics: states from the replayed actions).
void sac_update(benchmark::State& state) { run_updates(state, lans::sac::critic_memory_mode::replayed); }
BENCHMARK(sac_update)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5.0);

// critic_memory = sampled: the critics rerun over the sampled window (the work the
// PyTorch reference of compare_torch.sh does). The GFLOP figure counts this step's matrix work.
void sac_update_sampled(benchmark::State& state) {
  const double ms = run_updates(state, lans::sac::critic_memory_mode::sampled);
  state.counters["GFLOP_per_s"] = benchmark::Counter(10.54, benchmark::Counter::kIsIterationInvariantRate);
  const double pk = lans_bench::process_peak().gflops_2t;
  if (pk > 0) state.counters["of_peak_2t"] = 10.54 / (1e-3 * ms) / pk;
}
BENCHMARK(sac_update_sampled)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5.0);

// Both options step by step in alternation, so that load from other processes falls on both alike;
// the time reported is that of one pair, the counters split it.
void sac_update_alternating(benchmark::State& state) {
  const batch_data d;
  lans::sac::agent<> r(lans::input_layout::flat(obs_dim, act_dim), 7,
                       config(lans::sac::critic_memory_mode::replayed));
  lans::sac::agent<> s(lans::input_layout::flat(obs_dim, act_dim), 7,
                       config(lans::sac::critic_memory_mode::sampled));
  lans::rng gr(3), gs(3);
  for (int k = 0; k < 2; ++k) {
    r.update(d.obs, d.actions, d.rewards, d.terminated, d.mask, B, gr);
    s.update(d.obs, d.actions, d.rewards, d.terminated, d.mask, B, gs);
  }
  using clock = std::chrono::steady_clock;
  double tr = 0, ts = 0;
  for (auto _ : state) {
    const auto t0 = clock::now();
    benchmark::DoNotOptimize(r.update(d.obs, d.actions, d.rewards, d.terminated, d.mask, B, gr));
    const auto t1 = clock::now();
    benchmark::DoNotOptimize(s.update(d.obs, d.actions, d.rewards, d.terminated, d.mask, B, gs));
    const auto t2 = clock::now();
    tr += std::chrono::duration<double, std::milli>(t1 - t0).count();
    ts += std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  const auto it = static_cast<double>(state.iterations());
  state.counters["replayed_ms"] = tr / it;
  state.counters["sampled_ms"] = ts / it;
  state.counters["replayed_over_sampled"] = tr / ts;
}
BENCHMARK(sac_update_alternating)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(10.0);

// The replayed step pass by pass and the serial GRU recurrence (sac_passes.hpp).
[[maybe_unused]] const bool passes_registered =
    lans_bench::register_pass_benchmarks("sac_update_passes", "gru_recurrence");

// The data path: 105 values in 22 channels (Ant), 8 actions, history 1.
using ant_space = lans::signaled_space<11, 2, 2, 2, 2, 2, 2, 2, 2, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6>;
void data_path(benchmark::State& state) {
  using replay_t = lans::sac::sequence_replay<ant_space, 8, 1>;
  replay_t rep(1 << 20);
  lans::rng g(5);
  for (int k = 0; k < 8; ++k) {
    replay_t::rollout_type r;
    const int T = 1000;
    r.imputed = Eigen::MatrixXf::Random(ant_space::dim, T + 1);
    r.received = (Eigen::ArrayXXf::Random(ant_space::n_channels, T + 1) > 0.2f);
    r.delta.setZero(ant_space::n_channels, T + 1);
    r.history = Eigen::MatrixXf::Random(8, T + 1);
    r.actions = Eigen::MatrixXf::Random(8, T);
    r.rewards = Eigen::RowVectorXf::Random(T);
    rep.add(std::move(r));
  }
  replay_t::batch_type b;
  lans::nn::matrix<float> input;
  const lans::lans_masking noise(0.5);
  const lans::input_encoding<ant_space, 8, 1> encoding;
  // The paper's interval law on every channel, for what lies before an episode (never reached here:
  // the rollouts start with every channel read).
  struct paper_law {
    [[nodiscard]] int sample_interval(int, lans::rng& r) const {
      return lans::renewal::discrete_gamma::paper().sample_interval(r);
    }
  } law;
  for (auto _ : state) {
    rep.sample(B, Lw - 1, 0, g, b);
    noise.apply(b.obs, g, lans::sac::replay_window_history(b, law));
    input.resize(ant_space::dim + ant_space::n_channels + 8, b.obs.imputed.cols());
    encoding.encode(b.obs, b.history, input);
    benchmark::DoNotOptimize(input.data());
  }
}
BENCHMARK(data_path)->Unit(benchmark::kMillisecond)->UseRealTime();
}  // namespace

int main(int argc, char** argv) {
  lans::nn::use_network_level_threading();
  lans::nn::keep_freed_memory();
  lans::nn::pin_product_blocking();  // the blocking lans-train trains with
  const bool timing = !lans_bench::times_nothing(argc, argv);
  if (timing) {
    lans_bench::process_peak() = lans_bench::measure_peak();
    lans_bench::print_peak(lans_bench::process_peak());
  }
  const int rc = lans_bench::ratio_main(argc, argv,
                                        {{"sac_update", "sac_update_sampled"},
                                         {"data_path", "sac_update"},
                                         {"sac_update_passes/2", "sac_update"}});
  if (timing) lans_bench::print_pass_table(lans_bench::process_peak());
  return rc;
}
