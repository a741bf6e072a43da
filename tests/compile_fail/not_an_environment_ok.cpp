// async_env wraps Environments only; a type without reset() is refused by the concept.
#include "lans/amdp/async_env.hpp"
#include "lans/env/point_mass.hpp"

struct no_reset {
  using scalar_type = double;
  using space_type = lans::signaled_space<1>;
  using state_type = Eigen::Matrix<double, 1, 1>;
  using action_type = Eigen::Matrix<double, 1, 1>;
  static constexpr int action_dim = 1;
  lans::step_result<double, 1> step(const action_type& a) { return {a, 0.0, false, false}; }
  action_type action_low() const { return action_type::Constant(-1); }
  action_type action_high() const { return action_type::Constant(1); }
};

int main() {
  lans::async_env<lans::point_mass<double>> a(lans::point_mass<double>{},
                                              lans::renewal::discrete_gamma::paper());
  return a.omega() > 0 ? 0 : 1;
}
