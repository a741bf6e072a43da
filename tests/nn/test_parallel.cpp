#include "lans/nn/parallel.hpp"

#include <cstdlib>
#include <stdexcept>
#include <vector>

#include <doctest/doctest.h>

TEST_CASE("parallel_invoke runs both tasks") {
  int a = 0, b = 0;
  lans::nn::parallel_invoke([&] { a = 1; }, [&] { b = 2; });
  CHECK(a == 1);
  CHECK(b == 2);
}

TEST_CASE("parallel_cols covers every column exactly once, split on a multiple of 16") {
  for (Eigen::Index n : {1, 17, 63, 64, 100, 2048}) {
    std::vector<int> hit(static_cast<std::size_t>(n), 0);
    Eigen::Index first_split = -1;
    lans::nn::parallel_cols(n, [&](Eigen::Index c0, Eigen::Index nc) {
      if (c0 > 0) first_split = c0;
      for (Eigen::Index c = c0; c < c0 + nc; ++c) ++hit[static_cast<std::size_t>(c)];
    });
    for (int h : hit) CHECK(h == 1);
    if (first_split > 0) CHECK(first_split % 16 == 0);
  }
}

TEST_CASE("use_network_level_threading turns Eigen's GEMM threading off") {
  lans::nn::use_network_level_threading(2);
  CHECK(Eigen::nbThreads() == 1);
}

TEST_CASE("use_network_level_threading refuses fewer than one thread; OMP_NUM_THREADS wins when set") {
  CHECK_THROWS_WITH_AS(lans::nn::use_network_level_threading(0),
                       doctest::Contains("threads = 0 must be at least 1"), std::invalid_argument);
#ifdef _OPENMP
  ::setenv("OMP_NUM_THREADS", "1", 1);
  omp_set_num_threads(1);
  lans::nn::use_network_level_threading_unless_omp_num_threads(2);
  CHECK(omp_get_max_threads() == 1);  // the environment's count, not 2
  ::unsetenv("OMP_NUM_THREADS");
  lans::nn::use_network_level_threading_unless_omp_num_threads(2);
  CHECK(omp_get_max_threads() == 2);
#endif
  CHECK(Eigen::nbThreads() == 1);
}
