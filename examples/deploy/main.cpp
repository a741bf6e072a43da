// A trained policy on a plant whose sensors deliver timestamped readings at their own rates, with real
// threads and real clocks (issue 18, docs/deploy.md). One thread steps the plant (lans::point_mass) in
// real time; three sensor threads sample its state and publish a channel each: the position at 100 Hz,
// the velocity at 30 Hz and the goal at 5 Hz, from a camera that is blind for 2 s of every 10; the
// control loop ticks at 50 Hz with sleep_until. The program
//   (a) logs the readings to CSV while random actions drive the plant,
//   (b) fits every channel's renewal law from that log (lans::renewal::fit) and prints its rate and ω
//       with their intervals beside the rates the threads were asked for,
//   (c) trains LANS on the fitted AMDP (or loads --run DIR) and runs the policy live through
//       lans::deploy::stream_observer and controller, printing the live return beside the same policy's
//       return in simulation on the fitted AMDP, the late, collapsed and stale readings, and the
//       latency of tick + act.
//
//   deploy                 # ~2 minutes: 20 s of log, about a minute of training, 10 live episodes (20 s)
//   deploy --quick         # a smoke run of about 15 s (the ctest)
//   deploy --run DIR       # a policy saved by an earlier `deploy --save DIR`
//
// Exit status: 0; 1 when the live run refused a reading; 2 for bad options; 3 for any other error.
#include <CLI/CLI.hpp>

#include <lans/lans.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

// The point mass seen by three sensors: the plant and the flat state [x, v, g] of lans::point_mass, its
// channels split so that position, velocity and goal each come from their own sensor.
struct sensed_point_mass : lans::point_mass<double> {
  using space_type = lans::signaled_space<1, 1, 1>;
  using point_mass::point_mass;
};

using amdp_t = lans::async_env<sensed_point_mass, lans::renewal::any_process>;
using spec_t = lans::sac::small_spec;
using actor_t = lans::sac::agent<spec_t>::actor_type;
using controller_t = lans::deploy::controller<amdp_t, actor_t>;
using observer_t = lans::deploy::stream_observer<amdp_t::space_type, amdp_t::action_dim, amdp_t::history>;
constexpr int n_channels = amdp_t::n_channels;
constexpr int episode_steps = 100;              // the point mass's episode
constexpr std::int64_t period_ns = 20'000'000;  // control at 50 Hz
// The plant steps this long after each tick: the time the controller has to deliver its action.
constexpr std::int64_t plant_lag_ns = 2'000'000;

// What each sensor thread is asked for.
struct sensor_spec {
  const char* name;
  double hz;
  std::int64_t phase_ns;  // first sample after the session's start
  bool blind_spells;      // silent for dropout_len_s of every dropout_cycle_s
};
constexpr std::array<sensor_spec, n_channels> sensors{{
    {"x", 100.0, 1'300'000, false},
    {"v", 30.0, 4'100'000, false},
    {"goal", 5.0, 7'900'000, true},
}};
constexpr double dropout_cycle_s = 10.0, dropout_from_s = 4.0, dropout_len_s = 2.0;

bool blind_at(std::int64_t t_ns) {
  const double s = std::fmod(static_cast<double>(t_ns) * 1e-9, dropout_cycle_s);
  return s >= dropout_from_s && s < dropout_from_s + dropout_len_s;
}

// The share of [0, seconds) a sensor with blind spells is blind.
double blind_share(double seconds) {
  const double cycles = std::floor(seconds / dropout_cycle_s), rest = seconds - cycles * dropout_cycle_s;
  const double blind = cycles * dropout_len_s + std::clamp(rest - dropout_from_s, 0.0, dropout_len_s);
  return blind / seconds;
}

// λ the threads are asked for over `seconds`: the fraction of control steps that hold a reading.
double requested_rate(const sensor_spec& s, double seconds) {
  const double per_step = std::min(1.0, s.hz * 1e-9 * static_cast<double>(period_ns));
  return per_step * (s.blind_spells ? 1.0 - blind_share(seconds) : 1.0);
}

// The newest command of the control thread for the plant, a seqlock: posting never waits (the control
// thread's path), reading retries while a post is under way (the plant's side).
class command_slot {
 public:
  struct command {
    std::int64_t tick = -1;  // the tick that posted it
    int episode = -1;        // a new episode id asks for a reset
    double action = 0.0;
  };
  void post(const command& c) noexcept {
    const std::uint64_t v = version_.load(std::memory_order_relaxed);
    version_.store(v + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    tick_.store(c.tick, std::memory_order_relaxed);
    episode_.store(c.episode, std::memory_order_relaxed);
    action_.store(c.action, std::memory_order_relaxed);
    version_.store(v + 2, std::memory_order_release);
  }
  [[nodiscard]] command read() const noexcept {
    for (;;) {
      const std::uint64_t v = version_.load(std::memory_order_acquire);
      if (v % 2 == 1) continue;
      const command c{tick_.load(std::memory_order_relaxed), episode_.load(std::memory_order_relaxed),
                      action_.load(std::memory_order_relaxed)};
      std::atomic_thread_fence(std::memory_order_acquire);
      if (version_.load(std::memory_order_relaxed) == v) return c;
    }
  }

 private:
  std::atomic<std::uint64_t> version_{0};
  std::atomic<std::int64_t> tick_{-1};
  std::atomic<int> episode_{-1};
  std::atomic<double> action_{0.0};
};

// One reading as the sensor took it (stamp in ns since the session's start).
struct reading {
  std::int64_t t;
  double value;
  bool stale;  // taken after a tick but before the plant's step: it shows the state of the step before
};

// One phase of the rig: the plant thread, the sensor threads and the control thread, sharing a clock.
class rig {
 public:
  rig(int ticks, int episodes, std::uint64_t seed, observer_t* observer)
      : ticks_(ticks),
        returns_(static_cast<std::size_t>(episodes), 0.0),
        plant_steps_(static_cast<std::size_t>(episodes), 0),
        observer_(observer),
        plant_rng_(seed) {
    // Sized for the phase up front: a sensor thread does not allocate while it runs.
    const double seconds = (ticks + 2) * 1e-9 * static_cast<double>(period_ns);
    for (int i = 0; i < n_channels; ++i)
      log_[static_cast<std::size_t>(i)].reserve(static_cast<std::size_t>(seconds * sensors[i].hz * 1.5) + 16);
    state_ = plant_.reset(plant_rng_);
  }

  // Runs the phase: `control(j, t_ns)` is called by the control thread at tick j, at t_ns = (j+1)·Δ
  // after the start, and posts the plant's command through `post`.
  template <class Control>
  void run(Control&& control) {
    start_ = clock_type::now() + std::chrono::milliseconds(50);  // every thread is up by then
    std::thread plant([&] { plant_loop(); });
    std::vector<std::thread> sens;
    for (int i = 0; i < n_channels; ++i) sens.emplace_back([this, i] { sensor_loop(i); });
    std::thread ctl([&] {
      for (int j = 0; j < ticks_; ++j) {
        const std::int64_t t = static_cast<std::int64_t>(j + 1) * period_ns;
        std::this_thread::sleep_until(start_ + std::chrono::nanoseconds(t));
        control(j, t);
      }
      stop_.store(true, std::memory_order_release);
    });
    ctl.join();
    plant.join();
    for (auto& s : sens) s.join();
  }

  void post(const command_slot::command& c) noexcept { cmd_.post(c); }
  [[nodiscard]] clock_type::time_point start() const noexcept { return start_; }
  [[nodiscard]] std::int64_t now_ns() const noexcept {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(clock_type::now() - start_).count();
  }
  [[nodiscard]] const std::array<std::vector<reading>, n_channels>& log() const noexcept { return log_; }
  [[nodiscard]] const std::vector<double>& returns() const noexcept { return returns_; }
  [[nodiscard]] const std::vector<int>& plant_steps() const noexcept { return plant_steps_; }
  [[nodiscard]] long held_actions() const noexcept { return held_; }
  [[nodiscard]] long late_commands() const noexcept { return late_; }
  [[nodiscard]] std::uint64_t refused(int i) const noexcept {
    return refused_[static_cast<std::size_t>(i)].load(std::memory_order_relaxed);
  }

 private:
  // The plant at slot j (Δ·(j+1) + lag): applies the newest command: a reset when it opens a new
  // episode, else its action, or the last action again when no command came since (zero-order hold).
  void plant_loop() {
    std::int64_t applied = -1;
    int episode = -1;
    double held = 0.0;
    for (std::int64_t j = 0; !stop_.load(std::memory_order_acquire); ++j) {
      std::this_thread::sleep_until(start_ + std::chrono::nanoseconds((j + 1) * period_ns + plant_lag_ns));
      if (stop_.load(std::memory_order_acquire)) return;
      const auto c = cmd_.read();
      if (c.episode != episode) {
        episode = c.episode;
        applied = c.tick;
        held = 0.0;
        if (c.tick != j) ++late_;
        const auto s = plant_.reset(plant_rng_);
        publish(s, j);
        continue;
      }
      if (episode < 0) {
        publish(state_, j);
        continue;
      }
      if (c.tick > applied) {
        held = c.action;
        applied = c.tick;
        if (c.tick != j) ++late_;
      } else {
        ++held_;
      }
      const auto r = plant_.step(sensed_point_mass::action_type::Constant(held));
      if (episode < static_cast<int>(returns_.size())) {
        returns_[static_cast<std::size_t>(episode)] += static_cast<double>(r.reward);
        ++plant_steps_[static_cast<std::size_t>(episode)];
      }
      publish(r.state, j);
    }
  }

  void publish(const sensed_point_mass::state_type& s, std::int64_t slot) {
    const std::lock_guard<std::mutex> lock(state_mutex_);
    state_ = s;
    slot_ = slot;
  }

  // Sensor i samples the plant at its own period from its phase: the stamp is the clock when it woke,
  // so the machine's scheduling jitter is in the data.
  void sensor_loop(int i) {
    const auto& spec = sensors[static_cast<std::size_t>(i)];
    const auto period = static_cast<std::int64_t>(std::llround(1e9 / spec.hz));
    for (std::int64_t n = 0;; ++n) {
      std::this_thread::sleep_until(start_ + std::chrono::nanoseconds(spec.phase_ns + n * period));
      if (stop_.load(std::memory_order_acquire)) return;
      const std::int64_t t = now_ns();
      if (spec.blind_spells && blind_at(t)) continue;
      double value = 0.0;
      std::int64_t slot = 0;
      {
        const std::lock_guard<std::mutex> lock(state_mutex_);
        value = state_[i];
        slot = slot_;
      }
      // The tick closing (jΔ, (j+1)Δ] shows the state after plant slot j − 1, which ran at jΔ + lag;
      // a reading taken before that slot shows the state of the step before.
      const std::int64_t j = (t + period_ns - 1) / period_ns - 1;
      const bool stale = slot < j - 1;
      if (observer_ != nullptr &&
          observer_->push(i, t, std::span<const double>(&value, 1)) != lans::deploy::push_status::accepted)
        refused_[static_cast<std::size_t>(i)].fetch_add(1, std::memory_order_relaxed);
      log_[static_cast<std::size_t>(i)].push_back({t, value, stale});
    }
  }

  int ticks_;
  std::vector<double> returns_;
  std::vector<int> plant_steps_;
  observer_t* observer_;
  std::array<std::vector<reading>, n_channels> log_;
  lans::rng plant_rng_;
  sensed_point_mass plant_{1 << 30};  // episodes are the control loop's; the plant never truncates
  clock_type::time_point start_;
  command_slot cmd_;
  std::atomic<bool> stop_{false};
  std::mutex state_mutex_;
  sensed_point_mass::state_type state_;
  std::int64_t slot_ = -1;
  long held_ = 0, late_ = 0;  // plant thread only; read after join
  std::array<std::atomic<std::uint64_t>, n_channels> refused_{};
};

// p-quantile (nearest rank) of `v`, which it sorts.
double quantile(std::vector<std::int64_t>& v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return static_cast<double>(v[std::min(v.size(), std::max<std::size_t>(k, 1)) - 1]);
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}

double stddev_of(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

std::string short_spec(const std::string& s) { return s.size() <= 34 ? s : s.substr(0, 31) + "..."; }

struct options {
  double measure_s = 20;
  int episodes = 10;
  int sim_episodes = 100;
  int rollouts = 60;  // small_spec's schedule: the point mass learns in about a minute
  int grad_steps = 50;
  std::string run, save, out = "deploy-out";
  std::uint64_t seed = 1;
  bool quick = false;
};

// (a) The measurement: random actions, episodes of 100 steps, every reading logged; returns the CSV.
fs::path measure(const options& o) {
  const int ticks = static_cast<int>(std::llround(o.measure_s * 1e9 / static_cast<double>(period_ns)));
  rig r(ticks, ticks / (episode_steps + 1) + 1, o.seed, nullptr);
  lans::rng g(o.seed + 1);
  std::printf("(a) measuring for %.0f s: the plant stepped every %lld ms, %lld ms after each tick; sensors\n",
              o.measure_s, static_cast<long long>(period_ns / 1'000'000),
              static_cast<long long>(plant_lag_ns / 1'000'000));
  for (const auto& s : sensors)
    if (s.blind_spells) {
      std::printf("    %-5s %5.0f Hz, blind from %.0f s to %.0f s of every %.0f s\n", s.name, s.hz,
                  dropout_from_s, dropout_from_s + dropout_len_s, dropout_cycle_s);
    } else {
      std::printf("    %-5s %5.0f Hz\n", s.name, s.hz);
    }
  std::fflush(stdout);
  r.run([&](int j, std::int64_t) {
    const int pos = j % (episode_steps + 1);
    r.post({j, j / (episode_steps + 1), pos == 0 ? 0.0 : lans::random::uniform(g, -1.0, 1.0)});
  });
  struct row {
    std::int64_t t;
    int channel;
    double value;
  };
  std::vector<row> rows;
  for (int i = 0; i < n_channels; ++i)
    for (const auto& x : r.log()[static_cast<std::size_t>(i)]) rows.push_back({x.t, i, x.value});
  std::stable_sort(rows.begin(), rows.end(), [](const row& a, const row& b) { return a.t < b.t; });
  fs::create_directories(o.out);
  const fs::path csv = fs::path(o.out) / "sensors.csv";
  std::ofstream f(csv);
  f << "channel,timestamp_ns,value\n";
  char b[64];
  for (const auto& x : rows) {
    std::snprintf(b, sizeof b, ",%lld,%.17g\n", static_cast<long long>(x.t), x.value);
    f << sensors[static_cast<std::size_t>(x.channel)].name << b;
  }
  f.close();
  if (!f) throw std::runtime_error("cannot write " + csv.string());
  std::printf("    wrote %s: %zu readings\n", csv.string().c_str(), rows.size());
  return csv;
}

// (b) The laws of the log (`seconds` long), one process per channel, and the AMDP they make.
amdp_t fit_laws(const fs::path& csv, double seconds) {
  namespace r = lans::renewal;
  const r::sensor_log log = r::read_csv(csv.string());
  const std::int64_t start = r::default_start_ns(log, period_ns);
  std::printf("\n(b) renewal laws fitted from %s (period %s s):\n", csv.string().c_str(),
              r::format_seconds(period_ns).c_str());
  std::printf("    %-5s %4s %8s %9s %9s %-28s %8s %-8s %s\n", "chan", "Hz", "readings", "collapsed",
              "requested", "fitted lambda [95% CI]", "lag-1 r", "renewal", "law (lowest AIC)");
  std::vector<lans::renewal::any_process> laws;
  std::vector<r::rate_estimate> rates;
  double requested_omega = 0;
  for (int i = 0; i < n_channels; ++i) {
    const auto& s = sensors[static_cast<std::size_t>(i)];
    const int c = log.find(s.name);
    if (c < 0) throw std::runtime_error(std::string("the log has no reading of ") + s.name);
    const auto steps = r::to_steps(log.times_ns(c), {period_ns, start});
    if (steps.intervals.size() < 2)
      throw std::runtime_error(std::string("channel ") + s.name +
                               " was read at fewer than 3 steps: measure longer");
    const auto f = r::fit(steps.intervals);
    const std::string spec = r::to_spec(f);
    laws.push_back(r::from_string(spec));
    rates.push_back(f.rate);
    requested_omega += requested_rate(s, seconds) / n_channels;
    char ci[40];
    std::snprintf(ci, sizeof ci, "%.4f [%.4f, %.4f]", f.rate.value, f.rate.low, f.rate.high);
    std::printf("    %-5s %4.0f %8zu %9zu %9.4f %-28s %+8.3f %-8s %s\n", s.name, s.hz, steps.readings,
                steps.collapsed, requested_rate(s, seconds), ci, f.renewal.lag1,
                !f.renewal.available ? "n/a"
                : f.renewal.flagged  ? "flagged"
                                     : "ok",
                short_spec(spec).c_str());
  }
  const auto w = r::omega_of(rates);
  std::printf("    omega: requested %.4f, fitted %.4f [%.4f, %.4f]\n", requested_omega, w.value, w.low,
              w.high);
  std::printf(
      "    (requested: the share of steps the thread's rate and blind spells give; renewal flagged:\n"
      "    |lag-1 r| > 3 SE, the intervals are not independent, as a periodic sensor's are)\n");
  // A stream cannot show a reading from before its start: the fitted AMDP starts its episodes
  // stationary (a channel may be unread at o_0), as the observer after a reset does (docs/deploy.md).
  const std::array<lans::renewal::any_process, n_channels> per_channel{laws[0], laws[1], laws[2]};
  return amdp_t(sensed_point_mass(episode_steps), per_channel,
                lans::async_options{lans::episode_start::stationary});
}

// (c) The live run: the policy through the observer and the controller, episodes of 100 acting ticks
// each preceded by a reset tick.
int run_live(const options& o, controller_t& ctrl, const amdp_t& amdp) {
  observer_t obs;
  const int ticks = 1 + (episode_steps + 1) * o.episodes;
  rig r(ticks, o.episodes, o.seed + 2, &obs);
  std::vector<std::int64_t> latency, wake;
  latency.reserve(static_cast<std::size_t>(ticks));
  wake.reserve(static_cast<std::size_t>(ticks));
  std::printf("    live: %d episodes (%d ticks, %.1f s) through stream_observer and controller\n", o.episodes,
              ticks, ticks * 1e-9 * static_cast<double>(period_ns));
  std::fflush(stdout);
  int tick_errors = 0;
  r.run([&](int j, std::int64_t t) {
    const auto woke = clock_type::now();
    const int pos = j % (episode_steps + 1), episode = j / (episode_steps + 1);
    try {
      if (pos == 0) {
        // o_100 of the episode before closes here (not acted on, as in evaluate); the next one starts.
        obs.tick(t);
        r.post({j, episode, 0.0});  // after the last episode too: the plant then stops stepping
        obs.reset();
        ctrl.reset();
      } else {
        const auto& ob = obs.tick(t);
        const auto u = ctrl.act(ob);
        obs.record_action(u);
        const auto done = clock_type::now();
        r.post({j, episode, u[0]});
        latency.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(done - woke).count());
      }
    } catch (const std::invalid_argument&) {
      ++tick_errors;  // a tick not after the previous one: cannot happen on this clock, but is counted
    }
    wake.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(woke - r.start()).count() - t);
  });

  lans::rng g(o.seed + 3);
  amdp_t sim = amdp;
  const lans::encoded_policy policy(ctrl.actor(), ctrl.encoding());
  const auto res = lans::evaluate(policy, sim, o.sim_episodes, episode_steps, g);
  const auto& live = r.returns();
  const auto [min_steps, max_steps] = std::minmax_element(r.plant_steps().begin(), r.plant_steps().end());
  const double live_se = stddev_of(live) / std::sqrt(static_cast<double>(live.size()));
  std::printf(
      "    return: live %.2f (stderr %.2f, %d episodes); simulated on the fitted AMDP %.2f (stderr %.2f, %d "
      "episodes)\n",
      mean_of(live), live_se, o.episodes, res.mean, res.stderr_mean, res.episodes);
  std::printf("    live returns by episode:");
  for (std::size_t e = 0; e < live.size() && e < 20; ++e) std::printf(" %.1f", live[e]);
  std::printf("%s\n", live.size() > 20 ? " ..." : "");
  std::printf(
      "    plant: %d-%d steps per episode, %ld actions held (no new command by the plant's step), %ld "
      "commands late\n",
      *min_steps, *max_steps, r.held_actions(), r.late_commands());
  std::printf("    %-5s %8s %6s %9s %5s %13s %11s %7s\n", "chan", "accepted", "reads", "collapsed", "late",
              "stale (shown)", "overwritten", "refused");
  long refused = 0;
  for (int i = 0; i < n_channels; ++i) {
    const auto c = obs.counters(i);
    const auto& log = r.log()[static_cast<std::size_t>(i)];
    // A step shows its channel's latest reading; a stale one before it in the step is collapsed.
    std::size_t stale = 0, shown = 0;
    for (std::size_t k = 0; k < log.size(); ++k) {
      stale += log[k].stale ? 1 : 0;
      const bool last_of_step = k + 1 == log.size() || (log[k + 1].t + period_ns - 1) / period_ns !=
                                                           (log[k].t + period_ns - 1) / period_ns;
      shown += log[k].stale && last_of_step ? 1 : 0;
    }
    char st[32];
    std::snprintf(st, sizeof st, "%zu (%zu)", stale, shown);
    refused += static_cast<long>(r.refused(i));
    std::printf("    %-5s %8llu %6llu %9llu %5llu %13s %11llu %7llu\n",
                sensors[static_cast<std::size_t>(i)].name, static_cast<unsigned long long>(c.accepted),
                static_cast<unsigned long long>(c.reads), static_cast<unsigned long long>(c.collapsed),
                static_cast<unsigned long long>(c.late), st, static_cast<unsigned long long>(c.overwritten),
                static_cast<unsigned long long>(r.refused(i)));
  }
  std::printf(
      "    (stale: taken after a tick but before the plant's step, so showing the step before; shown: the\n"
      "    latest of its step, so the observation's)\n");
  const std::size_t acted = latency.size();
  std::printf(
      "    tick + act: p50 %.1f us, p99 %.1f us, max %.1f us over %zu ticks; control wake-up delay: p50 %.0f "
      "us, p99 %.0f us\n",
      quantile(latency, 0.5) * 1e-3, quantile(latency, 0.99) * 1e-3, quantile(latency, 1.0) * 1e-3, acted,
      quantile(wake, 0.5) * 1e-3, quantile(wake, 0.99) * 1e-3);
  return refused == 0 && tick_errors == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  lans::nn::use_network_level_threading(std::getenv("OMP_NUM_THREADS") != nullptr ? 0 : 2);
  CLI::App app{"lans deploy example: sensor threads, a log, fitted laws, a policy run live"};
  options o;
  app.add_option("--measure", o.measure_s, "seconds of sensor log to fit the laws from");
  app.add_option("--episodes", o.episodes, "live episodes (2 s each)");
  app.add_option("--sim-episodes", o.sim_episodes, "episodes of the simulated evaluation");
  app.add_option("--rollouts", o.rollouts, "training rollouts on the fitted AMDP");
  app.add_option("--grad-steps", o.grad_steps, "gradient steps per rollout");
  app.add_option("--run", o.run, "use the policy saved by an earlier --save DIR instead of training");
  app.add_option("--save", o.save, "save the trained policy (a checkpoint directory) for --run");
  app.add_option("--out", o.out, "directory of the sensor log (sensors.csv, replaced)");
  app.add_option("--seed", o.seed, "seed of the actions, the plant's resets and training");
  app.add_flag("--quick", o.quick,
               "a smoke run: 8 s of log, 3 rollouts x 5 gradient steps, 2 live episodes (unless given)");
  CLI11_PARSE(app, argc, argv);
  if (o.quick) {
    // The smoke run's budget, for what the command line leaves unset.
    if (app.count("--measure") == 0) o.measure_s = 8;
    if (app.count("--episodes") == 0) o.episodes = 2;
    if (app.count("--sim-episodes") == 0) o.sim_episodes = 20;
    if (app.count("--rollouts") == 0) o.rollouts = 3;
    if (app.count("--grad-steps") == 0) o.grad_steps = 5;
  }
  if (o.measure_s < 1 || o.episodes < 1 || o.sim_episodes < 1 || o.rollouts < 1 || o.grad_steps < 0) {
    std::fprintf(
        stderr,
        "deploy: --measure must be at least 1 s, --episodes, --sim-episodes, --rollouts at least 1\n");
    return 2;
  }
  if (!o.save.empty() && fs::exists(o.save) && !fs::is_empty(o.save)) {
    std::fprintf(stderr, "deploy: --save %s exists and is not empty; refusing to overwrite it\n",
                 o.save.c_str());
    return 2;
  }
  try {
    std::printf("lans deploy example: a point mass, control at 50 Hz, three sensor threads, real clocks\n\n");
    const fs::path csv = measure(o);
    amdp_t amdp = fit_laws(csv, o.measure_s);
    std::printf("\n(c) ");
    controller_t ctrl = [&] {
      if (!o.run.empty()) {
        const fs::path dir =
            fs::exists(fs::path(o.run) / "checkpoint") ? fs::path(o.run) / "checkpoint" : fs::path(o.run);
        std::printf("policy loaded from %s\n", dir.string().c_str());
        return controller_t::from_run<spec_t>(dir, amdp);
      }
      auto cfg = lans::sac::train_config::from_spec<spec_t>();
      cfg.rollouts = o.rollouts;
      cfg.grad_steps_per_rollout = o.grad_steps;
      std::printf("training LANS on the fitted AMDP (omega %.4f): %d rollouts x %d gradient steps ... ",
                  amdp.omega(), o.rollouts, o.grad_steps);
      std::fflush(stdout);
      const auto t0 = clock_type::now();
      lans::sac::trainer<amdp_t, lans::any_noise, spec_t> tr(
          amdp, amdp, lans::make_noise(lans::noise_config{}), cfg, o.seed);
      double last = std::nan("");
      while (!tr.done())
        for (const auto& e : tr.run_rollout()) last = e.return_mean;
      std::printf("%.0f s, last evaluation return %.2f\n",
                  std::chrono::duration<double>(clock_type::now() - t0).count(), last);
      if (!o.save.empty()) {
        lans::sac::save_checkpoint(o.save, tr);
        std::printf("    saved to %s (deploy --run %s uses it)\n", o.save.c_str(), o.save.c_str());
      }
      return controller_t(tr.policy(), amdp);
    }();
    return run_live(o, ctrl, amdp);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deploy: %s\n", e.what());
    return 3;
  }
}
