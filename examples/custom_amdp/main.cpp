// The shortest path to a custom AMDP: your own MDP and your own sensor-renewal law, written against the
// public concepts only, wrapped by lans::async_env and run. Build: cmake --build build --target custom_amdp
#include <lans/lans.hpp>

#include <cmath>
#include <cstdio>

// 1. An MDP with a signaled state space: a thermostat. Channel 0 is a thermometer (1 value), channel 1
//    an IMU-like pair (heater power, its rate of change). Anything satisfying lans::Environment works.
struct thermostat {
  using scalar_type = double;
  using space_type = lans::signaled_space<1, 2>;
  using state_type = Eigen::Matrix<double, 3, 1>;
  using action_type = Eigen::Matrix<double, 1, 1>;
  static constexpr int action_dim = 1;

  state_type reset(lans::rng& g) {
    temperature = lans::random::uniform(g, 15.0, 25.0);
    power = 0.0;
    t = 0;
    return state(0.0);
  }
  lans::step_result<double, 3> step(const action_type& a) {
    const double target_power = std::clamp(a[0], -1.0, 1.0);
    const double dpower = target_power - power;
    power = target_power;
    temperature += 0.5 * power - 0.05 * (temperature - 18.0);
    ++t;
    return {state(dpower), -std::abs(temperature - 21.0), false, t >= 200};
  }
  action_type action_low() const { return action_type::Constant(-1.0); }
  action_type action_high() const { return action_type::Constant(1.0); }

  double temperature = 20.0, power = 0.0;
  int t = 0;

 private:
  state_type state(double dpower) const { return {temperature, power, dpower}; }
};
static_assert(lans::Environment<thermostat>);

// 2. A sensor whose readings arrive every 2 or 3 steps with equal odds: a RenewalProcess needs the
//    hazard, the interval law, the exact rate and a sampler.
struct every_two_or_three {
  double hazard(int k) const { return k == 2 ? 0.5 : (k >= 3 ? 1.0 : 0.0); }
  double pmf(int k) const { return (k == 2 || k == 3) ? 0.5 : 0.0; }
  double survival(int k) const { return k < 2 ? 1.0 : (k == 2 ? 0.5 : 0.0); }
  double mean_interval() const { return 2.5; }
  double rate() const { return 1.0 / 2.5; }
  int max_interval() const { return 3; }
  template <class G>
  int sample_interval(G& g) const {
    return lans::random::bernoulli(g, 0.5) ? 2 : 3;
  }
};
static_assert(lans::RenewalProcess<every_two_or_three>);

int main() {
  // 3. Thermometer on the custom law, the IMU on the paper's capped Gamma(1,1); last 2 actions seen.
  using channels = lans::per_channel<every_two_or_three, lans::renewal::discrete_gamma>;
  lans::async_env<thermostat, channels, 2> amdp(
      thermostat{}, channels(every_two_or_three{}, lans::renewal::discrete_gamma::paper()));
  lans::rng g(7);
  long received[2] = {0, 0}, steps = 0;
  double ret = 0.0;
  for (int episode = 0; episode < 50; ++episode) {
    amdp.reset(g);
    for (bool done = false; !done; ++steps) {
      // A controller that uses only what the AMDP shows: the hold-last temperature reading.
      const auto& o = amdp.observation();
      const auto r =
          amdp.step(Eigen::Matrix<double, 1, 1>(std::clamp(0.5 * (21.0 - o.imputed[0]), -1.0, 1.0)));
      for (int i = 0; i < 2; ++i) received[i] += r.observation.received[i];
      ret += r.reward;
      done = r.truncated || r.terminated;
    }
  }
  std::printf("custom AMDP: %d channels, network input of %d values\n", decltype(amdp)::n_channels,
              lans::encoding_for<decltype(amdp)>::dim);
  std::printf("  thermometer rate: exact %.4f, measured %.4f\n", amdp.rates()[0],
              double(received[0]) / steps);
  std::printf("  IMU rate:         exact %.4f, measured %.4f\n", amdp.rates()[1],
              double(received[1]) / steps);
  std::printf("  omega exact %.4f; A[0.2] has omega %.4f\n", amdp.omega(), lans::at_omega(amdp, 0.2).omega());
  std::printf("  mean return of the hold-last controller: %.2f\n", ret / 50);
  // Exit status reflects whether the measured rates agree with the exact ones within 2%.
  const bool ok = std::abs(double(received[0]) / steps - amdp.rates()[0]) < 0.02 &&
                  std::abs(double(received[1]) / steps - amdp.rates()[1]) < 0.02;
  return ok ? 0 : 1;
}
