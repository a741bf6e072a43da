#include "lans/sac/replay.hpp"

#include <doctest/doctest.h>

#include <cstring>
#include <deque>
#include <sstream>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/data/imputation.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/discrete_gamma.hpp"

namespace {
using env_t = lans::point_mass<double>;
using amdp_t = lans::async_env<env_t, lans::renewal::discrete_gamma, 2>;
using replay_t = lans::sac::sequence_replay<amdp_t::space_type, 1, 2>;

// The replay through its ROLL records (as a checkpoint's segments hold it), restored into a new one.
replay_t through_records(const replay_t& rep) {
  std::stringstream ss;
  const auto id = [&](std::size_t i) { return rep.first_id() + static_cast<std::int64_t>(i); };
  for (std::size_t i = 0; i < rep.size(); ++i) replay_t::write_rollout(ss, rep.at(i), id(i));
  std::deque<replay_t::rollout_type> back;
  for (std::size_t i = 0; i < rep.size(); ++i) back.push_back(replay_t::read_rollout(ss, id(i), "test"));
  replay_t out(rep.capacity());
  out.restore(rep.first_id(), std::move(back));
  return out;
}

replay_t::rollout_type record(amdp_t& a, lans::rng& g, int T) {
  replay_t::rollout_type r;
  r.imputed.resize(3, T + 1);
  r.received.resize(2, T + 1);
  r.delta.resize(2, T + 1);
  r.history.resize(2, T + 1);
  r.actions.resize(1, T);
  r.rewards.resize(1, T);
  auto rec = [&](int f, const auto& o) {
    r.imputed.col(f) = o.imputed.template cast<float>();
    r.received.col(f) = o.received;
    r.store_delta(f, o.delta);
    r.history.col(f) = Eigen::Map<const Eigen::Vector2d>(o.actions.data()).cast<float>();
  };
  rec(0, a.reset(g));
  for (int t = 0; t < T; ++t) {
    const float u = lans::random::uniform<float>(g, -1.f, 1.f);
    const auto s = a.step(Eigen::Matrix<double, 1, 1>(u));
    r.actions(0, t) = u;
    r.rewards(t) = static_cast<float>(s.reward);
    rec(t + 1, s.observation);
  }
  r.terminated = true;
  return r;
}
}  // namespace

TEST_CASE("sequence_replay: capacity in frames, oldest rollouts leave first") {
  amdp_t a(env_t(1000), lans::renewal::discrete_gamma::paper());
  lans::rng g(1);
  replay_t rep(100);
  rep.add(record(a, g, 39));  // 40 frames
  rep.add(record(a, g, 29));  // 30 frames
  CHECK(rep.frames() == 70);
  rep.add(record(a, g, 49));  // 50 frames: the first rollout must go
  CHECK(rep.frames() == 80);
  CHECK(rep.size() == 2);
  CHECK(rep.at(0).transitions() == 29);
  CHECK(rep.transitions() == 29 + 49);
}

TEST_CASE("sequence_replay: windows, padding, masks and prefixes are those of the recorded rollouts") {
  amdp_t a(env_t(1000), lans::renewal::discrete_gamma::paper());
  lans::rng g(2);
  replay_t rep(100000);
  rep.add(record(a, g, 20));
  rep.add(record(a, g, 70));
  replay_t::batch_type b;
  const int B = 64, L = 16;
  rep.sample(B, L, 0, g, b);
  CHECK(b.obs.length == L + 1);
  long padded = 0;
  std::vector<bool> real(static_cast<std::size_t>(b.obs.imputed.cols()), false);
  for (int k = 0; k < B; ++k) {
    // Locate the window by matching its first observation, then check every step against the rollout.
    bool found = false;
    for (std::size_t ri = 0; ri < rep.size() && !found; ++ri) {
      const auto& r = rep.at(ri);
      for (int s = 0; s < r.transitions() && !found; ++s) {
        const auto c0 = b.obs.column(0, k);
        if (r.imputed.col(s) != b.obs.imputed.col(c0) || r.actions(0, s) != b.actions(0, c0)) continue;
        found = true;
        for (int t = 0; t <= L; ++t) {
          const auto c = b.obs.column(t, k);
          const int f = s + t;
          if (f > r.transitions()) {
            CHECK(b.mask(c) == 0.f);
            CHECK(b.obs.imputed.col(c).isZero());
            ++padded;
            continue;
          }
          real[static_cast<std::size_t>(c)] = true;
          CHECK(b.obs.imputed.col(c) == r.imputed.col(f));
          CHECK((b.obs.delta.col(c) == r.delta.col(f).cast<int>()).all());
          CHECK(b.history.col(c) == r.history.col(f));
          const bool transition = f < r.transitions() && t < L;
          CHECK(b.mask(c) == (transition ? 1.f : 0.f));
          if (transition) {
            CHECK(b.rewards(c) == r.rewards(f));
            CHECK(b.terminated(c) == ((f == r.transitions() - 1) ? 1.f : 0.f));
          }
        }
        // The prefix is the observation before the window, so imputation recomputes consistently.
        if (s > 0)
          CHECK(b.obs.prefix_imputed.col(k) == r.imputed.col(s - 1));
        else
          CHECK(b.obs.prefix_imputed.col(k).isZero());
      }
    }
    CHECK(found);
  }
  CHECK(padded > 0);  // the 20-step rollout forces padding
  // Recorded frames are consistent with their prefixes (padding is not a frame).
  auto copy = b.obs;
  lans::recompute_imputation(copy);
  for (Eigen::Index c = 0; c < copy.imputed.cols(); ++c) {
    if (!real[static_cast<std::size_t>(c)]) continue;
    CHECK(copy.imputed.col(c) == b.obs.imputed.col(c));
    CHECK((copy.delta.col(c) == b.obs.delta.col(c)).all());
  }
}

TEST_CASE("sequence_replay: burn-in steps are not in the loss; save/load round-trips") {
  amdp_t a(env_t(1000), lans::renewal::discrete_gamma::paper());
  lans::rng g(3);
  replay_t rep(100000);
  rep.add(record(a, g, 200));
  replay_t::batch_type b;
  rep.sample(8, 10, 5, g, b);
  CHECK(b.obs.length == 16);
  for (int k = 0; k < 8; ++k) {
    float in_loss = 0;
    for (int t = 0; t < 16; ++t) in_loss += b.mask(b.obs.column(t, k));
    CHECK(in_loss <= 10.f);
  }
  const replay_t back = through_records(rep);
  CHECK(back.frames() == rep.frames());
  CHECK(back.at(0).imputed == rep.at(0).imputed);
  CHECK((back.at(0).received == rep.at(0).received).all());
  lans::rng g1(9), g2(9);
  replay_t::batch_type b1, b2;
  rep.sample(4, 8, 0, g1, b1);
  back.sample(4, 8, 0, g2, b2);
  CHECK(b1.obs.imputed == b2.obs.imputed);
  std::stringstream full;
  replay_t::write_rollout(full, rep.at(0), 0);
  std::stringstream truncated(full.str().substr(0, full.str().size() / 2));
  CHECK_THROWS_WITH_AS((void)replay_t::read_rollout(truncated, 0, "here"),
                       doctest::Contains("here: rollout 0: record ROLL is truncated"), lans::record_error);
}

TEST_CASE(
    "sequence_replay: windows carry their recordings; a stationary start's ages survive recomputation") {
  amdp_t a(env_t(1000), lans::renewal::discrete_gamma::paper(), {lans::episode_start::stationary});
  lans::rng g(9);
  replay_t rep(100000);
  for (int k = 0; k < 30; ++k) {
    auto r = record(a, g, 20);
    r.start = a.start_mode();
    rep.add(std::move(r));
  }
  replay_t::batch_type b;
  rep.sample(64, 6, 0, g, b);
  REQUIRE(b.sources.size() == 64);
  REQUIRE(b.window_start.size() == 64);
  const lans::sac::replay_window_history history(b, a);
  static_assert(lans::WindowHistory<decltype(history), float>);
  int from_start = 0, aged = 0, law_draws = 0;
  for (int w = 0; w < 64; ++w) {
    const int s = b.window_start[static_cast<std::size_t>(w)];
    CHECK(history.window_start(w) == s);
    CHECK(history.start(w) == lans::episode_start::stationary);
    // The history is the window's own recording: its first step agrees with the batch.
    for (int i = 0; i < 2; ++i) CHECK(history.delta(w, i, s) == b.obs.delta(i, b.obs.column(0, w)));
    CHECK(history.value(w, 0, s) == b.obs.imputed(0, b.obs.column(0, w)));
    // Before the episode: the target's interval law (the paper's: 2 … 5 steps).
    const int d = history.pre_episode_interval(w % 2, g);
    law_draws += d >= 2 && d <= 5;
    if (s == 0) {
      ++from_start;
      aged += (b.obs.delta.col(b.obs.column(0, w)) > 0).any();
    }
  }
  CHECK(from_start > 0);
  CHECK(aged > 0);
  CHECK(law_draws == 64);
  // Recomputing from the replay's prefixes reproduces every recorded step (padding past an episode's
  // end aside), frame-0 windows' ages included.
  auto copy = b.obs;
  lans::recompute_imputation(copy);
  int mismatches = 0;
  for (int w = 0; w < 64; ++w)
    for (int t = 0; t < 7 && b.window_start[static_cast<std::size_t>(w)] + t <= 20; ++t) {
      const auto c = b.obs.column(t, w);
      mismatches +=
          !(copy.delta.col(c) == b.obs.delta.col(c)).all() || copy.imputed.col(c) != b.obs.imputed.col(c);
    }
  CHECK(mismatches == 0);
  // The episode start survives save/load.
  CHECK(through_records(rep).at(0).start == lans::episode_start::stationary);
}

TEST_CASE("sequence_replay: rollouts keep their identities across evictions, save/load and restore") {
  amdp_t a(env_t(1000), lans::renewal::discrete_gamma::paper());
  lans::rng g(4);
  replay_t rep(100);
  rep.add(record(a, g, 39));
  rep.add(record(a, g, 29));
  rep.add(record(a, g, 49));  // evicts the first
  CHECK(rep.first_id() == 1);
  CHECK(rep.next_id() == 3);
  const replay_t back = through_records(rep);
  CHECK(back.first_id() == 1);
  CHECK(back.capacity() == 100);
  CHECK(back.at(1).rewards == rep.at(1).rewards);
  CHECK((back.at(0).delta == rep.at(0).delta).all());
  CHECK(back.at(1).terminated == rep.at(1).terminated);
  // A ROLL record is exactly its announced size, and carries its identity.
  std::stringstream one;
  const auto sum = replay_t::write_rollout(one, rep.at(0), 5);
  CHECK(one.str().size() == 16 + replay_t::rollout_record_size(rep.at(0)) + 8);
  std::uint64_t read_sum = 0;
  std::stringstream copy(one.str());
  CHECK(replay_t::read_rollout(copy, 5, "here", &read_sum).actions == rep.at(0).actions);
  CHECK(read_sum == sum);
  CHECK_THROWS_WITH_AS((void)replay_t::read_rollout(one, 6, "here"),
                       doctest::Contains("here: rollout 6: the record is rollout 5"), lans::record_error);
  // A ROLL record whose fields do not agree with its T, or hold a value no rollout has, is refused
  // naming the field (the payload rewritten with a valid checksum, as only a forger or a bug would).
  const auto forged = [&](auto&& edit) {
    std::istringstream is(one.str());
    const auto h = lans::read_record_header(is, "t");
    std::string p = lans::read_record_payload(is, h, "t");
    edit(p);
    std::stringstream out;
    lans::write_record(out, h.tag, h.version, p);
    try {
      (void)replay_t::read_rollout(out, 5, "here");
    } catch (const lans::record_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::int32_t longer = rep.at(0).transitions() + 1;
  CHECK(forged([&](std::string& p) {
          std::memcpy(p.data() + 8, &longer, 4);
        }).find("here: rollout 5: record ROLL: field imputed: shape mismatch") == 0);
  CHECK(forged([](std::string& p) { p[12] = 2; }).find("field terminated: holds 2, not a bool") !=
        std::string::npos);
  CHECK(forged([](std::string& p) { p[13] = 5; }).find("field start: holds 5, not a value of the enum") !=
        std::string::npos);
  // More frames than the capacity, as add() never leaves them, are refused.
  std::deque<replay_t::rollout_type> many{rep.at(0), rep.at(1), rep.at(0)};  // 30 + 50 + 30 frames
  replay_t small(100);
  CHECK_THROWS_WITH_AS(small.restore(0, many), doctest::Contains("do not fit a replay of capacity 100"),
                       lans::record_error);
  CHECK(small.size() == 0);
}
