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
// The message of the record_error `f` throws.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const lans::record_error& e) {
    return e.what();
  }
  FAIL("no record_error thrown");
  return {};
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
}

TEST_CASE("each corrupt or mismatched record is refused naming the field, and loads nothing") {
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

  SUBCASE("not a network record") {
    std::string s = good;
    s[0] = 'X';
    CHECK(error_of([&] { try_load(s); }).find("expected record NNAD, found XNAD") != std::string::npos);
  }
  SUBCASE("unsupported version") {
    std::string s = good;
    s[4] = 7;
    CHECK(error_of([&] { try_load(s); }).find("record NNAD has version 7; this build reads version 3") !=
          std::string::npos);
  }
  SUBCASE("other shapes") {
    critic<float, tiny_spec> other(3, 1, 1);
    adam<float> other_opt(other);
    std::istringstream is(good);
    CHECK(error_of([&] {
            load(is, other, other_opt);
          }).find("lans::nn::load: record NNAD: field network: shape mismatch: the record has {5, 1") == 0);
  }
  SUBCASE("other scalar type") {
    critic<double, tiny_spec> dq(3, 2, 1);
    adam<double> dq_opt(dq);
    std::istringstream is(good);
    CHECK(error_of([&] {
            load(is, dq, dq_opt);
          }).find("field network.parameters: holds 4-byte coefficients, this build reads 8-byte ones") !=
          std::string::npos);
  }
  SUBCASE("bad checksum") {
    std::string s = good;
    s[s.size() / 2] ^= 0x10;
    CHECK(error_of([&] { try_load(s); }).find("checksum mismatch") != std::string::npos);
  }
  SUBCASE("truncated anywhere") {
    for (std::size_t cut :
         {std::size_t{3}, std::size_t{10}, std::size_t{30}, good.size() / 3, good.size() - 1}) {
      CAPTURE(cut);
      CHECK(error_of([&] { try_load(good.substr(0, cut)); }).find("truncated") != std::string::npos);
    }
  }
  SUBCASE("a payload cut short inside the moments, with a valid checksum") {
    std::istringstream is(good);
    const auto h = lans::read_record_header(is, "t");
    const std::string payload = lans::read_record_payload(is, h, "t");
    std::stringstream cut;
    lans::write_record(cut, h.tag, h.version, payload.substr(0, payload.size() - 4));
    CHECK(error_of([&] { try_load(cut.str()); }).find("field adam.v: a ") != std::string::npos);
  }
  SUBCASE("optimiser state requested from a parameters-only record") {
    std::stringstream p_only;
    save(p_only, q);
    CHECK(error_of([&] { try_load(p_only.str()); }).find("expected record NNAD, found NNET") !=
          std::string::npos);
  }
  CHECK(unchanged());
}

TEST_CASE("a network's archive is its shape and parameters, the same fields both ways") {
  critic<float, tiny_spec> q(3, 2, 1), r(3, 2, 5);
  const std::string bytes = lans::to_archive_bytes(q);
  // u64 count + the shape, then the parameter vector's header (u32 + 2 u64) and its coefficients.
  CHECK(bytes.size() == 8 + 8 * q.shape().size() + 4 + 16 + 4 * static_cast<std::size_t>(q.param_count()));
  lans::from_archive_bytes(bytes, "t", r);
  CHECK(r.params() == q.params());
}
