#include "sw/driver/host_program.hpp"

#include <algorithm>
#include <cmath>

namespace rheosim {

const char* to_string(Partition partition) {
  return partition == Partition::hw_integrate ? "hw-integrate" : "sw-integrate";
}

std::int64_t steps_per_haptic_period(const Scenario& scenario, double haptic_rate_hz) {
  return std::max<std::int64_t>(1, std::llround(1.0 / (haptic_rate_hz * scenario.time.dt_s)));
}

namespace {

// Operations the host spends on one integrated step (for its time model): per free point
// 3 x (add, divide, multiply, add) for v and 3 x (multiply, add) for x; per element a
// multiply and an add for a, and an add for the finiteness check.
std::uint64_t integration_ops(const Scenario& s) {
  return 18 * s.object.node_count() + 3 * s.object.element_count();
}

void hw_integrate(const Scenario& scenario, AcceleratorDriver& driver, DeviceBus& bus,
                  const HostProgramConfig& config, RunRecorder& recorder, HostRunResult& result) {
  StepRules rules(scenario);
  MotionState state = rules.initial_state();
  const std::int64_t steps = scenario.time.steps();
  const std::int64_t period = steps_per_haptic_period(scenario, config.haptic_rate_hz);
  rules.begin_step(0);
  // The drive table holds one run's steps, and only an indenter needs it.
  driver.load(scenario, rules, config.order, state,
              scenario.indenter ? std::min(period, steps) : 1);
  bus.mark("steps");
  std::vector<Vec3> probe_x, probe_f;
  std::vector<DrivenMotion> drive;
  bool first = true;
  for (std::int64_t n = 0; n < steps;) {
    const bool external_changed = rules.begin_step(n) || first;
    // Run to the next haptic tick, or sooner where a load switches or the indenter lets go:
    // the device must not cross a change of its inputs.
    std::int64_t end = std::min(steps, (n / period + 1) * period);
    for (std::int64_t m = n + 1; m < end; ++m)
      if (!rules.same_conditions(n, m)) {
        end = m;
        break;
      }
    drive.clear();
    if (rules.driving()) {
      for (std::int64_t m = n; m < end; ++m)
        drive.push_back(rules.driven_motion(m));
      bus.compute(2 * drive.size(), 0);
    }
    // LOAD already carried the first external forces.
    driver.run(end - n, rules.driving() ? &drive : nullptr,
               external_changed && !first ? &rules.external_forces() : nullptr);
    first = false;
    ++result.commands;
    ++result.haptic_periods;
    if (scenario.indenter) {
      driver.read_probe(probe_x, probe_f);
      const double reaction =
          rules.driving() ? indenter_reaction_of(*scenario.indenter, probe_f) : 0.0;
      recorder.probe(
          rules.time_of_step(n),
          indenter_displacement_of(*scenario.indenter, probe_x, scenario.object.position),
          reaction);
    }
    n = end;
    result.steps_done = n;
    if (n < steps && config.stop_signal && (result.stopped_by = config.stop_signal()) != 0) break;
  }
  bus.mark("finish");
  result.final_state = driver.store();
  // The last probe sample, at the end of the run (or where it stopped), as the golden model
  // takes it.
  const std::int64_t last = result.steps_done;
  rules.begin_step(last);
  double reaction = 0.0;
  if (scenario.indenter && rules.driving()) {
    Rates rates;
    driver.evaluate(result.final_state, rates);
    reaction = rules.reaction_N(rates);
  }
  recorder.probe(rules.time_of_step(last), rules.displacement_m(result.final_state), reaction);
  result.ok = true;
}

void sw_integrate(const Scenario& scenario, AcceleratorDriver& driver, DeviceBus& bus,
                  const HostProgramConfig& config, RunRecorder& recorder,
                  const HostStepObserver& observer, HostRunResult& result) {
  StepRules rules(scenario);
  MotionState state = rules.initial_state();
  Rates rates;
  const std::int64_t steps = scenario.time.steps();
  const std::int64_t probe_every = scenario.probe_every_steps();
  const bool rk4 = scenario.time.integrator == Integrator::rk4;
  rules.begin_step(0);
  driver.load(scenario, rules, config.order, state, 1);
  bus.mark("steps");
  const std::uint64_t ops = integration_ops(scenario) * (rk4 ? 4 : 1);
  for (std::int64_t n = 0; n < steps; ++n) {
    rules.begin_step(n);
    const bool probe = n % probe_every == 0;
    const double displacement = probe ? rules.displacement_m(state) : 0.0;
    if (rk4) {
      rules.rk4(state, rates, n, [&](const MotionState& s, Rates& r) {
        driver.evaluate(s, r);
        ++result.commands;
      });
    } else {
      driver.evaluate(state, rates);
      ++result.commands;
      rules.semi_implicit_euler(state, rates, n);
    }
    bus.compute(ops, 0);
    if (probe) recorder.probe(rules.time_of_step(n), displacement, rules.reaction_N(rates));
    result.steps_done = n + 1;
    if (observer) observer(n + 1, state, rates);
    if (n + 1 < steps && config.stop_signal && (result.stopped_by = config.stop_signal()) != 0)
      break;
  }
  bus.mark("finish");
  const std::int64_t last = result.steps_done;
  rules.begin_step(last);
  driver.evaluate(state, rates);
  recorder.probe(rules.time_of_step(last), rules.displacement_m(state), rules.reaction_N(rates));
  result.final_state = state;
  result.ok = true;
}

}  // namespace

HostRunResult run_host_program(const Scenario& scenario, AcceleratorDriver& driver, DeviceBus& bus,
                               const HostProgramConfig& config, RunRecorder& recorder,
                               const HostStepObserver& observer) {
  // A failure keeps what was done up to it: steps, commands, haptic periods.
  HostRunResult result;
  try {
    if (config.partition == Partition::hw_integrate)
      hw_integrate(scenario, driver, bus, config, recorder, result);
    else
      sw_integrate(scenario, driver, bus, config, recorder, observer, result);
  } catch (const DriverError& e) {
    result.error = e.what();
    result.error_step = e.step;
    if (e.step >= 0) result.steps_done = e.step;
  } catch (const SimulationError& e) {
    result.error = e.what();
    result.error_step = e.step;
  } catch (const DeviceBusError& e) {
    result.error = std::string("host bus access failed: ") + e.what();
  }
  return result;
}

}  // namespace rheosim
