#include "lans/nn/parallel.hpp"
#include "lans/sac/agent.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <tuple>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {
struct tiny : lans::sac::default_spec {
  struct actor_spec : lans::nn::actor_spec {
    static constexpr int embed = 8, gru_hidden = 8, mlp_hidden = 16;
  };
  struct critic_spec : lans::nn::critic_spec {
    static constexpr int embed = 8, gru_hidden = 8, mlp_hidden = 16;
  };
};

struct fixture {
  int in = 5, act = 2, B = 4, Lw = 9;
  Eigen::Index n = 36;
  lans::nn::matrix<float> obs, actions;
  Eigen::Array<float, 1, Eigen::Dynamic> rewards, terminated, mask;
  fixture() {
    lans::rng g(5);
    obs.resize(in, n);
    actions.resize(act, n);
    rewards.resize(1, n);
    terminated.setZero(1, n);
    mask.setOnes(1, n);
    for (Eigen::Index c = 0; c < n; ++c) {
      for (int r = 0; r < in; ++r) obs(r, c) = lans::random::uniform<float>(g, -1.f, 1.f);
      for (int r = 0; r < act; ++r) actions(r, c) = lans::random::uniform<float>(g, -1.f, 1.f);
      rewards(c) = obs(0, c) - 0.5f * actions(0, c);
    }
    mask.tail(B) = 0.f;  // the last step of each window has no successor
  }
};

// The agent's algorithm written out with the networks' ordinary forward() only. `sampled` is the
// update of the starting commit verbatim; `replayed` evaluates Q_t(o_t, ã_t, h_t) by L ordinary
// forwards, the t-th on the replayed actions with step t replaced by the sampled ones, and takes the
// actor's gradient at step t from dQ_t alone.
struct reference_sac {
  using actor_type = lans::nn::actor<float, tiny::actor_spec>;
  using critic_type = lans::nn::critic<float, tiny::critic_spec>;
  lans::sac::train_config cfg;
  actor_type actor;
  critic_type q1, q2, q1_target, q2_target;
  lans::nn::adam<float> actor_opt, q1_opt, q2_opt, alpha_opt;
  lans::nn::vector<float> log_alpha, d_log_alpha;
  double target_entropy;
  lans::nn::row_vector<float> y;

  static lans::nn::adam_config adam_cfg(const lans::sac::train_config& c) {
    return {c.lr, 0.9, 0.999, 1e-8, c.max_grad_norm};
  }
  reference_sac(int in_dim, int act_dim, std::uint64_t seed, const lans::sac::train_config& c)
      : cfg(c),
        actor(in_dim, act_dim, seed),
        q1(in_dim, act_dim, seed + 1),
        q2(in_dim, act_dim, seed + 2),
        q1_target(q1),
        q2_target(q2),
        actor_opt(actor, adam_cfg(c)),
        q1_opt(q1, adam_cfg(c)),
        q2_opt(q2, adam_cfg(c)),
        alpha_opt(1, lans::nn::adam_config{c.lr, 0.9, 0.999, 1e-8, 0.0}),
        log_alpha(lans::nn::vector<float>::Constant(1, static_cast<float>(std::log(c.initial_alpha)))),
        d_log_alpha(lans::nn::vector<float>::Zero(1)),
        target_entropy(-static_cast<double>(act_dim)) {}

  // Q_t(o_t, a_pi_t, h_t) with h_t from the replayed actions, step by step; with d, also writes
  // dL/d a_pi_t = (dQ_t/d a_pi_t) d_t into da.
  static void q_per_step(critic_type& q, const lans::nn::matrix<float>& obs,
                         const lans::nn::matrix<float>& actions, const lans::nn::matrix<float>& a_pi,
                         int batch, lans::nn::row_vector<float>& out,
                         const lans::nn::row_vector<float>* d = nullptr,
                         lans::nn::matrix<float>* da = nullptr) {
    const Eigen::Index n = obs.cols();
    out.resize(n);
    if (da != nullptr) da->resize(a_pi.rows(), n);
    for (Eigen::Index c0 = 0; c0 < n; c0 += batch) {
      lans::nn::matrix<float> a = actions;
      a.middleCols(c0, batch) = a_pi.middleCols(c0, batch);
      out.segment(c0, batch) = q.forward(obs, a, batch).segment(c0, batch);
      if (d == nullptr) continue;
      lans::nn::row_vector<float> dq = lans::nn::row_vector<float>::Zero(n);
      dq.segment(c0, batch) = d->segment(c0, batch);
      q.backward(dq, lans::nn::grad_mode::input);
      da->middleCols(c0, batch) = q.action_grad().middleCols(c0, batch);
    }
  }

  lans::sac::update_stats update(const lans::nn::matrix<float>& obs, const lans::nn::matrix<float>& actions,
                                 const Eigen::Array<float, 1, Eigen::Dynamic>& rewards,
                                 const Eigen::Array<float, 1, Eigen::Dynamic>& terminated,
                                 const Eigen::Array<float, 1, Eigen::Dynamic>& mask, int batch,
                                 lans::rng& g) {
    namespace nn = lans::nn;
    const bool replayed = cfg.critic_memory == lans::sac::critic_memory_mode::replayed;
    const Eigen::Index n = obs.cols();
    const double valid = std::max(1.0, static_cast<double>(mask.sum()));
    const float alpha = std::exp(log_alpha[0]);
    const auto gamma = static_cast<float>(cfg.gamma), rs = static_cast<float>(cfg.reward_scale);
    actor.forward(obs, batch, g);
    const nn::matrix<float>& a_pi = actor.action();
    const nn::row_vector<float>& logp = actor.log_prob();
    nn::row_vector<float> qt1, qt2;
    if (replayed) {
      q_per_step(q1_target, obs, actions, a_pi, batch, qt1);
      q_per_step(q2_target, obs, actions, a_pi, batch, qt2);
    } else {
      nn::parallel_invoke([&] { qt1 = q1_target.forward(obs, a_pi, batch); },
                          [&] { qt2 = q2_target.forward(obs, a_pi, batch); });
    }
    y.setZero(n);
    for (Eigen::Index c = 0; c + batch < n; ++c) {
      if (mask(c) == 0.f) continue;
      const Eigen::Index nx = c + batch;
      const float soft = std::min(qt1(nx), qt2(nx)) - alpha * logp(nx);
      y(c) = rs * rewards(c) + gamma * (1.f - terminated(c)) * soft;
    }
    double l1 = 0, l2 = 0;
    auto critic_step = [&](critic_type& q, nn::adam<float>& opt, double& loss) {
      const nn::row_vector<float>& qv = q.forward(obs, actions, batch);
      nn::row_vector<float> dq = (qv.array() - y.array()) * mask;
      loss = static_cast<double>(dq.squaredNorm()) / valid;
      dq *= static_cast<float>(2.0 / valid);
      q.zero_grad();
      q.backward(dq, nn::grad_mode::params);
      opt.step(q);
    };
    nn::parallel_invoke([&] { critic_step(q1, q1_opt, l1); }, [&] { critic_step(q2, q2_opt, l2); });
    nn::row_vector<float> qa1, qa2;
    if (replayed) {
      q_per_step(q1, obs, actions, a_pi, batch, qa1);
      q_per_step(q2, obs, actions, a_pi, batch, qa2);
    } else {
      nn::parallel_invoke([&] { qa1 = q1.forward(obs, a_pi, batch); },
                          [&] { qa2 = q2.forward(obs, a_pi, batch); });
    }
    nn::row_vector<float> d1 = nn::row_vector<float>::Zero(n), d2 = nn::row_vector<float>::Zero(n);
    double actor_loss = 0, logp_sum = 0;
    for (Eigen::Index c = 0; c < n; ++c) {
      if (mask(c) == 0.f) continue;
      const bool first = qa1(c) <= qa2(c);
      actor_loss += alpha * logp(c) - (first ? qa1(c) : qa2(c));
      logp_sum += logp(c);
      (first ? d1 : d2)(c) = static_cast<float>(-1.0 / valid);
    }
    nn::matrix<float> d_action;
    if (replayed) {
      nn::row_vector<float> unused;
      nn::matrix<float> da1, da2;
      q_per_step(q1, obs, actions, a_pi, batch, unused, &d1, &da1);
      q_per_step(q2, obs, actions, a_pi, batch, unused, &d2, &da2);
      d_action = da1 + da2;
    } else {
      nn::parallel_invoke([&] { q1.backward(d1, nn::grad_mode::input); },
                          [&] { q2.backward(d2, nn::grad_mode::input); });
      d_action = q1.action_grad() + q2.action_grad();
    }
    const nn::row_vector<float> d_logp = (mask * static_cast<float>(alpha / valid)).matrix();
    actor.zero_grad();
    actor.backward(d_action, d_logp);
    actor_opt.step(actor);
    d_log_alpha[0] = static_cast<float>(-(logp_sum / valid + target_entropy));
    alpha_opt.step(log_alpha, d_log_alpha);
    nn::polyak_update(q1_target, q1, static_cast<float>(cfg.tau));
    nn::polyak_update(q2_target, q2, static_cast<float>(cfg.tau));
    return {0.5 * (l1 + l2), actor_loss / valid, alpha, -logp_sum / valid};
  }
};

lans::sac::train_config config_with(lans::sac::critic_memory_mode m) {
  auto cfg = lans::sac::train_config::from_spec<tiny>();
  cfg.critic_memory = m;
  return cfg;
}
}  // namespace

TEST_CASE("agent: same seed, same updates; a fixed regression target is learnt") {
  fixture f;
  auto cfg = lans::sac::train_config::from_spec<tiny>();
  cfg.gamma = 0.0;  // targets are the scaled rewards: a plain regression the critics must fit
  cfg.lr = 3e-3;
  lans::sac::agent<tiny> a(lans::input_layout::flat(f.in, f.act), 3, cfg),
      b(lans::input_layout::flat(f.in, f.act), 3, cfg);
  lans::rng ga(1), gb(1);
  double first = 0, last = 0;
  for (int k = 0; k < 500; ++k) {
    const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, ga);
    const auto sb = b.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, gb);
    CHECK(sa.critic_loss == sb.critic_loss);
    CHECK(sa.actor_loss == sb.actor_loss);
    if (k == 0) first = sa.critic_loss;
    last = sa.critic_loss;
  }
  INFO("critic loss " << first << " -> " << last);
  CHECK(last < 0.1 * first);
  CHECK(a.actor().params() == b.actor().params());
}

TEST_CASE("agent: the target critics start as the critics and move a step tau towards them (Polyak)") {
  fixture f;
  const auto cfg = lans::sac::train_config::from_spec<tiny>();
  lans::sac::agent<tiny> a(lans::input_layout::flat(f.in, f.act), 3, cfg);
  CHECK(a.target_critic1().params() == a.critic1().params());
  CHECK(a.target_critic2().params() == a.critic2().params());
  CHECK(a.critic1().params() != a.critic2().params());  // seeded 4 and 5
  const lans::nn::vector<float> q1 = a.critic1().params(), q2 = a.critic2().params();
  lans::rng g(6);
  (void)a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, g);
  const auto tau = static_cast<float>(cfg.tau);
  const lans::nn::vector<float> want1 = (1 - tau) * q1 + tau * a.critic1().params(),
                                want2 = (1 - tau) * q2 + tau * a.critic2().params();
  // One float rounding per coordinate apart at most (polyak_update may order the terms otherwise).
  CHECK((a.target_critic1().params() - want1).cwiseAbs().maxCoeff() <=
        1e-6f * (1 + want1.cwiseAbs().maxCoeff()));
  CHECK((a.target_critic2().params() - want2).cwiseAbs().maxCoeff() <=
        1e-6f * (1 + want2.cwiseAbs().maxCoeff()));
  CHECK(a.target_critic1().params() != a.critic1().params());
}

TEST_CASE("agent: masked columns do not influence the update") {
  fixture f;
  const auto cfg = lans::sac::train_config::from_spec<tiny>();
  lans::sac::agent<tiny> a(lans::input_layout::flat(f.in, f.act), 3, cfg),
      b(lans::input_layout::flat(f.in, f.act), 3, cfg);
  auto rewards2 = f.rewards;
  rewards2.tail(f.B) = 1000.f;  // only masked columns change
  lans::rng ga(2), gb(2);
  const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, ga);
  const auto sb = b.update(f.obs, f.actions, rewards2, f.terminated, f.mask, f.B, gb);
  CHECK(sa.critic_loss == sb.critic_loss);
  CHECK(a.critic1().params() == b.critic1().params());
}

TEST_CASE("agent: termination stops bootstrapping, truncation does not") {
  fixture f;
  auto cfg = lans::sac::train_config::from_spec<tiny>();
  lans::sac::agent<tiny> a(lans::input_layout::flat(f.in, f.act), 3, cfg),
      b(lans::input_layout::flat(f.in, f.act), 3, cfg);
  auto term = f.terminated;
  term.setOnes();
  lans::rng ga(4), gb(4);
  const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, ga);
  const auto sb = b.update(f.obs, f.actions, f.rewards, term, f.mask, f.B, gb);
  CHECK(sa.critic_loss != sb.critic_loss);
}

TEST_CASE("agent: save/load continues bit for bit") {
  fixture f;
  const auto cfg = lans::sac::train_config::from_spec<tiny>();
  lans::sac::agent<tiny> a(lans::input_layout::flat(f.in, f.act), 3, cfg);
  lans::rng g(6);
  for (int k = 0; k < 5; ++k) a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, g);
  std::stringstream ss;
  a.save(ss);
  lans::sac::agent<tiny> b(lans::input_layout::flat(f.in, f.act), 99, cfg);
  b.load(ss);
  lans::rng g2 = g;
  const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, g);
  const auto sb = b.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, g2);
  CHECK(sa.critic_loss == sb.critic_loss);
  CHECK(sa.alpha == sb.alpha);
  CHECK(a.actor().params() == b.actor().params());
  std::stringstream bad(ss.str().substr(0, 10));
  CHECK_THROWS(b.load(bad));
}

TEST_CASE("agent: critic_memory = sampled is the starting commit's update, bit for bit") {
  fixture f;
  const auto cfg = config_with(lans::sac::critic_memory_mode::sampled);
  lans::sac::agent<tiny> a(lans::input_layout::flat(f.in, f.act), 3, cfg);
  reference_sac r(f.in, f.act, 3, cfg);
  lans::rng ga(7), gr(7);
  for (int k = 0; k < 8; ++k) {
    const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, ga);
    const auto sr = r.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, gr);
    CAPTURE(k);
    CHECK(sa.critic_loss == sr.critic_loss);
    CHECK(sa.actor_loss == sr.actor_loss);
    CHECK(sa.alpha == sr.alpha);
    CHECK(sa.entropy == sr.entropy);
  }
  CHECK(a.actor().params() == r.actor.params());
  CHECK(a.critic1().params() == r.q1.params());
}

TEST_CASE("agent: critic_memory = replayed evaluates Q_t from the replayed state, step by step") {
  fixture f;
  const auto cfg = config_with(lans::sac::critic_memory_mode::replayed);
  lans::sac::agent<tiny> a(lans::input_layout::flat(f.in, f.act), 3, cfg);
  reference_sac r(f.in, f.act, 3, cfg);
  lans::rng ga(8), gr(8);
  // The branch and the step-by-step forwards agree to the last bit on the builds tested (see
  // test_critic); a relative 1e-5 after several Adam steps admits a few ulps of difference per pass.
  auto close = [](double x, double y) { return std::abs(x - y) <= 1e-5 * (1.0 + std::abs(y)); };
  for (int k = 0; k < 8; ++k) {
    const auto sa = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, ga);
    const auto sr = r.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, gr);
    CAPTURE(k);
    CHECK(close(sa.critic_loss, sr.critic_loss));
    CHECK(close(sa.actor_loss, sr.actor_loss));
    CHECK(close(sa.alpha, sr.alpha));
    CHECK(close(sa.entropy, sr.entropy));
  }
  CHECK((a.actor().params() - r.actor.params()).cwiseAbs().maxCoeff() <= 1e-5f);
  CHECK((a.critic1().params() - r.q1.params()).cwiseAbs().maxCoeff() <= 1e-5f);
  // The two options are different algorithms: after the first step the critics have moved, and the
  // sampled window's states differ from the replayed ones.
  lans::sac::agent<tiny> s(lans::input_layout::flat(f.in, f.act), 3,
                           config_with(lans::sac::critic_memory_mode::sampled));
  lans::sac::agent<tiny> p(lans::input_layout::flat(f.in, f.act), 3, cfg);
  lans::rng gs(9), gp(9);
  s.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, gs);
  p.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, gp);
  CHECK(s.actor().params() != p.actor().params());
}

TEST_CASE("agent: critic_memory parses, prints and rejects unknown values") {
  using lans::sac::critic_memory_mode;
  CHECK(lans::sac::train_config{}.critic_memory == critic_memory_mode::replayed);
  CHECK(lans::sac::parse_critic_memory("sampled") == critic_memory_mode::sampled);
  CHECK(lans::sac::parse_critic_memory(" replayed\r") == critic_memory_mode::replayed);
  CHECK(lans::sac::to_string(critic_memory_mode::sampled) == "sampled");
  auto c = lans::sac::train_config::from_spec<tiny>();
  c.set("critic_memory", "sampled");
  CHECK(c.critic_memory == critic_memory_mode::sampled);
  CHECK(c.to_string().find("critic_memory = sampled\n") != std::string::npos);
  CHECK_THROWS_WITH_AS(c.set("critic_memory", "lived"),
                       doctest::Contains("critic_memory = \"lived\" is unknown; known: replayed, sampled"),
                       std::invalid_argument);
  CHECK(c.critic_memory == critic_memory_mode::sampled);  // a failed set leaves the configuration unchanged
}

#ifdef _OPENMP
TEST_CASE("agent: updates do not depend on the number of OpenMP threads, in both critic_memory modes") {
  fixture f;
  for (const auto m : {lans::sac::critic_memory_mode::replayed, lans::sac::critic_memory_mode::sampled}) {
    auto run = [&](int threads) {
      // As every training binary runs (lans-train): OpenMP threads for lans's own split, Eigen's products
      // on one thread. Eigen's threaded product blocks by other depths, which on a 48 KiB L1 changed the
      // sums between one and two threads (the Zen 5 machine of 2026-12-18).
      lans::nn::use_network_level_threading(threads);
      lans::sac::agent<tiny> a(lans::input_layout::flat(f.in, f.act), 3, config_with(m));
      lans::rng g(10);
      lans::sac::update_stats s;
      for (int k = 0; k < 4; ++k) s = a.update(f.obs, f.actions, f.rewards, f.terminated, f.mask, f.B, g);
      return std::make_tuple(s.critic_loss, s.actor_loss, lans::nn::vector<float>(a.actor().params()),
                             lans::nn::vector<float>(a.critic1().params()));
    };
    const auto one = run(1);
    const auto two = run(2);
    CAPTURE(lans::sac::to_string(m));
    CHECK(std::get<0>(one) == std::get<0>(two));
    CHECK(std::get<1>(one) == std::get<1>(two));
    CHECK(std::get<2>(one) == std::get<2>(two));
    CHECK(std::get<3>(one) == std::get<3>(two));
  }
}
#endif
