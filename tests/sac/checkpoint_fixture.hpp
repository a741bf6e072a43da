// What the checkpoint tests share: a tiny point-mass run (and one whose replay evicts), scratch
// directories, and a directory's files as a comparable snapshot.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/core/file_system.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/noise/noise.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/sac/presets.hpp"
#include "lans/sac/trainer.hpp"

namespace checkpoint_fixture {

namespace fs = std::filesystem;
using quick = lans::sac::small_spec;
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t>;
using tr_t = lans::sac::trainer<amdp_t, lans::no_noise, quick>;

inline amdp_t target() { return amdp_t(env_t(30), lans::renewal::discrete_gamma::paper()); }

inline lans::sac::train_config_for<quick> tiny() {
  auto cfg = lans::sac::train_config::from_spec<quick>();
  cfg.rollouts = 4;
  cfg.random_rollouts = 1;
  cfg.grad_steps_per_rollout = 2;
  cfg.batch = 4;
  cfg.seq_len = 8;
  cfg.eval_every = 4;
  cfg.eval_episodes = 1;
  return cfg;
}

// Rollouts of 31 frames (30 steps) and room for two: every third rollout evicts one.
inline lans::sac::train_config_for<quick> evicting() {
  auto cfg = tiny();
  cfg.rollouts = 7;
  cfg.max_rollout_frames = 40;
  cfg.replay_capacity = 70;
  return cfg;
}

// An empty directory `name` under the temporary directory's `root`.
inline fs::path scratch(const char* root, const char* name) {
  const fs::path d = fs::temp_directory_path() / root / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline std::vector<double> run_rest(tr_t& tr) {
  std::vector<double> out;
  while (!tr.done())
    for (const auto& e : tr.run_rollout()) out.push_back(e.return_mean);
  return out;
}

inline std::vector<std::string> names(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& f : fs::directory_iterator(dir)) out.push_back(f.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Every file of a directory with its contents: "nothing destroyed" is this map unchanged.
using files = std::map<std::string, std::string>;
inline files snapshot(const fs::path& dir) {
  files out;
  for (const auto& f : fs::directory_iterator(dir))
    out[f.path().filename().string()] = lans::read_file(f.path());
  return out;
}

inline void put(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Makes `dir` hold exactly `want`.
inline void restore(const fs::path& dir, const files& want) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& [name, bytes] : want) put(dir / name, bytes);
}

}  // namespace checkpoint_fixture
