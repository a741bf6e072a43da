// lans::sac::agent::update at the paper's shape (B = 32 windows of 64 steps, obs 40, act 6, App. B
// networks): actor forward, target critics, twin critic regression with Adam, actor update through the
// frozen critics, α update, Polyak. Also the data path of a gradient step (replay sampling, LANS
// masking, input building) on an Ant-sized AMDP batch, and the step's share of it.
#include <benchmark/benchmark.h>

#include "lans/data/input_encoding.hpp"
#include "lans/noise/lans_masking.hpp"
#include "lans/sac/agent.hpp"
#include "lans/sac/replay.hpp"
#include "lans/space/signaled_space.hpp"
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

void sac_update(benchmark::State& state) {
  const batch_data d;
  const auto cfg = lans::sac::train_config::from_spec<lans::sac::default_spec>();
  lans::sac::agent<> a(obs_dim, act_dim, 7, cfg);
  lans::rng g(3);
  for (int k = 0; k < 2; ++k) a.update(d.obs, d.actions, d.rewards, d.terminated, d.mask, B, g);  // warm-up
  for (auto _ : state) {
    const auto s = a.update(d.obs, d.actions, d.rewards, d.terminated, d.mask, B, g);
    benchmark::DoNotOptimize(s);
  }
  state.counters["steps_per_s"] = benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GFLOP_per_s"] = benchmark::Counter(10.54, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(sac_update)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5.0);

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
  for (auto _ : state) {
    rep.sample(B, Lw - 1, 0, g, b);
    noise.apply(b.obs, g);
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
  return lans_bench::ratio_main(argc, argv, {{"data_path", "sac_update"}});
}
