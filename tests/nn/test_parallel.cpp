#include "lans/nn/parallel.hpp"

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
