// signaled_space<2, 1> has channels 0 and 1 only.
#include "lans/space/signaled_space.hpp"

int main() {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  return static_cast<int>(lans::signaled_space<2, 1>::channel<1>(x).size());
}
