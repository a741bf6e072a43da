// A channel view of a vector whose size is not the space's dimension (3).
#include "lans/space/signaled_space.hpp"

int main() {
  Eigen::Matrix<double, 4, 1> x = Eigen::Matrix<double, 4, 1>::Zero();
  return static_cast<int>(lans::signaled_space<2, 1>::channel<0>(x).size());
}
