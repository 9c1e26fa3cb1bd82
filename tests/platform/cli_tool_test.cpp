// What a SystemC user expects of the tool: the effective configuration with its sources, the
// version, parameters by module path, log levels per module, FST and transaction traces with a
// signal filter, and frames that meshio reads.

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sw/golden/golden_model.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/vcd_reader.hpp"

namespace rheosim::testing {
namespace {

namespace fs = std::filesystem;

const std::string kSource = RHEOSIM_SOURCE_DIR;

nlohmann::json short_cube() {
  nlohmann::json doc = small_pressed_cube(0.002, 0.004);
  doc["check"] = {{"every_steps", 1}};
  return doc;
}

// ------------------------------------------------------------------ effective configuration

// A table of a doc: the rows under the first table after the line `heading`, as cells.
std::vector<std::vector<std::string>> doc_table(const std::string& file,
                                                const std::string& heading) {
  std::istringstream in(read_text(kSource + "/" + file));
  std::vector<std::vector<std::string>> rows;
  bool found = false, inside = false;
  for (std::string line; std::getline(in, line);) {
    if (!found) {
      found = line == heading;
      continue;
    }
    if (line.rfind("|", 0) != 0) {
      if (inside) break;
      continue;
    }
    inside = true;
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(1));
    for (std::string cell; std::getline(ss, cell, '|');) {
      while (!cell.empty() && cell.front() == ' ')
        cell.erase(cell.begin());
      while (!cell.empty() && cell.back() == ' ')
        cell.pop_back();
      cells.push_back(cell);
    }
    if (cells.size() >= 2 && cells[0] != "key" && cells[0].rfind("---", 0) != 0)
      rows.push_back(cells);
  }
  EXPECT_TRUE(found) << file << " has no line '" << heading << "'";
  return rows;
}

// The `names` of a cell, in order: "`a`, `b`" -> a, b.
std::vector<std::string> backticked(const std::string& cell) {
  std::vector<std::string> names;
  for (std::size_t at = cell.find('`'); at != std::string::npos;) {
    const std::size_t end = cell.find('`', at + 1);
    if (end == std::string::npos) break;
    names.push_back(cell.substr(at + 1, end - at - 1));
    at = cell.find('`', end + 1);
  }
  return names;
}

// A documented default as a value: a number (2^N too), `true`/`false`, a `string` or
// `"string"`; null when the docs give prose ("see ...").
nlohmann::json doc_value(std::string text) {
  while (!text.empty() && text.back() == ' ')
    text.pop_back();
  if (text.size() > 2 && text.front() == '`') {
    text = text.substr(1, text.find('`', 1) - 1);
    if (text == "true" || text == "false") return text == "true";
    if (text.size() > 1 && text.front() == '"') return text.substr(1, text.size() - 2);
    if (text.front() == '[' || text.front() == '{')  // a list or an object, as JSON
      return nlohmann::json::parse(text, nullptr, false);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end && *end == '\0' && !text.empty()) return v;
    return text;
  }
  const std::string first = text.substr(0, text.find(' '));
  if (first.rfind("2^", 0) == 0) return std::ldexp(1.0, std::stoi(first.substr(2)));
  char* end = nullptr;
  const double v = std::strtod(first.c_str(), &end);
  if (!first.empty() && end && *end == '\0') return v;
  return nullptr;
}

// Every key the docs' settings tables name, with its documented default where the docs state
// one plainly: key -> default (null: prose).
std::map<std::string, nlohmann::json> documented_settings() {
  std::map<std::string, nlohmann::json> keys;
  auto add = [&](const std::vector<std::vector<std::string>>& rows, const std::string& prefix) {
    for (const auto& row : rows) {
      const std::vector<std::string> names = backticked(row[0]);
      // Defaults listed in the same order as the keys ("50, 20").
      std::vector<std::string> defaults;
      std::stringstream ss(row[1]);
      for (std::string d; std::getline(ss, d, ',');)
        defaults.push_back(d.substr(d.find_first_not_of(' ')));
      for (std::size_t i = 0; i < names.size(); ++i)
        keys[prefix + names[i]] =
            defaults.size() == names.size() ? doc_value(defaults[i]) : doc_value(row[1]);
    }
  };
  add(doc_table("docs/cosimulation.md", "### `accelerator`"), "accelerator.");
  add(doc_table("docs/cosimulation.md", "### `bus`, `dram`, `host`, `partition`, `check`, `trace`"),
      "");
  add(doc_table("docs/scenarios.md", "## `time`"), "time.");
  add(doc_table("docs/scenarios.md", "## `output`"), "output.");
  add(doc_table("docs/scenarios.md", "## `limits`"), "limits.");
  return keys;
}

// Every parameter the docs list is in the effective configuration with the default the docs
// state; a key the scenario file gives has source "scenario" and the file's value, an override
// "--set" (by its module path too), and everything else "default" with the default as value.
TEST(EffectiveConfig, ListsEveryDocumentedParameterWithItsDefaultAndSource) {
  nlohmann::json doc = short_cube();
  doc["bus"] = {{"width_bytes", 32}};
  const std::string file = write_scenario("config", doc);
  const std::string dump = test_temp_dir() + "/effective.json";
  const std::string out = test_temp_dir() + "/out";
  const CommandResult r =
      run_program({RHEOSIM_EXE, "run", file, "-q", "--set", "soc.accelerator.element_units=7",
                   "--set", "host.haptic_rate_hz=500", "--dump-config", dump, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json config = read_json_file(dump);
  EXPECT_EQ(read_json_file(out + "/report.json")["config"], config) << "report.json's config";

  const auto documented = documented_settings();
  ASSERT_GT(documented.size(), 50u);
  for (const auto& [key, default_value] : documented) {
    if (key == "accelerator.fixed_point") continue;  // an object of its own keys
    ASSERT_TRUE(config.contains(key)) << key << " is documented but not in the dump";
    const nlohmann::json& e = config[key];
    if (default_value.is_null()) continue;
    if (e["default"].is_number()) {
      EXPECT_DOUBLE_EQ(e["default"].get<double>(), default_value.get<double>()) << key;
    } else {
      EXPECT_EQ(e["default"], default_value) << key;
    }
  }
  EXPECT_EQ(config["accelerator.element_units"]["value"], 7);
  EXPECT_EQ(config["accelerator.element_units"]["source"], "--set");
  EXPECT_EQ(config["host.haptic_rate_hz"]["value"], 500.0);
  EXPECT_EQ(config["host.haptic_rate_hz"]["source"], "--set");
  EXPECT_EQ(config["bus.width_bytes"]["value"], 32);
  EXPECT_EQ(config["bus.width_bytes"]["source"], "scenario");
  EXPECT_EQ(config["time.dt_s"]["source"], "scenario");
  // The default tolerances are derived from the number format (float64, colored order).
  EXPECT_EQ(config["check.tolerance_m"]["source"], "derived");
  EXPECT_GT(config["check.tolerance_m"]["value"].get<double>(), 0.0);
  // The document as run (the name a file without one takes from its file name, say).
  const nlohmann::json as_run = read_json_file(out + "/report.json")["scenario_document"];
  for (const auto& [key, e] : config.items()) {
    if (e["source"] == "default") {
      EXPECT_EQ(e["value"], e["default"]) << key;
    }
    if (e["source"] == "scenario") {
      // The value the file gives, at its dotted key.
      const nlohmann::json* node = &as_run;
      std::stringstream parts(key);
      for (std::string part; node && std::getline(parts, part, '.');)
        node = node->contains(part) ? &(*node)[part] : nullptr;
      ASSERT_NE(node, nullptr) << key << " says scenario, but the file has no such key";
      if (node->is_number() && e["value"].is_number()) {
        EXPECT_EQ(node->get<double>(), e["value"].get<double>()) << key;
      } else if (!node->is_object()) {
        EXPECT_EQ(*node, e["value"]) << key;
      }
    }
  }
  // The module path and the scenario key are one parameter: the runs are the same.
  const CommandResult plain =
      run_program({RHEOSIM_EXE, "run", file, "-q", "--set", "accelerator.element_units=7", "--set",
                   "host.haptic_rate_hz=500", "--out", out + "_plain"});
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(read_json_file(out + "_plain/report.json")["hw"],
            read_json_file(out + "/report.json")["hw"]);
}

// Without FILE the table is printed and nothing runs; golden lists only what it reads.
TEST(EffectiveConfig, PrintedWithoutAFileAndNothingRuns) {
  const std::string file = write_scenario("config", short_cube());
  const std::string out = test_temp_dir() + "/out";
  const CommandResult r = run_program(
      {RHEOSIM_EXE, "run", file, "--dump-config", "--set", "soc.bus.width_bytes=64", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::regex_search(
      r.output, std::regex("\nbus\\.width_bytes +64 +16 +--set +soc\\.bus\\.width_bytes\n")))
      << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("\ntime\\.integrator +semi-implicit-euler "
                                                     "+semi-implicit-euler +default\n")))
      << r.output;
  EXPECT_FALSE(fs::exists(out + "/report.json")) << "it ran";
  const CommandResult g = run_program({RHEOSIM_EXE, "golden", file, "--dump-config"});
  ASSERT_EQ(g.exit_code, 0) << g.output;
  EXPECT_TRUE(contains(g.output, "\ntime.dt_s ")) << g.output;
  EXPECT_FALSE(contains(g.output, "accelerator.")) << "golden has no accelerator: " << g.output;
  // The scenario file itself is never overwritten.
  const CommandResult self = run_program({RHEOSIM_EXE, "run", file, "--dump-config", file});
  EXPECT_EQ(self.exit_code, 2) << self.output;
  EXPECT_TRUE(contains(self.output, "it is the scenario file")) << self.output;
  EXPECT_EQ(read_json_file(file), short_cube());
}

// --print-hierarchy shows each module's parameters under it, by module path, with value,
// source and default.
TEST(EffectiveConfig, HierarchyShowsParametersBesideTheirModules) {
  const std::string file = write_scenario("hierarchy", short_cube());
  const CommandResult r =
      run_program({RHEOSIM_EXE, "run", file, "--print-hierarchy", "--set",
                   "soc.accelerator.banks=8", "--set", "dram.read_latency_ns=70"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // A parameter line follows its module's line (and the module's other parameters).
  std::istringstream lines(r.output);
  std::string module;
  std::map<std::string, std::string> owner;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  ", 0) == 0)
      owner[line.substr(2, line.find(' ', 2) - 2)] = module;
    else
      module = line.substr(0, line.find(' '));
  }
  EXPECT_EQ(owner["soc.accelerator.banks"], "soc.accelerator") << r.output;
  EXPECT_EQ(owner["soc.dram.read_latency_ns"], "soc.dram") << r.output;
  EXPECT_EQ(owner["soc.bus.width_bytes"], "soc.bus") << r.output;
  EXPECT_EQ(owner["soc.host.haptic_rate_hz"], "soc.host") << r.output;
  EXPECT_TRUE(contains(r.output, "\n  soc.accelerator.banks = 8 (--set, default 64)\n"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "\n  soc.dram.read_latency_ns = 70 (--set, default 50)\n"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "\n  soc.bus.width_bytes = 16 (default)\n")) << r.output;
}

// --version, and the version and source commit of every report: the project's version from
// CMakeLists.txt, and a commit of the source tree's history (HEAD when the binary was built
// after the last commit; an ancestor when a commit came after the build), "-modified" when the
// tree differed from it, or "unknown" outside git.
TEST(Version, InEveryReport) {
  const std::string cmake = read_text(kSource + "/CMakeLists.txt");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(cmake, m, std::regex("project\\(rheosim VERSION ([0-9.]+)")));
  const std::string version = m[1];
  const CommandResult r = run_program({RHEOSIM_EXE, "--version"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(std::regex_search(
      r.output, m,
      std::regex("^rheosim " + version + " \\(source ([0-9a-f]{40}(-modified)?|unknown)\\)\n")))
      << r.output;
  const std::string source = m[1];
  const std::string commit = source.substr(0, 40);
  const bool in_git =
      run_program({"/usr/bin/git", "-C", kSource, "rev-parse", "HEAD"}).exit_code == 0;
  if (in_git) {
    ASSERT_NE(source, "unknown");
    const CommandResult ancestor =
        run_program({"/usr/bin/git", "-C", kSource, "merge-base", "--is-ancestor", commit, "HEAD"});
    EXPECT_EQ(ancestor.exit_code, 0) << commit << " is not in the source tree's history";
  }
  const std::string file = write_scenario("version", short_cube());
  for (const char* command : {"golden", "run"}) {
    const std::string out = test_temp_dir() + "/" + command;
    ASSERT_EQ(run_program({RHEOSIM_EXE, command, file, "-q", "--out", out}).exit_code, 0);
    const nlohmann::json report = read_json_file(out + "/report.json");
    EXPECT_EQ(report["version"], version) << command;
    EXPECT_EQ(report["source_commit"], source) << command;
  }
}

// ------------------------------------------------------------------- report.json's keys

// A report's leaf keys, dotted (an array or an empty object is a leaf; so are the scenario
// document as run and the configuration, whose keys are the scenario's, not the report's).
void leaf_keys(const nlohmann::json& j, const std::string& prefix, std::set<std::string>& out) {
  if (j.is_object() && !j.empty() && prefix != "scenario_document" && prefix != "config") {
    for (auto it = j.begin(); it != j.end(); ++it)
      leaf_keys(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else {
    out.insert(prefix);
  }
}

// The docs' `a.{b,c}` as a.b and a.c.
std::vector<std::string> expand_braces(const std::string& pattern) {
  const std::size_t open = pattern.find('{');
  const std::size_t close = pattern.find('}', open);
  if (open == std::string::npos || close == std::string::npos) return {pattern};
  std::vector<std::string> out;
  std::stringstream alternatives(pattern.substr(open + 1, close - open - 1));
  for (std::string alternative; std::getline(alternatives, alternative, ',');) {
    alternative.erase(0, alternative.find_first_not_of(' '));
    for (const std::string& e :
         expand_braces(pattern.substr(0, open) + alternative + pattern.substr(close + 1)))
      out.push_back(e);
  }
  return out;
}

// A key is documented when a pattern names it, names an object holding it (the scenario
// document, the configuration, a histogram) or matches it with `*`.
std::string undocumented(const std::set<std::string>& keys, const std::vector<std::string>& cells) {
  std::vector<std::string> patterns;
  for (const std::string& cell : cells)
    for (const std::string& name : backticked(cell))
      for (const std::string& p : expand_braces(name))
        patterns.push_back(p);
  std::string missing;
  for (const std::string& key : keys) {
    const bool found = std::any_of(patterns.begin(), patterns.end(), [&](const std::string& p) {
      return key == p || key.rfind(p + ".", 0) == 0 || ::fnmatch(p.c_str(), key.c_str(), 0) == 0;
    });
    if (!found) missing += key + "\n";
  }
  return missing;
}

// Every key a run's report.json holds is in the docs' table of the report (docs/cosimulation.md
// for run, under both timing models and both hazard controls, with --ranges and an early stop;
// docs/scenarios.md's outputs for golden).
TEST(ReportKeys, EveryKeyARunWritesIsInTheDocs) {
  nlohmann::json doc = short_cube();
  const std::string file = write_scenario("keys", doc);
  std::set<std::string> run_keys, golden_keys;
  const std::vector<std::vector<std::string>> runs = {
      {},
      {"--set", "accelerator.model=structural", "--set", "accelerator.hazard_control=elastic"},
      {"--set", "accelerator.number_format=fixed", "--ranges", "--stop-beyond-position-m", "1e-30"},
      {"--set", "partition=sw-integrate"}};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string out = test_temp_dir() + "/keys_run" + std::to_string(i);
    std::vector<std::string> argv = {RHEOSIM_EXE, "run", file, "-q", "--out", out};
    argv.insert(argv.end(), runs[i].begin(), runs[i].end());
    const CommandResult r = run_program(argv);
    ASSERT_TRUE(r.exit_code == 0 || (i == 2 && r.exit_code == 3)) << r.output;
    leaf_keys(read_json_file(out + "/report.json"), "", run_keys);
  }
  ASSERT_TRUE(run_keys.count("stop.reason")) << "the early stop ran";
  ASSERT_TRUE(run_keys.count("hw.stall_cycles.fifo_full")) << "the elastic run ran";
  std::vector<std::string> table;
  for (const auto& row : doc_table("docs/cosimulation.md", "## The report"))
    table.push_back(row[0]);
  EXPECT_EQ(undocumented(run_keys, table), "");

  const std::string out = test_temp_dir() + "/keys_golden";
  ASSERT_EQ(run_program({RHEOSIM_EXE, "golden", file, "-q", "--out", out}).exit_code, 0);
  leaf_keys(read_json_file(out + "/report.json"), "", golden_keys);
  std::vector<std::string> outputs;
  for (const auto& row : doc_table("docs/scenarios.md", "## Outputs"))
    if (row[0] == "`report.json`") outputs.push_back(row[1]);
  ASSERT_EQ(outputs.size(), 1u);
  EXPECT_EQ(undocumented(golden_keys, outputs), "");
}

// ---------------------------------------------------------------------------- synopses

// The synopsis of `command` in a doc: the line of a code block that starts "rheosim COMMAND "
// and holds an option in brackets, with the indented lines that continue it.
std::string synopsis(const std::string& file, const std::string& command) {
  std::istringstream in(read_text(kSource + "/" + file));
  std::string found;
  for (std::string line; std::getline(in, line);) {
    if (!found.empty()) {
      if (line.rfind("  ", 0) != 0) break;
      found += " " + line;
      continue;
    }
    if (line.rfind("rheosim " + command + " ", 0) == 0 && contains(line, "[")) found = line;
  }
  return found;
}

// The options a command's --help lists (--help itself aside): long name -> short name or "".
std::map<std::string, std::string> help_options(const std::string& command) {
  const CommandResult r = run_program({RHEOSIM_EXE, command, "--help"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::map<std::string, std::string> options;
  const std::regex option("^  (-[a-z]),?(--[a-z-]+)|^  (--[a-z-]+)");
  std::istringstream in(r.output);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, option)) continue;
    if (m[3].matched)
      options[m[3]] = "";
    else
      options[m[2]] = m[1];
  }
  options.erase("--help");
  return options;
}

// Every option of every command is in its synopsis, in the README where it has one and in the
// doc that describes the command.
TEST(Synopses, ListEveryOptionOfTheirCommand) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
      {"run", {"README.md", "docs/cosimulation.md"}},
      {"golden", {"README.md"}},
      {"sweep", {"docs/exploration.md"}},
      {"feasibility", {"docs/exploration.md"}},
      {"regress", {"README.md", "docs/regression.md"}},
      {"wordlength", {"docs/numerics.md"}},
      {"fit", {"README.md", "docs/objects.md"}}};
  for (const auto& [command, files] : commands) {
    const std::map<std::string, std::string> options = help_options(command);
    EXPECT_GE(options.size(), 2u) << command;
    for (const std::string& file : files) {
      const std::string text = synopsis(file, command);
      ASSERT_FALSE(text.empty()) << file << " has no synopsis of " << command;
      for (const auto& [option, short_name] : options)
        EXPECT_TRUE(std::regex_search(
            text, std::regex("(^|[\\[ ])(" + option + (short_name.empty() ? "" : "|" + short_name) +
                             ")([\\] ]|$)")))
            << file << ": the synopsis of " << command << " lacks " << option << ": " << text;
    }
  }
}

// The docs speak of the project only: no commit hashes (seven or more hex digits with a letter
// and a digit, not a 0x number), issue numbers or branch names.
TEST(Docs, NameNoCommitIssueOrBranch) {
  std::vector<std::string> files = {"README.md"};
  for (const auto& e : fs::directory_iterator(kSource + "/docs"))
    if (e.path().extension() == ".md") files.push_back("docs/" + e.path().filename().string());
  ASSERT_GE(files.size(), 10u);
  const std::regex hash(
      "(^|[^0-9a-fx.])((?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40})"
      "(?![0-9a-f])");
  const std::regex issue("\\b[Ii]ssues? #?[0-9]+|\\bbranch(es)? [a-z]|#[0-9]+\\b");
  for (const std::string& file : files) {
    std::istringstream in(read_text(kSource + "/" + file));
    int n = 0;
    for (std::string line; std::getline(in, line);) {
      ++n;
      std::smatch m;
      EXPECT_FALSE(std::regex_search(line, m, hash)) << file << ":" << n << ": " << m[2];
      EXPECT_FALSE(std::regex_search(line, m, issue)) << file << ":" << n << ": " << m[0];
    }
  }
}

// ---------------------------------------------------------------------------------- logs

struct LogLine {
  double t_s;
  std::string level, module, message;
};

std::vector<LogLine> log_lines(const std::string& output) {
  std::vector<LogLine> lines;
  const std::regex line("^\\[([0-9.]+) s\\] (\\w+) +([a-z_0-9.]+): (.*)$");
  std::istringstream in(output);
  for (std::string text; std::getline(in, text);) {
    std::smatch m;
    if (std::regex_match(text, m, line)) lines.push_back({std::stod(m[1]), m[2], m[3], m[4]});
  }
  return lines;
}

// A cube under a constant force, 250 steps of 20 us at a 1 kHz haptic rate: five RUNs of 50.
nlohmann::json five_runs() {
  nlohmann::json doc = cube(3, 0.01, 1e-3, 200.0, 2.0, 60.0);
  doc["fixed_nodes"] = {{"face", "z-"}};
  doc["loads"] = {{{"type", "force"}, {"nodes", {{"face", "z+"}}}, {"force", {0, 0, -0.01}}}};
  doc["time"] = {{"dt_s", 2e-5}, {"duration_s", 0.005}};
  return doc;
}

// Levels per module: a module's level holds for the modules inside it, each line names its
// module and the simulated time, and a line below a module's level is not printed.
TEST(Logs, LevelsPerModuleWithTheModulesNameAndTimeOnEachLine) {
  const std::string file = write_scenario("log", five_runs());
  const CommandResult verbose =
      run_program({RHEOSIM_EXE, "run", file, "-q", "--log", "soc.accelerator=verbose"});
  ASSERT_EQ(verbose.exit_code, 0) << verbose.output;
  const auto lines = log_lines(verbose.output);
  int runs = 0;
  double last = -1;
  for (const LogLine& l : lines) {
    EXPECT_EQ(l.module.rfind("soc.accelerator", 0), 0u) << "outside soc.accelerator: " << l.module;
    EXPECT_NE(l.level, "debug") << l.message;
    EXPECT_GE(l.t_s, last) << l.message;
    last = l.t_s;
    if (l.module == "soc.accelerator.controller" && l.message == "RUN starts: 50 steps") ++runs;
  }
  EXPECT_EQ(runs, 5) << verbose.output;
  // The DMA's transfers at debug, and nothing else of the accelerator's.
  const CommandResult dma =
      run_program({RHEOSIM_EXE, "run", file, "-q", "--log", "soc.accelerator.dma=debug"});
  ASSERT_EQ(dma.exit_code, 0) << dma.output;
  const auto transfers = log_lines(dma.output);
  EXPECT_GT(transfers.size(), 5u) << dma.output;
  for (const LogLine& l : transfers) {
    EXPECT_EQ(l.module, "soc.accelerator.dma");
    EXPECT_EQ(l.level, "debug");
    EXPECT_TRUE(
        std::regex_match(l.message, std::regex("(read|wrote) [0-9]+ bytes at 0x[0-9a-f]+ from .*")))
        << l.message;
  }
  // info for all: the milestones of host and accelerator, not the commands (verbose).
  const CommandResult info = run_program({RHEOSIM_EXE, "run", file, "-q", "--log", "info"});
  ASSERT_EQ(info.exit_code, 0) << info.output;
  std::set<std::string> modules;
  for (const LogLine& l : log_lines(info.output)) {
    EXPECT_EQ(l.level, "info") << l.message;
    modules.insert(l.module);
  }
  EXPECT_EQ(modules, (std::set<std::string>{"soc.accelerator.controller", "soc.host"}))
      << info.output;
  // Default: no log lines.
  EXPECT_TRUE(log_lines(run_program({RHEOSIM_EXE, "run", file, "-q"}).output).empty());
  const CommandResult bad = run_program({RHEOSIM_EXE, "run", file, "--log", "soc.dma=loud"});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output, "--log 'soc.dma=loud': expected LEVEL or MODULE=LEVEL"))
      << bad.output;
}

// A module --log names must be one the platform has, or hold one (a misspelt name would log
// nothing, silently); the error names it.
TEST(Logs, AModuleThatIsNotThereIsRefusedNamingIt) {
  const std::string file = write_scenario("log_unknown", five_runs());
  const CommandResult typo =
      run_program({RHEOSIM_EXE, "run", file, "-q", "--log", "soc.acclerator=debug"});
  EXPECT_EQ(typo.exit_code, 2) << typo.output;
  EXPECT_TRUE(contains(typo.output, "--log 'soc.acclerator': no module of that name"))
      << typo.output;
  EXPECT_TRUE(contains(typo.output, "soc.accelerator")) << "the modules there are: " << typo.output;
  // A prefix of a module's name is a name only as a whole part of its path.
  const CommandResult part =
      run_program({RHEOSIM_EXE, "run", file, "-q", "--log", "soc.acc=debug"});
  EXPECT_EQ(part.exit_code, 2) << part.output;
  // A module and one holding others are accepted.
  for (const char* known : {"soc=info", "soc.accelerator.dma=debug"}) {
    const CommandResult ok = run_program({RHEOSIM_EXE, "run", file, "-q", "--log", known});
    EXPECT_EQ(ok.exit_code, 0) << known << ": " << ok.output;
  }
}

}  // namespace
}  // namespace rheosim::testing
