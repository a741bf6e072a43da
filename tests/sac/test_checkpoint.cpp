#include "lans/sac/checkpoint.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/noise/noise.hpp"
#include "lans/renewal/discrete_gamma.hpp"
#include "lans/sac/presets.hpp"
#include "lans/sac/trainer.hpp"

namespace fs = std::filesystem;

namespace {
using quick = lans::sac::small_spec;
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t>;
using tr_t = lans::sac::trainer<amdp_t, lans::no_noise, quick>;

amdp_t target() { return amdp_t(env_t(30), lans::renewal::discrete_gamma::paper()); }

lans::sac::train_config tiny() {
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

fs::path scratch(const char* name) {
  const fs::path d = fs::temp_directory_path() / "lans_test_checkpoint" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<double> run_rest(tr_t& tr) {
  std::vector<double> out;
  while (!tr.done())
    for (const auto& e : tr.run_rollout()) out.push_back(e.return_mean);
  return out;
}
}  // namespace

TEST_CASE("checkpoint: save, load into a trainer of another seed, continue = the uninterrupted run") {
  const fs::path dir = scratch("roundtrip");
  tr_t full(target(), target(), lans::no_noise{}, tiny(), 5);
  const auto expected = [&] {
    tr_t t(target(), target(), lans::no_noise{}, tiny(), 5);
    t.run_rollout();
    t.run_rollout();
    return run_rest(t);
  }();
  full.run_rollout();
  full.run_rollout();
  lans::sac::save_checkpoint(dir / "ck.bin", full);
  CHECK_FALSE(fs::exists(dir / "ck.bin.tmp"));
  tr_t resumed(target(), target(), lans::no_noise{}, tiny(), 99);
  lans::sac::load_checkpoint(dir / "ck.bin", resumed);
  CHECK(resumed.rollouts() == 2);
  CHECK(resumed.grad_steps() == 4);
  CHECK(resumed.evaluations() == full.evaluations());
  CHECK(resumed.replay().frames() == full.replay().frames());
  CHECK(run_rest(resumed) == expected);
}

TEST_CASE("checkpoint: the agent alone loads without the replay and equals the trainer's") {
  const fs::path dir = scratch("agent");
  tr_t tr(target(), target(), lans::no_noise{}, tiny(), 6);
  tr.run_rollout();
  tr.run_rollout();
  lans::sac::save_checkpoint(dir / "ck.bin", tr);
  lans::sac::agent<quick> a(amdp_t::input_dim, amdp_t::action_dim, 1234, tiny());
  CHECK(a.actor().params() != tr.learner().actor().params());
  lans::sac::load_agent(dir / "ck.bin", a);
  CHECK(a.actor().params() == tr.learner().actor().params());
  CHECK(a.critic1().params() == tr.learner().critic1().params());
  CHECK(a.alpha() == tr.learner().alpha());
}

TEST_CASE("checkpoint: a corrupt, truncated, extended or foreign file is refused naming it, the trainer unchanged") {
  const fs::path dir = scratch("bad");
  tr_t tr(target(), target(), lans::no_noise{}, tiny(), 7);
  tr.run_rollout();
  const fs::path good = dir / "ck.bin";
  lans::sac::save_checkpoint(good, tr);
  const std::string bytes = lans::read_file(good);
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return dir / name;
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;  // inside the replay
  std::string magic = bytes;
  magic[0] = 'X';
  const struct {
    fs::path file;
    const char* message;
  } cases[] = {
      {write("flipped.bin", flipped), "checksum mismatch"},
      {write("cut.bin", bytes.substr(0, bytes.size() - 3)), "truncated"},
      {write("cut_early.bin", bytes.substr(0, 300)), "truncated"},
      {write("longer.bin", bytes + "xx"), "trailing bytes after the END record"},
      {write("magic.bin", magic), "bad magic: not a lans checkpoint"},
      {dir / "missing.bin", "cannot be opened"},
  };
  tr_t other(target(), target(), lans::no_noise{}, tiny(), 8);
  other.run_rollout();
  other.run_rollout();
  const auto params = other.learner().actor().params();
  for (const auto& c : cases) {
    CAPTURE(c.file);
    CHECK_THROWS_WITH_AS(lans::sac::load_checkpoint(c.file, other), doctest::Contains(c.message), lans::record_error);
    CHECK_THROWS_WITH_AS(lans::sac::load_checkpoint(c.file, other), doctest::Contains(c.file.string().c_str()),
                         lans::record_error);
    CHECK(other.rollouts() == 2);
    CHECK(other.learner().actor().params() == params);
  }
  // A checkpoint of other networks is refused by shape, before anything changes.
  lans::sac::trainer<amdp_t, lans::no_noise, lans::sac::default_spec> big(
      target(), target(), lans::no_noise{}, [] {
        auto c = lans::sac::train_config::from_spec<lans::sac::default_spec>();
        c.replay_capacity = 4096;
        return c;
      }(), 1);
  CHECK_THROWS_WITH_AS(lans::sac::load_checkpoint(good, big), doctest::Contains("shape mismatch"), lans::record_error);
  CHECK(big.rollouts() == 0);
}
