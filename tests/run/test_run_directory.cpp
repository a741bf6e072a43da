#include "lans/run/run_directory.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "lans/core/file_system.hpp"
#include "lans/sac/checkpoint.hpp"
#include "run_fixture.hpp"

namespace {

using lans::run::run_directory;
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
  auto tr = trainer_for(rc);
  d.open(d.plan(rc.text(), 4), rc.text(), tr);
  CHECK_FALSE(std::filesystem::exists(d.checkpoint_path()));  // the partial save is dropped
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
