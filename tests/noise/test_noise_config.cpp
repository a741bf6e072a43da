#include "lans/noise/noise_config.hpp"

#include <doctest/doctest.h>

#include <sstream>
#include <stdexcept>
#include <string>

namespace {
struct heavier : lans::default_noise_spec {
  static constexpr double lans_c = 0.1;
};
}  // namespace

TEST_CASE("noise_config: Sec. 5.2 defaults, spec overrides, set by name, printed and parsed back") {
  const lans::noise_config d;
  CHECK(d.method == "lans");
  CHECK(d.lans_c == 0.5);
  CHECK(d.dae_nu == 0.5);
  CHECK(d.gauss_sigma == 0.1);
  CHECK(lans::config_table<lans::noise_config>::from_spec<heavier>().lans_c == 0.1);
  lans::noise_config c;
  c.set("method", " dae ");
  c.set("dae_nu", "0.25");
  CHECK(c.method == "dae");
  CHECK(c.dae_nu == 0.25);
  lans::noise_config back;
  std::istringstream in(c.to_string());
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find(" = ");
    back.set(line.substr(0, eq), line.substr(eq + 3));
  }
  CHECK(back.to_string() == c.to_string());
}

TEST_CASE("noise_config: bad names and values are errors naming them, and change nothing") {
  lans::noise_config c;
  CHECK_THROWS_WITH_AS(c.set("method", "ppo"),
                       doctest::Contains("method = \"ppo\" is unknown; known: lans, gru_sac"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(c.set("lans_c", "0"), "lans::noise_config: lans_c = 0 must lie in (0, 1]",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(c.set("lans_c", "1.5"), doctest::Contains("lans_c = 1.5"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(c.set("gauss_sigma", "-1"), doctest::Contains("gauss_sigma = -1 must be non-negative"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(c.set("dae_nu", "x"), doctest::Contains("dae_nu = \"x\" is not a valid number"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(c.set("sigma", "1"), doctest::Contains("unknown noise parameter \"sigma\""),
                       std::invalid_argument);
  CHECK(c.to_string() == lans::noise_config{}.to_string());
}
