// Incremental checkpoints at the paper's scale, HalfCheetah shape (17 values in 9 channels, 6 actions,
// history 1, App. B networks): one checkpoint after one new rollout of 1,024 frames, with ~15 k frames
// in the replay versus ~1.5 M (the paper's 1,536 rollouts). Targets: the ratio ≤ 2 (a checkpoint costs
// what changed, not the replay) and, from the same run's gradient step, the projected share of
// checkpoints in a paper-scale run ≤ 2 %. Also the checksum's throughput against memcpy.
//
// The checkpoints go to $LANS_BENCH_DIR (default: the system temporary directory) and fsync there:
// the numbers are those of that file system.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <lans_mujoco/half_cheetah.hpp>

#include "lans/data/input_encoding.hpp"
#include "lans/sac/agent.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/sac/replay.hpp"
#include "ratio_main.hpp"

namespace {
namespace fs = std::filesystem;
using space = lans_mujoco::half_cheetah_space;
constexpr int act_dim = 6, history = 1, T = 1024;
constexpr int input_dim = space::dim + space::n_channels + history * act_dim;
using spec = lans::sac::default_spec;

// What save_checkpoint needs of a trainer: the real agent and replay, a TRNR-sized state record.
struct bench_trainer {
  using replay_type = lans::sac::sequence_replay<space, act_dim, history>;
  lans::sac::agent<spec> agent{lans::input_encoding<space, act_dim, history>().layout(), 7,
                               lans::sac::train_config::from_spec<spec>()};
  replay_type rep;
  explicit bench_trainer(std::int64_t capacity) : rep(capacity) {}
  template <lans::RecordSink Sink>
  void save_state(Sink& out) const {
    out(lans::make_tag("TRNR"), 3, std::array<std::uint64_t, 22>{});  // a TRNR-sized record
    out(lans::make_tag("AGNT"), lans::sac::agent<spec>::record_version, agent);
  }
  [[nodiscard]] const replay_type& replay() const { return rep; }
};

bench_trainer::replay_type::rollout_type make_rollout(lans::rng& g) {
  bench_trainer::replay_type::rollout_type r;
  r.imputed = Eigen::MatrixXf::Random(space::dim, T + 1);
  r.received = Eigen::ArrayXXf::Random(space::n_channels, T + 1) > 0.2f;
  r.delta.resize(space::n_channels, T + 1);
  for (Eigen::Index c = 0; c < r.delta.cols(); ++c)
    for (int i = 0; i < space::n_channels; ++i)
      r.delta(i, c) = static_cast<std::uint16_t>(lans::random::uniform_index(g, 5));
  r.history = Eigen::MatrixXf::Random(history * act_dim, T + 1);
  r.actions = Eigen::MatrixXf::Random(act_dim, T);
  r.rewards = Eigen::RowVectorXf::Random(T);
  return r;
}

fs::path bench_dir(const std::string& name) {
  const char* env = std::getenv("LANS_BENCH_DIR");
  const fs::path root = env != nullptr ? fs::path(env) : fs::temp_directory_path();
  return root / ("lans-bench-checkpoint-" + name);
}

// A checkpoint after each new rollout, the replay holding `rollouts` rollouts of T + 1 frames: its
// capacity makes each new rollout evict the oldest, so the size stays put and every checkpoint also
// deletes a segment, as at the end of a run longer than the replay.
void checkpoint(benchmark::State& state) {
  const auto rollouts = static_cast<int>(state.range(0));
  lans::rng g(1);
  auto tr = std::make_unique<bench_trainer>(static_cast<std::int64_t>(rollouts) * (T + 1));
  const auto proto = make_rollout(g);
  for (int k = 0; k < rollouts; ++k) tr->rep.add(proto);
  const fs::path dir = bench_dir(std::to_string(rollouts));
  fs::remove_all(dir);
  lans::sac::save_checkpoint(dir, *tr);  // the first one writes the whole replay, once
  for (auto _ : state) {
    state.PauseTiming();
    tr->rep.add(proto);
    state.ResumeTiming();
    lans::sac::save_checkpoint(dir, *tr);
  }
  state.counters["replay_frames"] = static_cast<double>(tr->rep.frames());
  state.counters["state_bytes"] = static_cast<double>(fs::file_size(lans::sac::state_path(dir)));
  fs::remove_all(dir);
}
// ~15 k and ~1.5 M frames (15 and 1,500 rollouts of 1,025 frames).
BENCHMARK(checkpoint)->Arg(15)->Arg(1500)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(40);

// One App. B gradient step at this input size (B = 32 windows of 64 steps): the run's main cost.
void gradient_step(benchmark::State& state) {
  const Eigen::Index n = 32 * 64;
  lans::rng g(2);
  lans::nn::matrix<float> obs = lans::nn::matrix<float>::Random(input_dim, n);
  lans::nn::matrix<float> actions = lans::nn::matrix<float>::Random(act_dim, n);
  Eigen::Array<float, 1, Eigen::Dynamic> rewards = Eigen::Array<float, 1, Eigen::Dynamic>::Random(n),
                                         terminated, mask;
  terminated.setZero(n);
  mask.setOnes(n);
  lans::sac::agent<spec> a(lans::input_encoding<space, act_dim, history>().layout(), 7,
                           lans::sac::train_config::from_spec<spec>());
  a.update(obs, actions, rewards, terminated, mask, 32, g);  // warm-up
  for (auto _ : state) benchmark::DoNotOptimize(a.update(obs, actions, rewards, terminated, mask, 32, g));
}
BENCHMARK(gradient_step)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// The record checksum over 64 MiB, against copying the same bytes.
void checksum(benchmark::State& state) {
  const std::string bytes(std::size_t{64} << 20, 'x');
  for (auto _ : state) benchmark::DoNotOptimize(lans::detail::checksum64::of(bytes.data(), bytes.size()));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(checksum)->Unit(benchmark::kMillisecond)->UseRealTime();
void memory_copy(benchmark::State& state) {
  const std::string bytes(std::size_t{64} << 20, 'x');
  std::string out(bytes.size(), '\0');
  for (auto _ : state) {
    std::memcpy(out.data(), bytes.data(), bytes.size());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(memory_copy)->Unit(benchmark::kMillisecond)->UseRealTime();
}  // namespace

int main(int argc, char** argv) {
  lans::nn::use_network_level_threading();
  lans::nn::keep_freed_memory();
  lans::nn::pin_product_blocking();  // the blocking lans-train trains with
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  lans_bench::ratio_reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& t = reporter.times;  // real time, in each benchmark's unit: ms here
  const auto get = [&](const char* k) { return t.count(k) ? t.at(k) : 0.0; };
  const double small = get("checkpoint/15"), large = get("checkpoint/1500");
  const double step = get("gradient_step");
  std::printf("\nratios (same run, real time):\n");
  if (small > 0 && large > 0)
    std::printf("  checkpoint at 1.5 M frames / at 15 k frames          = %.3f (target <= 2)\n",
                large / small);
  if (large > 0 && step > 0) {
    // 1,536 checkpoints (one per rollout) against 196,608 gradient steps; collection and evaluation,
    // left out, only make the share smaller.
    const double ck = 1536 * large, grad = 196608 * step;
    std::printf(
        "  checkpoint share of a paper-scale HalfCheetah run   <= %.3f %% (target <= 2 %%; %.0f s of "
        "checkpoints, %.0f s of gradient steps)\n",
        100 * ck / (ck + grad), ck * 1e-3, grad * 1e-3);
  }
  if (get("checksum") > 0 && get("memory_copy") > 0)
    std::printf("  checksum / memcpy of 64 MiB                         = %.3f\n",
                get("checksum") / get("memory_copy"));
  benchmark::Shutdown();
  return 0;
}
