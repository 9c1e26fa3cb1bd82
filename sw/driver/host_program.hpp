#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "sw/driver/accelerator_driver.hpp"
#include "sw/golden/step_rules.hpp"
#include "sw/io/run_recorder.hpp"

namespace rheosim {

// Where the work is split between host and accelerator.
enum class Partition {
  hw_integrate,  // state lives on the accelerator; the host updates loads once a haptic period
  sw_integrate,  // the accelerator returns rates every step and the host integrates
};

const char* to_string(Partition partition);

struct HostProgramConfig {
  Partition partition = Partition::hw_integrate;
  ElementOrder order = ElementOrder::colored;
  double haptic_rate_hz = 1000.0;  // how often the host exchanges loads and probe readings
  // Asked between commands (hw-integrate: after each haptic period's RUN; sw-integrate: after
  // each step): a signal number stops the program there, as if the scenario ended (the state
  // read back, the last probe sample taken). 0: go on.
  std::function<int()> stop_signal;
};

struct HostRunResult {
  bool ok = false;
  std::string error;  // why the run stopped, when !ok
  std::int64_t error_step = -1;
  std::int64_t steps_done = 0;
  std::int64_t commands = 0;        // accelerator commands issued (RUN or EVALUATE)
  std::int64_t haptic_periods = 0;  // host exchanges (hw-integrate)
  int stopped_by = 0;               // the signal that stopped the program early, 0 for none
  MotionState final_state;          // valid when ok
};

// Called after every step the host integrates (sw-integrate) with the steps done so far, the
// new state, and the rates that produced it.
using HostStepObserver = std::function<void(std::int64_t, const MotionState&, const Rates&)>;

// The application the simulated host CPU runs: the whole scenario through the accelerator,
// with the time-step rules of the golden model (StepRules), so that in double precision and
// the golden order it reproduces the golden model bit for bit. Probe samples go to
// `recorder`: once per haptic period in hw-integrate (what the haptic loop sees), at the
// scenario's probe interval in sw-integrate.
HostRunResult run_host_program(const Scenario& scenario, AcceleratorDriver& driver, DeviceBus& bus,
                               const HostProgramConfig& config, RunRecorder& recorder,
                               const HostStepObserver& observer = {});

// Steps in one haptic period of the scenario (at least 1).
std::int64_t steps_per_haptic_period(const Scenario& scenario, double haptic_rate_hz);

}  // namespace rheosim
