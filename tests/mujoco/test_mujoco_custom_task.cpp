// A sixth task in one small file, as examples/mujoco/README.md shows it: a damped pendulum held upright.
#include <doctest/doctest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "lans_mujoco/tasks.hpp"

namespace {

constexpr const char* swing_xml = R"(<mujoco model="swing">
  <option timestep="0.01"/>
  <worldbody>
    <body name="pole" pos="0 0 1">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.1"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.5" size="0.03"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="hinge" ctrllimited="true" ctrlrange="-1 1" gear="2"/>
  </actuator>
</mujoco>
)";

struct swing_spec {
  static constexpr int frame_skip = 2, max_episode_steps = 500;
};
class swing : public lans_mujoco::mujoco_env<swing, lans::signaled_space<2>, 1> {
  friend mujoco_env;

 public:
  static constexpr std::string_view name = "swing";
  static constexpr std::array<std::string_view, 1> channel_names{"hinge"};
  // Not the identity, so that the round trip below sees the permutation.
  static constexpr std::array<int, 2> gymnasium_index{1, 0};
  static_assert(lans_mujoco::is_permutation_of_iota(gymnasium_index));
  explicit swing(const std::filesystem::path& xml)
      : mujoco_env(xml, swing_spec::frame_skip, swing_spec::max_episode_steps), hinge_(sim_.joint("hinge")) {}

 private:
  void reset_model(lans::rng& g) { lans_mujoco::add_uniform_noise(sim_.qpos(), g, 0.1); }
  void before_step() {}
  lans_mujoco::step_outcome after_step(const action_type& a) const {
    return {-sim_.qpos(hinge_).squaredNorm() - 1e-3 * a.squaredNorm(), false};
  }
  void observe(state_type& s) const { write_joint(s, 0, hinge_); }  // [qpos, qvel] of the hinge
  lans_mujoco::joint_ref hinge_;
};

static_assert(lans::Environment<swing>);

}  // namespace

TEST_CASE("a user task in one small file runs raw and wrapped") {
  const auto path = std::filesystem::temp_directory_path() / "lans_test_swing.xml";
  std::ofstream(path) << swing_xml;
  swing env(path);
  lans::rng g(3);
  auto s = env.reset(g);
  CHECK(std::abs(s[0]) <= 0.1);
  CHECK(s[1] == 0.0);
  const auto o = lans_mujoco::to_gymnasium<swing>(s);
  CHECK(o[0] == s[1]);
  CHECK(o[1] == s[0]);
  CHECK(lans_mujoco::from_gymnasium<swing>(o) == s);
  int steps = 0;
  for (;;) {
    auto r = env.step(swing::action_type::Constant(0.3));
    ++steps;
    CHECK(r.reward <= 0.0);
    if (r.truncated) break;
  }
  CHECK(steps == 500);
  CHECK(env.dt() == doctest::Approx(0.02));

  auto w = lans_mujoco::make_async<swing>("bernoulli(0.5)", swing(path));
  CHECK(w.omega() == doctest::Approx(0.5));
  w.reset(g);
  for (int t = 0; t < 20; ++t) w.step(swing::action_type::Zero());
  std::filesystem::remove(path);
}
