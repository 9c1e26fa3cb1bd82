// `rheosim rtl` against two tools independent of rheosim: Verilator lints the emitted circuits
// with -Wall and runs the testbenches of the word-length search's answer, and Icarus Verilog
// runs each testbench, whose vectors are the C++ fixed datapath's results (the element circuit
// and the bank adder) or the general fixed-point operations' (the node-update lane), for the
// default formats and a narrow DSP-friendly set (27-bit words, so that a product fits one
// DSP48E2). A testbench with one expected bit flipped must fail. The tests skip, naming the
// tool, where Verilator or Icarus Verilog is not installed.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim::testing {
namespace {

const std::string kScenario = std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/push_release.json";
const char* const kModules[] = {"rheosim_element_circuit", "rheosim_bank_adder",
                                "rheosim_node_update_lane"};

// The tool's path on PATH, or "".
std::string find_tool(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  std::size_t at = 0;
  while (at <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', at), dirs.size());
    const std::string candidate = dirs.substr(at, end - at) + "/" + name;
    if (end > at && access(candidate.c_str(), X_OK) == 0) return candidate;
    at = end + 1;
  }
  return "";
}

std::vector<std::string> narrow_formats() {
  std::vector<std::string> sets;
  for (const char* c : {"position", "velocity", "damper_length", "force", "accumulator", "material",
                        "intermediate"})
    sets.push_back(std::string("accelerator.fixed_point.") + c + "=Q8.19");
  return sets;
}

// rheosim rtl into a fresh directory; its rtl.json.
nlohmann::json emit(const std::string& dir, const std::vector<std::string>& sets) {
  std::filesystem::remove_all(dir);
  std::vector<std::string> args = {
      RHEOSIM_EXE, "rtl", kScenario, "--out", dir, "--set", "accelerator.number_format=fixed"};
  for (const std::string& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  const CommandResult r = run_argv(args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir + "/rtl.json");
  return nlohmann::json::parse(in, nullptr, false);
}

// Compiles and runs tb_<module> in `dir`: its RESULT line.
std::string simulate(const std::string& iverilog, const std::string& vvp, const std::string& dir,
                     const std::string& module) {
  const CommandResult c = run_argv(
      {iverilog, "-g2005", "-o", module + ".vvp", "tb_" + module + ".v", module + ".v"}, dir);
  EXPECT_EQ(c.exit_code, 0) << c.output;
  const CommandResult r = run_argv({vvp, "-n", module + ".vvp"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::size_t at = r.output.find("RESULT");
  return at == std::string::npos ? r.output : r.output.substr(at, r.output.find('\n', at) - at);
}

// The 1 um answer of `rheosim wordlength` on the default scenario (docs/numerics.md): the
// narrow set a team would take to RTL.
std::vector<std::string> wordlength_answer_formats() {
  std::vector<std::string> sets;
  const char* const classes[][2] = {{"position", "Q1.29"},      {"velocity", "Q1.23"},
                                    {"damper_length", "Q1.36"}, {"force", "Q2.15"},
                                    {"accumulator", "Q3.15"},   {"material", "Q10.26"},
                                    {"intermediate", "Q10.28"}};
  for (const auto& c : classes)
    sets.push_back(std::string("accelerator.fixed_point.") + c[0] + "=" + c[1]);
  return sets;
}

// Flips the lowest expected bit of vector 7 in a vector file: the last hex digit of a vector
// holds its lowest expected bits (a saturation flag, the verdict). False if the file is short.
bool flip_one_expected_bit(const std::string& path) {
  std::vector<std::string> lines;
  {
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);)
      lines.push_back(line);
  }
  if (lines.size() <= 8u || lines[7].empty()) return false;
  char& digit = lines[7].back();
  digit = "0123456789abcdef"[std::stoi(std::string(1, digit), nullptr, 16) ^ 1];
  std::ofstream out(path);
  for (const std::string& line : lines)
    out << line << "\n";
  return static_cast<bool>(out);
}

struct FormatSet {
  const char* name;
  std::vector<std::string> sets;
};
const FormatSet kSets[] = {{"default formats", {}},
                           {"Q8.19 everywhere", narrow_formats()},
                           {"the 1 um word-length answer", wordlength_answer_formats()}};

TEST(Rtl, EmittedCircuitsLintCleanUnderVerilatorWall) {
  const std::string verilator = find_tool("verilator");
  if (verilator.empty()) GTEST_SKIP() << "verilator is not installed";
  for (const FormatSet& set : kSets) {
    SCOPED_TRACE(set.name);
    const std::string dir = test_temp_dir() + "/lint";
    emit(dir, set.sets);
    for (const char* m : kModules) {
      const CommandResult r =
          run_argv({verilator, "--lint-only", "-Wall", std::string(m) + ".v"}, dir);
      EXPECT_EQ(r.exit_code, 0) << m << "\n" << r.output;
      EXPECT_EQ(r.output, "") << m;
    }
  }
}

TEST(Rtl, IcarusRunsEveryTestbenchWithoutAMismatch) {
  const std::string iverilog = find_tool("iverilog"), vvp = find_tool("vvp");
  if (iverilog.empty() || vvp.empty()) GTEST_SKIP() << "iverilog (Icarus Verilog) is not installed";
  for (const FormatSet& set : kSets) {
    SCOPED_TRACE(set.name);
    const std::string dir = test_temp_dir() + "/sim";
    const nlohmann::json m = emit(dir, set.sets);
    ASSERT_TRUE(m.is_object());
    for (const auto& c : m["circuits"]) {
      const std::string module = c["module"];
      const std::size_t n = c["vectors"];
      EXPECT_GT(n, 100u) << module;
      EXPECT_EQ(simulate(iverilog, vvp, dir, module),
                "RESULT " + std::to_string(n) + " vectors 0 mismatches")
          << module;
    }
    // Every saturation class of each circuit, collapses and dampers out of range are among
    // the vectors, so that the flags and the verdict are checked both ways.
    const auto& element = m["circuits"][0];
    for (const char* cls : {"intermediate", "force", "damper_length"})
      EXPECT_GT(element["vectors_saturating"].value(cls, 0), 0) << cls;
    EXPECT_GT(element["vectors_collapsed"].get<int>(), 0);
    EXPECT_GT(element["vectors_damper_out_of_range"].get<int>(), 0);
    EXPECT_GT(m["circuits"][1]["vectors_saturating"].value("accumulator", 0), 0);
    for (const char* cls : {"accumulator", "velocity", "position"})
      EXPECT_GT(m["circuits"][2]["vectors_saturating"].value(cls, 0), 0) << cls;
  }
}

TEST(Rtl, ATestbenchWithOneExpectedBitFlippedFails) {
  const std::string iverilog = find_tool("iverilog"), vvp = find_tool("vvp");
  if (iverilog.empty() || vvp.empty()) GTEST_SKIP() << "iverilog (Icarus Verilog) is not installed";
  const std::string dir = test_temp_dir() + "/flip";
  const nlohmann::json m = emit(dir, narrow_formats());
  ASSERT_TRUE(m.is_object());
  ASSERT_TRUE(flip_one_expected_bit(dir + "/rheosim_element_circuit_vectors.hex"));
  const std::size_t n = m["circuits"][0]["vectors"];
  EXPECT_EQ(simulate(iverilog, vvp, dir, "rheosim_element_circuit"),
            "RESULT " + std::to_string(n) + " vectors 1 mismatches");
}

// A directory for Verilator's build: the test's own, or, where that path holds a space (which
// the GNU Make of verilated.mk refuses to build in), a fresh one under /tmp.
std::string verilator_build_dir() {
  const std::string own = test_temp_dir() + "/verilated";
  if (own.find_first_of(" \t") == std::string::npos) return own;
  std::string name = "/tmp/rheosim_verilated_XXXXXX";
  if (mkdtemp(name.data()) == nullptr) return own;
  return name;
}

// Verilator (5, `--binary`: its own timing and main) compiles tb_<module> in `dir` into
// obj_<module>/tb; "" where that failed (the output says why).
std::string verilate_testbench(const std::string& verilator, const std::string& dir,
                               const std::string& module) {
  const std::string obj = "obj_" + module;
  const CommandResult c = run_argv(
      {verilator, "--binary", "-j", "2", "-Wno-fatal", "-Wno-lint", "-Wno-style", "--top-module",
       "tb_" + module, "--Mdir", obj, "-o", "tb", "tb_" + module + ".v", module + ".v"},
      dir);
  EXPECT_EQ(c.exit_code, 0) << c.output;
  return c.exit_code == 0 ? dir + "/" + obj + "/tb" : "";
}

// Runs a verilated testbench in `dir` (it reads its vector file from there): its RESULT line.
std::string run_verilated(const std::string& binary, const std::string& dir) {
  const CommandResult r = run_argv({binary}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::size_t at = r.output.find("RESULT");
  return at == std::string::npos ? r.output : r.output.substr(at, r.output.find('\n', at) - at);
}

// The same testbenches and vectors under a second, independent simulator: Verilator compiles
// the circuits and the self-checking testbench itself, so every result of the C++ datapath is
// compared again, here for the word-length search's 1 um answer. One flipped expected bit must
// then be seen (the same binary rerun: the testbench reads its vectors when it starts).
TEST(Rtl, VerilatorRunsTheTestbenchesOfTheWordLengthAnswerWithoutAMismatch) {
  const std::string verilator = find_tool("verilator");
  if (verilator.empty()) GTEST_SKIP() << "verilator is not installed";
  const std::string dir = verilator_build_dir();
  const nlohmann::json m = emit(dir, wordlength_answer_formats());
  ASSERT_TRUE(m.is_object());
  std::string element_binary;
  for (const auto& c : m["circuits"]) {
    const std::string module = c["module"];
    const std::size_t n = c["vectors"];
    EXPECT_GT(n, 100u) << module;
    const std::string binary = verilate_testbench(verilator, dir, module);
    ASSERT_FALSE(binary.empty()) << module;
    EXPECT_EQ(run_verilated(binary, dir), "RESULT " + std::to_string(n) + " vectors 0 mismatches")
        << module;
    if (module == "rheosim_element_circuit") element_binary = binary;
  }
  ASSERT_FALSE(element_binary.empty());
  ASSERT_TRUE(flip_one_expected_bit(dir + "/rheosim_element_circuit_vectors.hex"));
  const std::size_t n = m["circuits"][0]["vectors"];
  EXPECT_EQ(run_verilated(element_binary, dir),
            "RESULT " + std::to_string(n) + " vectors 1 mismatches");
}

TEST(Rtl, AFloatFormatIsRefusedNamingTheKey) {
  const CommandResult r =
      run_argv({RHEOSIM_EXE, "rtl", kScenario, "--out", test_temp_dir() + "/float"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("accelerator.number_format"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace rheosim::testing
