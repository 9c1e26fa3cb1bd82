#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "platform/platform_config.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim::app {

// What every command that takes a scenario reads: the document as run (overrides applied),
// the physical scenario, and the co-simulation's sections (checked even where unused, so a
// typo there is caught early).
struct ScenarioInputs {
  nlohmann::json document;
  Scenario scenario;
  platform::PlatformConfig config;
  // Every parameter read, with its value, default and source (the effective configuration).
  ConfigRecord effective;
};

// Checks a scenario document (overrides applied) as every command does; throws ConfigError
// naming the key. `override_keys`: the keys of the overrides applied, for the sources of the
// effective configuration.
ScenarioInputs check_scenario_document(nlohmann::json document,
                                       const std::vector<std::string>& override_keys = {});

// What `rheosim run` checks beyond that: the resource model's device and cost table, and a
// partition that can run the integrator. Throws ConfigError naming the key.
void check_run_inputs(const ScenarioInputs& in);

// Reads and checks `file` with `overrides` (keys may be module paths: soc.accelerator.x). On bad
// input prints "rheosim COMMAND: ..." naming the file (and the key) on standard error and returns
// nothing.
std::optional<ScenarioInputs> read_scenario_inputs(const char* command, const std::string& file,
                                                   const std::vector<std::string>& overrides);

// Creates `out_dir` (with its parents) and checks that a file can be created in it, before any
// work starts: an --out that cannot be written is bad input, not a failed run. With
// `set_files`, the members of the OutputSet the command will publish there are checked too
// (OutputSet::check: a directory or a FIFO where one of them goes). On failure prints
// "rheosim COMMAND: --out 'DIR': why" and returns false.
bool prepare_output_dir(const char* command, const std::string& out_dir,
                        const std::vector<std::string>& set_files = {});

// Checks each single-file output the command will write, (option, path) with an empty path for
// one not given, by the output rule (check_output_file), before anything runs. On the first
// that fails prints "rheosim COMMAND: --vcd 'PATH': why" and returns false.
bool check_output_files(const char* command,
                        const std::vector<std::pair<std::string, std::string>>& outputs);

// The effective configuration as a table for a terminal: key, value, default, source and, for
// a module's parameter, its module path.
std::string effective_config_text(const ConfigRecord& record);

// --dump-config [FILE] of run and golden: with no FILE prints the table on standard output
// (`dump_to_stdout`), with one checks FILE by the output rule and refuses the scenario file
// itself. Returns false after printing "rheosim COMMAND: --dump-config 'FILE': why".
bool check_dump_config(const char* command, const std::string& file, const std::string& scenario);
// No two of `outputs` (option, path; empty paths skipped) name the same file, and none names
// the scenario file `scenario`: each would overwrite the other. Same file: the same
// lexically-normal absolute path, or std::filesystem::equivalent when both exist. Prints an
// error naming both options and returns false otherwise.
bool check_distinct_outputs(const char* command,
                            const std::vector<std::pair<std::string, std::string>>& outputs,
                            const std::string& scenario);

// Registers --dump-config on `cmd`: `given` is set when it is on the command line, `file` to
// its value ("" for none).
void add_dump_config_option(CLI::App* cmd, bool& given, std::string& file);

// Registers --progress SECONDS on `cmd`: seconds between progress lines when standard error is
// not a terminal (on one, the line is redrawn in place); 0 turns progress off.
void add_progress_option(CLI::App* cmd, double& interval_s);

// Registers --max-memory-mb on `cmd`: the memory a lattice may be planned to need.
void add_memory_option(CLI::App* cmd, std::optional<double>& limit_mb);

// An option's check that its value is a finite number > 0: "OPTION: must be a finite number
// > 0, got nan" (CLI11's own ranges print the largest double in full).
CLI::Validator positive_number();

}  // namespace rheosim::app
