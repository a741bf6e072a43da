#include "lans/run/run_config.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "lans/sac/presets.hpp"

namespace {

namespace fs = std::filesystem;
using lans::run::config_sources;
using lans::run::resolve_config;

std::string error_of(const config_sources& src) {
  try {
    (void)resolve_config<lans::sac::small_spec>(src);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

fs::path write_config(const char* name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

// A program's refinement: its own tasks as the choices of env.
struct my_settings : lans::run::run_settings {
  static constexpr std::string_view where = "my-program";
  static constexpr std::string_view choices(std::string_view key) {
    return key == "env" ? std::string_view("point-mass, my-robot") : std::string_view{};
  }
};

}  // namespace

TEST_CASE("resolve_config starts from the spec's values and the default run settings") {
  const auto rc = resolve_config<lans::sac::small_spec>({});
  CHECK(rc.train.to_string() == lans::sac::train_config::from_spec<lans::sac::small_spec>().to_string());
  CHECK(rc.train.to_string() != lans::sac::train_config::from_spec<lans::sac::default_spec>().to_string());
  CHECK(rc.noise.to_string() == lans::noise_config{}.to_string());
  CHECK(rc.run.env == "point-mass");
  CHECK(rc.run.seed == 1);
}

TEST_CASE("resolve_config: the file < --set < flags, each over the base settings") {
  const auto file =
      write_config("lans_run_config_prec.cfg", "# a comment\nlans_c = 0.2\nrollouts = 5\nseed = 9\n");
  config_sources src{file, {"lans_c=0.3", " batch =7"}, {{"rollouts", "11", "--rollouts"}}};
  lans::run::run_settings base;
  base.seed = 4;
  base.renewal = "bernoulli(0.5)";
  const auto rc = resolve_config<lans::sac::small_spec>(src, base);
  CHECK(rc.noise.lans_c == 0.3);
  CHECK(rc.train.rollouts == 11);
  CHECK(rc.train.batch == 7);
  CHECK(rc.run.seed == 9);  // the file wins over the base
  CHECK(rc.run.renewal == "bernoulli(0.5)");
}

TEST_CASE("resolve_config: configuration text in memory comes after the file and names its origin") {
  const auto file = write_config("lans_run_config_text.cfg", "lans_c = 0.2\nrollouts = 5\n");
  config_sources src{file, {"batch=7"}, {}};
  src.text = "# a policy's source\nrollouts = 6\nseed = 3\n";
  src.text_origin = "pm.policy (its source)";
  const auto rc = resolve_config<lans::sac::small_spec>(src);
  CHECK(rc.noise.lans_c == 0.2);  // the file
  CHECK(rc.train.rollouts == 6);  // the text over the file
  CHECK(rc.run.seed == 3);
  CHECK(rc.train.batch == 7);  // --set over both
  config_sources bad;
  bad.text = "rollouts = 5\nbatch = many\n";
  bad.text_origin = "pm.policy (its source)";
  const auto e = error_of(bad);
  CHECK(e.find("pm.policy (its source):2") != std::string::npos);
}

TEST_CASE("resolve_config names where each bad entry came from") {
  const auto file = write_config("lans_run_config_bad.cfg", "batch = 4\nlans_d = 0.1\n");
  const auto e1 = error_of({file, {}, {}});
  CHECK(e1.find("lans_run_config_bad.cfg:2") != std::string::npos);
  CHECK(e1.find("unknown hyperparameter \"lans_d\"") != std::string::npos);
  CHECK(e1.find("lans_c") != std::string::npos);  // the known keys are listed
  const auto e2 = error_of({{}, {"lans_c"}, {}});
  CHECK(e2.find("--set lans_c: expected key=value") != std::string::npos);
  const auto e3 = error_of({{}, {"lans_c=2"}, {}});
  CHECK(e3.find("--set lans_c=2") != std::string::npos);
  const auto e4 = error_of({{}, {}, {{"rollouts", "-3", "--rollouts"}}});
  CHECK(e4.find("--rollouts") != std::string::npos);
  const auto e5 = error_of({fs::temp_directory_path() / "lans_run_config_missing.cfg", {}, {}});
  CHECK(e5.find("lans_run_config_missing.cfg\" cannot be read") != std::string::npos);
  const auto e6 = error_of({write_config("lans_run_config_noeq.cfg", "batch 4\n"), {}, {}});
  CHECK(e6.find("lans_run_config_noeq.cfg:1") != std::string::npos);
}

TEST_CASE("constraints between keys are checked once, after every source, in whatever order they came") {
  using spec = lans::sac::small_spec;
  const std::string cap = std::to_string(spec::replay_capacity);
  const std::string longer =
      std::to_string(spec::replay_capacity + 1);  // a rollout the default replay cannot hold
  const std::string bigger = std::to_string(2 * (spec::replay_capacity + 1));
  // The file raises the rollout before the replay (table order, as a run's config.txt lists them).
  const auto file = write_config("lans_run_config_order.cfg",
                                 "max_rollout_frames = " + longer + "\nreplay_capacity = " + bigger + "\n");
  const auto rc = resolve_config<spec>({file, {}, {}});
  CHECK(rc.train.max_rollout_frames == spec::replay_capacity + 1);
  CHECK(rc.train.replay_capacity == 2 * (spec::replay_capacity + 1));
  CHECK(resolve_config<spec>({file, {}, {}}).text() ==
        resolve_config<spec>({write_config("lans_run_config_order2.cfg", rc.text()), {}, {}}).text());
  // A later source may repair what an earlier one left inconsistent.
  const auto half = write_config("lans_run_config_half.cfg", "max_rollout_frames = " + longer + "\n");
  CHECK(resolve_config<spec>({half, {"replay_capacity=" + bigger}, {}}).train.replay_capacity ==
        2 * (spec::replay_capacity + 1));
  // Left inconsistent, the error names the sources and both keys.
  const auto e = error_of({half, {}, {{"rollouts", "3", "--rollouts"}}});
  CHECK(e.find("the configuration from the spec, ") != std::string::npos);
  CHECK(e.find("lans_run_config_half.cfg, --rollouts: ") != std::string::npos);
  CHECK(e.find("replay_capacity = " + cap + " must be at least max_rollout_frames = " + longer) !=
        std::string::npos);
}

TEST_CASE("a run's text reads back to the same configuration") {
  auto rc = resolve_config<lans::sac::small_spec>(
      {{}, {"method=dae", "dae_nu=0.25", "critic_memory=sampled", "seed=12"}, {}});
  const auto file = write_config("lans_run_config_back.cfg", rc.text());
  const auto back = resolve_config<lans::sac::default_spec>({file, {}, {}});
  CHECK(back.text() == rc.text());
  CHECK(back.run.seed == 12);
}

TEST_CASE("set leaves the configuration unchanged when it refuses a value") {
  auto rc = resolve_config<lans::sac::small_spec>({});
  const auto before = rc.text();
  CHECK_THROWS_AS(rc.set("gamma", "1.5"), std::invalid_argument);
  CHECK_THROWS_AS(rc.set("seed", "x"), std::invalid_argument);
  CHECK_THROWS_AS(rc.set("nope", "1"), std::invalid_argument);
  CHECK(rc.text() == before);
  rc.set("env", "async-hopper");
  CHECK(rc.run.env == "async-hopper");
}

TEST_CASE("a program's settings give env its choices in the schema and errors in its name") {
  using cfg = lans::run::basic_run_config<my_settings, lans::sac::small_spec>;
  const auto schema = cfg::schema();
  CHECK(schema.find("\"run\": [") == 1);
  CHECK(schema.find("[\"point-mass\", \"my-robot\"]") != std::string::npos);
  CHECK(lans::run::run_config<>::schema().find("my-robot") == std::string::npos);
  // Each default is the spec's.
  CHECK(schema.find("{\"key\": \"batch\", \"type\": \"integer\", \"default\": 16,") != std::string::npos);
  CHECK(lans::run::run_config<>::schema().find(
            "{\"key\": \"batch\", \"type\": \"integer\", \"default\": 32,") != std::string::npos);
  // The last member is metrics.csv's columns, whatever the spec.
  const std::string columns = "\"metrics_columns\": " + lans::run::metrics_columns_json() + "}\n";
  CHECK(schema.size() > columns.size());
  CHECK(schema.compare(schema.size() - columns.size(), columns.size(), columns) == 0);
  CHECK(columns.find("[\"env_frames\", ") != std::string::npos);
  cfg rc;
  try {
    rc.set("seed", "-1");
    FAIL("a negative seed was accepted");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("my-program") != std::string::npos);
  }
}
