#include "lans/amdp/input_builder.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

#include "batch_fixture.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/bernoulli.hpp"

TEST_CASE_TEMPLATE("build_network_input: same layout as async_env::write_network_input", T, float, double) {
  using env_t = lans::point_mass<T>;
  using amdp_t = lans::async_env<env_t, lans::renewal::bernoulli, 2>;
  amdp_t amdp(env_t(50), lans::renewal::bernoulli(0.5));
  lans::rng g(4);
  const auto ep = lans_test::record_episode(amdp, g);
  const auto batch = lans_test::cut_batch(ep, 3, 10, g);
  // Action history rows as the replay provides them: the observation's own history.
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> hist(2, 30);
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> expected(amdp_t::input_dim, 30);
  for (int b = 0; b < 3; ++b)
    for (int t = 0; t < 10; ++t) {
      const auto c = batch.column(t, b);
      // Locate the recorded observation of this column by its imputed values and δ.
      for (const auto& o : ep.obs) {
        if (o.imputed == batch.imputed.col(c) && (o.delta == batch.delta.col(c)).all()) {
          hist.col(c) = Eigen::Map<const Eigen::Matrix<T, 2, 1>>(o.actions.data());
          expected.col(c).template head<3>() = o.imputed;
          expected.col(c).template segment<2>(3) = (o.delta.template cast<T>() * T(0.25)).matrix();
          expected.col(c).template tail<2>() = hist.col(c);
          break;
        }
      }
    }
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> out(amdp_t::input_dim, 30);
  lans::build_network_input(batch, hist, 0.25, out);
  CHECK(out == expected);
  // The single-step path writes the same layout.
  typename amdp_t::input_type x;
  amdp.write_network_input(x);
  CHECK(x.template head<3>() == amdp.observation().imputed);

  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> wrong(amdp_t::input_dim + 1, 30);
  CHECK_THROWS_WITH_AS(lans::build_network_input(batch, hist, 0.25, wrong),
                       doctest::Contains("out.rows() = 8"), std::invalid_argument);
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> short_hist(2, 29);
  CHECK_THROWS_WITH_AS(lans::build_network_input(batch, short_hist, 0.25, out),
                       doctest::Contains("action_history.cols() = 29"), std::invalid_argument);
}
