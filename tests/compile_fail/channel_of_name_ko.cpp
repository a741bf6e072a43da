// A name the task does not have, as a constant: refused at compile time.
#include <array>
#include <string_view>

#include "lans/env/channel_names.hpp"
#include "lans/env/point_mass.hpp"

struct named : lans::point_mass<double> {
  static constexpr std::array<std::string_view, 2> channel_names{"body", "goal"};
};

int main() {
  constexpr int goal = lans::channel_of<named>("gaol");
  return goal - 1;
}
