#include "platform/app/scenario_inputs.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <new>

#include <fcntl.h>
#include <unistd.h>

#include "platform/resource_report.hpp"
#include "sw/io/output_file.hpp"
#include "sw/io/output_set.hpp"
#include "sw/io/text_output.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario_file.hpp"

namespace rheosim::app {

namespace {

// Counts that are rounded to 64-bit integers, and times that become SystemC times (64-bit
// picoseconds, about 1.8e7 s), must fit.
void check_run_lengths(const Scenario& scenario, const platform::PlatformConfig& config) {
  const double steps_per_period = 1.0 / (config.host.haptic_rate_hz * scenario.time.dt_s);
  if (!(steps_per_period <= 9e15))
    throw ConfigError("host.haptic_rate_hz: a haptic period of " +
                      format_double(1.0 / config.host.haptic_rate_hz) + " s is more than 9e15 " +
                      "steps of " + format_double(scenario.time.dt_s) + " s");
  if (scenario.time.duration_s > 1e6)
    throw ConfigError(
        "time.duration_s: at most 1e6 s can be simulated (SystemC's time range), "
        "got " +
        format_double(scenario.time.duration_s));
}

}  // namespace

ScenarioInputs check_scenario_document(nlohmann::json document,
                                       const std::vector<std::string>& override_keys) {
  ScenarioInputs in;
  in.document = std::move(document);
  in.effective = ConfigRecord(override_keys);
  try {
    const ConfigRecording recording(in.effective);
    const ConfigObject root(in.document, "");
    in.scenario = read_scenario(root);
    in.config = platform::read_platform_config(root);
    root.finish();
    check_run_lengths(in.scenario, in.config);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::bad_alloc&) {  // not the input's fault: the machine's memory ran out
    throw;
  } catch (const std::exception& e) {  // ObjectError: it names the node or element
    throw ConfigError(e.what());
  }
  return in;
}

void check_run_inputs(const ScenarioInputs& in) {
  try {
    platform::resource_report(in.scenario, in.config);  // an unknown device or a bad cost table
  } catch (const ConfigError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(e.what());
  }
  if (in.config.partition == Partition::hw_integrate &&
      in.scenario.time.integrator == Integrator::rk4)
    throw ConfigError(
        "time.integrator: the accelerator's node-update unit integrates semi-implicit "
        "Euler; use partition sw-integrate (the host integrates) for rk4");
  if (in.scenario.output.raw_fixed) {
    if (in.config.accelerator.number_format != hw::NumberFormat::fixed)
      throw ConfigError(std::string("output.raw_fixed: the raw fixed-point state needs "
                                    "accelerator.number_format = fixed, got ") +
                        hw::to_string(in.config.accelerator.number_format));
    if (in.config.partition != Partition::hw_integrate)
      throw ConfigError(
          "output.raw_fixed: with partition sw-integrate the host integrates in float64 and the "
          "outputs hold its state, not the device's; use partition hw-integrate");
    if (in.scenario.object.element_count() > in.config.accelerator.element_capacity)
      throw ConfigError(
          "output.raw_fixed: the object's " + std::to_string(in.scenario.object.element_count()) +
          " elements exceed accelerator.element_capacity (" +
          std::to_string(in.config.accelerator.element_capacity) +
          "): a streamed table's D words pass through DRAM as float64, so the device holds no "
          "raw D to write");
  }
  // An element table beyond local memory is streamed from DRAM each pass, where something
  // can hold it between passes (the device refuses the rest too, less helpfully).
  const hw::AcceleratorConfig& a = in.config.accelerator;
  const std::size_t elements = in.scenario.object.element_count();
  if (elements > a.element_capacity) {
    const std::string beyond = "the object's " + std::to_string(elements) +
                               " elements exceed accelerator.element_capacity (" +
                               std::to_string(a.element_capacity) + ")";
    if (a.fabric == hw::Fabric::spatial)
      throw ConfigError("accelerator.element_capacity: " + beyond +
                        ", and the spatial fabric has a circuit per element: its table cannot "
                        "be streamed from DRAM");
    if (a.overlap == hw::Overlap::streaming)
      throw ConfigError("accelerator.overlap: " + beyond +
                        "; streaming overlap needs the whole table in local memory (a streamed "
                        "table is modelled with overlap none)");
  }
}

std::optional<ScenarioInputs> read_scenario_inputs(const char* command, const std::string& file,
                                                   const std::vector<std::string>& overrides) {
  nlohmann::json document;
  try {
    document = load_scenario_document(file, platform::canonical_overrides(overrides));
  } catch (const ConfigError& e) {  // the message names the file or the --set
    std::cerr << "rheosim " << command << ": " << e.what() << "\n";
    return std::nullopt;
  }
  try {
    return check_scenario_document(std::move(document), platform::override_keys(overrides));
  } catch (const ConfigError& e) {  // it names the key
    std::cerr << "rheosim " << command << ": " << file << ": " << e.what() << "\n";
    return std::nullopt;
  }
}

}  // namespace rheosim::app

namespace rheosim::app {

bool prepare_output_dir(const char* command, const std::string& out_dir,
                        const std::vector<std::string>& set_files) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  std::string why = ec ? ec.message() : "";
  if (why.empty()) {
    std::string probe = out_dir + "/.rheosim-write-check-XXXXXX";
    const int fd = ::mkstemp(probe.data());
    if (fd < 0) {
      why = std::string("cannot create a file in it: ") + std::strerror(errno);
    } else {
      ::close(fd);
      ::unlink(probe.c_str());
    }
  }
  if (why.empty()) {
    try {
      OutputSet::check(out_dir, set_files);
    } catch (const OutputPathError& e) {
      why = "'" + summarize_text(e.path, 4096) + "': " + e.reason;
    }
  }
  if (why.empty()) return true;
  std::cerr << "rheosim " << command << ": --out '" << summarize_text(out_dir, 4096) << "': " << why
            << "\n";
  return false;
}

bool check_output_files(const char* command,
                        const std::vector<std::pair<std::string, std::string>>& outputs) {
  for (const auto& [option, path] : outputs) {
    if (path.empty()) continue;
    try {
      check_output_file(path);
    } catch (const OutputPathError& e) {
      std::cerr << "rheosim " << command << ": " << option << " '" << summarize_text(path, 4096)
                << "': " << e.reason << "\n";
      return false;
    }
  }
  return true;
}

std::string effective_config_text(const ConfigRecord& record) {
  auto text = [](const nlohmann::json& v) {
    if (v.is_null()) return std::string("-");
    if (v.is_string()) return summarize_text(v.get<std::string>(), 40);
    if (v.is_number_float()) {
      std::string number;
      append_double(number, v.get<double>());  // 70, not 70.0
      return number;
    }
    return summarize_text(v.dump(), 40);
  };
  std::vector<std::array<std::string, 5>> rows = {
      {"key", "value", "default", "source", "module path"}};
  for (const ConfigEntry& e : record.entries())
    rows.push_back({e.key, text(e.value), text(e.default_value), e.source,
                    platform::module_parameter_path(e.key)});
  std::array<std::size_t, 5> width{};
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size(); ++c)
      width[c] = std::max(width[c], row[c].size());
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c)
      line += row[c] + (c + 1 < row.size() ? std::string(width[c] - row[c].size() + 2, ' ') : "");
    while (!line.empty() && line.back() == ' ')
      line.pop_back();
    out += line + "\n";
  }
  return out;
}

bool check_dump_config(const char* command, const std::string& file, const std::string& scenario) {
  if (file.empty()) return true;
  std::error_code ec;
  if (std::filesystem::equivalent(file, scenario, ec)) {
    std::cerr << "rheosim " << command << ": --dump-config '" << summarize_text(file, 4096)
              << "': it is the scenario file; give another file\n";
    return false;
  }
  return check_output_files(command, {{"--dump-config", file}});
}

namespace {

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  const std::filesystem::path pa = std::filesystem::absolute(a, ec).lexically_normal();
  const std::filesystem::path pb = std::filesystem::absolute(b, ec).lexically_normal();
  if (pa == pb) return true;
  std::error_code ea, eb;
  if (std::filesystem::exists(a, ea) && std::filesystem::exists(b, eb))
    return std::filesystem::equivalent(a, b, ec);
  return false;
}

}  // namespace

bool check_distinct_outputs(const char* command,
                            const std::vector<std::pair<std::string, std::string>>& outputs,
                            const std::string& scenario) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [option, path] = outputs[i];
    if (path.empty()) continue;
    if (same_file(path, scenario)) {
      std::cerr << "rheosim " << command << ": " << option << " '" << summarize_text(path, 4096)
                << "': it is the scenario file; give another file\n";
      return false;
    }
    for (std::size_t k = 0; k < i; ++k)
      if (!outputs[k].second.empty() && same_file(path, outputs[k].second)) {
        std::cerr << "rheosim " << command << ": " << outputs[k].first << " and " << option
                  << " name the same file '" << summarize_text(path, 4096)
                  << "'; give each its own\n";
        return false;
      }
  }
  return true;
}

void add_dump_config_option(CLI::App* cmd, bool& given, std::string& file) {
  cmd->add_option_function<std::vector<std::string>>(
         "--dump-config",
         [&given, &file](const std::vector<std::string>& v) {
           given = true;
           file = v.empty() ? "" : v.front();
         },
         "Every effective parameter with its value, default, source and module path: printed "
         "(and nothing run) without FILE; with FILE written there as JSON before the run "
         "(report.json holds it too, as config)")
      ->expected(0, 1)
      ->type_name("[FILE]");
}

CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0))
          return "must be a finite number > 0, got '" + summarize_text(text) + "'";
        return "";
      },
      "NUMBER > 0");
}

void add_progress_option(CLI::App* cmd, double& interval_s) {
  cmd->add_option("--progress", interval_s,
                  "Progress (steps, simulated time, time left) on standard error: redrawn on a "
                  "terminal, otherwise a line every this many seconds (default 5; 0: none)")
      ->check(CLI::Range(0.0, 1e6))
      ->type_name("SECONDS");
}

void add_memory_option(CLI::App* cmd, std::optional<double>& limit_mb) {
  cmd->add_option("--max-memory-mb", limit_mb,
                  "Refuse lattices estimated to need more memory than this [MiB] (default: the "
                  "memory available now)")
      ->check(positive_number());
}

}  // namespace rheosim::app
