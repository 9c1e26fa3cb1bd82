#pragma once

// Runs the rheosim executable on a scenario document, as a user would, and reads back what it
// wrote. Each co-simulation needs a process of its own (SystemC elaborates once per process),
// so tests that compare configurations run the program several times.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/read_files.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim::testing {

struct CliRun {
  int exit_code = -1;
  std::string output;
  std::string out_dir;
  nlohmann::json report;  // report.json, when written
};

inline nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// `command` is "golden" or "run"; `name` keeps the files of several runs apart. Each of `sets`
// goes to the program as one --set argument; `extra` are further arguments, one entry each.
inline CliRun run_rheosim(const std::string& command, const nlohmann::json& scenario,
                          const std::string& name, const std::vector<std::string>& sets = {},
                          const std::vector<std::string>& extra = {}) {
  const std::string dir = test_temp_dir();
  const std::string file = dir + "/" + name + ".json";
  std::ofstream(file) << scenario.dump(2);
  CliRun r;
  r.out_dir = dir + "/" + name + "_out";
  std::vector<std::string> args = {RHEOSIM_EXE, command, file, "-q", "--out", r.out_dir};
  for (const std::string& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  args.insert(args.end(), extra.begin(), extra.end());
  const CommandResult c = run_argv(args);
  r.exit_code = c.exit_code;
  r.output = c.output;
  std::ifstream in(r.out_dir + "/report.json");
  if (in) r.report = nlohmann::json::parse(in, nullptr, false);
  return r;
}

// The scenario files in `dir`, sorted; sweep and feasibility files (which name a base
// scenario instead of being one) and regression suites (which list cases) left out.
inline std::vector<std::string> shipped_scenarios(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    const nlohmann::json file = nlohmann::json::parse(in);
    if (!file.contains("base") && !file.contains("cases")) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace rheosim::testing
