#include <cstdlib>
#include <exception>
#include <iostream>

#include "platform/app/commands.hpp"
#include "sw/util/version.hpp"

int main(int argc, char** argv) {
  // Our own report says what ran; SystemC's banner would only clutter standard output.
  setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 0);
  CLI::App app{
      "rheosim: co-simulation of an FPGA accelerator for virtual rheological objects.\n"
      "Commands: golden (reference simulator), run (co-simulation), sweep (design space),\n"
      "feasibility (deadlines), resources (FPGA estimate), regress (regression suites),\n"
      "wordlength (fixed-point formats for a position error budget),\n"
      "fit (a material fitted to a measured creep, relaxation or indentation curve)."};
  app.set_version_flag("--version", rheosim::version_text());
  app.require_subcommand(1);
  int exit_code = rheosim::app::kExitOk;
  rheosim::app::add_golden_command(app, exit_code);
  rheosim::app::add_run_command(app, exit_code);
  rheosim::app::add_sweep_command(app, exit_code);
  rheosim::app::add_feasibility_command(app, exit_code);
  rheosim::app::add_resources_command(app, exit_code);
  rheosim::app::add_regress_command(app, exit_code);
  rheosim::app::add_wordlength_command(app, exit_code);
  rheosim::app::add_fit_command(app, exit_code);
  rheosim::app::add_rtl_command(app, exit_code);
  rheosim::app::add_synth_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : rheosim::app::kExitBadInput;
  } catch (const std::exception& e) {
    // Anything a command did not classify is still reported, never a crash.
    std::cerr << "rheosim: error: " << rheosim::app::error_text(e) << "\n";
    return rheosim::app::kExitRunFailed;
  }
  return exit_code;
}
