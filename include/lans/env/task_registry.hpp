/// @file task_registry.hpp
/// @brief Tasks known by name at run time, each a compile-time type: what a program's `--env` picks.
///
/// A program lists its tasks once, as types, and turns a name from the command line or a run's
/// config.txt into the task's type with `visit`, so that everything below is compiled for that task:
///
/// @code
/// struct cheetah : lans::task_entry<half_cheetah> {
///   static constexpr std::string_view name = "async-halfcheetah";
/// };
/// using tasks = lans::task_registry<point_mass_task, cheetah>;
/// tasks::visit(env, [](auto entry) { using E = typename decltype(entry)::type; train(E::make()); });
/// @endcode
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "lans/core/error.hpp"
#include "lans/env/environment_concepts.hpp"

namespace lans {

// clang-format 14 misparses requires-expressions; formatted by hand.
// clang-format off
/// @brief A task a program knows by name: `static constexpr std::string_view name`, the environment
/// type `task_type` and `static task_type make()`, which builds it as the program runs it.
///
/// An entry may add what the program needs per task (lans-train reads an optional `spec_type`, the
/// networks the task trains with). Satisfied by any struct deriving from `lans::task_entry<Task>` that
/// gives a `name`, and by any user struct with these members.
template <class T>
concept RegisteredTask = requires {
  { T::name } -> std::convertible_to<std::string_view>;
  typename T::task_type;
  requires Environment<typename T::task_type>;
  { T::make() } -> std::same_as<typename T::task_type>;
};
// clang-format on

/// @brief The base of a registry entry: `task_type` = Task, made by default construction. Derive and add
/// `static constexpr std::string_view name`; override `make()` for a task built with arguments.
template <Environment Task>
struct task_entry {
  using task_type = Task;  ///< the environment
  /// @brief The task as the program runs it.
  [[nodiscard]] static Task make() { return Task{}; }
};

/// @brief A closed list of named tasks; `visit` turns a name into the entry's type.
template <RegisteredTask... Entries>
struct task_registry {
  static_assert(sizeof...(Entries) > 0, "lans::task_registry: list at least one task");

  /// @brief The tasks' names, in the order listed.
  static constexpr std::array<std::string_view, sizeof...(Entries)> names{std::string_view(Entries::name)...};

 private:
  static constexpr bool names_ok = [] {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i].empty()) return false;
      for (std::size_t j = 0; j < i; ++j)
        if (names[i] == names[j]) return false;
    }
    return true;
  }();
  static_assert(names_ok,
                "lans::task_registry: every task needs a name of its own (one is empty or repeated)");

  static constexpr std::size_t list_size = [] {
    std::size_t n = 0;
    for (const auto s : names) n += s.size();
    return n + 2 * (names.size() - 1);
  }();
  static constexpr std::array<char, list_size> list_text = [] {
    std::array<char, list_size> a{};
    std::size_t k = 0;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (i > 0) {
        a[k++] = ',';
        a[k++] = ' ';
      }
      for (const char c : names[i]) a[k++] = c;
    }
    return a;
  }();

  template <std::size_t I>
  using entry_at = std::tuple_element_t<I, std::tuple<Entries...>>;

 public:
  /// @brief Number of tasks.
  static constexpr std::size_t size = sizeof...(Entries);

  /// @brief The names joined by ", " (for `--help`, a schema's choices and error messages).
  [[nodiscard]] static constexpr std::string_view list() noexcept {
    return {list_text.data(), list_text.size()};
  }

  /// @brief Whether a task is called `name`.
  [[nodiscard]] static constexpr bool contains(std::string_view name) noexcept {
    for (const auto n : names)
      if (n == name) return true;
    return false;
  }

  /// @brief Calls `f(std::type_identity<Entry>{})` for the entry called `name` and returns what it
  /// returns (every call must return the same type); throws `std::invalid_argument`
  /// `<what> = "<name>" is unknown; known: <list>` before calling anything for an unknown name.
  template <class F>
  static decltype(auto) visit(std::string_view name, F&& f, std::string_view what = "task") {
    if (!contains(name))
      throw std::invalid_argument(std::string(what) + " = " + lans::quoted(name) +
                                  " is unknown; known: " + std::string(list()));
    return visit_from<0>(name, f);
  }

 private:
  template <std::size_t I, class F>
  static decltype(auto) visit_from(std::string_view name, F& f) {
    if constexpr (I + 1 == sizeof...(Entries)) {
      return f(std::type_identity<entry_at<I>>{});  // `contains` leaves only this one
    } else {
      if (name == entry_at<I>::name) return f(std::type_identity<entry_at<I>>{});
      return visit_from<I + 1>(name, f);
    }
  }
};

namespace detail {
template <class A, class B>
struct registry_cat;
template <class... A, class... B>
struct registry_cat<task_registry<A...>, task_registry<B...>> {
  using type = task_registry<A..., B...>;
};
}  // namespace detail

/// @brief The tasks of registry A followed by those of B (names must stay distinct).
template <class A, class B>
using task_registry_cat_t = typename detail::registry_cat<A, B>::type;

}  // namespace lans
