// A trained policy on a plant whose sensors deliver timestamped readings at their own rates, with real
// threads and real clocks (docs/deploy.md). One thread steps the plant in real time, sensor
// threads sample its state and publish a channel each, and the control loop ticks with sleep_until.
// By default the plant is lans::point_mass: the position at 100 Hz, the velocity at 30 Hz and the goal
// at 5 Hz, from a camera that is blind for 2 s of every 10; control at 50 Hz. With --run DIR of a
// lans-train run on a MuJoCo task (config.txt: env = async-halfcheetah, ...) the plant is that task,
// ticked at its own step (timestep x frame skip), with one sensor thread per channel of the task whose
// intervals are drawn from the run's law for that channel (docs/deploy.md). The program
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
//   deploy --run FILE      # a policy saved by an earlier `deploy --save FILE`, or exported from a
//                          # lans-train run (`lans-train export-policy`; a MuJoCo task's needs MuJoCo)
//   deploy --run DIR       # a lans-train run directory on a MuJoCo task (built with MuJoCo only)
//
// Exit status: 0; 1 when the live run refused a reading; 2 for bad options or a run directory this
// program cannot run (unknown env, no checkpoint, a MuJoCo run in a build without MuJoCo); 3 for any
// other error.
#include <CLI/CLI.hpp>

#include <lans/lans.hpp>

#ifdef LANS_DEPLOY_WITH_MUJOCO
#include <lans_mujoco/tasks.hpp>
#endif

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
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <utility>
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

// What each sensor thread is asked for.
struct sensor_spec {
  std::string name;
  double hz;              // periodic: the rate; drawn intervals: the mean rate, law.rate() / Δ
  std::int64_t phase_ns;  // periodic: first sample after the session's start
  bool blind_spells;      // silent for dropout_len_s of every dropout_cycle_s
  // When set, the intervals between samples are drawn from this law, in control steps (a MuJoCo run's
  // own law for the channel), each sample at a random point of its step after the plant's step.
  std::optional<lans::renewal::any_process> law = std::nullopt;
};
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

// A plant with its sensors, control period and episodes, and the types that act on it: what the rig,
// the fit and the live run are generic over. `Spec` is the networks' (small_spec for the point mass,
// the paper's default_spec for a lans-train MuJoCo run).
template <class Plant, class Spec>
struct plant_setup {
  using plant_type = Plant;
  using amdp_type = lans::async_env<Plant, lans::renewal::any_process>;
  using spec_type = Spec;
  using actor_type = typename lans::sac::agent<Spec>::actor_type;
  using controller_type = lans::deploy::controller<amdp_type, actor_type>;
  using space_type = typename amdp_type::space_type;
  using observer_type = lans::deploy::stream_observer<space_type, amdp_type::action_dim, amdp_type::history>;
  static constexpr int n_channels = amdp_type::n_channels;
  static constexpr int action_dim = amdp_type::action_dim;
  // The widest channel: a reading's values, and the CSV's value columns.
  static constexpr int width = *std::max_element(space_type::dims.begin(), space_type::dims.end());

  std::string title;  // the program's first line
  std::int64_t period_ns;
  // The plant steps this long after each tick: the time the controller has to deliver its action.
  std::int64_t plant_lag_ns;
  int episode_steps;
  std::vector<sensor_spec> sensors;  // one per channel, in the space's order
  // The plant with episodes of at most `max_steps` (the rig's never truncates: its episodes are the
  // control loop's).
  std::function<Plant(int max_steps)> make_plant;
  // The box of the measurement's random actions.
  std::array<double, action_dim> random_low, random_high;

  // The width of the channel column of the tables (at least 5, the point mass's).
  [[nodiscard]] int name_width() const {
    int w = 5;
    for (const auto& s : sensors) w = std::max(w, static_cast<int>(s.name.size()));
    return w;
  }

  // λ the threads are asked for over `seconds`: the fraction of control steps that hold a reading.
  [[nodiscard]] double requested_rate(const sensor_spec& s, double seconds) const {
    if (s.law) return s.law->rate();
    const double per_step = std::min(1.0, s.hz * 1e-9 * static_cast<double>(period_ns));
    return per_step * (s.blind_spells ? 1.0 - blind_share(seconds) : 1.0);
  }
};

// The newest command of the control thread for the plant, a seqlock: posting never waits (the control
// thread's path), reading retries while a post is under way (the plant's side).
template <int ActionDim>
class command_slot {
 public:
  struct command {
    std::int64_t tick = -1;  // the tick that posted it
    int episode = -1;        // a new episode id asks for a reset
    std::array<double, ActionDim> action{};
  };
  void post(const command& c) noexcept {
    const std::uint64_t v = version_.load(std::memory_order_relaxed);
    version_.store(v + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    tick_.store(c.tick, std::memory_order_relaxed);
    episode_.store(c.episode, std::memory_order_relaxed);
    for (int k = 0; k < ActionDim; ++k) action_[k].store(c.action[k], std::memory_order_relaxed);
    version_.store(v + 2, std::memory_order_release);
  }
  [[nodiscard]] command read() const noexcept {
    for (;;) {
      const std::uint64_t v = version_.load(std::memory_order_acquire);
      if (v % 2 == 1) continue;
      command c{tick_.load(std::memory_order_relaxed), episode_.load(std::memory_order_relaxed), {}};
      for (int k = 0; k < ActionDim; ++k) c.action[k] = action_[k].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (version_.load(std::memory_order_relaxed) == v) return c;
    }
  }

 private:
  std::atomic<std::uint64_t> version_{0};
  std::atomic<std::int64_t> tick_{-1};
  std::atomic<int> episode_{-1};
  std::array<std::atomic<double>, ActionDim> action_{};
};

// One reading as the sensor took it (stamp in ns since the session's start).
template <int Width>
struct reading {
  std::int64_t t;
  std::array<double, Width> value;  // the channel's values first; the rest unused
  bool stale;  // taken after a tick but before the plant's step: it shows the state of the step before
};

// One phase of the rig: the plant thread, the sensor threads and the control thread, sharing a clock.
template <class Setup>
class rig {
 public:
  using plant_type = typename Setup::plant_type;
  using space_type = typename Setup::space_type;
  using observer_type = typename Setup::observer_type;
  using slot_type = command_slot<Setup::action_dim>;
  using reading_type = reading<Setup::width>;
  static constexpr int n_channels = Setup::n_channels;

  rig(const Setup& setup, int ticks, int episodes, std::uint64_t seed, observer_type* observer)
      : setup_(setup),
        ticks_(ticks),
        returns_(static_cast<std::size_t>(episodes), 0.0),
        plant_steps_(static_cast<std::size_t>(episodes), 0),
        observer_(observer),
        plant_rng_(seed),
        sensor_seed_(seed),
        plant_(setup.make_plant(1 << 30)) {
    // Sized for the phase up front: a sensor thread does not allocate while it runs.
    const double seconds = (ticks + 2) * 1e-9 * static_cast<double>(setup_.period_ns);
    for (int i = 0; i < n_channels; ++i)
      log_[static_cast<std::size_t>(i)].reserve(
          static_cast<std::size_t>(seconds * setup_.sensors[static_cast<std::size_t>(i)].hz * 1.5) + 16);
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
        const std::int64_t t = static_cast<std::int64_t>(j + 1) * setup_.period_ns;
        std::this_thread::sleep_until(start_ + std::chrono::nanoseconds(t));
        control(j, t);
      }
      stop_.store(true, std::memory_order_release);
    });
    ctl.join();
    plant.join();
    for (auto& s : sens) s.join();
  }

  void post(const typename slot_type::command& c) noexcept { cmd_.post(c); }
  [[nodiscard]] clock_type::time_point start() const noexcept { return start_; }
  [[nodiscard]] std::int64_t now_ns() const noexcept {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(clock_type::now() - start_).count();
  }
  [[nodiscard]] const std::array<std::vector<reading_type>, n_channels>& log() const noexcept { return log_; }
  [[nodiscard]] const std::vector<double>& returns() const noexcept { return returns_; }
  [[nodiscard]] const std::vector<int>& plant_steps() const noexcept { return plant_steps_; }
  [[nodiscard]] long held_actions() const noexcept { return held_; }
  [[nodiscard]] long late_commands() const noexcept { return late_; }
  [[nodiscard]] long terminations() const noexcept { return terminated_; }
  [[nodiscard]] std::uint64_t refused(int i) const noexcept {
    return refused_[static_cast<std::size_t>(i)].load(std::memory_order_relaxed);
  }

 private:
  // The plant at slot j (Δ·(j+1) + lag): applies the newest command: a reset when it opens a new
  // episode, else its action, or the last action again when no command came since (zero-order hold).
  // A plant that terminates (a MuJoCo walker falls) stands still until the next reset, as the AMDP's
  // episode ends there.
  void plant_loop() {
    std::int64_t applied = -1;
    int episode = -1;
    bool ended = false;
    typename plant_type::action_type held = plant_type::action_type::Zero();
    for (std::int64_t j = 0; !stop_.load(std::memory_order_acquire); ++j) {
      std::this_thread::sleep_until(
          start_ + std::chrono::nanoseconds((j + 1) * setup_.period_ns + setup_.plant_lag_ns));
      if (stop_.load(std::memory_order_acquire)) return;
      const auto c = cmd_.read();
      if (c.episode != episode) {
        episode = c.episode;
        applied = c.tick;
        held.setZero();
        ended = false;
        if (c.tick != j) ++late_;
        const auto s = plant_.reset(plant_rng_);
        publish(s, j);
        continue;
      }
      if (episode < 0 || ended) {
        publish(state_, j);
        continue;
      }
      if (c.tick > applied) {
        for (int k = 0; k < Setup::action_dim; ++k) held[k] = c.action[static_cast<std::size_t>(k)];
        applied = c.tick;
        if (c.tick != j) ++late_;
      } else {
        ++held_;
      }
      const auto r = plant_.step(held);
      if (episode < static_cast<int>(returns_.size())) {
        returns_[static_cast<std::size_t>(episode)] += static_cast<double>(r.reward);
        ++plant_steps_[static_cast<std::size_t>(episode)];
      }
      if (r.terminated) {
        ended = true;
        ++terminated_;
      }
      publish(r.state, j);
    }
  }

  void publish(const typename plant_type::state_type& s, std::int64_t slot) {
    const std::lock_guard<std::mutex> lock(state_mutex_);
    state_ = s;
    slot_ = slot;
  }

  // Sensor i samples the plant at its own period from its phase, or at intervals drawn from its law:
  // the stamp is the clock when it woke, so the machine's scheduling jitter is in the data.
  void sensor_loop(int i) {
    const auto& spec = setup_.sensors[static_cast<std::size_t>(i)];
    const std::int64_t period_ns = setup_.period_ns, lag_ns = setup_.plant_lag_ns;
    const auto period = static_cast<std::int64_t>(std::llround(1e9 / spec.hz));
    lans::rng g(sensor_seed_, static_cast<std::uint64_t>(i) + 1);
    // Drawn intervals: the channel is read at step `step`, i.e. sampled in (step−1)Δ + lag + (0.1 … 0.9)
    // of (Δ − lag), after the plant's step of that tick: the AMDP's reading of that step.
    std::int64_t step = spec.law ? spec.law->sample_interval(g) : 0;
    auto wake_at = [&](std::int64_t n) {
      if (!spec.law) return spec.phase_ns + n * period;
      const double u = lans::random::uniform(g, 0.1, 0.9);
      return (step - 1) * period_ns + lag_ns +
             static_cast<std::int64_t>(u * static_cast<double>(period_ns - lag_ns));
    };
    const int off = space_type::offset(i), dim = space_type::channel_dim(i);
    for (std::int64_t n = 0;; ++n) {
      std::this_thread::sleep_until(start_ + std::chrono::nanoseconds(wake_at(n)));
      if (spec.law) step += spec.law->sample_interval(g);
      if (stop_.load(std::memory_order_acquire)) return;
      const std::int64_t t = now_ns();
      if (spec.blind_spells && blind_at(t)) continue;
      std::array<double, Setup::width> value{};
      std::int64_t slot = 0;
      {
        const std::lock_guard<std::mutex> lock(state_mutex_);
        for (int k = 0; k < dim; ++k)
          value[static_cast<std::size_t>(k)] = static_cast<double>(state_[off + k]);
        slot = slot_;
      }
      // The tick closing (jΔ, (j+1)Δ] shows the state after plant slot j − 1, which ran at jΔ + lag;
      // a reading taken before that slot shows the state of the step before.
      const std::int64_t j = (t + period_ns - 1) / period_ns - 1;
      const bool stale = slot < j - 1;
      if (observer_ != nullptr &&
          !lans::deploy::stored(
              observer_->push(i, t, std::span<const double>(value.data(), static_cast<std::size_t>(dim)))))
        refused_[static_cast<std::size_t>(i)].fetch_add(1, std::memory_order_relaxed);
      log_[static_cast<std::size_t>(i)].push_back({t, value, stale});
    }
  }

  const Setup& setup_;
  int ticks_;
  std::vector<double> returns_;
  std::vector<int> plant_steps_;
  observer_type* observer_;
  std::array<std::vector<reading_type>, n_channels> log_;
  lans::rng plant_rng_;
  std::uint64_t sensor_seed_;
  plant_type plant_;  // episodes are the control loop's; the plant never truncates
  clock_type::time_point start_;
  slot_type cmd_;
  std::atomic<bool> stop_{false};
  std::mutex state_mutex_;
  typename plant_type::state_type state_;
  std::int64_t slot_ = -1;
  long held_ = 0, late_ = 0, terminated_ = 0;  // plant thread only; read after join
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
  int episode_steps = 0;  // a MuJoCo run's live episodes; 0: the run's max_rollout_frames
  std::string run, save, out = "deploy-out";
  std::uint64_t seed = 1;
  bool quick = false;
};

// (a) The measurement: random actions, episodes of the setup's length, every reading logged; returns
// the CSV.
template <class Setup>
fs::path measure(const Setup& setup, const options& o) {
  const std::int64_t period_ns = setup.period_ns;
  const int episode_steps = setup.episode_steps, nw = setup.name_width();
  const int ticks = static_cast<int>(std::llround(o.measure_s * 1e9 / static_cast<double>(period_ns)));
  rig<Setup> r(setup, ticks, ticks / (episode_steps + 1) + 1, o.seed, nullptr);
  lans::rng g(o.seed + 1);
  std::printf("(a) measuring for %.0f s: the plant stepped every %lld ms, %lld ms after each tick; sensors\n",
              o.measure_s, static_cast<long long>(period_ns / 1'000'000),
              static_cast<long long>(setup.plant_lag_ns / 1'000'000));
  for (const auto& s : setup.sensors)
    if (s.law) {
      std::printf("    %-*s %5.1f Hz on average: intervals drawn from %s (lambda %.4f per step)\n", nw,
                  s.name.c_str(), s.hz, s.law->description().c_str(), s.law->rate());
    } else if (s.blind_spells) {
      std::printf("    %-*s %5.0f Hz, blind from %.0f s to %.0f s of every %.0f s\n", nw, s.name.c_str(),
                  s.hz, dropout_from_s, dropout_from_s + dropout_len_s, dropout_cycle_s);
    } else {
      std::printf("    %-*s %5.0f Hz\n", nw, s.name.c_str(), s.hz);
    }
  std::fflush(stdout);
  r.run([&](int j, std::int64_t) {
    const int pos = j % (episode_steps + 1);
    typename rig<Setup>::slot_type::command c{j, j / (episode_steps + 1), {}};
    if (pos != 0)
      for (int k = 0; k < Setup::action_dim; ++k)
        c.action[static_cast<std::size_t>(k)] = lans::random::uniform(
            g, setup.random_low[static_cast<std::size_t>(k)], setup.random_high[static_cast<std::size_t>(k)]);
    r.post(c);
  });
  struct row {
    std::int64_t t;
    int channel;
    const std::array<double, Setup::width>* value;
  };
  std::vector<row> rows;
  for (int i = 0; i < Setup::n_channels; ++i)
    for (const auto& x : r.log()[static_cast<std::size_t>(i)]) rows.push_back({x.t, i, &x.value});
  std::stable_sort(rows.begin(), rows.end(), [](const row& a, const row& b) { return a.t < b.t; });
  fs::create_directories(o.out);
  const fs::path csv = fs::path(o.out) / "sensors.csv";
  std::ofstream f(csv);
  // One value column per coordinate of the widest channel; a narrower channel's are padded with nan
  // (what lans-train replay-log reads back).
  f << "channel,timestamp_ns";
  if (Setup::width == 1) {
    f << ",value";
  } else {
    for (int k = 0; k < Setup::width; ++k) f << ",v" << k;
  }
  f << "\n";
  char b[64];
  for (const auto& x : rows) {
    f << setup.sensors[static_cast<std::size_t>(x.channel)].name;
    std::snprintf(b, sizeof b, ",%lld", static_cast<long long>(x.t));
    f << b;
    const int dim = Setup::space_type::channel_dim(x.channel);
    for (int k = 0; k < Setup::width; ++k) {
      if (k < dim) {
        std::snprintf(b, sizeof b, ",%.17g", (*x.value)[static_cast<std::size_t>(k)]);
        f << b;
      } else {
        f << ",nan";
      }
    }
    f << "\n";
  }
  f.close();
  if (!f) throw std::runtime_error("cannot write " + csv.string());
  std::printf("    wrote %s: %zu readings\n", csv.string().c_str(), rows.size());
  return csv;
}

// The N processes of `laws` as the array async_env takes.
template <std::size_t N>
std::array<lans::renewal::any_process, N> to_array(const std::vector<lans::renewal::any_process>& laws) {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<lans::renewal::any_process, N>{laws[I]...};
  }
  (std::make_index_sequence<N>{});
}

// (b) The laws of the log (`seconds` long), one process per channel, and the AMDP they make.
template <class Setup>
typename Setup::amdp_type fit_laws(const Setup& setup, const fs::path& csv, double seconds) {
  namespace r = lans::renewal;
  constexpr int n_channels = Setup::n_channels;
  const int nw = setup.name_width();
  const r::sensor_log log = r::read_csv(csv.string());
  const std::int64_t start = r::default_start_ns(log, setup.period_ns);
  std::printf("\n(b) renewal laws fitted from %s (period %s s):\n", csv.string().c_str(),
              r::format_seconds(setup.period_ns).c_str());
  std::printf("    %-*s %4s %8s %9s %9s %-28s %8s %-8s %s\n", nw, "chan", "Hz", "readings", "collapsed",
              "requested", "fitted lambda [95% CI]", "lag-1 r", "renewal", "law (chosen by AIC)");
  std::vector<lans::renewal::any_process> laws;
  std::vector<r::rate_estimate> rates;
  double requested_omega = 0;
  for (int i = 0; i < n_channels; ++i) {
    const auto& s = setup.sensors[static_cast<std::size_t>(i)];
    const int c = log.find(s.name);
    if (c < 0) throw std::runtime_error("the log has no reading of " + s.name);
    const auto steps = r::to_steps(log.times_ns(c), {setup.period_ns, start});
    if (steps.intervals.size() < 2)
      throw std::runtime_error("channel " + s.name + " was read at fewer than 3 steps: measure longer");
    const auto f = r::fit(steps.intervals);
    const std::string spec = r::to_spec(f);
    laws.push_back(r::from_string(spec));
    rates.push_back(f.rate);
    requested_omega += setup.requested_rate(s, seconds) / n_channels;
    char ci[40];
    std::snprintf(ci, sizeof ci, "%.4f [%.4f, %.4f]", f.rate.value, f.rate.low, f.rate.high);
    std::printf("    %-*s %4.0f %8zu %9zu %9.4f %-28s %+8.3f %-8s %s\n", nw, s.name.c_str(), s.hz,
                steps.readings, steps.collapsed, setup.requested_rate(s, seconds), ci, f.renewal.lag1,
                !f.renewal.available ? "n/a"
                : f.renewal.flagged  ? "flagged"
                                     : "ok",
                short_spec(spec).c_str());
  }
  const auto w = r::omega_of(rates);
  std::printf("    omega: requested %.4f, fitted %.4f [%.4f, %.4f]\n", requested_omega, w.value, w.low,
              w.high);
  if (setup.sensors.front().law) {
    std::printf(
        "    (requested: lambda of the run's law, which the threads draw their intervals from; renewal\n"
        "    flagged: |lag-1 r| > 3 SE, the intervals are not independent)\n");
  } else {
    std::printf(
        "    (requested: the share of steps the thread's rate and blind spells give; renewal flagged:\n"
        "    |lag-1 r| > 3 SE, the intervals are not independent, as a periodic sensor's are)\n");
  }
  // A stream cannot show a reading from before its start: the fitted AMDP starts its episodes
  // stationary (a channel may be unread at o_0), as the observer after a reset does (docs/deploy.md).
  return typename Setup::amdp_type(setup.make_plant(setup.episode_steps), to_array<n_channels>(laws),
                                   lans::async_options{lans::episode_start::stationary});
}

// (c) The live run: the policy through the observer and the controller, episodes of the setup's
// length in acting ticks, each preceded by a reset tick.
template <class Setup>
int run_live(const Setup& setup, const options& o, typename Setup::controller_type& ctrl,
             const typename Setup::amdp_type& amdp) {
  const std::int64_t period_ns = setup.period_ns;
  const int episode_steps = setup.episode_steps, nw = setup.name_width();
  typename Setup::observer_type obs;
  const int ticks = 1 + (episode_steps + 1) * o.episodes;
  rig<Setup> r(setup, ticks, o.episodes, o.seed + 2, &obs);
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
        // o_T of the episode before closes here (not acted on, as in evaluate); the next one starts.
        obs.tick(t);
        r.post({j, episode, {}});  // after the last episode too: the plant then stops stepping
        obs.reset();
        ctrl.reset();
      } else {
        const auto u = ctrl.step(obs, t);
        const auto done = clock_type::now();
        typename rig<Setup>::slot_type::command c{j, episode, {}};
        for (int k = 0; k < Setup::action_dim; ++k)
          c.action[static_cast<std::size_t>(k)] = static_cast<double>(u[k]);
        r.post(c);
        latency.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(done - woke).count());
      }
    } catch (const std::invalid_argument&) {
      ++tick_errors;  // a tick not after the previous one: cannot happen on this clock, but is counted
    }
    wake.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(woke - r.start()).count() - t);
  });

  lans::rng g(o.seed + 3);
  typename Setup::amdp_type sim = amdp;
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
  if (r.terminations() > 0)
    std::printf("    plant: %ld episodes terminated early (the plant then stood still until the reset)\n",
                r.terminations());
  std::printf("    %-*s %8s %6s %9s %5s %13s %11s %7s\n", nw, "chan", "accepted", "reads", "collapsed",
              "late", "stale (shown)", "overwritten", "refused");
  long refused = 0;
  for (int i = 0; i < Setup::n_channels; ++i) {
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
    std::printf("    %-*s %8llu %6llu %9llu %5llu %13s %11llu %7llu\n", nw,
                setup.sensors[static_cast<std::size_t>(i)].name.c_str(),
                static_cast<unsigned long long>(c.accepted), static_cast<unsigned long long>(c.reads),
                static_cast<unsigned long long>(c.collapsed), static_cast<unsigned long long>(c.late), st,
                static_cast<unsigned long long>(c.overwritten),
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

// The whole session on one plant: (a), (b), then `make_controller(amdp)` prints its line of (c) and
// gives the policy, which runs live.
template <class Setup, class MakeController>
int session(const Setup& setup, const options& o, MakeController&& make_controller) {
  std::printf("%s\n\n", setup.title.c_str());
  const fs::path csv = measure(setup, o);
  typename Setup::amdp_type amdp = fit_laws(setup, csv, o.measure_s);
  std::printf("\n(c) ");
  typename Setup::controller_type ctrl = make_controller(amdp);
  return run_live(setup, o, ctrl, amdp);
}

// The default plant: the point mass, control at 50 Hz, three sensors.
using point_mass_setup = plant_setup<sensed_point_mass, lans::sac::small_spec>;

point_mass_setup make_point_mass_setup() {
  point_mass_setup s;
  s.title = "lans deploy example: a point mass, control at 50 Hz, three sensor threads, real clocks";
  s.period_ns = 20'000'000;
  s.plant_lag_ns = 2'000'000;
  s.episode_steps = 100;  // the point mass's episode
  s.sensors = {
      {"x", 100.0, 1'300'000, false},
      {"v", 30.0, 4'100'000, false},
      {"goal", 5.0, 7'900'000, true},
  };
  s.make_plant = [](int max_steps) { return sensed_point_mass(max_steps); };
  s.random_low = {-1.0};
  s.random_high = {1.0};
  return s;
}

int run_point_mass(const options& o) {
  using setup_t = point_mass_setup;
  using amdp_t = setup_t::amdp_type;
  using spec_t = setup_t::spec_type;
  using controller_t = setup_t::controller_type;
  const setup_t setup = make_point_mass_setup();
  return session(setup, o, [&](const amdp_t& amdp) {
    if (!o.run.empty()) {
      std::printf("policy loaded from %s\n", lans::policy_file_of(o.run).string().c_str());
      return controller_t::load(o.run, amdp);
    }
    auto cfg = lans::sac::train_config::from_spec<spec_t>();
    cfg.rollouts = o.rollouts;
    cfg.grad_steps_per_rollout = o.grad_steps;
    std::printf("training LANS on the fitted AMDP (omega %.4f): %d rollouts x %d gradient steps ... ",
                amdp.omega(), o.rollouts, o.grad_steps);
    std::fflush(stdout);
    const auto t0 = clock_type::now();
    lans::sac::trainer<amdp_t, lans::any_noise, spec_t> tr(amdp, amdp, lans::make_noise(lans::noise_config{}),
                                                           cfg, o.seed);
    double last = std::nan("");
    while (!tr.done())
      for (const auto& e : tr.run_rollout()) last = e.return_mean;
    std::printf("%.0f s, last evaluation return %.2f\n",
                std::chrono::duration<double>(clock_type::now() - t0).count(), last);
    if (!o.save.empty()) {
      lans::saved_policy<setup_t::actor_type> p(tr.learner().actor(), tr.learner().layout());
      p.set_action_box(amdp.action_low(), amdp.action_high());
      // The laws are the fitted ones, not a renewal string of lans-train's: only the task is named.
      p.set_source(
          "# trained by the deploy example on the renewal laws fitted from its sensor log\nenv = "
          "point-mass\n");
      lans::save_policy(o.save, p);
      std::printf("    saved to %s (deploy --run %s uses it)\n", o.save.c_str(), o.save.c_str());
    }
    return controller_t(tr.policy(), amdp);
  });
}

// The MuJoCo tasks lans-train trains (its `env` choices), known here also in a build without MuJoCo,
// so that such a run is refused for what it is.
constexpr std::array<std::string_view, 6> mujoco_envs{"async-halfcheetah", "async-hopper",
                                                      "async-walker2d",    "async-ant",
                                                      "async-reacher",     "async-ant-nocontact"};

// The spec lans-train trains the MuJoCo tasks with: a MuJoCo run's networks and learner settings.
using mujoco_spec = lans::sac::default_spec;

bool is_mujoco_env(std::string_view env) {
  return std::find(mujoco_envs.begin(), mujoco_envs.end(), env) != mujoco_envs.end();
}

// What deploy needs of a trained policy: where it is (a lans-train run directory, whose config.txt
// names the task, or a policy file, whose source does) and the run's settings.
struct run_info {
  std::string origin;                // --run, as given
  fs::path policy;                   // what controller::load reads
  lans::run::run_settings settings;  // env, renewal: lans-train's defaults for keys the configuration lacks
  int max_rollout_frames;            // a MuJoCo run's, as lans-train resolves it; 0 for other envs
};

// The run's configuration read (a run directory's config.txt, a policy file's source), or nothing when
// `run` has none (a checkpoint directory). Throws for a configuration that cannot be read or parsed,
// and for a file that is not a policy.
std::optional<run_info> read_run(const std::string& run) {
  lans::run::config_sources src;
  run_info r{run, run, {}, 0};
  if (fs::is_regular_file(run)) {
    const lans::policy_info info = lans::read_policy_info(run);
    if (info.source.empty()) return std::nullopt;
    src.text = info.source;
    src.text_origin = run + " (its source)";
    r.settings = lans::run::run_settings_of(info.source, src.text_origin);
  } else {
    const lans::run::run_directory dir(run);
    if (!fs::is_regular_file(dir.config_path())) return std::nullopt;
    src.file = dir.config_path();
    r.settings = lans::run::stored_run_settings(dir);
    r.policy = dir.checkpoint_path();
  }
  // The learner's keys resolve against the spec of the run's task, which only a MuJoCo run's is here.
  if (is_mujoco_env(r.settings.env))
    r.max_rollout_frames = lans::run::resolve_config<mujoco_spec>(src).train.max_rollout_frames;
  return r;
}

// Throws std::invalid_argument saying why a lans-train run on `run.settings.env` (not the point mass)
// cannot run here.
void refuse_unrunnable(const run_info& run) {
  const std::string& env = run.settings.env;
  if (!is_mujoco_env(env)) {
    std::string known = "point-mass";
    for (const auto n : mujoco_envs) known.append(", ").append(n);
    throw std::invalid_argument("--run " + run.origin + ": its configuration names env = \"" + env +
                                "\", which deploy does not know; known: " + known);
  }
#ifndef LANS_DEPLOY_WITH_MUJOCO
  throw std::invalid_argument(
      "--run " + run.origin + " is a policy of a lans-train run on " + env +
      ", a MuJoCo task, and this build of deploy has no MuJoCo (configure with -DLANS_BUILD_MUJOCO=ON, "
      "which needs libmujoco-dev)");
#else
  if (fs::is_directory(run.origin)) lans::run::require_saved_run(lans::run::run_directory(run.origin));
#endif
}

#ifdef LANS_DEPLOY_WITH_MUJOCO
// A lans-train run on MuJoCo task `Task`: the plant is the task ticked at its own step (timestep x frame
// skip), one sensor thread per channel drawing its intervals from the run's law for that channel, the
// policy the run's checkpoint (the paper's networks, as lans-train trains them).
template <class Task>
int run_mujoco(const options& o, const run_info& run) {
  using spec_t = mujoco_spec;
  using setup_t = plant_setup<Task, spec_t>;
  using amdp_t = typename setup_t::amdp_type;
  using controller_t = typename setup_t::controller_type;
  const Task probe;
  setup_t s;
  s.period_ns = std::llround(probe.dt() * 1e9);
  s.plant_lag_ns = std::min<std::int64_t>(2'000'000, s.period_ns / 4);
  // The run's episodes (as lans-train evaluates them), at most the task's own time limit.
  const int frames = std::min(run.max_rollout_frames, probe.max_episode_steps());
  s.episode_steps = o.episode_steps > 0 ? std::min(o.episode_steps, probe.max_episode_steps())
                    : o.quick           ? std::min(frames, 100)
                                        : frames;
  const auto laws = lans_mujoco::channel_renewals<Task>(run.settings.renewal);
  for (int i = 0; i < setup_t::n_channels; ++i) {
    const auto& law = laws[static_cast<std::size_t>(i)];
    s.sensors.push_back({std::string(Task::channel_names[static_cast<std::size_t>(i)]),
                         law.rate() / (1e-9 * static_cast<double>(s.period_ns)), 0, false, law});
  }
  s.make_plant = [](int) { return Task{}; };
  for (int k = 0; k < setup_t::action_dim; ++k) {
    // An unbounded actuator is driven in [-1, 1].
    const double lo = probe.action_low()[k], hi = probe.action_high()[k];
    s.random_low[static_cast<std::size_t>(k)] = std::isfinite(lo) ? lo : -1.0;
    s.random_high[static_cast<std::size_t>(k)] = std::isfinite(hi) ? hi : 1.0;
  }
  char title[256];
  std::snprintf(title, sizeof title,
                "lans deploy example: %s from the lans-train run %s, control at %.4g Hz (the task's step, "
                "%g s x %d frames), %d sensor threads, real clocks",
                run.settings.env.c_str(), run.origin.c_str(), 1e9 / static_cast<double>(s.period_ns),
                probe.sim().model()->opt.timestep, probe.frame_skip(), setup_t::n_channels);
  s.title = title;
  double trained_omega = 0;
  for (const auto& law : laws) trained_omega += law.rate() / setup_t::n_channels;
  // The checkpoint is loaded before anything runs, so that one this build cannot read (corrupt, of an
  // older lans, of another shape) is refused at once; the fitted AMDP has the same shape and bounds.
  const fs::path dir = run.policy;
  const controller_t loaded =
      controller_t::load(dir, amdp_t(Task{}, laws, lans::async_options{lans::episode_start::stationary}));
  return session(s, o, [&](const amdp_t& amdp) {
    std::printf("policy loaded from %s (env %s, trained on renewal \"%s\", omega %.4f; fitted omega %.4f)\n",
                dir.string().c_str(), run.settings.env.c_str(), run.settings.renewal.c_str(), trained_omega,
                amdp.omega());
    return loaded;
  });
}
#endif

// A lans-train run on a MuJoCo task that refuse_unrunnable() accepted.
int run_lans_train_run(const options& o, const run_info& run) {
#ifdef LANS_DEPLOY_WITH_MUJOCO
  return lans_mujoco::with_task(run.settings.env,
                                [&](auto t) { return run_mujoco<typename decltype(t)::type>(o, run); });
#else
  (void)o;
  throw std::logic_error("deploy: " + run.settings.env + " needs MuJoCo");
#endif
}

}  // namespace

int main(int argc, char** argv) {
  lans::nn::use_network_level_threading_unless_omp_num_threads(2);
  lans::nn::pin_product_blocking();  // the numbers lans-train's evaluation gives, on any machine
  CLI::App app{"lans deploy example: sensor threads, a log, fitted laws, a policy run live"};
  options o;
  app.add_option("--measure", o.measure_s, "seconds of sensor log to fit the laws from");
  app.add_option("--episodes", o.episodes, "live episodes (2 s each for the point mass)");
  app.add_option("--sim-episodes", o.sim_episodes, "episodes of the simulated evaluation");
  app.add_option("--rollouts", o.rollouts, "training rollouts on the fitted AMDP");
  app.add_option("--grad-steps", o.grad_steps, "gradient steps per rollout");
  app.add_option("--run", o.run,
                 "use a policy instead of training: a file saved by an earlier --save FILE or exported by "
                 "lans-train export-policy, or a lans-train run directory on a MuJoCo task (its config.txt "
                 "names the env)");
  app.add_option("--save", o.save, "save the trained policy as a policy file, for --run");
  app.add_option(
      "--episode-steps", o.episode_steps,
      "a MuJoCo run's live and simulated episodes, in steps (default: the run's max_rollout_frames "
      "within the task's time limit; 100 at most with --quick)");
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
  if (!o.save.empty() && fs::exists(o.save)) {
    std::fprintf(stderr, "deploy: --save %s exists; refusing to overwrite it\n", o.save.c_str());
    return 2;
  }
  // A lans-train run on a MuJoCo task is checked before anything runs; the point mass's (a policy of
  // `deploy --save`, or a run whose config.txt names point-mass) goes on as ever.
  std::optional<run_info> run;
  if (!o.run.empty()) {
    try {
      run = read_run(o.run);
      if (run && run->settings.env == "point-mass") run.reset();
      if (run) refuse_unrunnable(*run);
    } catch (const std::exception& e) {  // a config.txt that cannot be read or parsed, or a run not for here
      std::fprintf(stderr, "deploy: %s\n", e.what());
      return 2;
    }
  }
  if (!run && app.count("--episode-steps") > 0) {
    std::fprintf(stderr,
                 "deploy: --episode-steps is for a lans-train run on a MuJoCo task (--run DIR); the "
                 "point mass's episodes are 100 steps\n");
    return 2;
  }
  if (o.episode_steps < 0 || (app.count("--episode-steps") > 0 && o.episode_steps < 1)) {
    std::fprintf(stderr, "deploy: --episode-steps must be at least 1\n");
    return 2;
  }
  try {
    return run ? run_lans_train_run(o, *run) : run_point_mass(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deploy: %s\n", e.what());
    return 3;
  }
}
