#include "lans/run/saved_run.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "lans/acting/encoded_policy.hpp"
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
    const auto out = lans::run::train_in(dir, dir.plan(rc.text(), 4), rc.text(), tr);
    REQUIRE(out.status == lans::run::run_status::finished);
    return dir;
  }();
  return d;
}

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
