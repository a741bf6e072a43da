#include "lans/run/train_run.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <string>

#include "lans/core/file_system.hpp"
#include "lans/policy/policy_file.hpp"
#include "lans/run/saved_run.hpp"
#include "run_fixture.hpp"

namespace {

using lans::run::run_directory;
using lans::run::run_status;
using namespace run_fixture;

// Counts the events and, when asked, requests a stop (as SIGTERM would) after a given rollout.
struct recorder {
  int opens = 0, evaluations = 0, rollouts = 0, warnings = 0;
  std::int64_t stop_after = -1, opened_at = -1;
  void opened(const lans::run::run_plan&, std::int64_t done, std::int64_t) {
    ++opens;
    opened_at = done;
  }
  void evaluated(const lans::sac::eval_record&) { ++evaluations; }
  void rollout_done(std::int64_t done, double) {
    ++rollouts;
    if (done == stop_after) std::raise(SIGTERM);
  }
  void warning(const std::string&) { ++warnings; }
};

// The first nine columns of metrics.csv (all but the wall time).
std::string metrics_without_time(const run_directory& d) {
  std::string out, line;
  const std::string text = lans::read_file(d.metrics_path());
  std::size_t at = 0;
  while (at < text.size()) {
    const auto nl = text.find('\n', at);
    line = text.substr(at, nl - at);
    out += line.substr(0, line.rfind(',')) + "\n";
    at = nl + 1;
  }
  return out;
}

lans::run::run_outcome run_in(const run_directory& d, const lans::run::run_config<quick>& rc, recorder& ev,
                              const lans::run::run_options& o = {}) {
  const auto plan = d.plan(rc.text(), rc.train.rollouts);
  auto tr = trainer_for(rc);
  return lans::run::train_in_directory(d, plan, rc.text(), tr, o, ev);
}

}  // namespace

TEST_CASE("a run trains to its last rollout, logging every evaluation and checkpointing") {
  const run_directory d(scratch("lans_train_run", "full"));
  recorder ev;
  const auto out = run_in(d, tiny_run(), ev);
  CHECK(out.status == run_status::finished);
  CHECK(out.rollouts == 4);
  CHECK(out.saved_at == 4);
  CHECK(ev.rollouts == 4);
  CHECK(ev.evaluations == 3);  // untrained, after 4 and after 8 gradient steps (eval_every = 4)
  CHECK(d.has_checkpoint());
  // The header and one row per evaluation.
  const auto text = lans::read_file(d.metrics_path());
  CHECK(std::count(text.begin(), text.end(), '\n') == 1 + ev.evaluations);
  CHECK(std::isfinite(out.last_return));
  CHECK(ev.opens == 1);
  CHECK(ev.opened_at == 0);
}

TEST_CASE("a stopped run checkpoints, says how to resume, and resumes to the uninterrupted run's numbers") {
  const run_directory full(scratch("lans_train_run", "ref"));
  recorder ref;
  REQUIRE(run_in(full, tiny_run(6), ref).status == run_status::finished);

  const run_directory d(scratch("lans_train_run", "stopped"));
  lans::run::clear_stop_request();
  lans::run::install_stop_handlers();
  recorder ev;
  ev.stop_after = 2;
  const auto out = run_in(d, tiny_run(6), ev);
  CHECK(out.status == run_status::stopped);
  CHECK(out.rollouts == 2);  // seen before rollout 3 starts
  CHECK(out.message.find("stopped cleanly on SIGTERM after rollout") == 0);
  CHECK(out.message.find("rerun the same command to resume") != std::string::npos);
  CHECK(out.saved_at == out.rollouts);
  lans::run::clear_stop_request();
  recorder again;
  const auto rest = run_in(d, tiny_run(6), again);
  CHECK(rest.status == run_status::finished);
  CHECK(again.opened_at == 2);
  CHECK(metrics_without_time(d) == metrics_without_time(full));
}

TEST_CASE("a finished run extends to more rollouts exactly as if they had been asked for at the start") {
  const run_directory ref(scratch("lans_train_run", "ref6"));
  recorder r;
  REQUIRE(run_in(ref, tiny_run(6), r).status == run_status::finished);
  const run_directory d(scratch("lans_train_run", "extended"));
  recorder a, b;
  REQUIRE(run_in(d, tiny_run(4), a).status == run_status::finished);
  // The finished run's policy file, which a robot loads from the run directory, ...
  using actor_t = lans::sac::agent<quick>::actor_type;
  const amdp_t shape = target();
  CHECK(lans::run::write_run_policy<actor_t>(d, shape.action_low(), shape.action_high()) > 0);
  CHECK(lans::policy_file_of(d.path()) == d.policy_path());
  const auto saved = lans::load_policy<actor_t>(d.path());
  CHECK(saved.has_action_box());
  CHECK(saved.actor().params() == lans::run::load_run_policy<actor_t>(d).actor().params());
  CHECK(saved.source() == lans::read_file(d.config_path()));
  CHECK(d.plan(tiny_run(6).text(), 6).kind == lans::run::start_kind::extend);
  REQUIRE(run_in(d, tiny_run(6), b).status == run_status::finished);
  CHECK(metrics_without_time(d) == metrics_without_time(ref));
  // ... is gone once the run trains past it: the policy is the checkpoint's again.
  CHECK_FALSE(std::filesystem::exists(d.policy_path()));
  CHECK(lans::policy_file_of(d.path()) == d.checkpoint_path() / "state.bin");
}

TEST_CASE("a diverging run saves nothing after the divergence and says so") {
  const run_directory d(scratch("lans_train_run", "diverged"));
  auto rc = tiny_run(6);
  rc.train.lr = 1e30;  // diverges in the first gradient step, before any checkpoint
  recorder ev;
  const auto out = run_in(d, rc, ev);
  REQUIRE(out.status == run_status::diverged);
  CHECK(out.saved_at == -1);
  CHECK(out.message.find("training diverged at gradient step ") == 0);
  CHECK(out.message.find("no checkpoint had been written yet") != std::string::npos);
  CHECK_FALSE(d.has_checkpoint());
}

TEST_CASE("train_in_directory refuses checkpoint_every below 1 before touching the directory") {
  const auto root = scratch("lans_train_run", "every");
  const run_directory d(root / "run");
  recorder ev;
  CHECK_THROWS_WITH_AS(run_in(d, tiny_run(), ev, {0}), "--checkpoint-every = 0 must be at least 1",
                       std::invalid_argument);
  CHECK_FALSE(std::filesystem::exists(d.path()));
}
