#pragma once

#include <functional>
#include <utility>

#include <systemc>

namespace rheosim::hw {

// The controller: takes each command the registers start and sequences it through the DMA
// engine and the compute side (the accelerator's command loop runs in its thread).
class Controller : public sc_core::sc_module {
 public:
  Controller(const sc_core::sc_module_name& name, std::function<void()> command_loop)
      : sc_module(name), command_loop_(std::move(command_loop)) {
    SC_HAS_PROCESS(Controller);
    SC_THREAD(run);
  }
  const char* kind() const override { return "Controller"; }

 private:
  void run() { command_loop_(); }
  std::function<void()> command_loop_;
};

}  // namespace rheosim::hw
