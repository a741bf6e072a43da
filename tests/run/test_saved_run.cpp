#include "lans/run/saved_run.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "lans/acting/encoded_policy.hpp"
#include "lans/core/file_system.hpp"
#include "lans/renewal/always.hpp"
#include "lans/run/train_run.hpp"
#include "run_fixture.hpp"

namespace {

using lans::run::run_directory;
using namespace run_fixture;

// A finished tiny run, trained once for every test case of this file.
const run_directory& trained() {
  static const run_directory d = [] {
    const run_directory dir(scratch("lans_saved_run", "run"));
    const auto rc = tiny_run();
    auto tr = trainer_for(rc);
    const auto out = lans::run::train_in_directory(dir, dir.plan(rc.text(), 4), rc.text(), tr);
    REQUIRE(out.status == lans::run::run_status::finished);
    return dir;
  }();
  return d;
}

// A program's run settings, which name it in their errors.
struct program_settings : lans::run::run_settings {
  static constexpr std::string_view where = "my-program";
};

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST_CASE("stored_setting reads the run's config.txt and names what is missing") {
  CHECK(lans::run::stored_setting(trained(), "env") == "point-mass");
  CHECK(lans::run::stored_setting(trained(), "rollouts") == "4");
  CHECK_THROWS_WITH_AS((void)lans::run::stored_setting(trained(), "nope"),
                       doctest::Contains("has no key \"nope\""), std::invalid_argument);
  const run_directory empty(scratch("lans_saved_run", "empty"));
  CHECK_THROWS_WITH_AS((void)lans::run::stored_setting(empty, "env"), doctest::Contains("has no config.txt"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)(lans::run::load_run_agent<quick, amdp_t>(empty, tiny_run().train, 1)),
                       doctest::Contains("has no checkpoint"), std::invalid_argument);
}

TEST_CASE("load_run_policy reads the run's actor without building an agent, its config.txt the source") {
  const auto agent = lans::run::load_run_agent<quick, amdp_t>(trained(), tiny_run().train, 1);
  const auto p = lans::run::load_run_policy<lans::sac::agent<quick>::actor_type>(trained());
  CHECK(p.actor().params() == agent.actor().params());
  CHECK(p.layout() == agent.layout());
  CHECK(p.source() == lans::read_file(trained().config_path()));
  CHECK_FALSE(p.has_action_box());
  const run_directory empty(scratch("lans_saved_run", "empty_policy"));
  CHECK_THROWS_WITH_AS((void)lans::run::load_run_policy(empty), doctest::Contains("has no config.txt"),
                       std::invalid_argument);
}

TEST_CASE("run_settings_of reads the run settings of configuration text and names a bad line") {
  const auto s = lans::run::run_settings_of("env = point-mass\nlans_c = 0.1\nseed = 8\n", "src");
  CHECK(s.env == "point-mass");
  CHECK(s.seed == 8);
  CHECK(s.renewal == "gamma");  // absent: the default
  CHECK_THROWS_WITH_AS((void)lans::run::run_settings_of("seed = 8\nseed = x\n", "pm.policy"),
                       doctest::Contains("pm.policy:2"), std::invalid_argument);
}

TEST_CASE("stored_run_settings gives lans-train's defaults for absent keys and refuses a bad value by file") {
  const auto all = lans::run::stored_run_settings(trained());
  CHECK(all.env == "point-mass");
  CHECK(all.seed == 1);
  CHECK(all.renewal == "gamma");
  const run_directory dir(scratch("lans_saved_run", "settings"));
  const std::string file = dir.config_path().string();
  // Only the seed is set; the learner's keys are skipped, not refused.
  lans::write_file_atomically(dir.config_path(), "# a hand-written run\nseed = 7\nbatch = 3\n");
  const auto some = lans::run::stored_run_settings(dir);
  CHECK(some.env == "point-mass");
  CHECK(some.seed == 7);
  CHECK(some.renewal == "gamma");
  lans::write_file_atomically(dir.config_path(), "env = async-ant\nrenewal = bernoulli(0.5)\n");
  const auto other = lans::run::stored_run_settings(dir);
  CHECK(other.env == "async-ant");
  CHECK(other.seed == 1);
  CHECK(other.renewal == "bernoulli(0.5)");
  // A program's settings name it in their errors.
  lans::write_file_atomically(dir.config_path(), "env = async-ant\nseed = many\n");
  const std::string bad_seed = file + ":2: my-program: seed = \"many\" is not a valid integer";
  CHECK_THROWS_WITH_AS((void)lans::run::stored_run_settings<program_settings>(dir), bad_seed.c_str(),
                       std::invalid_argument);
  lans::write_file_atomically(dir.config_path(), "env\n");
  CHECK_THROWS_WITH_AS((void)lans::run::stored_run_settings(dir),
                       doctest::Contains((file + ":1: expected key = value").c_str()), std::invalid_argument);
  const run_directory empty(scratch("lans_saved_run", "no-settings"));
  const std::string no_config = "run directory " + empty.path().string() + " has no config.txt";
  CHECK_THROWS_WITH_AS((void)lans::run::stored_run_settings(empty), no_config.c_str(), std::invalid_argument);
}

TEST_CASE("require_saved_run accepts a run with its config.txt and checkpoint and names what is missing") {
  CHECK_NOTHROW(lans::run::require_saved_run(trained()));
  const run_directory dir(scratch("lans_saved_run", "unsaved"));
  const std::string no_config = "run directory " + dir.path().string() + " has no config.txt";
  CHECK_THROWS_WITH_AS(lans::run::require_saved_run(dir), no_config.c_str(), std::invalid_argument);
  lans::write_file_atomically(dir.config_path(), lans::read_file(trained().config_path()));
  const std::string no_checkpoint =
      "run directory " + dir.path().string() + " has no checkpoint (checkpoint/state.bin)";
  CHECK_THROWS_WITH_AS(lans::run::require_saved_run(dir), no_checkpoint.c_str(), std::invalid_argument);
  // A checkpoint directory without its state file (a save interrupted before it) is no checkpoint.
  std::filesystem::create_directories(dir.checkpoint_path());
  for (const auto& f : std::filesystem::directory_iterator(trained().checkpoint_path()))
    if (f.path().filename() != "state.bin")
      std::filesystem::copy_file(f.path(), dir.checkpoint_path() / f.path().filename());
  CHECK_THROWS_WITH_AS(lans::run::require_saved_run(dir), no_checkpoint.c_str(), std::invalid_argument);
  std::filesystem::copy_file(trained().checkpoint_path() / "state.bin", dir.checkpoint_path() / "state.bin");
  CHECK_NOTHROW(lans::run::require_saved_run(dir));
}

TEST_CASE("the saved agent acts as the trained one; robustness rows cover the asked omegas") {
  const auto rc = tiny_run();
  const auto agent = lans::run::load_run_agent<quick, amdp_t>(trained(), rc.train, rc.run.seed);
  const auto policy = lans::policy_for<amdp_t>(agent.actor(), agent.layout());
  const auto w0 = target().omega();
  const auto omegas = lans::run::default_omegas(w0);
  REQUIRE(omegas.front() == w0);
  CHECK(std::all_of(omegas.begin() + 1, omegas.end(), [&](double w) { return w < w0; }));
  auto rows = lans::run::evaluate_across_omega(policy, target(), omegas, 2, 11, 30);
  REQUIRE(rows.size() == omegas.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    CHECK(rows[i].kind == "omega");
    CHECK(rows[i].omega == doctest::Approx(omegas[i]).epsilon(1e-3));
    CHECK(rows[i].result.episodes == 2);
  }
  // Same seed, same numbers.
  const auto again = lans::run::evaluate_across_omega(policy, target(), omegas, 2, 11, 30);
  CHECK(again[1].result.mean == rows[1].result.mean);
  lans::async_env<env_t, lans::renewal::always> sync(env_t(30), lans::renewal::always{});
  rows.push_back(lans::run::evaluate_row("sync", policy, sync, 2, 11, 30));
  CHECK(rows.back().omega == 1.0);
  const auto csv = lans::run::robustness_csv(rows);
  CHECK(lines(csv) == 1 + static_cast<int>(rows.size()));
  CHECK(csv.find("kind,omega,mean,std,stderr,episodes\nomega,") == 0);
  CHECK(csv.find("\nsync,1,") != std::string::npos);
  CHECK_THROWS_WITH_AS((void)lans::run::evaluate_across_omega(policy, target(), {w0 + 0.2}, 2, 11, 30),
                       doctest::Contains("exceeds the target"), std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)lans::run::evaluate_across_omega(policy, target(), omegas, 0, 11, 30),
                       "--episodes = 0 must be at least 1", std::invalid_argument);
}

TEST_CASE("diagnose_policy reports what it is asked for, and refuses unknown options by name") {
  const auto rc = tiny_run();
  const auto agent = lans::run::load_run_agent<quick, amdp_t>(trained(), rc.train, rc.run.seed);
  const auto policy = lans::policy_for<amdp_t>(agent.actor(), agent.layout());
  lans::run::diagnose_options d;
  d.observations = 12;
  d.samples = 8;
  auto amdp = target();
  const auto both = lans::run::diagnose_policy(policy, amdp, d, 0.5, 30, "the run");
  REQUIRE(both.curvature);
  REQUIRE(both.prop2);
  CHECK(both.curvature->mean >= 0);
  CHECK(both.prop2->variance >= 0);
  CHECK(both.text.find("diagnostics of the run, 12 observations") == 0);
  CHECK(both.text.find("curvature (Sec. 5.3)") != std::string::npos);
  CHECK(both.text.find("Prop. 2 (one-step LANS noise, c = 0.5)") != std::string::npos);
  d.what = "curvature";
  const auto one = lans::run::diagnose_policy(policy, amdp, d, 0.5, 30, "the run");
  CHECK(one.curvature);
  CHECK_FALSE(one.prop2);
  CHECK(lines(one.text) == 2);
  CHECK(one.json.find("\"prop2\": null") != std::string::npos);
  d.what = "hessian";
  CHECK_THROWS_WITH_AS(d.validate(), doctest::Contains("--what = \"hessian\" is unknown"),
                       std::invalid_argument);
  d.what = "both";
  d.coords = "some";
  CHECK_THROWS_WITH_AS(d.validate(), doctest::Contains("--coords = \"some\""), std::invalid_argument);
  d.coords = "all";
  d.observations = 0;
  CHECK_THROWS_WITH_AS(d.validate(), "--observations = 0 must be at least 1", std::invalid_argument);
}

namespace {
// The number after `"key": ` in `json` (after `from`, the start of an object), read back with strtod.
double json_field(const std::string& json, const std::string& key, std::size_t from = 0) {
  const std::string tag = "\"" + key + "\": ";
  const auto at = json.find(tag, from);
  REQUIRE(at != std::string::npos);
  return std::strtod(json.c_str() + at + tag.size(), nullptr);
}
}  // namespace

TEST_CASE("diagnose_policy's JSON holds the text's numbers with every digit; write_diagnostics writes both") {
  const auto rc = tiny_run();
  const auto agent = lans::run::load_run_agent<quick, amdp_t>(trained(), rc.train, rc.run.seed);
  const auto policy = lans::policy_for<amdp_t>(agent.actor(), agent.layout());
  lans::run::diagnose_options d;
  d.observations = 12;
  d.samples = 8;
  d.h = 0.0123456789012345;
  auto amdp = target();
  const auto r = lans::run::diagnose_policy(policy, amdp, d, 0.5, 30, "the run");
  REQUIRE(r.curvature);
  REQUIRE(r.prop2);
  CHECK(r.json.find("{\"format\": \"lans-diagnostics\", \"version\": 1, \"observations\": 12, \"seed\": 7") ==
        0);
  const auto curv = r.json.find("\"curvature\": {\"coords\": \"values\"");
  REQUIRE(curv != std::string::npos);
  // Exactly the doubles the text rounds to six digits.
  CHECK(json_field(r.json, "mean", curv) == r.curvature->mean);
  CHECK(json_field(r.json, "std", curv) == r.curvature->stddev);
  CHECK(json_field(r.json, "stderr", curv) == r.curvature->stderr_mean);
  CHECK(json_field(r.json, "h", curv) == d.h);
  CHECK(json_field(r.json, "count", curv) == 12);
  const auto prop2 = r.json.find("\"prop2\": {");
  REQUIRE(prop2 != std::string::npos);
  CHECK(json_field(r.json, "lans_c", prop2) == 0.5);
  CHECK(json_field(r.json, "samples", prop2) == 8);
  CHECK(json_field(r.json, "variance", prop2) == r.prop2->variance);
  CHECK(json_field(r.json, "variance_stderr", prop2) == r.prop2->variance_stderr);
  CHECK(json_field(r.json, "trace_sampled", prop2) == r.prop2->trace_sampled);
  CHECK(r.json.back() == '\n');
  CHECK(std::count(r.json.begin(), r.json.end(), '{') == std::count(r.json.begin(), r.json.end(), '}'));
  // A non-finite number is JSON's null (the text prints nan).
  CHECK(lans::run::detail::json_number(std::nan("")) == "null");
  CHECK(lans::run::detail::json_number(0.1) == "0.10000000000000001");
  const run_directory out(scratch("lans_saved_run", "diagnostics"));
  lans::run::write_diagnostics(out, r);
  CHECK(lans::read_file(out.path() / "diagnostics.txt") == r.text);
  CHECK(lans::read_file(out.path() / "diagnostics.json") == r.json);
}
