// `rheosim synth` through Yosys (synth_xilinx, UltraScale+): the DSP48E2 blocks it maps the
// element circuit's and a node-update lane's products onto are the tiles the operator graph
// predicts, and doubling the products' width raises them. A narrow format keeps the synthesis short
// (about half a minute); the test skips, naming the tool, where Yosys is not installed.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "platform/yosys_synth.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim::testing {
namespace {

nlohmann::json synth(const std::string& dir, const std::string& circuit,
                     const std::vector<std::string>& sets) {
  std::filesystem::remove_all(dir);
  std::vector<std::string> args = {
      RHEOSIM_EXE, "synth", std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/push_release.json",
      "--out",     dir,     "--circuits",
      circuit,     "--set", "accelerator.number_format=fixed"};
  for (const char* c : {"position", "velocity", "damper_length", "force", "accumulator", "material",
                        "intermediate"}) {
    args.push_back("--set");
    args.push_back(std::string("accelerator.fixed_point.") + c + "=Q4.14");  // 18-bit words
  }
  for (const std::string& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  const CommandResult r = run_argv(args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir + "/synth.json");
  return nlohmann::json::parse(in, nullptr, false);
}

TEST(Synth, DspBlocksAreTheGraphsTilesAndGrowWithAProductsWidth) {
  if (platform::find_on_path("yosys").empty()) GTEST_SKIP() << "yosys is not installed";
  // 18-bit words: each of the element circuit's 16 products (the kernel's 15 and dt Ddot) is
  // 18 x 18, one 27 x 18 block.
  const nlohmann::json narrow = synth(test_temp_dir() + "/narrow", "element_circuit", {});
  ASSERT_TRUE(narrow.is_object());
  const auto& e = narrow["circuits"]["element_circuit"];
  EXPECT_EQ(e["dsp"].get<int>(), 16) << e.dump();
  EXPECT_EQ(e["predicted_dsp"].get<int>(), 16);
  EXPECT_GT(e["lut"].get<int>(), 0);
  EXPECT_GT(e["ff"].get<int>(), 0);
  // The node-update lane (quicker to synthesize, so that CI runs one element circuit only):
  // its 12 products (dt/m F, dt v, d e, speed e per component) each take a material word, 18 x 18
  // bits, one block each; material constants of 36 bits make each 36 x 18, two blocks.
  const nlohmann::json lane = synth(test_temp_dir() + "/lane", "node_update_lane", {});
  ASSERT_TRUE(lane.is_object());
  EXPECT_EQ(lane["circuits"]["node_update_lane"]["dsp"].get<int>(), 12) << lane["circuits"].dump();
  EXPECT_EQ(lane["circuits"]["node_update_lane"]["predicted_dsp"].get<int>(), 12);
  const nlohmann::json wide = synth(test_temp_dir() + "/wide", "node_update_lane",
                                    {"accelerator.fixed_point.material=Q4.32"});
  ASSERT_TRUE(wide.is_object());
  const auto& w = wide["circuits"]["node_update_lane"];
  EXPECT_EQ(w["dsp"].get<int>(), 2 * 12) << w.dump();
  EXPECT_EQ(w["predicted_dsp"].get<int>(), 2 * 12);
  // 36 x 27 products, wider than one block both ways: 27 bits on the A port and 36 = 17 + 17
  // + a signed top of 2 on the B port, three blocks each (the emitter writes the tiling out;
  // Yosys's own split of a wide product would take four).
  std::vector<std::string> sets = {"accelerator.fixed_point.material=Q4.32"};
  for (const char* c :
       {"position", "velocity", "damper_length", "force", "accumulator", "intermediate"})
    sets.push_back(std::string("accelerator.fixed_point.") + c + "=Q4.23");
  const nlohmann::json tiled = synth(test_temp_dir() + "/tiled", "node_update_lane", sets);
  ASSERT_TRUE(tiled.is_object());
  const auto& t = tiled["circuits"]["node_update_lane"];
  EXPECT_EQ(t["dsp"].get<int>(), 3 * 12) << t.dump();
  EXPECT_EQ(t["predicted_dsp"].get<int>(), 3 * 12);
}

TEST(Synth, YosysStatisticsAreCountedByKind) {
  const nlohmann::json stat = {{"design",
                                {{"num_cells_by_type",
                                  {{"LUT2", 3},
                                   {"LUT6", 4},
                                   {"FDRE", 5},
                                   {"FDSE", 1},
                                   {"CARRY8", 2},
                                   {"DSP48E2", 7},
                                   {"SRLC32E", 2},
                                   {"RAMB36E2", 1},
                                   {"IBUF", 9}}}}}};
  const platform::SynthCounts c = platform::parse_yosys_stat(stat, "test");
  EXPECT_EQ(c.lut, 7u);
  EXPECT_EQ(c.ff, 6u);
  EXPECT_EQ(c.carry, 2u);
  EXPECT_EQ(c.dsp, 7u);
  EXPECT_EQ(c.srl, 2u);
  EXPECT_EQ(c.bram, 1u);
  EXPECT_THROW(platform::parse_yosys_stat(nlohmann::json::object(), "test"), std::runtime_error);
}

}  // namespace
}  // namespace rheosim::testing
