// The name registry and run-time renewal specs used by the training program.
#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

#include "lans_mujoco/tasks.hpp"

namespace lm = lans_mujoco;

namespace {

// Element by element: on a block of a fixed-size temporary GCC 12 warns (-Warray-bounds) about Eigen's
// packet path of a reduction, which never reads past the block.
template <class A, class B>
bool same_values(const A& a, const B& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index j = 0; j < a.size(); ++j)
    if (a[j] != b[j]) return false;
  return true;
}

}  // namespace

TEST_CASE("with_task maps every name to its task type") {
  auto dims = [](std::string_view name) {
    return lm::with_task(name, []<class T>(std::type_identity<T>) {
      return std::pair{lans::env_state_dim_v<T>, T::action_dim};
    });
  };
  CHECK(dims("async-halfcheetah") == std::pair{17, 6});
  CHECK(dims("async-hopper") == std::pair{11, 3});
  CHECK(dims("async-walker2d") == std::pair{17, 6});
  CHECK(dims("async-ant") == std::pair{105, 8});
  CHECK(dims("async-ant-nocontact") == std::pair{27, 8});
  CHECK(dims("async-reacher") == std::pair{10, 2});
}

TEST_CASE("with_task rejects an unknown name, naming it and listing the valid ones") {
  try {
    lm::with_task("async-humanoid", [](auto) { return 0; });
    FAIL("must throw");
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    CHECK(msg.find("async-humanoid") != std::string::npos);
    for (auto n : lm::task_names) CHECK(msg.find(n) != std::string::npos);
  }
}

TEST_CASE("with_task returns what the callback returns, and can build and run the wrapped task") {
  const double omega = lm::with_task("async-reacher", []<class T>(std::type_identity<T>) {
    auto w = lm::make_paper_async<T>();
    lans::rng g(1);
    w.reset(g);
    for (int t = 0; t < 10; ++t) w.step(T::action_type::Zero());
    return w.omega();
  });
  CHECK(omega == doctest::Approx(0.39170).epsilon(1e-4));
}

TEST_CASE("channel_renewals: default, overrides by channel name, errors") {
  const auto r = lm::channel_renewals<lm::hopper>("bernoulli(0.5); rootz=always; foot_joint = periodic(4)");
  CHECK(r[0].rate() == doctest::Approx(0.5));
  CHECK(r[1].rate() == doctest::Approx(1.0));
  CHECK(r[5].rate() == doctest::Approx(0.25));
  const auto d = lm::channel_renewals<lm::ant>("");
  for (const auto& p : d) CHECK(p.rate() == doctest::Approx(0.39170).epsilon(1e-4));
  try {
    (void)lm::channel_renewals<lm::hopper>("knee=always");
    FAIL("must throw");
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    CHECK(msg.find("knee") != std::string::npos);
    CHECK(msg.find("thigh_joint") != std::string::npos);
  }
  CHECK_THROWS_AS((void)lm::channel_renewals<lm::hopper>("rootz=sometimes"), std::invalid_argument);
}

TEST_CASE("async wrapper: received channels carry the raw state, nulls are held") {
  using space = lm::walker2d::space_type;
  auto w = lm::make_paper_async<lm::walker2d>();
  lans::rng g(4);
  const auto o0 = w.reset(g);
  CHECK(o0.received.all());  // default start: every sensor initialises at reset
  for (int t = 0; t < 50; ++t) {
    const auto r = w.step(lm::walker2d::action_type::Zero());
    for (int i = 0; i < lm::walker2d::space_type::n_channels; ++i) {
      if (r.observation.received[i]) {
        CHECK(r.observation.delta[i] == 0);
        CHECK(same_values(space::channel(r.observation.values, i), space::channel(r.observation.imputed, i)));
        const auto state = w.env().state();
        CHECK(same_values(space::channel(r.observation.values, i), space::channel(state, i)));
      } else {
        CHECK(r.observation.delta[i] >= 1);
        CHECK(r.observation.delta[i] <= 4);  // the paper's cap
      }
    }
    if (r.terminated || r.truncated) break;
  }
}
