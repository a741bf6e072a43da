// The five MuJoCo tasks: dimensions, channel layouts, Gymnasium order, determinism, errors, termination.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>

#include "lans/env/environment_concepts.hpp"
#include "lans_mujoco/ant.hpp"
#include "lans_mujoco/half_cheetah.hpp"
#include "lans_mujoco/hopper.hpp"
#include "lans_mujoco/reacher.hpp"
#include "lans_mujoco/walker2d.hpp"

namespace lm = lans_mujoco;

static_assert(lans::Environment<lm::half_cheetah>);
static_assert(lans::Environment<lm::hopper>);
static_assert(lans::Environment<lm::walker2d>);
static_assert(lans::Environment<lm::ant>);
static_assert(lans::Environment<lm::ant_no_contact>);
static_assert(lans::Environment<lm::reacher>);

// Gymnasium v5 observation and action dimensions.
static_assert(lans::env_state_dim_v<lm::half_cheetah> == 17 && lm::half_cheetah::action_dim == 6);
static_assert(lans::env_state_dim_v<lm::hopper> == 11 && lm::hopper::action_dim == 3);
static_assert(lans::env_state_dim_v<lm::walker2d> == 17 && lm::walker2d::action_dim == 6);
static_assert(lans::env_state_dim_v<lm::ant> == 105 && lm::ant::action_dim == 8);
static_assert(lans::env_state_dim_v<lm::ant_no_contact> == 27 && lm::ant_no_contact::action_dim == 8);
static_assert(lans::env_state_dim_v<lm::reacher> == 10 && lm::reacher::action_dim == 2);
// One channel per joint, plus the non-joint parts.
static_assert(lans::env_channels_v<lm::half_cheetah> == 9);
static_assert(lans::env_channels_v<lm::hopper> == 6);
static_assert(lans::env_channels_v<lm::walker2d> == 9);
static_assert(lans::env_channels_v<lm::ant> == 22);
static_assert(lans::env_channels_v<lm::ant_no_contact> == 9);
static_assert(lans::env_channels_v<lm::reacher> == 4);

namespace {

template <class Task>
typename Task::action_type random_action(lans::rng& g) {
  typename Task::action_type a;
  for (int i = 0; i < Task::action_dim; ++i) a[i] = lans::random::uniform(g, -1.0, 1.0);
  return a;
}

template <class Task>
void check_permutation() {
  constexpr int n = Task::space_type::dim;
  CHECK(Task::gymnasium_index.size() == static_cast<std::size_t>(n));
  std::array<int, n> sorted = Task::gymnasium_index;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < n; ++i) CHECK(sorted[static_cast<std::size_t>(i)] == i);
  // to_gymnasium and from_gymnasium are inverse maps.
  lans::rng g(7);
  Eigen::Matrix<double, n, 1> s;
  for (int i = 0; i < n; ++i) s[i] = lans::random::normal(g);
  CHECK((lm::from_gymnasium<Task>(lm::to_gymnasium<Task>(s)) - s).norm() == 0.0);
  CHECK(Task::channel_names.size() == static_cast<std::size_t>(Task::space_type::n_channels));
}

// Gymnasium's _get_obs, written directly from qpos/qvel/xpos/cfrc_ext (not through the channel code).
Eigen::VectorXd gym_obs(const lm::half_cheetah& e) {
  Eigen::VectorXd o(17);
  o << e.sim().qpos().tail(8), e.sim().qvel();
  return o;
}
Eigen::VectorXd gym_obs(const lm::hopper& e) {
  Eigen::VectorXd o(11);
  o << e.sim().qpos().tail(5), e.sim().qvel().cwiseMax(-10.0).cwiseMin(10.0);
  return o;
}
Eigen::VectorXd gym_obs(const lm::walker2d& e) {
  Eigen::VectorXd o(17);
  o << e.sim().qpos().tail(8), e.sim().qvel().cwiseMax(-10.0).cwiseMin(10.0);
  return o;
}
template <class Spec>
Eigen::VectorXd gym_obs(const lm::basic_ant<Spec>& e) {
  Eigen::VectorXd o(Spec::include_contact_forces ? 105 : 27);
  o.head(13) = e.sim().qpos().tail(13);
  o.segment(13, 14) = e.sim().qvel();
  if constexpr (Spec::include_contact_forces) {
    for (int i = 0; i < 78; ++i) o[27 + i] = std::clamp(e.sim().data()->cfrc_ext[6 + i], -1.0, 1.0);
  }
  return o;
}
Eigen::VectorXd gym_obs(const lm::reacher& e) {
  const auto q = e.sim().qpos();
  const auto v = e.sim().qvel();
  const Eigen::Vector3d diff = e.sim().xpos(e.sim().body("fingertip")) - e.sim().xpos(e.sim().body("target"));
  Eigen::VectorXd o(10);
  o << std::cos(q[0]), std::cos(q[1]), std::sin(q[0]), std::sin(q[1]), q[2], q[3], v[0], v[1], diff[0],
      diff[1];
  return o;
}

template <class Task>
void check_gymnasium_layout() {
  Task env;
  lans::rng g(3);
  auto s = env.reset(g);
  CHECK((lm::to_gymnasium<Task>(s) - gym_obs(env)).norm() == 0.0);
  for (int t = 0; t < 20; ++t) {
    auto r = env.step(random_action<Task>(g));
    CHECK((lm::to_gymnasium<Task>(r.state) - gym_obs(env)).norm() == 0.0);
    if (r.terminated) break;
  }
}

template <class Task>
void check_determinism() {
  Task a;
  Task b;
  lans::rng ga(11);
  lans::rng gb(11);
  auto sa = a.reset(ga);
  auto sb = b.reset(gb);
  CHECK((sa - sb).norm() == 0.0);
  for (int t = 0; t < 30; ++t) {
    auto ra = a.step(random_action<Task>(ga));
    auto rb = b.step(random_action<Task>(gb));
    CHECK((ra.state - rb.state).norm() == 0.0);
    CHECK(ra.reward == rb.reward);
    if (ra.terminated) break;
  }
  // A copy continues exactly like the original.
  Task c = a;
  lans::rng gc = ga;
  auto ra = a.step(random_action<Task>(ga));
  auto rc = c.step(random_action<Task>(gc));
  CHECK((ra.state - rc.state).norm() == 0.0);
}

template <class Task>
void check_time_limit(int limit) {
  Task env;
  CHECK(env.max_episode_steps() == limit);
  lans::rng g(5);
  env.reset(g);
  typename Task::action_type zero = Task::action_type::Zero();
  for (int t = 1; t <= limit; ++t) {
    auto r = env.step(zero);
    if (r.terminated) return;  // only tasks that stay healthy under zero action reach the limit
    CHECK(r.truncated == (t == limit));
  }
}

template <class Task>
void check_errors() {
  Task env;
  typename Task::action_type a = Task::action_type::Zero();
  CHECK_THROWS_AS(env.step(a), std::logic_error);  // before reset
  lans::rng g(1);
  env.reset(g);
  a[Task::action_dim - 1] = std::nan("");
  try {
    env.step(a);
    FAIL("a NaN action must throw");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("action[" + std::to_string(Task::action_dim - 1) + "]") !=
          std::string::npos);
  }
  CHECK_THROWS_AS(Task("/nonexistent/model.xml"), std::invalid_argument);
  CHECK((env.action_low().array() == -1.0).all());
  CHECK((env.action_high().array() == 1.0).all());
}

}  // namespace

TEST_CASE_TEMPLATE("task layout, Gymnasium order, determinism and errors", T, lm::half_cheetah, lm::hopper,
                   lm::walker2d, lm::ant, lm::ant_no_contact, lm::reacher) {
  check_permutation<T>();
  check_gymnasium_layout<T>();
  check_determinism<T>();
  check_errors<T>();
}

TEST_CASE("time limits: 1000 steps, Reacher 50") {
  check_time_limit<lm::half_cheetah>(1000);
  check_time_limit<lm::reacher>(50);
  check_time_limit<lm::ant>(1000);
}

TEST_CASE("control intervals match Gymnasium's dt") {
  CHECK(lm::half_cheetah{}.dt() == doctest::Approx(0.05));
  CHECK(lm::hopper{}.dt() == doctest::Approx(0.008));
  CHECK(lm::walker2d{}.dt() == doctest::Approx(0.008));
  CHECK(lm::ant{}.dt() == doctest::Approx(0.05));
  CHECK(lm::reacher{}.dt() == doctest::Approx(0.02));
}

TEST_CASE("missing model names the file") {
  try {
    lm::hopper h("/nonexistent/hopper.xml");
    FAIL("must throw");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("/nonexistent/hopper.xml") != std::string::npos);
  }
}

TEST_CASE("Ant: actuators follow Gymnasium's order, not qpos order") {
  lm::ant env;
  const mjModel* m = env.sim().model();
  const char* expected[] = {"hip_4", "ankle_4", "hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3"};
  for (int i = 0; i < 8; ++i) {
    const int jnt = m->actuator_trnid[2 * i];
    CHECK(std::string(mj_id2name(m, mjOBJ_JOINT, jnt)) == expected[i]);
  }
  // qpos order of the hinges is hip_1, ankle_1, ..., hip_4, ankle_4 after the 7 free-joint entries.
  CHECK(env.sim().joint("hip_1").qpos_adr == 7);
  CHECK(env.sim().joint("ankle_4").qpos_adr == 14);
}

TEST_CASE("reset noise: Reacher target on the disc, target velocity zero; Hopper near its reference") {
  lm::reacher r;
  lans::rng g(9);
  for (int i = 0; i < 200; ++i) {
    auto s = r.reset(g);
    CHECK(std::hypot(s[6], s[7]) < 0.2);
    CHECK(r.sim().qvel()[2] == 0.0);
    CHECK(r.sim().qvel()[3] == 0.0);
  }
  lm::hopper h;
  auto s = h.reset(g);
  CHECK(std::abs(s[1] - 1.25) <= 5e-3);  // rootz is absolute (ref 1.25)
  CHECK(std::abs(h.sim().qpos()[0]) <= 5e-3);
}

namespace {
// Runs random actions until termination; checks that termination coincides with leaving the healthy
// set and that the terminal step pays no healthy reward (v5).
template <class Task>
void check_unhealthy_termination(double ctrl_weight) {
  Task env;
  lans::rng g(21);
  int terminated_episodes = 0;
  for (int ep = 0; ep < 20; ++ep) {
    env.reset(g);
    for (int t = 0; t < 1000; ++t) {
      const auto a = random_action<Task>(g);
      const double x0 = env.sim().qpos()[0];
      auto r = env.step(a);
      const bool healthy = env.is_healthy();
      CHECK(r.terminated == !healthy);
      const double expected =
          (healthy ? 1.0 : 0.0) + (env.sim().qpos()[0] - x0) / env.dt() - ctrl_weight * a.squaredNorm();
      CHECK(r.reward == doctest::Approx(expected).epsilon(1e-12));
      if (r.terminated) {
        ++terminated_episodes;
        break;
      }
    }
  }
  // Random actions topple both walkers within a few dozen steps.
  CHECK(terminated_episodes == 20);
}
}  // namespace

TEST_CASE("Hopper and Walker2d terminate when unhealthy") {
  check_unhealthy_termination<lm::hopper>(1e-3);
  check_unhealthy_termination<lm::walker2d>(1e-3);
}

TEST_CASE("Hopper: healthy bounds are strict and use unclipped velocities") {
  lm::hopper h;
  lans::rng g(2);
  h.reset(g);
  CHECK(h.is_healthy());
  h.sim().qvel()[3] = 50.0;  // clipped to 10 in the observation, still healthy
  CHECK(h.is_healthy());
  h.sim().qvel()[3] = 100.0;  // the bound itself is unhealthy
  CHECK_FALSE(h.is_healthy());
  h.sim().qvel()[3] = 0.0;
  h.sim().qpos()[2] = 0.2;
  CHECK_FALSE(h.is_healthy());
  h.sim().qpos()[2] = 0.0;
  h.sim().qpos()[1] = 0.7;
  CHECK_FALSE(h.is_healthy());
}

TEST_CASE("model directory can be overridden by the environment") {
  const auto dflt = lm::model_directory();
  CHECK(std::filesystem::exists(dflt / "hopper.xml"));
  ::setenv("LANS_MUJOCO_MODEL_DIR", "/nonexistent-dir", 1);
  CHECK(lm::model_directory() == std::filesystem::path("/nonexistent-dir"));
  CHECK_THROWS_AS(lm::hopper{}, std::invalid_argument);
  ::unsetenv("LANS_MUJOCO_MODEL_DIR");
  CHECK(lm::model_directory() == dflt);
}

namespace {
double total_mass(const lm::simulation& s) {
  double m = 0.0;
  for (int b = 0; b < s.model()->nbody; ++b) m += s.model()->body_mass[b];
  return m;
}
}  // namespace

TEST_CASE("models: compiled masses and timing match the Gymnasium facts") {
  CHECK(total_mass(lm::half_cheetah{}.sim()) == doctest::Approx(14.0).epsilon(1e-9));  // settotalmass
  CHECK(total_mass(lm::hopper{}.sim()) == doctest::Approx(15.820).epsilon(1e-4));
  CHECK(total_mass(lm::walker2d{}.sim()) == doctest::Approx(23.677).epsilon(1e-4));
  CHECK(total_mass(lm::ant{}.sim()) == doctest::Approx(0.910880).epsilon(1e-5));
  lm::reacher r;
  CHECK(r.sim().model()->body_mass[r.sim().body("fingertip")] == doctest::Approx(0.004189).epsilon(1e-3));
  CHECK(r.sim().model()->body_mass[r.sim().body("target")] == doctest::Approx(0.003054).epsilon(1e-3));
  // Integrators: HalfCheetah Euler, the others RK4.
  CHECK(lm::half_cheetah{}.sim().model()->opt.integrator == mjINT_EULER);
  CHECK(lm::hopper{}.sim().model()->opt.integrator == mjINT_RK4);
  CHECK(lm::ant{}.sim().model()->opt.integrator == mjINT_RK4);
  CHECK(r.sim().model()->opt.integrator == mjINT_RK4);
  // Hopper/Walker2d rootz is absolute (ref 1.25); Reacher's target slides are world coordinates.
  CHECK(lm::hopper{}.sim().qpos0()[1] == 1.25);
  CHECK(r.sim().qpos0()[2] == doctest::Approx(0.1));
  CHECK(r.sim().qpos0()[3] == doctest::Approx(-0.1));
}

TEST_CASE("rewards: HalfCheetah forward minus control, Reacher distance minus control") {
  lans::rng g(31);
  lm::half_cheetah hc;
  hc.reset(g);
  for (int t = 0; t < 20; ++t) {
    const auto a = random_action<lm::half_cheetah>(g);
    const double x0 = hc.sim().qpos()[0];
    const auto r = hc.step(a);
    CHECK(r.reward ==
          doctest::Approx((hc.sim().qpos()[0] - x0) / 0.05 - 0.1 * a.squaredNorm()).epsilon(1e-12));
    CHECK_FALSE(r.terminated);
  }
  lm::reacher re;
  re.reset(g);
  for (int t = 0; t < 20; ++t) {
    const auto a = random_action<lm::reacher>(g);
    const auto r = re.step(a);
    // The arm and target move in the plane z = 0.01, so the 3-D distance is that of the observed (dx, dy).
    CHECK(r.reward == doctest::Approx(-std::hypot(r.state[8], r.state[9]) - a.squaredNorm()).epsilon(1e-12));
  }
}

TEST_CASE("Ant: contact-force channels see the ground once the legs touch it") {
  lm::ant env;
  lans::rng g(41);
  env.reset(g);
  double max_abs = 0.0;
  for (int t = 0; t < 20; ++t) {
    const auto r = env.step(lm::ant::action_type::Zero());
    max_abs = std::max(max_abs, r.state.tail<78>().cwiseAbs().maxCoeff());
    CHECK(r.state.tail<78>().cwiseAbs().maxCoeff() <= 1.0);  // clipped to ±1
  }
  CHECK(max_abs > 0.0);
}
