#include "lans/nn/serialize.hpp"

#include <sstream>
#include <string>

#include <doctest/doctest.h>

#include "fd_check.hpp"
#include "lans/nn/actor.hpp"
#include "lans/nn/critic.hpp"

using namespace lans::nn;
using lans_test::tiny_spec;

namespace {
template <class F>
serialize_errc code_of(F&& f) {
  try {
    f();
  } catch (const serialize_error& e) {
    return e.code();
  }
  FAIL("no serialize_error thrown");
  return serialize_errc::io;
}
}  // namespace

TEST_CASE_TEMPLATE("save then load reproduces the outputs exactly, with the optimiser state", T, float,
                   double) {
  actor<T> a(40, 6, 1), b(40, 6, 2);
  adam<T> oa(a), ob(b);
  a.grads().setRandom();
  oa.step(a);
  oa.step(a);
  std::stringstream ss;
  save(ss, a, oa);
  load(ss, b, ob);
  CHECK(b.params() == a.params());
  CHECK(ob.m() == oa.m());
  CHECK(ob.v() == oa.v());
  CHECK(ob.steps() == 2);
  const matrix<T> obs = matrix<T>::Random(40, 8 * 4);
  lans::rng g1(5), g2(5);
  a.forward(obs, 4, g1);
  b.forward(obs, 4, g2);
  CHECK(a.action() == b.action());
  CHECK(a.log_prob() == b.log_prob());
}

TEST_CASE("several records share one stream") {
  actor<float, tiny_spec> pi(3, 2, 1), pi2(3, 2, 9);
  critic<float, tiny_spec> q(3, 2, 2), q2(3, 2, 8);
  adam<float> qo(q), qo2(q2);
  std::stringstream ss;
  save(ss, pi);
  save(ss, q, qo);
  load(ss, pi2);
  load(ss, q2, qo2);
  CHECK(pi2.params() == pi.params());
  CHECK(q2.params() == q.params());
  // A record with optimiser state also loads as parameters only.
  std::stringstream s2;
  save(s2, q, qo);
  critic<float, tiny_spec> q3(3, 2, 3);
  load(s2, q3);
  CHECK(q3.params() == q.params());
}

TEST_CASE("each corrupt or mismatched record throws its own error and loads nothing") {
  critic<float, tiny_spec> q(3, 2, 1);
  adam<float> qo(q);
  q.grads().setRandom();
  qo.step(q);
  std::stringstream ss;
  save(ss, q, qo);
  const std::string good = ss.str();
  critic<float, tiny_spec> dst(3, 2, 7);
  adam<float> dst_opt(dst);
  const vector<float> p0 = dst.params();
  auto try_load = [&](const std::string& bytes) {
    std::istringstream is(bytes);
    load(is, dst, dst_opt);
  };
  auto unchanged = [&] { return dst.params() == p0 && dst_opt.steps() == 0 && dst_opt.m().isZero(); };

  SUBCASE("bad magic") {
    std::string s = good;
    s[0] = 'X';
    CHECK(code_of([&] { try_load(s); }) == serialize_errc::bad_magic);
    CHECK_THROWS_WITH(try_load(s), doctest::Contains("bad magic"));
  }
  SUBCASE("unsupported version") {
    std::string s = good;
    s[8] = 7;
    CHECK(code_of([&] { try_load(s); }) == serialize_errc::bad_version);
    CHECK_THROWS_WITH(try_load(s), doctest::Contains("version 7"));
  }
  SUBCASE("other shapes") {
    critic<float, tiny_spec> other(3, 1, 1);
    adam<float> other_opt(other);
    std::istringstream is(good);
    CHECK(code_of([&] { load(is, other, other_opt); }) == serialize_errc::shape_mismatch);
    std::istringstream is2(good);
    CHECK_THROWS_WITH(load(is2, other, other_opt), doctest::Contains("shape mismatch: file has {5, 1"));
  }
  SUBCASE("other scalar type") {
    critic<double, tiny_spec> dq(3, 2, 1);
    std::istringstream is(good);
    CHECK_THROWS_WITH(load(is, dq), doctest::Contains("scalar size mismatch: file has 4-byte"));
  }
  SUBCASE("bad checksum") {
    std::string s = good;
    s[s.size() / 2] ^= 0x10;
    CHECK(code_of([&] { try_load(s); }) == serialize_errc::bad_checksum);
    CHECK_THROWS_WITH(try_load(s), doctest::Contains("checksum mismatch"));
  }
  SUBCASE("truncated anywhere") {
    for (std::size_t cut :
         {std::size_t{3}, std::size_t{10}, std::size_t{30}, good.size() / 3, good.size() - 1}) {
      CAPTURE(cut);
      CHECK(code_of([&] { try_load(good.substr(0, cut)); }) == serialize_errc::truncated);
    }
    CHECK_THROWS_WITH(try_load(good.substr(0, good.size() - 1)), doctest::Contains("truncated record"));
  }
  SUBCASE("optimiser state requested from a parameters-only record") {
    std::stringstream p_only;
    save(p_only, q);
    std::istringstream is(p_only.str());
    CHECK(code_of([&] { load(is, dst, dst_opt); }) == serialize_errc::shape_mismatch);
  }
  CHECK(unchanged());
}
