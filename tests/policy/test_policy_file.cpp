// Tests of the policy file and of load_policy: a saved policy reads back whole; a checkpoint's policy is
// the head of its AGNT record; every path a user may give is resolved or refused by name; a damaged or
// foreign file is refused naming it.
#include "lans/policy/policy_file.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "lans/core/file_system.hpp"
#include "lans/nn/adam.hpp"
#include "tiny_actor.hpp"

namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "lans_test_policy_file" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

lans::input_layout layout() { return lans::input_layout{{2, 1}, 1, 1, 0.5}; }

template <class Actor>
lans::saved_policy<Actor> exported() {
  const auto l = layout();
  lans::saved_policy<Actor> p(Actor(l.dim(), l.action_dim, 11), l);
  const std::vector<double> lo{-2.0}, hi{3.0};
  p.set_action_box(lo, hi);
  p.set_source("env = point-mass\n");
  return p;
}

void put(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

// A record of three counters, standing for the trainer's TRNR.
struct counters {
  std::int64_t a = 1, b = 2, c = 3;
  template <lans::Archive Ar>
  void serialize(Ar& ar) {
    ar(lans::field("a", a), lans::field("b", b), lans::field("c", c));
  }
};

// An AGNT record as the agent writes one: the head, then fields a policy reader never looks at.
template <class Actor>
struct agent_like {
  lans::input_layout layout;
  Actor actor;
  lans::nn::adam<typename Actor::scalar> opt;
  std::vector<double> rest{1, 2, 3};
  template <lans::Archive Ar>
  void serialize(Ar& ar) {
    lans::detail::agent_record_head(ar, layout, actor, opt, [] {});
    ar(lans::field("rest", rest));
  }
};

// A checkpoint state file holding `actor` reading `l` (TRNR, AGNT, then a SEGS stand-in and END, as sac
// writes).
template <class Actor>
std::string state_file(const Actor& actor, const lans::input_layout& l = layout()) {
  std::ostringstream os;
  lans::record_stream out(os);
  out.file_header(lans::checkpoint_state_magic, lans::checkpoint_state_version);
  out(lans::make_tag("TRNR"), 1, counters{});
  agent_like<Actor> a{l, actor, lans::nn::adam<typename Actor::scalar>(actor)};
  out(lans::agent_record_tag, lans::agent_record_version, a);
  out(lans::make_tag("SEGS"), 2, counters{});
  out(lans::make_tag("END "), 0, counters{});
  return os.str();
}
}  // namespace

TEST_CASE_TEMPLATE("policy file: what save_policy writes, load_policy reads back whole", T, float, double) {
  using actor_t = lans_test::tiny_actor<T>;
  const fs::path d = scratch("round_trip");
  const auto p = exported<actor_t>();
  const std::uint64_t bytes = lans::save_policy(d / "p.lans", p);
  CHECK(bytes == fs::file_size(d / "p.lans"));
  const auto q = lans::load_policy<actor_t>(d / "p.lans");
  CHECK(q.layout() == p.layout());
  CHECK(q.actor().params() == p.actor().params());
  CHECK(q.action_low() == p.action_low());
  CHECK(q.action_high() == p.action_high());
  CHECK(q.source() == "env = point-mass\n");
  // What the file says of itself, without the networks.
  const lans::policy_info info = lans::read_policy_info(d / "p.lans");
  CHECK_FALSE(info.from_checkpoint);
  CHECK(info.file == d / "p.lans");
  CHECK(info.layout == p.layout());
  CHECK(info.action_low == p.action_low());
  CHECK(info.action_high == p.action_high());
  CHECK(info.source == p.source());
  CHECK(info.actor_shape == p.actor().shape());
  // Saving again replaces the file with the same bytes (same policy, same file).
  const std::string first = lans::read_file(d / "p.lans");
  lans::save_policy(d / "p.lans", q);
  CHECK(lans::read_file(d / "p.lans") == first);
}

TEST_CASE_TEMPLATE("policy file: a checkpoint's policy is the head of its AGNT record, found from any path",
                   T, float, double) {
  using actor_t = lans_test::tiny_actor<T>;
  const fs::path run = scratch("run");
  const actor_t trained(layout().dim(), 1, 5);
  fs::create_directories(run / "checkpoint");
  put(run / "checkpoint" / "state.bin", state_file(trained));
  for (const fs::path& p : {run, run / "checkpoint", run / "checkpoint" / "state.bin"}) {
    CAPTURE(p);
    const auto q = lans::load_policy<actor_t>(p);
    CHECK(q.actor().params() == trained.params());
    CHECK(q.layout() == layout());
    CHECK_FALSE(q.has_action_box());
    CHECK(q.source().empty());
  }
  CHECK(lans::policy_file_of(run) == run / "checkpoint" / "state.bin");
  // A finished run's policy file, beside its checkpoint, is what the run directory reads.
  put(run / lans::run_policy_file_name, "");
  CHECK(lans::policy_file_of(run) == run / "policy.lans");
  CHECK(lans::policy_file_of(run / "checkpoint") == run / "checkpoint" / "state.bin");
  fs::remove(run / lans::run_policy_file_name);
  const lans::policy_info info = lans::read_policy_info(run);
  CHECK(info.from_checkpoint);
  CHECK(info.layout == layout());
  CHECK(info.actor_shape == trained.shape());
  CHECK(info.source.empty());
  CHECK_THROWS_WITH_AS((void)lans::load_policy<actor_t>(run / "nothing"),
                       doctest::Contains("nothing\" does not exist"), std::invalid_argument);
  const fs::path empty = scratch("empty");
  CHECK_THROWS_WITH_AS((void)lans::load_policy<actor_t>(empty),
                       doctest::Contains("is a directory holding no policy"), std::invalid_argument);
  // Networks of another size than the reader's actor: the field and both shapes are named.
  CHECK_THROWS_WITH_AS((void)lans::load_policy<lans::nn::actor<T>>(run),
                       doctest::Contains("state.bin: record AGNT: field actor.network: shape mismatch"),
                       lans::record_error);
}

TEST_CASE("policy file: a damaged, foreign or other-version file is refused naming it") {
  using actor_t = lans_test::tiny_actor<float>;
  const fs::path d = scratch("damaged");
  lans::save_policy(d / "good.lans", exported<actor_t>());
  const std::string good = lans::read_file(d / "good.lans");
  struct damage {
    const char* name;
    std::string bytes;
    const char* message;
  };
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x20);
  std::string other_version = good;
  other_version[8] = 7;
  const damage cases[] = {
      {"flipped", flipped, "checksum mismatch"},
      {"short", good.substr(0, good.size() - 30), "truncated"},
      {"header", good.substr(0, 5), "truncated (shorter than its header)"},
      {"trailing", good + "x", "bytes follow the END record"},
      {"version", other_version, "a version-7 policy file of a later lans"},
      {"foreign", "PK\x03\x04 a zip file, not a policy", "neither a lans policy file"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.name);
    const fs::path p = d / (std::string(c.name) + ".lans");
    put(p, c.bytes);
    CHECK_THROWS_WITH_AS((void)lans::load_policy<actor_t>(p), doctest::Contains(c.message),
                         lans::record_error);
    try {
      (void)lans::load_policy<actor_t>(p);
    } catch (const lans::record_error& e) {
      CHECK(e.file() == p);
    }
  }
  // A checkpoint state of another version, and one whose first record is not the trainer's.
  std::string state = state_file(actor_t(layout().dim(), 1));
  std::string old = state;
  old[8] = 3;
  put(d / "old.bin", old);
  CHECK_THROWS_WITH_AS((void)lans::load_policy<actor_t>(d / "old.bin"),
                       doctest::Contains("a version-3 checkpoint state of an earlier lans"),
                       lans::record_error);
  std::string no_trnr = state;
  no_trnr[12] = 'X';
  put(d / "no_trnr.bin", no_trnr);
  CHECK_THROWS_WITH_AS((void)lans::load_policy<actor_t>(d / "no_trnr.bin"),
                       doctest::Contains("expected record TRNR, found XRNR"), lans::record_error);
  // A checkpoint whose layout no policy reads is refused as a policy file's is, before the actor is sized.
  lans::input_layout bad_scale = layout();
  bad_scale.delta_scale = -2;
  put(d / "bad_scale.bin", state_file(actor_t(layout().dim(), 1), bad_scale));
  CHECK_THROWS_WITH_AS((void)lans::load_policy<actor_t>(d / "bad_scale.bin"),
                       doctest::Contains("AGNT: layout: delta_scale = -2 (must be positive"),
                       lans::record_error);
}
