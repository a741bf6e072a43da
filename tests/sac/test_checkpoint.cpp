#include "lans/sac/checkpoint.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "checkpoint_fixture.hpp"

namespace fs = std::filesystem;
using namespace checkpoint_fixture;

namespace {
fs::path scratch(const char* name) { return checkpoint_fixture::scratch("lans_test_checkpoint", name); }
}  // namespace

TEST_CASE("checkpoint: save, load into a trainer of another seed, continue = the uninterrupted run") {
  const fs::path dir = scratch("roundtrip") / "ck";
  tr_t full(target(), target(), lans::no_noise{}, tiny(), 5);
  const auto expected = [&] {
    tr_t t(target(), target(), lans::no_noise{}, tiny(), 5);
    t.run_rollout();
    t.run_rollout();
    return run_rest(t);
  }();
  full.run_rollout();
  full.run_rollout();
  lans::sac::save_checkpoint(dir, full);
  CHECK(names(dir) == std::vector<std::string>{"replay-000000.seg", "state.bin"});
  tr_t resumed(target(), target(), lans::no_noise{}, tiny(), 99);
  lans::sac::load_checkpoint(dir, resumed);
  CHECK(resumed.rollouts() == 2);
  CHECK(resumed.grad_steps() == 4);
  CHECK(resumed.evaluations() == full.evaluations());
  CHECK(resumed.replay().frames() == full.replay().frames());
  CHECK(run_rest(resumed) == expected);
}

TEST_CASE(
    "checkpoint: each save writes only the new rollouts, as one new segment; old segments stay as written") {
  const fs::path dir = scratch("incremental") / "ck";
  tr_t tr(target(), target(), lans::no_noise{}, tiny(), 5);
  tr.run_rollout();
  tr.run_rollout();
  lans::sac::save_checkpoint(dir, tr);
  const std::string seg0 = lans::read_file(lans::sac::segment_path(dir, 0));
  lans::sac::save_checkpoint(dir, tr);  // nothing new: no segment
  CHECK(names(dir) == std::vector<std::string>{"replay-000000.seg", "state.bin"});
  tr.run_rollout();
  lans::sac::save_checkpoint(dir, tr);
  CHECK(names(dir) == std::vector<std::string>{"replay-000000.seg", "replay-000001.seg", "state.bin"});
  CHECK(lans::read_file(lans::sac::segment_path(dir, 0)) == seg0);
  const auto list = lans::sac::read_segment_list(dir);
  REQUIRE(list.live.size() == 2);
  CHECK(list.live[0].count == 2);
  CHECK(list.live[1].first == 2);
  CHECK(list.live[1].count == 1);
  CHECK(list.next_id == 3);
  // The new segment is about one rollout long, not the replay's length.
  const auto s1 = fs::file_size(lans::sac::segment_path(dir, 1));
  CHECK(s1 < seg0.size());
  CHECK(s1 >= tr.replay().at(2).transitions() * tr_t::replay_type::rollout_type::bytes_per_frame);
}

TEST_CASE("checkpoint: a replay that evicts deletes wholly evicted segments and resumes exactly") {
  const fs::path dir = scratch("evict") / "ck";
  const auto expected = [&] {
    tr_t t(target(), target(), lans::no_noise{}, evicting(), 5);
    return run_rest(t);
  }();
  tr_t tr(target(), target(), lans::no_noise{}, evicting(), 5);
  std::vector<double> got;
  for (int k = 0; k < 5; ++k) {
    for (const auto& e : tr.run_rollout()) got.push_back(e.return_mean);
    lans::sac::save_checkpoint(dir, tr);
  }
  REQUIRE(tr.replay().first_id() >= 2);  // the capacity evicted rollouts
  const auto list = lans::sac::read_segment_list(dir);
  CHECK(list.first_live == tr.replay().first_id());
  // Only segments holding live rollouts remain on disk.
  std::vector<std::string> want{"state.bin"};
  for (const auto& e : list.live) want.push_back(lans::sac::segment_path(dir, e.number).filename().string());
  std::sort(want.begin(), want.end());
  CHECK(names(dir) == want);
  CHECK(fs::exists(lans::sac::segment_path(dir, 4)));
  CHECK_FALSE(fs::exists(lans::sac::segment_path(dir, 0)));
  tr_t resumed(target(), target(), lans::no_noise{}, evicting(), 42);
  lans::sac::load_checkpoint(dir, resumed);
  CHECK(resumed.replay().first_id() == tr.replay().first_id());
  CHECK(resumed.replay().frames() == tr.replay().frames());
  for (const double r : run_rest(resumed)) got.push_back(r);
  CHECK(got == expected);
}

TEST_CASE(
    "checkpoint: stopped between gradient steps of a rollout, saved and resumed = the uninterrupted run") {
  const fs::path dir = scratch("stop") / "ck";
  auto cfg = tiny();
  cfg.grad_steps_per_rollout = 5;
  cfg.eval_every = 3;
  std::vector<double> expected;
  {
    tr_t t(target(), target(), lans::no_noise{}, cfg, 5);
    while (!t.done())
      for (const auto& e : t.run_rollout()) expected.push_back(e.critic_loss + e.return_mean);
  }
  tr_t tr(target(), target(), lans::no_noise{}, cfg, 5);
  std::vector<double> got;
  for (const auto& e : tr.run_rollout()) got.push_back(e.critic_loss + e.return_mean);
  int asked = 0;
  for (const auto& e : tr.run_rollout([&] { return ++asked > 2; }))
    got.push_back(e.critic_loss + e.return_mean);
  CHECK(tr.pending_steps() == 3);
  CHECK(tr.grad_steps() == 7);
  CHECK_FALSE(tr.done());
  lans::sac::save_checkpoint(dir, tr);
  tr_t resumed(target(), target(), lans::no_noise{}, cfg, 77);
  lans::sac::load_checkpoint(dir, resumed);
  CHECK(resumed.pending_steps() == 3);
  CHECK(resumed.rollouts() == 2);
  while (!resumed.done())
    for (const auto& e : resumed.run_rollout()) got.push_back(e.critic_loss + e.return_mean);
  CHECK(got == expected);
}

TEST_CASE("checkpoint: the agent alone loads without the replay and equals the trainer's") {
  const fs::path dir = scratch("agent") / "ck";
  tr_t tr(target(), target(), lans::no_noise{}, tiny(), 6);
  tr.run_rollout();
  tr.run_rollout();
  lans::sac::save_checkpoint(dir, tr);
  for (const fs::path& p : {dir, lans::sac::state_path(dir)}) {
    lans::sac::agent<quick> a(lans::encoding_for<amdp_t>().layout(), 1234, tiny());
    CHECK(a.actor().params() != tr.learner().actor().params());
    lans::sac::load_agent(p, a);
    CHECK(a.actor().params() == tr.learner().actor().params());
    CHECK(a.critic1().params() == tr.learner().critic1().params());
    CHECK(a.alpha() == tr.learner().alpha());
  }
  // The replay is not read: the agent loads with its segment gone.
  fs::remove(lans::sac::segment_path(dir, 0));
  lans::sac::agent<quick> a(lans::encoding_for<amdp_t>().layout(), 1234, tiny());
  lans::sac::load_agent(dir, a);
  CHECK(a.actor().params() == tr.learner().actor().params());
  CHECK(a.layout() == tr.learner().layout());
  // A policy saved for one AMDP is refused by an agent for another, naming the difference.
  lans::sac::agent<quick> k2(
      lans::encoding_for<lans::async_env<lans::point_mass<double>, lans::renewal::discrete_gamma, 2>>()
          .layout(),
      1, tiny());
  CHECK_THROWS_WITH_AS(lans::sac::load_agent(dir, k2),
                       doctest::Contains("the saved policy does not fit this agent's input: the policy reads "
                                         "the last 1 actions (k), the AMDP's observation 2"),
                       lans::record_error);
}

TEST_CASE(
    "checkpoint: a corrupt, missing, cut, extra or foreign file is refused naming it; nothing changes") {
  const fs::path root = scratch("bad");
  const fs::path good = root / "good";
  tr_t tr(target(), target(), lans::no_noise{}, tiny(), 7);
  tr.run_rollout();
  lans::sac::save_checkpoint(good, tr);
  tr.run_rollout();
  lans::sac::save_checkpoint(good, tr);
  const std::string state = lans::read_file(lans::sac::state_path(good));
  const std::string seg1 = lans::read_file(lans::sac::segment_path(good, 1));
  tr_t other_run(target(), target(), lans::no_noise{}, tiny(), 8);
  for (int k = 0; k < 2; ++k) {
    other_run.run_rollout();
    lans::sac::save_checkpoint(root / "foreign", other_run);
  }

  struct bad_case {
    const char* name;
    const char* file;     // the file the message must name
    const char* message;  // what it must say
    std::function<void(const fs::path&)> damage;
  };
  auto flip = [](const fs::path& p, std::size_t at) {
    std::string b = lans::read_file(p);
    b[at % b.size()] ^= 0x10;
    put(p, b);
  };
  const std::vector<bad_case> cases = {
      {"seg_flipped", "replay-000001.seg", "checksum mismatch",
       [&](const fs::path& d) { flip(lans::sac::segment_path(d, 1), seg1.size() / 2); }},
      {"seg_missing", "replay-000001.seg", "missing",
       [&](const fs::path& d) { fs::remove(lans::sac::segment_path(d, 1)); }},
      {"seg_cut", "replay-000001.seg", "truncated",
       [&](const fs::path& d) { put(lans::sac::segment_path(d, 1), seg1.substr(0, seg1.size() - 5)); }},
      {"seg_foreign", "replay-000001.seg", "differ",
       [&](const fs::path& d) {
         fs::copy_file(lans::sac::segment_path(root / "foreign", 1), lans::sac::segment_path(d, 1),
                       fs::copy_options::overwrite_existing);
       }},
      {"seg_extra", "replay-000007.seg", "extra segment",
       [&](const fs::path& d) { put(lans::sac::segment_path(d, 7), seg1); }},
      {"file_extra", "notes.txt", "extra file", [&](const fs::path& d) { put(d / "notes.txt", "mine"); }},
      {"state_flipped", "state.bin", "checksum mismatch",
       [&](const fs::path& d) { flip(lans::sac::state_path(d), state.size() / 2); }},
      {"state_cut", "state.bin", "truncated",
       [&](const fs::path& d) { put(lans::sac::state_path(d), state.substr(0, 300)); }},
      {"state_longer", "state.bin", "trailing bytes after the END record",
       [&](const fs::path& d) { put(lans::sac::state_path(d), state + "xx"); }},
      {"state_magic", "state.bin", "bad magic",
       [&](const fs::path& d) { put(lans::sac::state_path(d), "X" + state.substr(1)); }},
      {"state_v2", "state.bin", "a version-2 checkpoint",
       [&](const fs::path& d) {
         std::string s = state;
         s[8] = 2;
         put(lans::sac::state_path(d), s);
       }},
      {"state_v3", "state.bin",
       "a version-3 checkpoint state of an earlier lans; this build reads version 4: retrain, or resume it "
       "with the lans version that wrote it",
       [&](const fs::path& d) {
         std::string s = state;
         s[8] = 3;
         put(lans::sac::state_path(d), s);
       }},
      {"seg_v1", "replay-000001.seg",
       "a version-1 replay segment of an earlier lans; this build reads version 2",
       [&](const fs::path& d) {
         std::string s = seg1;
         s[8] = 1;
         put(lans::sac::segment_path(d, 1), s);
       }},
      {"state_missing", "state.bin", "cannot be opened",
       [&](const fs::path& d) { fs::remove(lans::sac::state_path(d)); }},
  };
  tr_t other(target(), target(), lans::no_noise{}, tiny(), 9);
  other.run_rollout();
  other.run_rollout();
  other.run_rollout();
  const auto params = other.learner().actor().params();
  for (const auto& c : cases) {
    const std::string name = c.name;
    CAPTURE(name);
    const fs::path d = root / c.name;
    fs::copy(good, d);
    c.damage(d);
    const auto before = snapshot(d);
    CHECK_THROWS_WITH_AS(lans::sac::load_checkpoint(d, other), doctest::Contains(c.message),
                         lans::record_error);
    CHECK_THROWS_WITH_AS(lans::sac::load_checkpoint(d, other),
                         doctest::Contains((d / c.file).string().c_str()), lans::record_error);
    CHECK(snapshot(d) == before);
    CHECK(other.rollouts() == 3);
    CHECK(other.learner().actor().params() == params);
  }
  // A checkpoint of other networks is refused by shape, before anything changes.
  lans::sac::trainer<amdp_t, lans::no_noise, lans::sac::default_spec> big(
      target(), target(), lans::no_noise{},
      [] {
        auto c = lans::sac::train_config::from_spec<lans::sac::default_spec>();
        c.replay_capacity = tiny().replay_capacity;
        return c;
      }(),
      1);
  CHECK_THROWS_WITH_AS(lans::sac::load_checkpoint(good, big), doctest::Contains("shape mismatch"),
                       lans::record_error);
  CHECK(big.rollouts() == 0);
}

TEST_CASE(
    "checkpoint: what a crash leaves (temporaries, the next segment, evicted ones) loads; the next save "
    "cleans it") {
  const fs::path dir = scratch("crash") / "ck";
  tr_t tr(target(), target(), lans::no_noise{}, tiny(), 7);
  tr.run_rollout();
  lans::sac::save_checkpoint(dir, tr);
  const std::string seg0 = lans::read_file(lans::sac::segment_path(dir, 0));
  put(lans::sac::segment_path(dir, 1), "half a segment");  // the save after it was interrupted
  put(dir / "replay-000001.seg.tmp", "x");
  put(dir / "state.bin.tmp", "y");
  tr_t back(target(), target(), lans::no_noise{}, tiny(), 1);
  lans::sac::load_checkpoint(dir, back);
  CHECK(back.rollouts() == 1);
  back.run_rollout();
  lans::sac::save_checkpoint(dir, back);
  CHECK(names(dir) == std::vector<std::string>{"replay-000000.seg", "replay-000001.seg", "state.bin"});
  CHECK(lans::read_file(lans::sac::segment_path(dir, 0)) == seg0);
  tr_t again(target(), target(), lans::no_noise{}, tiny(), 2);
  lans::sac::load_checkpoint(dir, again);
  CHECK(again.rollouts() == 2);
}

TEST_CASE("checkpoint: a save over a checkpoint of another run writes a complete new one") {
  const fs::path dir = scratch("overwrite") / "ck";
  tr_t a(target(), target(), lans::no_noise{}, tiny(), 7);
  for (int k = 0; k < 3; ++k) a.run_rollout();
  lans::sac::save_checkpoint(dir, a);
  tr_t b(target(), target(), lans::no_noise{}, tiny(), 8);
  b.run_rollout();  // fewer rollouts than the checkpoint lists: cannot continue it
  lans::sac::save_checkpoint(dir, b);
  tr_t c(target(), target(), lans::no_noise{}, tiny(), 9);
  lans::sac::load_checkpoint(dir, c);
  CHECK(c.rollouts() == 1);
  CHECK(c.learner().actor().params() == b.learner().actor().params());
  CHECK(names(dir) == std::vector<std::string>{"replay-000001.seg", "state.bin"});
}
