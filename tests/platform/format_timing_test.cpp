// Timing and resources by number format through the scenario reader and the command line:
// the per-format defaults of D and A apply only where a scenario leaves them out, the RAW
// hazards of the default scenario fall with fixed point's short adders (the issue-slot model
// itself decides), and `rheosim resources` shows the word lengths.

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hw/timing/circuit_schedule.hpp"
#include "hw/timing/format_timing.hpp"
#include "hw/timing/step_timing.hpp"
#include "platform/platform_config.hpp"
#include "platform/resource_report.hpp"
#include "sw/driver/element_schedule.hpp"
#include "sw/golden/element_table.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario.hpp"
#include "sw/scenario/scenario_file.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim::testing {
namespace {

const std::string kDefaultScenario =
    std::string(RHEOSIM_SOURCE_DIR) + "/scenarios/push_release.json";

hw::AcceleratorConfig accelerator(const nlohmann::json& section) {
  const nlohmann::json root = {{"accelerator", section}};
  return platform::read_platform_config(ConfigObject(root, "")).accelerator;
}

TEST(FormatTiming, DefaultsApplyOnlyWhereTheScenarioIsSilent) {
  const hw::AcceleratorConfig shipped;
  const hw::AcceleratorConfig f64 = accelerator(nlohmann::json::object());
  EXPECT_EQ(f64.pipeline_depth_cycles, shipped.pipeline_depth_cycles);
  EXPECT_EQ(f64.adder_latency_cycles, shipped.adder_latency_cycles);

  const hw::FixedPointConfig default_formats;
  for (const char* format : {"float32", "fixed"}) {
    const hw::FormatTiming expected = hw::default_format_timing(
        std::string(format) == "fixed" ? hw::NumberFormat::fixed : hw::NumberFormat::float32,
        default_formats);
    const hw::AcceleratorConfig silent = accelerator({{"number_format", format}});
    EXPECT_EQ(silent.pipeline_depth_cycles, expected.pipeline_depth_cycles) << format;
    EXPECT_EQ(silent.adder_latency_cycles, expected.adder_latency_cycles) << format;
    EXPECT_LT(silent.adder_latency_cycles, shipped.adder_latency_cycles) << format;
    // Each key set wins on its own, whichever side of number_format it is written on.
    const hw::AcceleratorConfig a_set =
        accelerator({{"adder_latency_cycles", 14}, {"number_format", format}});
    EXPECT_EQ(a_set.adder_latency_cycles, 14u) << format;
    EXPECT_EQ(a_set.pipeline_depth_cycles, expected.pipeline_depth_cycles) << format;
    // (Fixed point refuses a D shorter than its schedule: a longer one is taken.)
    const std::uint32_t longer = std::max(64u, expected.pipeline_depth_cycles + 10);
    const hw::AcceleratorConfig d_set =
        accelerator({{"number_format", format}, {"pipeline_depth_cycles", longer}});
    EXPECT_EQ(d_set.pipeline_depth_cycles, longer) << format;
    EXPECT_EQ(d_set.adder_latency_cycles, expected.adder_latency_cycles) << format;
  }
  // In float64 too, a set key is taken as it is.
  EXPECT_EQ(accelerator({{"adder_latency_cycles", 3}}).adder_latency_cycles, 3u);
  EXPECT_EQ(accelerator({{"adder_latency_cycles", 3}}).pipeline_depth_cycles, 64u);

  // The fixed-point defaults follow the formats read: a 48-bit accumulator adds in a cycle.
  const hw::AcceleratorConfig narrow =
      accelerator({{"number_format", "fixed"},
                   {"fixed_point",
                    {{"accumulator", "Q16.32"}, {"force", "Q16.32"}, {"intermediate", "Q16.32"}}}});
  EXPECT_EQ(narrow.adder_latency_cycles, 1u);
  EXPECT_LT(
      narrow.pipeline_depth_cycles,
      hw::default_format_timing(hw::NumberFormat::fixed, default_formats).pipeline_depth_cycles);
}

struct DefaultScenario {
  Scenario scenario;
  ElementTable table;
  std::size_t points = 0;
};

const DefaultScenario& default_scenario() {
  static const DefaultScenario s = [] {
    const nlohmann::json doc = load_scenario_document(kDefaultScenario, {});
    DefaultScenario d{read_scenario(ConfigObject(doc, "")), {}, 0};
    d.table = make_element_table(d.scenario.object);
    d.points = d.scenario.object.node_count();
    return d;
  }();
  return s;
}

// One force pass of the default scenario's object on `config`, in the input order or the
// host's colored order for this accelerator's hazards.
hw::StepTiming pass(const hw::AcceleratorConfig& config, bool colored) {
  const DefaultScenario& s = default_scenario();
  std::vector<std::uint32_t> order(s.table.elements.size());
  for (std::uint32_t k = 0; k < order.size(); ++k)
    order[k] = k;
  if (colored)
    order = colored_element_order(s.table.elements, s.points,
                                  {config.element_units, config.initiation_interval,
                                   config.adder_latency_cycles, config.banks});
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ends;
  for (std::uint32_t k : order)
    ends.emplace_back(s.table.elements[k].start, s.table.elements[k].end);
  return hw::banked_step_timing(ends, s.points, config);
}

// accelerator.fixed_point.operators.<name> refines one operation's format; a name no operation
// has, or a malformed format, is refused naming the key.
TEST(FormatTiming, OperatorFormatsAreReadAndBadOnesNamed) {
  const hw::AcceleratorConfig refined = accelerator(
      {{"number_format", "fixed"},
       {"fixed_point", {{"operators", {{"d_squared", "Q2.30"}, {"length", "Q4.36"}}}}}});
  ASSERT_EQ(refined.fixed_point.operators.size(), 2u);
  EXPECT_EQ(refined.fixed_point.operators.at("d_squared").to_string(), "Q2.30");
  EXPECT_EQ(refined.fixed_point.operators.at("length").to_string(), "Q4.36");
  for (const auto& [ops, named] :
       {std::pair<nlohmann::json, std::string>{{{"d_cubed", "Q2.30"}}, "operators.d_cubed"},
        {{{"d_squared", "Q2"}}, "operators.d_squared"},
        {{{"force_terms", "Q2.30"}}, "operators.force_terms"}}) {
    try {
      accelerator({{"number_format", "fixed"}, {"fixed_point", {{"operators", ops}}}});
      ADD_FAILURE() << "accepted " << ops.dump();
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  }
}

// pipeline_depth_cycles = "auto" takes D from the element circuit's schedule; an explicit D
// shorter than it is refused naming the critical path, which is the longest (its operations'
// latencies add up to the schedule's depth, the brute-force check is circuit_schedule_test's).
TEST(FormatTiming, FixedPointDepthIsTheScheduleAndAShorterOneIsRefused) {
  for (const double clock_hz : {200e6, 350e6}) {
    hw::AcceleratorConfig base;
    base.number_format = hw::NumberFormat::fixed;
    base.clock_hz = clock_hz;
    const hw::CircuitSchedule s = hw::schedule_element_circuit(base);
    const hw::AcceleratorConfig autod = accelerator(
        {{"number_format", "fixed"}, {"clock_hz", clock_hz}, {"pipeline_depth_cycles", "auto"}});
    EXPECT_EQ(autod.pipeline_depth_cycles, s.critical_depth);
    EXPECT_EQ(accelerator({{"number_format", "fixed"},
                           {"clock_hz", clock_hz},
                           {"pipeline_depth_cycles", s.critical_depth}})
                  .pipeline_depth_cycles,
              s.critical_depth);
    std::uint64_t sum = 0;
    for (int i : s.critical_path)
      sum += s.latency[static_cast<std::size_t>(i)];
    EXPECT_EQ(sum, s.critical_depth);
    try {
      accelerator({{"number_format", "fixed"},
                   {"clock_hz", clock_hz},
                   {"pipeline_depth_cycles", s.critical_depth - 1}});
      ADD_FAILURE() << "took a D shorter than the schedule";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("accelerator.pipeline_depth_cycles"), std::string::npos) << what;
      EXPECT_NE(what.find(s.critical_path_text()), std::string::npos) << what;
    }
  }
  // A faster clock takes more cycles.
  EXPECT_GT(accelerator({{"number_format", "fixed"}, {"clock_hz", 400e6}}).pipeline_depth_cycles,
            accelerator({{"number_format", "fixed"}, {"clock_hz", 200e6}}).pipeline_depth_cycles);
  EXPECT_THROW(accelerator({{"number_format", "fixed"}, {"pipeline_depth_cycles", "soon"}}),
               ConfigError);
}

// accelerator.operator_library: an edited library changes the schedule (slower carry chains:
// more cycles per adder and a deeper circuit); a bad file is refused naming it and the key.
TEST(FormatTiming, AnEditedOperatorLibraryReschedulesTheCircuit) {
  const std::string path = test_temp_dir() + "/operators.json";
  std::ofstream(path) << R"({"adder": {"carry_ns_per_bit": 0.1666666}})";
  const hw::AcceleratorConfig shipped = accelerator({{"number_format", "fixed"}});
  const hw::AcceleratorConfig slow =
      accelerator({{"number_format", "fixed"}, {"operator_library", path}});
  EXPECT_GT(slow.pipeline_depth_cycles, shipped.pipeline_depth_cycles);
  // 24 bits a cycle: a 64-bit accumulator adder takes 3 cycles instead of 2.
  EXPECT_EQ(shipped.adder_latency_cycles, 2u);
  EXPECT_EQ(slow.adder_latency_cycles, 3u);
  // A directory is refused as any scenario file would be, naming the key.
  try {
    accelerator({{"number_format", "fixed"}, {"operator_library", test_temp_dir()}});
    ADD_FAILURE() << "took a directory";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("accelerator.operator_library"), std::string::npos)
        << e.what();
  }
  std::ofstream(path) << R"({"adder": {"carry_ns_per_bits": 0.1}})";
  try {
    accelerator({{"number_format", "fixed"}, {"operator_library", path}});
    ADD_FAILURE() << "took an unknown key";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("accelerator.operator_library"), std::string::npos) << what;
    EXPECT_NE(what.find("carry_ns_per_bits"), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
  }
}

TEST(FormatTiming, FixedPointsShortAddersRemoveRawHazards) {
  const hw::AcceleratorConfig f64 = accelerator(nlohmann::json::object());
  const hw::AcceleratorConfig f32 = accelerator({{"number_format", "float32"}});
  const hw::AcceleratorConfig fixed = accelerator({{"number_format", "fixed"}});
  ASSERT_LT(fixed.adder_latency_cycles, f32.adder_latency_cycles);
  ASSERT_LT(f32.adder_latency_cycles, f64.adder_latency_cycles);
  // In the input order every element waits for its neighbours' sums: the stalls shrink with A.
  const hw::StepTiming input64 = pass(f64, false), input32 = pass(f32, false),
                       input_fixed = pass(fixed, false);
  EXPECT_GT(input64.stalls.raw_hazard, 0u);
  EXPECT_LT(input32.stalls.raw_hazard, input64.stalls.raw_hazard);
  EXPECT_LT(input_fixed.stalls.raw_hazard, input32.stalls.raw_hazard);
  EXPECT_LT(input_fixed.issue_span_cycles, input64.issue_span_cycles);
  EXPECT_GT(input_fixed.unit_utilization, input64.unit_utilization);
  // The colored order hides them in every format; never more stalls with shorter adders.
  const hw::StepTiming colored64 = pass(f64, true), colored_fixed = pass(fixed, true);
  EXPECT_LE(colored_fixed.stalls.raw_hazard + colored_fixed.stalls.bank_conflict,
            colored64.stalls.raw_hazard + colored64.stalls.bank_conflict);
  EXPECT_LE(colored_fixed.issue_span_cycles, colored64.issue_span_cycles);
}

TEST(FormatTiming, ResourcesCommandShowsTheWordLengths) {
  const CommandResult r = run_argv({RHEOSIM_EXE, "resources", kDefaultScenario, "--json", "--set",
                                    "accelerator.number_format=fixed"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.output;
  ASSERT_TRUE(j.contains("fixed_point")) << r.output;
  EXPECT_EQ(j["fixed_point"]["formats"]["intermediate"], "Q24.40");
  // The timing defaults it shows are those a run of the same scenario takes.
  const hw::AcceleratorConfig run = accelerator({{"number_format", "fixed"}});
  EXPECT_EQ(j["fixed_point"]["default_pipeline_depth_cycles"], run.pipeline_depth_cycles);
  EXPECT_EQ(j["fixed_point"]["default_adder_latency_cycles"], run.adder_latency_cycles);
  // 16 element circuits of 11 intermediate x intermediate multipliers, 64 x 64 bits: 12 blocks
  // of 27 x 18 each (3 x 4 tiles).
  // (Eight of them give an intermediate, the three of f e a force.)
  std::uint64_t count = 0;
  for (const auto& op : j["fixed_point"]["operators"]) {
    if (op["part"] != "element_circuit" || op["kind"] != "mul" ||
        op["operands"] != "intermediate x intermediate")
      continue;
    count += op["count"].get<std::uint64_t>();
    EXPECT_EQ(op["bits"], "64x64");
    EXPECT_EQ(op["each"]["dsp"].get<double>(), 12.0);
  }
  EXPECT_EQ(count, 16u * 11) << r.output;
  // Narrower intermediates: 32 x 32 bits, 2 x 2 blocks.
  std::vector<std::string> narrow_command = {RHEOSIM_EXE,
                                             "resources",
                                             kDefaultScenario,
                                             "--set",
                                             "accelerator.number_format=fixed",
                                             "--set",
                                             "accelerator.fixed_point.intermediate=Q12.20"};
  const CommandResult narrow = run_argv(narrow_command);
  ASSERT_EQ(narrow.exit_code, 0) << narrow.output;
  EXPECT_NE(narrow.output.find("intermediate Q12.20"), std::string::npos) << narrow.output;
  EXPECT_NE(narrow.output.find("32x32"), std::string::npos) << narrow.output;
  // A material constant (Q24.40, 64 bits) times an intermediate (32 bits): 3 x 2 blocks of
  // 27 x 18 (turned, 2 x 4 would be more).
  narrow_command.push_back("--json");
  const CommandResult narrow_json = run_argv(narrow_command);
  ASSERT_EQ(narrow_json.exit_code, 0) << narrow_json.output;
  const nlohmann::json narrow_report = nlohmann::json::parse(narrow_json.output, nullptr, false);
  ASSERT_TRUE(narrow_report.contains("fixed_point")) << narrow_json.output;
  std::uint64_t mixed = 0;
  for (const auto& op : narrow_report["fixed_point"]["operators"]) {
    if (op["kind"] != "mul" || op["operands"] != "material x intermediate") continue;
    EXPECT_EQ(op["bits"], "64x32");
    EXPECT_EQ(op["each"]["dsp"].get<double>(), 6.0);
    mixed += op["count"].get<std::uint64_t>();
  }
  // (The graph lists 1/(c1 + c2) times the drive with the constant first, as the others.)
  EXPECT_EQ(mixed, 16u * 4) << "k1 (..), c1 ldot, 1/(c1 + c2) (..) and c2 Ddot in each of 16 "
                               "circuits";
  // A float format reports no word lengths.
  const CommandResult f64 = run_argv({RHEOSIM_EXE, "resources", kDefaultScenario, "--json"});
  ASSERT_EQ(f64.exit_code, 0) << f64.output;
  EXPECT_FALSE(nlohmann::json::parse(f64.output, nullptr, false).contains("fixed_point"));
}

}  // namespace
}  // namespace rheosim::testing
