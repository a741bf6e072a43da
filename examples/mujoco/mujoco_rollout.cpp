// Random-policy rollouts of an asynchronous MuJoCo task chosen by name, with channel processes chosen
// by a run-time spec: the same two look-ups the training program makes.
//
//   lans_mujoco_rollout [--task async-hopper] [--renewal "gamma; rootz=always"] [--episodes 5]
//                       [--seed 0] [--stationary] [--list]
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <string_view>

#include "lans_mujoco/tasks.hpp"

namespace lm = lans_mujoco;

namespace {

struct options {
  std::string task = "async-hopper";
  std::string renewal;  // empty: the paper's capped Gamma(1,1) on every channel
  int episodes = 5;
  std::uint64_t seed = 0;
  bool stationary = false;
  bool list = false;
};

options parse(int argc, char** argv) {
  options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("option " + std::string(a) + " needs a value");
      return argv[++i];
    };
    if (a == "--task") {
      o.task = value();
    } else if (a == "--renewal") {
      o.renewal = value();
    } else if (a == "--episodes") {
      o.episodes = std::stoi(value());
    } else if (a == "--seed") {
      o.seed = std::stoull(value());
    } else if (a == "--stationary") {
      o.stationary = true;
    } else if (a == "--list") {
      o.list = true;
    } else {
      throw std::invalid_argument("unknown option \"" + std::string(a) +
                                  "\"; options: --task --renewal --episodes --seed --stationary --list");
    }
  }
  if (o.episodes < 1)
    throw std::invalid_argument("--episodes = " + std::to_string(o.episodes) + " must be >= 1");
  return o;
}

template <class Task>
int run(const options& o) {
  lans::async_options ao;
  ao.start = o.stationary ? lans::episode_start::stationary : lans::episode_start::all_read;
  auto w = lm::make_async<Task>(o.renewal, Task{}, ao);
  std::printf("%s (%s): state %d, %d channels, action %d, omega = %.5f\n", o.task.c_str(),
              std::string(Task::name).c_str(), Task::space_type::dim, Task::space_type::n_channels,
              Task::action_dim, w.omega());
  if (o.list) {
    w.for_each_renewal([&](int i, const auto& r) {
      std::printf("  channel %2d %-22s dim %2d  %-28s lambda %.5f\n", i,
                  std::string(Task::channel_names[static_cast<std::size_t>(i)]).c_str(),
                  Task::space_type::channel_dim(i), r.description().c_str(), r.rate());
    });
  }
  lans::rng g(o.seed);
  for (int e = 0; e < o.episodes; ++e) {
    w.reset(g);
    double ret = 0.0;
    long steps = 0;
    long received = 0;
    for (;;) {
      typename Task::action_type a;
      for (int i = 0; i < Task::action_dim; ++i) a[i] = lans::random::uniform(g, -1.0, 1.0);
      const auto r = w.step(a);
      ret += r.reward;
      ++steps;
      received += r.observation.received.count();
      if (r.terminated || r.truncated) {
        std::printf(
            "episode %d: return %9.3f, %4ld steps (%s), received fraction %.4f\n", e, ret, steps,
            r.terminated ? "terminated" : "truncated",
            static_cast<double>(received) / static_cast<double>(steps * Task::space_type::n_channels));
        break;
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const options o = parse(argc, argv);
    return lm::with_task(o.task, [&]<class Task>(std::type_identity<Task>) { return run<Task>(o); });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lans_mujoco_rollout: %s\n", e.what());
    return 2;
  }
}
