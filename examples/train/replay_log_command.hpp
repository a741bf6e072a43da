// `lans-train replay-log`: the actions a trained policy would have taken on a log of timestamped sensor
// readings, computed through the path a robot runs (lans::deploy::stream_observer, then
// lans::deploy::controller), to validate a deployment without the robot:
//
//   lans-train replay-log --run runs/pm --log sensors.csv --period 0.02
//
// It writes OUT/actions.csv (step,t,a0,...) and OUT/reads.csv (step,t,read_<channel>,...: 1 where the
// channel was read at that step), OUT being --out or RUN/replay-<log file stem>; existing outputs are
// refused without --force. With --simulate it writes such a log instead, from one episode of the policy
// on the run's own AMDP, and OUT/evaluate_actions.csv, the actions `lans-train evaluate` takes in that
// episode (docs/deploy.md). Included by lans_train.cpp only.
#pragma once

#include <CLI/CLI.hpp>

#include <lans/acting/encoded_policy.hpp>
#include <lans/acting/evaluate.hpp>
#include <lans/amdp/async_env.hpp>
#include <lans/core/random.hpp>
#include <lans/core/record_io.hpp>
#include <lans/deploy/deploy.hpp>
#include <lans/env/point_mass.hpp>
#include <lans/renewal/any_process.hpp>
#include <lans/renewal/from_string.hpp>
#include <lans/renewal/sensor_log.hpp>
#include <lans/run/run_config.hpp>
#include <lans/run/run_directory.hpp>
#include <lans/run/saved_run.hpp>
#include <lans/sac/presets.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "fit_renewal_command.hpp"
#include "run_settings.hpp"
#include "task_amdp.hpp"

#ifdef LANS_TRAIN_WITH_MUJOCO
#include <lans_mujoco/tasks.hpp>
#endif

namespace lans_train {

/// @brief The options of `lans-train replay-log`.
struct replay_log_options {
  std::string run;                 ///< run directory (config.txt, checkpoint/)
  std::string policy;              ///< a policy file instead of the run's checkpoint; empty: the checkpoint
  std::string log;                 ///< the CSV log (written instead, with --simulate)
  std::string period;              ///< control period Δ in decimal seconds (read exactly)
  std::string start;               ///< t₀ in decimal seconds; empty: the grid of multiples of Δ
  std::string channels;            ///< mapping pattern=channel,…; empty: log channels named as the AMDP's
  std::string time_unit = "auto";  ///< auto (from the header) | s | ns
  std::string steps;               ///< steps to replay; empty: up to the step of the last reading
  std::string out;                 ///< output directory; empty: RUN/replay-<log file stem>
  bool force = false;              ///< overwrite existing outputs
  bool simulate = false;           ///< write a log of one simulated episode instead of replaying one
  std::string seed = "11";         ///< --simulate: the episode's seed (`lans-train evaluate`'s default)
};

/// @brief Registers the `replay-log` subcommand on `app`, filling `o`; returns it (test `parsed()`).
inline CLI::App* add_replay_log_command(CLI::App& app, replay_log_options& o) {
  auto* c = app.add_subcommand(
      "replay-log",
      "the actions a trained policy takes on a log of timestamped readings (actions.csv, reads.csv)");
  c->add_option("--run", o.run, "run directory with config.txt and checkpoint/")->required();
  c->add_option("--policy", o.policy,
                "a policy file (lans-train export-policy) to act with instead of the run's checkpoint; the "
                "run gives the task");
  c->add_option("--log", o.log,
                "CSV log: header channel,timestamp,values... (a channel's values first, then padding 0 or "
                "nan up to the widest channel)")
      ->required();
  c->add_option("--period", o.period, "control period in seconds, e.g. 0.02")->required();
  c->add_option("--start", o.start,
                "start t0 in seconds (default: the multiple of the period before the first reading)");
  c->add_option("--channels", o.channels,
                "map log channels to the AMDP's channels, pattern=channel,... (glob * ?; a channel is a "
                "name of the task or an index); default: log channels carry those names");
  c->add_option("--time-unit", o.time_unit, "timestamp unit: auto (from the header), s or ns");
  c->add_option("--steps", o.steps, "steps to replay (default: up to the step of the log's last reading)");
  c->add_option("--out", o.out, "output directory (default: RUN/replay-<log file stem>)");
  c->add_flag("--force", o.force, "overwrite existing outputs");
  c->add_flag("--simulate", o.simulate,
              "instead: write --log from one simulated episode of the policy on the run's AMDP, and "
              "OUT/evaluate_actions.csv, the actions `lans-train evaluate --episodes 1 --seed S` takes");
  c->add_option("--seed", o.seed, "with --simulate: the episode's seed (as lans-train evaluate --seed)");
  return c;
}

namespace replay_detail {

namespace fs = std::filesystem;

// What replay-log needs of a run: where it is, its task and channel processes.
struct run_info {
  lans::run::run_directory dir;
  run_settings settings;  // env, renewal: lans-train's defaults for keys config.txt lacks
};

inline run_info read_run(const std::string& run) {
  if (run.empty() || !fs::is_directory(run))
    throw std::invalid_argument("--run = \"" + run + "\" is not a directory");
  const lans::run::run_directory dir(run);
  lans::run::require_saved_run(dir);
  return {dir, lans::run::stored_run_settings<run_settings>(dir)};
}

// The run's learner settings: its spec's, overridden by its config.txt, as lans-train resolves them.
template <class Spec>
lans::sac::train_config train_settings(const run_info& r) {
  return lans::run::resolve_config<Spec>({r.dir.config_path(), {}, {}}, run_settings{}).train;
}

// Channel names: the task's, or the indices for a task without names (point-mass: "0", "1").
template <class Task>
std::vector<std::string> channel_names() {
  std::vector<std::string> names;
  if constexpr (requires { Task::channel_names; }) {
    for (const auto n : Task::channel_names) names.emplace_back(n);
  } else {
    for (int i = 0; i < Task::space_type::n_channels; ++i) names.push_back(std::to_string(i));
  }
  return names;
}

// "name" (qualified: std::quoted would win by argument-dependent lookup on a std::string).
inline std::string in_quotes(std::string_view s) { return lans::renewal::detail::quoted(s); }

inline std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s.append(s.empty() ? "" : ", ").append(x);
  return s;
}

// The AMDP channel called `target` (a name, or an index), or −1.
inline int channel_index(const std::string& target, const std::vector<std::string>& names) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == target) return static_cast<int>(i);
  std::size_t i = 0;
  const auto [ptr, ec] = std::from_chars(target.data(), target.data() + target.size(), i);
  if (ec == std::errc{} && ptr == target.data() + target.size() && !target.empty() && i < names.size())
    return static_cast<int>(i);
  return -1;
}

// A whole number ≥ lowest from an option's text; throws std::invalid_argument naming the option.
inline std::uint64_t parse_whole(const std::string& option, const std::string& text, std::uint64_t lowest) {
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec == std::errc::result_out_of_range)
    throw std::invalid_argument(option + " = \"" + text + "\" is out of range");
  if (ec != std::errc{} || ptr != text.data() + text.size() || text.empty() || v < lowest)
    throw std::invalid_argument(option + " = \"" + text + "\" must be a whole number of at least " +
                                std::to_string(lowest));
  return v;
}

inline std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

/// @brief The most steps one `replay-log` call replays (its outputs, built in memory, then stay below
/// about a gigabyte).
inline constexpr std::int64_t max_replay_steps = 10'000'000;

// Throws when `path` exists and --force was not given: outputs are never replaced silently.
inline void refuse_existing(const fs::path& path, bool force) {
  if (!force && fs::exists(path))
    throw std::invalid_argument(path.string() + " exists; pass --force to overwrite it");
}

// What the controller loads: --policy, or the run's checkpoint.
inline fs::path policy_path(const replay_log_options& o, const run_info& r) {
  return o.policy.empty() ? r.dir.checkpoint_path() : fs::path(o.policy);
}

inline fs::path output_dir(const replay_log_options& o, const run_info& r) {
  return o.out.empty() ? r.dir.path() / ("replay-" + fs::path(o.log).stem().string()) : fs::path(o.out);
}

// The header of actions.csv and evaluate_actions.csv.
inline std::string action_header(int action_dim) {
  std::string h = "step,t";
  for (int j = 0; j < action_dim; ++j) h += ",a" + std::to_string(j);
  return h + "\n";
}

template <class Action>
std::string action_row(std::int64_t step, std::int64_t t_ns, const Action& u) {
  // Appended, not `"," + number(…)`: GCC 12 warns falsely (-Wrestrict) on that form here.
  std::string row = std::to_string(step);
  row.append(",").append(lans::renewal::format_seconds(t_ns));
  for (Eigen::Index j = 0; j < u.size(); ++j) row.append(",").append(number(static_cast<double>(u[j])));
  row.push_back('\n');
  return row;
}

// One AMDP channel's readings gathered from the log channels mapped onto it, in stamp order.
struct channel_feed {
  std::vector<std::string> sources;  // log channels
  std::vector<std::int64_t> times;   // ns, non-decreasing
  std::vector<double> values;        // the channel's dimension per reading
  std::size_t before_start = 0;      // stamped at or before t0 (the first step takes the latest)
  std::size_t after_end = 0;         // stamped after the last step: never pushed
};

// The log's readings per AMDP channel, every value checked: the channel's own values finite, the
// columns after them padding (0 or nan). Throws std::invalid_argument naming the file and line.
template <class Space>
std::vector<channel_feed> feeds_of(const lans::renewal::sensor_log& log, const std::string& mapping,
                                   const std::vector<std::string>& names) {
  std::vector<lans::renewal::channel_rule> rules;
  if (!mapping.empty()) rules = lans::renewal::parse_channel_map(mapping);
  std::vector<channel_feed> feeds(static_cast<std::size_t>(Space::n_channels));
  struct entry {
    std::int64_t t;
    int log_channel;
    std::size_t reading;
  };
  std::vector<std::vector<entry>> merged(feeds.size());
  for (int c = 0; c < log.channel_count(); ++c) {
    const std::string& name = log.channel_names()[static_cast<std::size_t>(c)];
    const std::string where = log.where(log.lines(c).front());
    std::string target = name;
    if (!rules.empty()) {
      const auto rule = std::find_if(rules.begin(), rules.end(), [&](const auto& r) {
        return lans::renewal::glob_match(r.pattern, name);
      });
      if (rule == rules.end()) {
        std::string patterns;
        for (const auto& r : rules) patterns.append(patterns.empty() ? "" : ", ").append(r.pattern);
        throw std::invalid_argument(where + ": channel = " + in_quotes(name) +
                                    " is unknown: it matches none of the patterns " + patterns);
      }
      target = rule->target;
    }
    const int i = channel_index(target, names);
    if (i < 0)
      throw std::invalid_argument(where + ": channel = " + in_quotes(target) +
                                  (target == name ? "" : " (log channel " + in_quotes(name) + ")") +
                                  " is not a channel of the run's task; its channels: " + joined(names) +
                                  (mapping.empty() ? " (map others with --channels)" : ""));
    const auto width = log.value_width(c);
    const int dim = Space::channel_dim(i);
    if (width == 0)
      throw std::invalid_argument(log.where(0) +
                                  ": the log has no value columns: replay-log needs each "
                                  "reading's values (header channel,timestamp,v1,...)");
    if (width < static_cast<std::size_t>(dim))
      throw std::invalid_argument(
          log.where(0) + ": channel " + in_quotes(names[static_cast<std::size_t>(i)]) + " has " +
          std::to_string(dim) + " values, the log only " + std::to_string(width) + " value column(s)");
    const auto values = log.values(c);
    for (std::size_t r = 0; r < log.times_ns(c).size(); ++r) {
      for (std::size_t j = 0; j < width; ++j) {
        const double v = values[r * width + j];
        const bool own = j < static_cast<std::size_t>(dim);
        if (own ? std::isfinite(v) : (v == 0.0 || std::isnan(v))) continue;
        const std::string at = log.where(log.lines(c)[r]) + ": value " + std::to_string(j + 1) +
                               " of channel " + in_quotes(name) + " = " + number(v);
        throw std::invalid_argument(at +
                                    (own ? " is not finite"
                                         : " is not padding: the channel has " + std::to_string(dim) +
                                               " value(s), and the columns after them must be 0 or nan"));
      }
      merged[static_cast<std::size_t>(i)].push_back({log.times_ns(c)[r], c, r});
    }
    feeds[static_cast<std::size_t>(i)].sources.push_back(name);
  }
  for (std::size_t i = 0; i < feeds.size(); ++i) {
    if (merged[i].empty())
      throw std::invalid_argument(log.where(0) + ": channel " + in_quotes(names[i]) +
                                  " of the run's task receives no reading from the log");
    // Stable: readings of one log channel keep their order, also at equal stamps.
    std::stable_sort(merged[i].begin(), merged[i].end(),
                     [](const entry& a, const entry& b) { return a.t < b.t; });
    const int dim = Space::channel_dim(static_cast<int>(i));
    for (const auto& e : merged[i]) {
      feeds[i].times.push_back(e.t);
      const auto w = log.value_width(e.log_channel);
      for (int j = 0; j < dim; ++j) feeds[i].values.push_back(log.values(e.log_channel)[e.reading * w + j]);
    }
  }
  return feeds;
}

// Replays the log through the observer and the controller, tick by tick, and writes the outputs.
template <class Spec, class Task>
int replay(const replay_log_options& o, const run_info& run, Task task) {
  namespace r = lans::renewal;
  using amdp_t = lans::async_env<Task, r::any_process>;
  using space_t = typename amdp_t::space_type;
  using observer_t = lans::deploy::stream_observer_for<amdp_t>;
  using controller_t = lans::deploy::controller<amdp_t, typename lans::sac::agent<Spec>::actor_type>;
  const std::int64_t period = lans::renewal::period_to_ns(o.period);
  r::csv_options copt = csv_options_for(o.time_unit);
  const std::uint64_t steps_given = o.steps.empty() ? 0 : parse_whole("--steps", o.steps, 1);
  if (steps_given > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    throw std::invalid_argument("--steps = " + o.steps + " overflows the clock");
  const fs::path out = output_dir(o, run);
  refuse_existing(out / "actions.csv", o.force);
  refuse_existing(out / "reads.csv", o.force);

  const auto names = channel_names<Task>();
  const r::sensor_log log = r::read_csv(o.log, copt);
  auto feeds = feeds_of<space_t>(log, o.channels, names);  // the log's channels first, then the period
  r::check_period(log, period, "--period", o.period);
  const std::int64_t start =
      o.start.empty() ? r::default_start_ns(log, period) : r::seconds_to_ns(o.start, "--start");
  const r::step_grid grid{period, start};
  std::int64_t last = std::numeric_limits<std::int64_t>::min();
  for (const auto& f : feeds) last = std::max(last, f.times.back());
  const std::int64_t steps =
      steps_given > 0 ? static_cast<std::int64_t>(steps_given) : r::step_of(last, grid);
  if (steps < 1)
    throw std::invalid_argument("--start = " + r::format_seconds(start) +
                                " s is at or after the log's last reading (" + r::format_seconds(last) +
                                " s): there is no step to replay");
  if (steps > (std::numeric_limits<std::int64_t>::max() - std::max<std::int64_t>(start, 0)) / period)
    throw std::invalid_argument("--steps = " + std::to_string(steps) + " overflows the clock");
  // The outputs are built in memory and written whole (nothing partial is ever left), so one call
  // replays a bounded number of steps.
  if (steps > max_replay_steps) {
    const std::string what = steps_given > 0 ? "--steps = " + o.steps
                                             : "the log at --period = " + o.period + " s spans " +
                                                   std::to_string(steps) + " steps";
    throw std::invalid_argument(what + ", more than the " + std::to_string(max_replay_steps) +
                                " steps one replay writes: pass --steps N (or --start) to replay part of it");
  }
  // Each channel's ring must hold what one tick takes, so that nothing is overwritten in a replay
  // (the first tick takes every reading stamped before the start, too).
  std::size_t capacity = 2;
  for (auto& f : feeds) {
    std::size_t run_len = 0;
    std::int64_t prev = 0;
    for (const std::int64_t t : f.times) {
      const std::int64_t k = r::step_of(t, grid);
      if (k > steps) {
        ++f.after_end;
        continue;
      }
      if (k <= 0) ++f.before_start;
      const std::int64_t step = std::max<std::int64_t>(k, 1);
      run_len = step == prev ? run_len + 1 : 1;
      prev = step;
      capacity = std::max(capacity, run_len);
    }
  }

  amdp_t amdp = make_amdp(std::move(task), run.settings.renewal);
  auto ctrl = controller_t::load(policy_path(o, run), amdp);
  observer_t obs(static_cast<int>(std::min<std::size_t>(capacity, std::numeric_limits<int>::max())));
  std::string actions = action_header(amdp_t::action_dim), reads = "step,t";
  for (const auto& n : names) reads += ",read_" + n;
  reads += "\n";
  std::vector<std::size_t> next(feeds.size(), 0);
  auto lo_seen = amdp.action_high(), hi_seen = amdp.action_low();  // the range of the actions taken
  for (std::int64_t k = 1; k <= steps; ++k) {
    const std::int64_t t = start + k * period;
    for (std::size_t i = 0; i < feeds.size(); ++i) {
      const auto& f = feeds[i];
      const int dim = space_t::channel_dim(static_cast<int>(i));
      for (; next[i] < f.times.size() && f.times[next[i]] <= t; ++next[i]) {
        const Eigen::Map<const Eigen::VectorXd> v(f.values.data() + next[i] * static_cast<std::size_t>(dim),
                                                  dim);
        if (obs.push(static_cast<int>(i), f.times[next[i]], v) != lans::deploy::push_status::accepted)
          throw std::logic_error(
              "replay-log: a checked reading was refused by the observer or displaced an "
              "unread one (its rings hold what a tick takes)");
      }
    }
    const auto u = ctrl.step(obs, t);
    const auto& ob = obs.observation();
    lo_seen = lo_seen.cwiseMin(u);
    hi_seen = hi_seen.cwiseMax(u);
    actions += action_row(k - 1, t, u);
    reads += std::to_string(k - 1) + "," + r::format_seconds(t);
    for (int i = 0; i < amdp_t::n_channels; ++i) reads += ob.received[i] ? ",1" : ",0";
    reads += "\n";
  }

  std::printf("replay-log: %s on %s (env %s, trained at omega %.5f), period %s s, start %s s, %lld steps\n",
              o.log.c_str(), run.dir.path().string().c_str(), run.settings.env.c_str(), amdp.omega(),
              r::format_seconds(period).c_str(), r::format_seconds(start).c_str(),
              static_cast<long long>(steps));
  std::printf("%-10s %-20s %9s %7s %7s %7s %9s %8s\n", "channel", "log channels", "readings", "before",
              "after", "reads", "collapsed", "lambda");
  double omega = 0;
  for (int i = 0; i < amdp_t::n_channels; ++i) {
    const auto& f = feeds[static_cast<std::size_t>(i)];
    const auto c = obs.counters(i);
    const double lambda = static_cast<double>(c.reads) / static_cast<double>(steps);
    omega += lambda / amdp_t::n_channels;
    std::printf("%-10s %-20s %9zu %7zu %7zu %7llu %9llu %8.5f\n", names[static_cast<std::size_t>(i)].c_str(),
                joined(f.sources).c_str(), f.times.size(), f.before_start, f.after_end,
                static_cast<unsigned long long>(c.reads), static_cast<unsigned long long>(c.collapsed),
                lambda);
  }
  std::printf("omega of the log's reads: %.5f (the policy was trained at %.5f)\n", omega, amdp.omega());
  for (int j = 0; j < amdp_t::action_dim; ++j)
    std::printf("a%d in [%.6g, %.6g] (bounds [%.6g, %.6g])\n", j, static_cast<double>(lo_seen[j]),
                static_cast<double>(hi_seen[j]), static_cast<double>(amdp.action_low()[j]),
                static_cast<double>(amdp.action_high()[j]));
  fs::create_directories(out);
  lans::write_file_atomically(out / "actions.csv", actions);
  lans::write_file_atomically(out / "reads.csv", reads);
  std::printf("wrote %s (%lld steps) and %s\n", (out / "actions.csv").string().c_str(),
              static_cast<long long>(steps), (out / "reads.csv").string().c_str());
  return 0;
}

// One deterministic episode of the run's policy on its own AMDP, as `lans-train evaluate --episodes 1
// --seed S` runs it, written as a log (each reading stamped inside its step, some on its closing
// boundary, some after a stale reading of the same channel) with the actions evaluate took.
template <class Spec, class Task>
int simulate(const replay_log_options& o, const run_info& run, Task task) {
  namespace r = lans::renewal;
  using amdp_t = lans::async_env<Task, r::any_process>;
  using space_t = typename amdp_t::space_type;
  using controller_t = lans::deploy::controller<amdp_t, typename lans::sac::agent<Spec>::actor_type>;
  static_assert(amdp_t::history >= 1, "the actions taken are read from the observations' action history");
  const std::int64_t period = lans::renewal::period_to_ns(o.period);
  if (period < 4)
    throw std::invalid_argument("--period = " + o.period + " must be at least 4 ns with --simulate");
  const std::uint64_t seed = parse_whole("--seed", o.seed, 0);
  const std::int64_t start = o.start.empty() ? 0 : r::seconds_to_ns(o.start, "--start");
  const fs::path out = output_dir(o, run);
  refuse_existing(o.log, o.force);
  refuse_existing(out / "evaluate_actions.csv", o.force);

  const auto cfg = train_settings<Spec>(run);
  amdp_t amdp = make_amdp(std::move(task), run.settings.renewal);
  const auto ctrl = controller_t::load(policy_path(o, run), amdp);
  const lans::encoded_policy policy(ctrl.actor(), ctrl.encoding());
  std::vector<typename amdp_t::observation_type> seen;
  lans::rng g(seed);
  const auto res = lans::evaluate(policy, amdp, 1, cfg.max_rollout_frames, g, [&](const auto& s) {
    seen.push_back(s.observation);
    return true;
  });

  const auto names = channel_names<Task>();
  int width = 1;
  for (int i = 0; i < space_t::n_channels; ++i) width = std::max(width, space_t::channel_dim(i));
  std::string text = "channel,timestamp";
  for (int j = 0; j < width; ++j) text += ",v" + std::to_string(j);
  text += "\n";
  struct row {
    std::int64_t t;
    std::string line;
  };
  std::vector<row> rows;
  lans::rng jitter(seed ^ 0x51A7E5EEDULL);
  for (std::size_t k = 0; k < seen.size(); ++k) {
    const std::int64_t end = start + static_cast<std::int64_t>(k + 1) * period;
    for (int i = 0; i < space_t::n_channels; ++i) {
      if (!seen[k].received[i]) continue;
      const int off = space_t::offset(i), dim = space_t::channel_dim(i);
      auto reading = [&](std::int64_t t, auto value_of) {
        std::string line = names[static_cast<std::size_t>(i)] + "," + r::format_seconds(t);
        // Two appends, not "," + std::string&&, on which GCC 12 gives a false -Wrestrict at -O3.
        for (int j = 0; j < width; ++j) {
          line += ',';
          line += j < dim ? number(value_of(off + j)) : std::string("nan");
        }
        rows.push_back({t, line + "\n"});
      };
      const double u = lans::random::uniform01(jitter);
      const std::int64_t t =
          u < 0.25 ? end : end - period + 1 + static_cast<std::int64_t>(u * static_cast<double>(period - 2));
      if (lans::random::uniform01(jitter) < 0.3) {
        // A stale reading earlier in the step (the hold-last value before it), which the step collapses.
        const std::int64_t early = end - period + 1 + (t - (end - period + 1)) / 2;
        reading(early, [&](int j) { return k > 0 ? static_cast<double>(seen[k - 1].imputed[j]) : 0.0; });
      }
      reading(t, [&](int j) { return static_cast<double>(seen[k].values[j]); });
    }
  }
  std::stable_sort(rows.begin(), rows.end(), [](const row& a, const row& b) { return a.t < b.t; });
  for (const auto& x : rows) text += x.line;
  // evaluate acts on every observation but the last; the AMDP keeps each action in the next one's history.
  std::string actions = action_header(amdp_t::action_dim);
  for (std::size_t k = 0; k + 1 < seen.size(); ++k)
    actions += action_row(static_cast<std::int64_t>(k), start + static_cast<std::int64_t>(k + 1) * period,
                          seen[k + 1].actions.col(amdp_t::history - 1));

  std::printf(
      "replay-log --simulate: one deterministic episode of %s on its AMDP (env %s, renewal %s, seed %llu): "
      "%zu "
      "steps, return %.9g (lans-train evaluate --episodes 1 --seed %llu runs the same episode)\n",
      run.dir.path().string().c_str(), run.settings.env.c_str(), run.settings.renewal.c_str(),
      static_cast<unsigned long long>(seed), seen.size() - 1, res.mean,
      static_cast<unsigned long long>(seed));
  if (fs::path(o.log).has_parent_path()) fs::create_directories(fs::path(o.log).parent_path());
  fs::create_directories(out);
  lans::write_file_atomically(o.log, text);
  lans::write_file_atomically(out / "evaluate_actions.csv", actions);
  std::printf("wrote %s (%zu readings, period %s s) and %s\n", o.log.c_str(), rows.size(),
              r::format_seconds(period).c_str(), (out / "evaluate_actions.csv").string().c_str());
  return 0;
}

}  // namespace replay_detail

/// @brief Runs `replay-log` (or, with --simulate, writes a log of a simulated episode). Returns 0, or 2
/// for a bad log, option or run directory (the error names the value; nothing is written). A checkpoint
/// that cannot be read throws `lans::record_error` (lans-train's status 3).
inline int run_replay_log(const replay_log_options& o) {
  try {
    const auto run = replay_detail::read_run(o.run);
    return with_task(run.settings.env, [&](auto spec, auto task) {
      using spec_t = typename decltype(spec)::type;
      return o.simulate ? replay_detail::simulate<spec_t>(o, run, std::move(task))
                        : replay_detail::replay<spec_t>(o, run, std::move(task));
    });
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "lans-train replay-log: %s\n", e.what());
    return 2;
  }
}

}  // namespace lans_train
