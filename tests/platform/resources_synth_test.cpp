// `rheosim resources --synth`: the element circuits, accumulation adders and node-update lanes
// counted from a synthesis of one of each circuit, the cost table's figures beside them, and
// the synthesis cached by its design. A stand-in `yosys` on PATH (a shell script that logs its
// calls and writes fixed statistics) keeps real synthesis out of these tests: what they check
// is which runs happen and how the counts are used, not what Yosys maps (synth_test.cpp runs
// the real one).

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "platform/yosys_synth.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim::testing {
namespace {

// Per module: DSP48E2, LUT6, SRLC32E, FDRE cells of the stand-in's statistics.
constexpr int kElement[4] = {7, 100, 4, 50};
constexpr int kBank[4] = {0, 3, 0, 2};
constexpr int kLane[4] = {5, 20, 0, 10};

std::string stat_json(const int c[4]) {
  return "{\"design\":{\"num_cells_by_type\":{\"DSP48E2\":" + std::to_string(c[0]) +
         ",\"LUT6\":" + std::to_string(c[1]) + ",\"SRLC32E\":" + std::to_string(c[2]) +
         ",\"FDRE\":" + std::to_string(c[3]) + ",\"CARRY8\":1}}}";
}

// A `yosys` in DIR/bin that appends its script's name to DIR/yosys_calls and writes the
// statistics the script asks for; PATH starts with DIR/bin.
std::string install_fake_yosys(const std::string& dir) {
  std::filesystem::create_directories(dir + "/bin");
  const std::string calls = dir + "/yosys_calls";
  std::ofstream s(dir + "/bin/yosys");
  s << "#!/bin/sh\n"
    << "# called as: yosys -q -s synth_<module>.ys, in the folder of <module>.v\n"
    << "echo \"$3\" >> \"${0%/*}/../yosys_calls\"\n"  // beside bin/, no path in the text
    << "m=${3#synth_}; m=${m%.ys}\n"
    << "test -f \"$m.v\" || exit 3\n"
    << "case \"$m\" in\n"
    << "  rheosim_element_circuit) echo '" << stat_json(kElement) << "' > \"synth_$m.json\";;\n"
    << "  rheosim_bank_adder) echo '" << stat_json(kBank) << "' > \"synth_$m.json\";;\n"
    << "  *) echo '" << stat_json(kLane) << "' > \"synth_$m.json\";;\n"
    << "esac\n";
  s.close();
  chmod((dir + "/bin/yosys").c_str(), 0755);
  const char* path = std::getenv("PATH");
  setenv("PATH", (dir + "/bin:" + (path ? path : "/usr/bin:/bin")).c_str(), 1);
  return calls;
}

std::vector<std::string> lines_of(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

struct Resources {
  CommandResult run;
  nlohmann::json report;
};

Resources resources(const std::string& cache, const std::vector<std::string>& sets) {
  std::vector<std::string> args = {
      RHEOSIM_EXE, "resources", std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/push_release.json",
      "--json",    "--synth",   "--synth-cache",
      cache};
  for (const std::string& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  Resources r;
  r.run = run_argv(args);
  // Standard error (the cache's log lines) comes first, then the JSON document.
  const std::size_t brace = r.run.output.find("\n{");
  const std::string json = r.run.output.rfind("{", 0) == 0
                               ? r.run.output
                               : (brace == std::string::npos ? "" : r.run.output.substr(brace));
  r.report = nlohmann::json::parse(json, nullptr, false);
  return r;
}

const std::vector<std::string> kNarrow = {
    "accelerator.number_format=fixed",        "accelerator.fixed_point.position=Q4.14",
    "accelerator.fixed_point.velocity=Q4.14", "accelerator.fixed_point.damper_length=Q4.14",
    "accelerator.fixed_point.force=Q4.14",    "accelerator.fixed_point.accumulator=Q4.14",
    "accelerator.fixed_point.material=Q4.14", "accelerator.fixed_point.intermediate=Q4.14"};

double mtime_ns(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return -1;
  return static_cast<double>(st.st_mtim.tv_sec) * 1e9 + static_cast<double>(st.st_mtim.tv_nsec);
}

TEST(ResourcesSynth, CountsComeFromTheSynthesisTimesTheCircuitsTheDesignHas) {
  const std::string dir = test_temp_dir();
  const std::string calls = install_fake_yosys(dir);
  const Resources r = resources(dir + "/cache", kNarrow);
  ASSERT_EQ(r.run.exit_code, 0) << r.run.output;
  ASSERT_TRUE(r.report.is_object()) << r.run.output;
  EXPECT_EQ(lines_of(calls).size(), 3u);  // one synthesis per circuit
  EXPECT_EQ(r.report["basis"], "synthesized");
  const double units = r.report["element_circuits"].get<double>();  // P = 16 by default
  const auto& b = r.report["breakdown"];
  EXPECT_EQ(b["element_circuits"]["dsp"].get<double>(), kElement[0] * units);
  // LUTs used as shift registers are LUTs.
  EXPECT_EQ(b["element_circuits"]["lut"].get<double>(), (kElement[1] + kElement[2]) * units);
  EXPECT_EQ(b["element_circuits"]["ff"].get<double>(), kElement[3] * units);
  // Each unit has two read-modify-write ports of three components: 6 bank adders.
  EXPECT_EQ(b["accumulation"]["lut"].get<double>(), kBank[1] * 6 * units);
  EXPECT_EQ(b["accumulation"]["ff"].get<double>(), kBank[3] * 6 * units);
  // Four node-update lanes by default.
  EXPECT_EQ(b["node_update"]["dsp"].get<double>(), kLane[0] * 4.0);
  // The cost table's figure beside each synthesized one, and the totals add up from the blocks.
  for (const char* block : {"element_circuits", "accumulation", "node_update"})
    EXPECT_TRUE(b[block]["cost_table"].contains("dsp")) << block;
  EXPECT_NE(b["element_circuits"]["cost_table"]["dsp"].get<double>(),
            b["element_circuits"]["dsp"].get<double>());
  double dsp = 0;
  for (const auto& [block, figures] : b.items())
    dsp += figures["dsp"].get<double>();
  EXPECT_EQ(r.report["dsp"].get<double>(), dsp);
  EXPECT_EQ(r.report["cost_table"]["dsp"].get<double>(),
            b["element_circuits"]["cost_table"]["dsp"].get<double>() +
                b["accumulation"]["cost_table"]["dsp"].get<double>() +
                b["node_update"]["cost_table"]["dsp"].get<double>() +
                b["memories"]["cost_table"]["dsp"].get<double>() +
                b["fixed"]["cost_table"]["dsp"].get<double>());
}

TEST(ResourcesSynth, TheSameDesignIsReusedAndAChangedFormatSynthesizedAgain) {
  const std::string dir = test_temp_dir();
  const std::string calls = install_fake_yosys(dir);
  const std::string cache = dir + "/cache";
  const Resources first = resources(cache, kNarrow);
  ASSERT_EQ(first.run.exit_code, 0) << first.run.output;
  ASSERT_EQ(lines_of(calls).size(), 3u);
  const std::string entry =
      first.report["synthesis"]["element_circuit"]["cache_entry"].get<std::string>();
  const std::string stat = entry + "/synth_rheosim_element_circuit.json";
  const double written = mtime_ns(stat);
  ASSERT_GT(written, 0) << stat;

  // The same design: no yosys process, the entry untouched, the same counts.
  const Resources again = resources(cache, kNarrow);
  ASSERT_EQ(again.run.exit_code, 0) << again.run.output;
  EXPECT_EQ(lines_of(calls).size(), 3u) << again.run.output;
  EXPECT_NE(again.run.output.find("element_circuit: reused the synthesis in " + entry),
            std::string::npos)
      << again.run.output;
  EXPECT_EQ(mtime_ns(stat), written);
  EXPECT_EQ(again.report["dsp"], first.report["dsp"]);
  EXPECT_TRUE(again.report["synthesis"]["element_circuit"]["reused"].get<bool>());

  // One more fraction bit in the intermediates changes the element circuit's design and
  // nothing else's: that circuit alone is synthesized again, into an entry of its own.
  std::vector<std::string> wider = kNarrow;
  wider.push_back("accelerator.fixed_point.intermediate=Q4.15");
  const Resources changed = resources(cache, wider);
  ASSERT_EQ(changed.run.exit_code, 0) << changed.run.output;
  const std::vector<std::string> made = lines_of(calls);
  ASSERT_EQ(made.size(), 4u) << changed.run.output;
  EXPECT_EQ(made.back(), "synth_rheosim_element_circuit.ys");
  const auto& s = changed.report["synthesis"];
  EXPECT_NE(s["element_circuit"]["cache_entry"].get<std::string>(), entry);
  EXPECT_FALSE(s["element_circuit"]["reused"].get<bool>());
  EXPECT_TRUE(s["bank_adder"]["reused"].get<bool>());
  EXPECT_TRUE(s["node_update_lane"]["reused"].get<bool>());
  EXPECT_EQ(mtime_ns(stat), written);  // the first design's entry stays
}

TEST(ResourcesSynth, TheKeyFollowsTheDesignAndAFloatFormatIsRefused) {
  const std::string dir = test_temp_dir();
  install_fake_yosys(dir);
  const std::string yosys = platform::find_on_path("yosys");
  EXPECT_EQ(platform::synthesis_key(yosys, "m", "module m; endmodule\n"),
            platform::synthesis_key(yosys, "m", "module m; endmodule\n"));
  EXPECT_NE(platform::synthesis_key(yosys, "m", "module m; endmodule\n"),
            platform::synthesis_key(yosys, "m", "module m;  endmodule\n"));
  EXPECT_NE(platform::synthesis_key(yosys, "m", "x"), platform::synthesis_key(yosys, "n", "x"));
  const Resources r = resources(dir + "/cache", {});
  EXPECT_EQ(r.run.exit_code, 2) << r.run.output;
  EXPECT_NE(r.run.output.find("--synth synthesizes the fixed-point circuits"), std::string::npos)
      << r.run.output;
}

}  // namespace
}  // namespace rheosim::testing
