#include "lans/env/task_registry.hpp"

#include <doctest/doctest.h>

#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include "lans/env/point_mass.hpp"

namespace {

template <class T>
struct short_mass : lans::task_entry<lans::point_mass<T>> {
  static constexpr std::string_view name = "short";
  static lans::point_mass<T> make() { return lans::point_mass<T>(10); }
};

template <class T>
struct long_mass : lans::task_entry<lans::point_mass<T>> {
  static constexpr std::string_view name = "long";
};

struct third : lans::task_entry<lans::point_mass<double>> {
  static constexpr std::string_view name = "third-task";
};

// No make(): not a registry entry.
struct nameless_make {
  static constexpr std::string_view name = "x";
  using task_type = lans::point_mass<double>;
};

// Steps until the episode truncates: how long the task made by the entry runs.
template <class Task>
int episode_length(Task task) {
  lans::rng g(3);
  task.reset(g);
  typename Task::action_type u;
  u.setZero();
  for (int t = 1;; ++t)
    if (task.step(u).truncated) return t;
}

}  // namespace

static_assert(lans::RegisteredTask<short_mass<float>>);
static_assert(lans::RegisteredTask<long_mass<double>>);
static_assert(!lans::RegisteredTask<nameless_make>, "an entry makes its task");
static_assert(!lans::RegisteredTask<lans::point_mass<double>>, "a task alone has no name");

TEST_CASE_TEMPLATE("task_registry: names, list, contains and visit by name", T, float, double) {
  using tasks = lans::task_registry<short_mass<T>, long_mass<T>>;
  static_assert(tasks::size == 2);
  static_assert(tasks::names[0] == "short" && tasks::names[1] == "long");
  static_assert(tasks::list() == "short, long", "the list is built at compile time");
  static_assert(tasks::contains("long") && !tasks::contains("lon") && !tasks::contains(""));

  const int short_steps = tasks::visit("short", [](auto e) {
    using entry = typename decltype(e)::type;
    static_assert(std::is_same_v<typename entry::task_type, lans::point_mass<T>>);
    return episode_length(entry::make());
  });
  CHECK(short_steps == 10);
  const int long_steps =
      tasks::visit("long", [](auto e) { return episode_length(decltype(e)::type::make()); });
  CHECK(long_steps == 100);
  // The entry visited is the one named, also for the last of the list.
  CHECK(tasks::visit("long", [](auto e) { return std::string(decltype(e)::type::name); }) == "long");
}

TEST_CASE(
    "task_registry: an unknown name is refused before anything is called, naming it and the known ones") {
  using tasks = lans::task_registry<short_mass<double>, long_mass<double>, third>;
  int calls = 0;
  std::string msg;
  try {
    tasks::visit(
        "medium", [&](auto) { return ++calls; }, "env");
  } catch (const std::invalid_argument& e) {
    msg = e.what();
  }
  CHECK(calls == 0);
  CHECK(msg == "env = \"medium\" is unknown; known: short, long, third-task");
  CHECK_THROWS_AS(tasks::visit("", [](auto) { return 0; }), std::invalid_argument);
}

TEST_CASE("task_registry_cat_t lists the tasks of both registries in order") {
  using a = lans::task_registry<short_mass<double>>;
  using b = lans::task_registry<long_mass<double>, third>;
  using both = lans::task_registry_cat_t<a, b>;
  static_assert(std::is_same_v<both, lans::task_registry<short_mass<double>, long_mass<double>, third>>);
  CHECK(both::list() == "short, long, third-task");
  CHECK(both::visit("third-task", [](auto e) { return episode_length(decltype(e)::type::make()); }) == 100);
}
