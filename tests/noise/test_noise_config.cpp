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

static_assert(lans::detail::lists_noise_methods("lans, gru_sac, dae, gauss"));
static_assert(!lans::detail::lists_noise_methods("lans, gru_sac, dae"), "a method left out");
static_assert(!lans::detail::lists_noise_methods("lans,gru_sac, dae, gauss"), "another separator");

TEST_CASE("noise_methods: every method is a choice of `method`, and its parameter a key of the table") {
  lans::noise_config c;
  for (const auto& m : lans::noise_methods) {
    CAPTURE(m.name);
    CHECK_NOTHROW(c.set("method", m.name));
    CHECK(c.method == m.name);
    CHECK_FALSE(m.label.empty());
    if (m.parameter.empty()) {
      CHECK(m.symbol.empty());
      continue;
    }
    CHECK_FALSE(m.symbol.empty());
    // The parameter is one of the table's keys: setting it to its own printed value succeeds.
    const std::string text = c.to_string();
    const std::string key = std::string(m.parameter) + " = ";
    const auto at = text.find(key);
    REQUIRE(at != std::string::npos);
    const std::string value = text.substr(at + key.size(), text.find('\n', at) - at - key.size());
    CHECK_NOTHROW(c.set(m.parameter, value));
  }
  CHECK(lans::noise_methods[1].name == "gru_sac");
  CHECK(lans::noise_methods[1].parameter.empty());
}
