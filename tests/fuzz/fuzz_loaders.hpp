// The fuzz target of the checkpoint and config loaders, shared by the libFuzzer build
// (fuzz_libfuzzer.cpp) and the deterministic mutation driver (fuzz_driver.cpp).
//
// The first input byte picks a loader; the rest is its input:
//   0  a config text: parse_key_values, then train_config / noise_config set() per entry
//   1  a ROLL record (one rollout) for sequence_replay::read_rollout
//   2  a checkpoint's state.bin beside a valid segment, for load_checkpoint
//   3  a checkpoint's replay-000000.seg beside a valid state.bin, for load_checkpoint
//   4  a state.bin for load_agent
//   5  a policy file for load_policy and read_policy_info
//   6  a state.bin for load_policy and read_policy_info (the policy of a checkpoint)
// For 1, 2, 4, 5 and 6 the harness rewrites every record checksum it can find to match before loading, so
// that mutations reach the payload parsers instead of stopping at the first checksum.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "lans/amdp/async_env.hpp"
#include "lans/core/config.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/noise/noise.hpp"
#include "lans/policy/policy_file.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/sac/checkpoint.hpp"
#include "lans/sac/trainer.hpp"

namespace lans_fuzz {

namespace fs = std::filesystem;

// Networks of a few hundred parameters: seeds stay a few kilobytes.
struct tiny_spec : lans::sac::default_spec {
  struct actor_spec : lans::nn::actor_spec {
    static constexpr int embed = 2, gru_hidden = 2, mlp_hidden = 2;
  };
  struct critic_spec : lans::nn::critic_spec {
    static constexpr int embed = 2, gru_hidden = 2, mlp_hidden = 2;
  };
  static constexpr int batch = 2, seq_len = 4, rollouts = 2, max_rollout_frames = 6, random_rollouts = 2,
                       grad_steps_per_rollout = 1, eval_every = 100, eval_episodes = 1;
  static constexpr std::int64_t replay_capacity = 64;
};

using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t>;
using trainer_t = lans::sac::trainer<amdp_t, lans::no_noise, tiny_spec>;

inline amdp_t target() { return amdp_t(env_t(5), lans::renewal::discrete_gamma::paper()); }
inline trainer_t make_trainer(std::uint64_t seed) {
  return trainer_t(target(), target(), lans::no_noise{}, lans::sac::train_config::from_spec<tiny_spec>(),
                   seed);
}

// A scratch directory of this process.
inline fs::path scratch() {
  static const fs::path d = fs::temp_directory_path() / ("lans-fuzz-" + std::to_string(::getpid()));
  return d;
}

// The valid checkpoint every file mode starts from: two rollouts, one gradient step each.
struct reference {
  std::string roll, state, segment, policy;
  reference() {
    trainer_t tr = make_trainer(1);
    while (!tr.done()) tr.run_rollout();
    std::ostringstream os;
    trainer_t::replay_type::write_rollout(os, tr.replay().at(0), 0);
    roll = os.str();
    const fs::path d = scratch() / "reference";
    fs::remove_all(d);
    lans::sac::save_checkpoint(d, tr);
    state = lans::read_file(lans::sac::state_path(d));
    segment = lans::read_file(lans::sac::segment_path(d, 0));
    auto p = lans::load_policy<trainer_t::agent_type::actor_type>(d);
    const amdp_t a = target();
    p.set_action_box(a.action_low(), a.action_high());
    p.set_source("env = point-mass\n");
    lans::save_policy(d / "p.policy", p);
    policy = lans::read_file(d / "p.policy");
    fs::remove_all(d);
  }
};
inline const reference& ref() {
  static const reference r;
  return r;
}

// Rewrites the checksum of every whole record from `offset` on.
inline void fix_checksums(std::string& b, std::size_t offset) {
  while (offset + 16 <= b.size()) {
    std::uint64_t n = 0;
    std::memcpy(&n, b.data() + offset + 8, 8);
    if (n > b.size() || offset + 16 + n + 8 > b.size()) return;
    const std::uint64_t h = lans::detail::checksum64::of(b.data() + offset + 16, static_cast<std::size_t>(n));
    std::memcpy(b.data() + offset + 16 + n, &h, 8);
    offset += 16 + n + 8;
  }
}

inline void put(const fs::path& p, const std::string& b) {
  std::ofstream os(p, std::ios::binary | std::ios::trunc);
  os.write(b.data(), static_cast<std::streamsize>(b.size()));
}

// Every loader must either succeed or throw one of the documented error types; anything else (a
// crash, a sanitizer report, another exception) is a finding.
inline int run_one(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int mode = data[0] % 7;
  std::string in(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (mode) {
      case 0: {
        auto cfg = lans::sac::train_config::from_spec<tiny_spec>();
        lans::noise_config noise;
        for (const auto& e : lans::parse_key_values(in, "fuzz.cfg")) {
          if (lans::config_table<lans::sac::train_config>::has(e.key)) {
            cfg.set(e.key, e.value);
          } else {
            noise.set(e.key, e.value);
          }
        }
        (void)cfg.to_string();
        (void)noise.to_string();
        break;
      }
      case 1: {
        fix_checksums(in, 0);
        std::istringstream is(in);
        (void)trainer_t::replay_type::read_rollout(is, 0, "fuzz");
        break;
      }
      case 2:
      case 3: {
        const fs::path d = scratch() / "case";
        fs::remove_all(d);
        fs::create_directories(d);
        if (mode == 2) fix_checksums(in, 12);
        put(lans::sac::state_path(d), mode == 2 ? in : ref().state);
        put(lans::sac::segment_path(d, 0), mode == 3 ? in : ref().segment);
        trainer_t tr = make_trainer(2);
        lans::sac::load_checkpoint(d, tr);
        break;
      }
      case 5:
      case 6: {
        const fs::path d = scratch() / "policy";
        fs::create_directories(d);
        fix_checksums(in, 12);
        const fs::path f = d / (mode == 5 ? "p.policy" : "state.bin");
        put(f, in);
        (void)lans::read_policy_info(f);
        (void)lans::load_policy<trainer_t::agent_type::actor_type>(f);
        break;
      }
      default: {
        const fs::path d = scratch() / "agent";
        fs::create_directories(d);
        fix_checksums(in, 12);
        put(d / "state.bin", in);
        lans::sac::agent<tiny_spec> a(lans::encoding_for<amdp_t>().layout(), 3,
                                      lans::sac::train_config::from_spec<tiny_spec>());
        lans::sac::load_agent(d / "state.bin", a);
        break;
      }
    }
  } catch (const std::invalid_argument&) {  // config values, named
  } catch (const lans::record_error&) {     // files and records, named
  }
  return 0;
}

// The seed inputs: one valid input per mode.
inline std::vector<std::pair<std::string, std::string>> seeds() {
  const auto& r = ref();
  auto with = [](char mode, const std::string& s) { return std::string(1, mode) + s; };
  return {
      {"config", with(0, "# a run\ngamma = 0.9\nlr = 0.001\nbatch = 8\nmethod = dae\ndae_nu = 0.25\n")},
      {"roll", with(1, r.roll)},
      {"state", with(2, r.state)},
      {"segment", with(3, r.segment)},
      {"agent", with(4, r.state)},
      {"policy", with(5, r.policy)},
      {"policy_checkpoint", with(6, r.state)},
  };
}

}  // namespace lans_fuzz
