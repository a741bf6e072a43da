// Two tasks under one name: refused at compile time.
#include <string_view>

#include "lans/env/point_mass.hpp"
#include "lans/env/task_registry.hpp"

struct a : lans::task_entry<lans::point_mass<double>> {
  static constexpr std::string_view name = "a";
};
struct b : lans::task_entry<lans::point_mass<double>> {
  static constexpr std::string_view name = "a";
};

int main() { return lans::task_registry<a, b>::size == 2 ? 0 : 1; }
