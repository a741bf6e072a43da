#include "lans/run/run_directory.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "lans/core/file_system.hpp"
#include "lans/sac/checkpoint.hpp"
#include "run_fixture.hpp"

namespace {

using lans::run::run_directory;
using lans::run::run_state;
using lans::run::start_kind;
using namespace run_fixture;

std::string refusal(const run_directory& d, const std::string& resolved, int rollouts) {
  try {
    (void)d.plan(resolved, rollouts);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("metrics_row writes every column of an evaluation") {
  lans::sac::eval_record e;
  e.env_frames = 310;
  e.learning_frames = 2048;
  e.grad_steps = 64;
  e.rollouts = 10;
  e.return_mean = -1.5;
  e.return_std = 0.25;
  e.critic_loss = 3;
  e.actor_loss = -2;
  e.alpha = 0.5;
  e.wall_time = 1.23456;
  CHECK(lans::run::metrics_row(e) == "310,2048,64,10,-1.5,0.25,3,-2,0.5,1.235\n");
  CHECK(std::string(lans::run::metrics_header).find("env_frames,") == 0);
}

TEST_CASE("the metrics header, a row and the schema's list name the same columns") {
  const auto& cols = lans::run::metrics_columns;
  std::string joined;
  for (const auto c : cols) joined += std::string(joined.empty() ? "" : ",") + std::string(c);
  CHECK(std::string(lans::run::metrics_header) == joined + "\n");
  CHECK(std::string(lans::run::metrics_header) ==
        "env_frames,learning_frames,grad_steps,rollouts,eval_return_mean,eval_return_std,critic_loss,"
        "actor_loss,alpha,wall_time_s\n");
  const std::string row = lans::run::metrics_row(lans::sac::eval_record{});
  CHECK(static_cast<std::size_t>(std::count(row.begin(), row.end(), ',')) + 1 == cols.size());
  CHECK(lans::run::metrics_columns_json().find("[\"env_frames\", \"learning_frames\", ") == 0);
  CHECK(lans::run::metrics_columns_json().find(", \"wall_time_s\"]") != std::string::npos);
}

TEST_CASE("report: a missing path, a file, or a checkpoint without config.txt are refused by name") {
  const auto root = scratch("lans_run_directory", "report_bad");
  CHECK_THROWS_WITH_AS((void)run_directory(root / "absent").report(),
                       doctest::Contains("report_bad/absent does not exist"), std::invalid_argument);
  lans::write_file_atomically(root / "a_file", "x");
  CHECK_THROWS_WITH_AS((void)run_directory(root / "a_file").report(),
                       doctest::Contains("a_file is not a directory"), std::invalid_argument);
  // Foreign files without a checkpoint: refused as plan refuses them (never overwritten).
  const run_directory notes(root / "notes");
  std::filesystem::create_directories(notes.path());
  lans::write_file_atomically(notes.path() / "notes.txt", "mine");
  CHECK_THROWS_WITH_AS((void)notes.report(), doctest::Contains("refusing to overwrite it"),
                       std::invalid_argument);
  // A checkpoint whose config.txt is gone: nothing says what to resume.
  const run_directory orphan(root / "orphan");
  const auto rc = tiny_run();
  auto tr = trainer_for(rc);
  orphan.open(orphan.plan(rc.text(), 4), rc.text(), tr);
  (void)tr.run_rollout();
  (void)lans::sac::save_checkpoint(orphan.checkpoint_path(), tr);
  std::filesystem::remove(orphan.config_path());
  CHECK_THROWS_WITH_AS((void)orphan.report(), doctest::Contains("holds a checkpoint but no config.txt"),
                       std::invalid_argument);
}

TEST_CASE("report: fresh, restart, partial and done, with the checkpoint's counters and metrics rows") {
  const auto root = scratch("lans_run_directory", "report");
  const run_directory d(root / "run");
  std::filesystem::create_directories(d.path());
  auto r = d.report();
  CHECK(r.state == run_state::fresh);
  CHECK(r.rerun.kind == start_kind::fresh);
  CHECK_FALSE(r.checkpoint);
  CHECK(r.rollouts_done() == 0);

  const auto rc = tiny_run(2);
  auto tr = trainer_for(rc);
  d.open(d.plan(rc.text(), 2), rc.text(), tr);
  // Killed before its first checkpoint: config.txt, the header and a partial save.
  std::filesystem::create_directories(d.checkpoint_path());
  lans::write_file_atomically(d.checkpoint_path() / "state.bin.tmp", "partial");
  r = d.report();
  CHECK(r.state == run_state::restart);
  CHECK(r.rerun.kind == start_kind::restart);
  CHECK(r.rollouts_planned == 2);
  CHECK(r.metrics_rows == 0);
  CHECK_FALSE(r.last_row_rollouts);
  CHECK(lans::run::to_string(r.state) == "restart");
  std::filesystem::remove_all(d.checkpoint_path());

  std::string rows;
  for (const auto& e : tr.run_rollout()) rows += lans::run::metrics_row(e);
  d.append_metrics(rows);
  (void)lans::sac::save_checkpoint(d.checkpoint_path(), tr);
  r = d.report();
  CHECK(r.state == run_state::partial);
  CHECK(r.rerun.kind == start_kind::resume);
  REQUIRE(r.checkpoint);
  CHECK(r.checkpoint->rollouts == 1);
  CHECK(r.checkpoint->grad_steps == 2);
  CHECK(r.checkpoint->pending_steps == 0);
  CHECK(r.checkpoint->evaluations == tr.evaluations());
  CHECK(r.checkpoint->env_frames == tr.env_frames());
  CHECK(r.rollouts_done() == 1);
  CHECK(r.metrics_rows == tr.evaluations());
  CHECK(r.last_row_rollouts == std::optional<std::int64_t>(0));  // the untrained policy's row

  // The last rollout collected but stopped after one of its two gradient steps: every rollout is
  // counted, yet the run is not done, and a rerun resumes it.
  int calls = 0;
  rows.clear();
  for (const auto& e : tr.run_rollout([&] { return calls++ >= 1; })) rows += lans::run::metrics_row(e);
  d.append_metrics(rows);
  REQUIRE(tr.pending_steps() == 1);
  (void)lans::sac::save_checkpoint(d.checkpoint_path(), tr);
  r = d.report();
  CHECK(r.checkpoint->rollouts == 2);
  CHECK(r.checkpoint->pending_steps == 1);
  CHECK(r.state == run_state::partial);
  CHECK(r.rollouts_done() == 1);

  rows.clear();
  for (const auto& e : tr.run_rollout()) rows += lans::run::metrics_row(e);
  d.append_metrics(rows);
  REQUIRE(tr.done());
  (void)lans::sac::save_checkpoint(d.checkpoint_path(), tr);
  // Files beside the run's own (evaluate, diagnose) do not change where it stands.
  lans::write_file_atomically(d.path() / "robustness.csv", "kind\n");
  r = d.report();
  CHECK(r.state == run_state::done);
  CHECK(lans::run::to_string(r.state) == "done");
  CHECK(r.rerun.kind == start_kind::resume);
  CHECK(r.rollouts_done() == 2);
  CHECK(r.checkpoint->grad_steps == 4);
  CHECK(r.last_row_rollouts == std::optional<std::int64_t>(2));
  CHECK(r.metrics_rows == tr.evaluations());
}

TEST_CASE("checkpoint_counters names a damaged state file") {
  const auto root = scratch("lans_run_directory", "counters");
  const run_directory d(root);
  CHECK_THROWS_AS((void)d.checkpoint_counters(), lans::record_error);
  std::filesystem::create_directories(d.checkpoint_path());
  lans::write_file_atomically(d.checkpoint_path() / "state.bin", "not a checkpoint");
  CHECK_THROWS_WITH_AS((void)d.checkpoint_counters(), doctest::Contains("state.bin"), lans::record_error);
  // A resumable directory whose state file cannot be read: the reader's error, not a usage error.
  lans::write_file_atomically(d.config_path(), tiny_run().text());
  CHECK_THROWS_AS((void)d.report(), lans::record_error);
}

TEST_CASE("a missing or empty directory starts fresh; open writes config.txt and the metrics header") {
  const auto root = scratch("lans_run_directory", "fresh");
  const run_directory missing(root / "new");
  CHECK(missing.plan("a = 1\n", 4).kind == start_kind::fresh);
  const run_directory empty(root);
  const auto rc = tiny_run();
  const auto plan = empty.plan(rc.text(), 4);
  CHECK(plan.kind == start_kind::fresh);
  auto tr = trainer_for(rc);
  missing.open(plan, rc.text(), tr);
  CHECK(lans::read_file(missing.config_path()) == rc.text());
  CHECK(lans::read_file(missing.metrics_path()) == lans::run::metrics_header);
  CHECK_FALSE(missing.has_checkpoint());
}

TEST_CASE("a directory of this configuration's first files restarts; anything else is refused") {
  const auto root = scratch("lans_run_directory", "restart");
  const run_directory d(root);
  const auto rc = tiny_run();
  lans::write_file_atomically(d.config_path(), rc.text());
  lans::write_file_atomically(d.metrics_path(), lans::run::metrics_header);
  std::filesystem::create_directories(d.checkpoint_path());
  lans::write_file_atomically(d.checkpoint_path() / "state.bin.tmp", "partial");
  CHECK(d.plan(rc.text(), 4).kind == start_kind::restart);
  // Killed again while that restart rewrote config.txt and metrics.csv: their temporaries are its own.
  lans::write_file_atomically(root / "config.txt.tmp", "env = poi");
  lans::write_file_atomically(root / "metrics.csv.tmp", "env_fr");
  CHECK(d.plan(rc.text(), 4).kind == start_kind::restart);
  auto tr = trainer_for(rc);
  d.open(d.plan(rc.text(), 4), rc.text(), tr);
  CHECK_FALSE(std::filesystem::exists(d.checkpoint_path()));  // the partial save is dropped
  CHECK_FALSE(std::filesystem::exists(root / "config.txt.tmp"));
  CHECK_FALSE(std::filesystem::exists(root / "metrics.csv.tmp"));
  // Another configuration's files, or a stranger's, are never overwritten.
  CHECK(refusal(d, tiny_run(5).text(), 5).find("is not empty and holds no checkpoint") != std::string::npos);
  lans::write_file_atomically(root / "notes.txt", "mine");
  CHECK(refusal(d, rc.text(), 4).find("refusing to overwrite it") != std::string::npos);
}

TEST_CASE("a checkpoint of this configuration resumes, with more rollouts extends, never shortens") {
  const auto root = scratch("lans_run_directory", "resume");
  const run_directory d(root);
  const auto rc = tiny_run();
  auto tr = trainer_for(rc);
  d.open(d.plan(rc.text(), 4), rc.text(), tr);
  (void)tr.run_rollout();
  (void)lans::sac::save_checkpoint(d.checkpoint_path(), tr);
  const auto resume = d.plan(rc.text(), 4);
  CHECK(resume.kind == start_kind::resume);
  CHECK(resume.stored_rollouts == 4);
  const auto more = tiny_run(9);
  const auto extend = d.plan(more.text(), 9);
  CHECK(extend.kind == start_kind::extend);
  CHECK(extend.stored_rollouts == 4);
  CHECK(refusal(d, tiny_run(3).text(), 3).find("rollouts = 3 is smaller than the 4") != std::string::npos);
  auto other = tiny_run();
  other.noise.lans_c = 0.25;
  CHECK(refusal(d, other.text(), 4).find("holds a run with another configuration") != std::string::npos);
  // Extending loads first, then stores the new configuration.
  auto tr2 = trainer_t(target(), target(), lans::make_noise(more.noise), more.train, more.run.seed);
  d.open(extend, more.text(), tr2);
  CHECK(tr2.rollouts() == 1);
  CHECK(lans::read_file(d.config_path()) == more.text());
}

TEST_CASE("a one-file checkpoint of an earlier lans is refused by name") {
  const auto root = scratch("lans_run_directory", "legacy");
  lans::write_file_atomically(root / "checkpoint.bin", "old");
  const auto why = refusal(run_directory(root), tiny_run().text(), 4);
  CHECK(why.find("checkpoint.bin: a one-file checkpoint of an earlier lans (version 2)") !=
        std::string::npos);
  CHECK_THROWS_AS((void)run_directory(root).plan("", 1), lans::record_error);
}

TEST_CASE("keep_metrics_rows keeps the header and the first rows") {
  const auto root = scratch("lans_run_directory", "rows");
  const run_directory d(root);
  lans::write_file_atomically(d.metrics_path(), std::string("h\n1\n2\n3\n"));
  d.keep_metrics_rows(1);
  CHECK(lans::read_file(d.metrics_path()) == "h\n1\n");
  d.append_metrics("4\n");
  CHECK(lans::read_file(d.metrics_path()) == "h\n1\n4\n");
  d.keep_metrics_rows(5);
  CHECK(lans::read_file(d.metrics_path()) == "h\n1\n4\n");
  d.keep_metrics_rows(0);
  CHECK(lans::read_file(d.metrics_path()) == "h\n");
}
