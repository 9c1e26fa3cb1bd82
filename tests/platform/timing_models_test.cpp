// The two timing models of one accelerator held equal on whole co-simulations: every shipped
// run scenario, and the default one in other fabrics, orders and partitions, run once with
// each model. The modelled time (cycles per step, every phase, every stall cause, bus
// figures) and the numbers (lock-step comparison with the golden model) must be identical:
// the models share the datapath and the issue rules, and differ in how time is kept.

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "sw/device/device_abi.hpp"
#include "sw/driver/element_schedule.hpp"
#include "sw/golden/element_table.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario.hpp"
#include "sw/scenario/scenario_file.hpp"
#include "tests/hw/random_tables.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/vcd_reader.hpp"

namespace rheosim::testing {
namespace {

const std::string kScenarios = std::string(RHEOSIM_SOURCE_DIR) + "/scenarios";

nlohmann::json run_report(const std::string& file, const std::string& name,
                          const std::vector<std::string>& sets) {
  const std::string out = test_temp_dir() + "/" + name;
  std::vector<std::string> args = {RHEOSIM_EXE, "run", file, "-q", "--out", out};
  for (const std::string& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  const CommandResult r = run_argv(args);
  EXPECT_EQ(r.exit_code, 0) << command_text(args) << "\n" << r.output;
  std::ifstream in(out + "/report.json");
  return in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
}

// Runs `file` with both models and compares everything the accelerator's time decides;
// returns the structural model's report.
nlohmann::json expect_models_equal(const std::string& file, const std::string& name,
                                   std::vector<std::string> sets) {
  sets.insert(sets.begin(), "time.duration_s=0.002");  // a case may shorten it
  std::vector<std::string> analytic = sets, structural = sets;
  analytic.push_back("accelerator.model=analytic");
  structural.push_back("accelerator.model=structural");
  const nlohmann::json a = run_report(file, name + "_analytic", analytic);
  const nlohmann::json s = run_report(file, name + "_structural", structural);
  EXPECT_TRUE(a.is_object() && s.is_object()) << name;
  if (!a.is_object() || !s.is_object()) return s;
  EXPECT_EQ(a["accelerator"]["model"], "analytic") << name;
  EXPECT_EQ(s["accelerator"]["model"], "structural") << name;
  EXPECT_EQ(a["steps_done"], s["steps_done"]) << name;
  EXPECT_GT(a["steps_done"].get<double>(), 0.0) << name;
  // Every figure of the hw section: cycles per step, each phase, each stall cause, the
  // force-pass timing, utilisation.
  EXPECT_EQ(a["hw"], s["hw"]) << name << "\nanalytic " << a["hw"].dump() << "\nstructural "
                              << s["hw"].dump();
  EXPECT_EQ(a["bus"], s["bus"]) << name;
  for (const char* key : {"step_latency_s", "max_haptic_rate_hz", "simulated_s", "stepping_s",
                          "accelerator_seconds_per_step", "meets_1khz"})
    EXPECT_EQ(a["timing"][key], s["timing"][key]) << name << " timing." << key;
  EXPECT_EQ(a["numerics"], s["numerics"]) << name;
  return s;
}

TEST(TimingModels, StructuralEqualsAnalyticOnEveryShippedScenario) {
  const std::vector<std::string> scenarios = shipped_scenarios(kScenarios);
  ASSERT_GE(scenarios.size(), 4u);
  for (const std::string& file : scenarios) {
    const std::string name = std::filesystem::path(file).stem().string();
    expect_models_equal(file, name, {});
  }
}

TEST(TimingModels, StructuralEqualsAnalyticInOtherFabricsOrdersAndPartitions) {
  const std::string file = kScenarios + "/push_release.json";
  expect_models_equal(file, "spatial_chain",
                      {"accelerator.fabric=spatial", "accelerator.adder_tree=chain"});
  expect_models_equal(file, "sw_integrate", {"partition=sw-integrate"});
  // In the golden model's order the structural model's numbers are the golden model's bit for
  // bit, in both partitions.
  for (const char* partition : {"hw-integrate", "sw-integrate"}) {
    const nlohmann::json s =
        expect_models_equal(file, std::string("exact_") + partition,
                            {std::string("partition=") + partition, "accelerator.order=input",
                             "time.duration_s=0.0004"});
    EXPECT_EQ(s["numerics"]["bit_exact"], true) << partition;
    EXPECT_GT(s["numerics"]["checks"].get<double>(), 0.0) << partition;
  }
  expect_models_equal(file, "streaming", {"accelerator.overlap=streaming"});
  expect_models_equal(file, "streaming_input",
                      {"accelerator.overlap=streaming", "accelerator.order=input",
                       "accelerator.banks=7", "time.duration_s=0.0004"});
  // Every stall cause at once: input order (RAW), few banks, odd read ports, II = 2.
  expect_models_equal(
      file, "stalls",
      {"accelerator.order=input", "accelerator.banks=5", "accelerator.node_read_ports=5",
       "accelerator.initiation_interval=2", "time.duration_s=0.0004"});
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(TimingModels, StreamingOverlapShortensTheDefaultStepAndStaysBitExact) {
  const std::string file = kScenarios + "/push_release.json";
  const std::vector<std::string> shorter = {"time.duration_s=0.004"};
  auto with = [&](std::vector<std::string> sets) {
    sets.insert(sets.begin(), shorter.begin(), shorter.end());
    return sets;
  };
  // The default configuration: overlap hides part of the node update and of the next step's
  // issue under each other.
  const nlohmann::json none = run_report(file, "overlap_none", with({}));
  const nlohmann::json streaming =
      run_report(file, "overlap_streaming", with({"accelerator.overlap=streaming"}));
  ASSERT_TRUE(none.is_object() && streaming.is_object());
  const double none_cycles = none["hw"]["cycles_per_step"].get<double>();
  const double streaming_cycles = streaming["hw"]["cycles_per_step"].get<double>();
  EXPECT_LT(streaming_cycles, 0.95 * none_cycles);
  // Still no faster than the element units can issue: K / P cycles a step.
  EXPECT_GE(streaming["hw"]["cycles_by_phase"]["elements"].get<double>() +
                streaming["hw"]["cycles_by_phase"]["accumulate"].get<double>() +
                streaming["hw"]["cycles_by_phase"]["node_update"].get<double>(),
            streaming["lattice"]["elements"].get<double>() / 16.0);
  EXPECT_GT(streaming["hw"]["stall_cycles"]["operand_wait"].get<double>(), 0.0);
  EXPECT_EQ(none["hw"]["stall_cycles"]["operand_wait"].get<double>(), 0.0);
  EXPECT_EQ(streaming["accelerator"]["overlap"], "streaming");

  // In the golden model's order the numbers stay bit for bit the golden model's, and the
  // same as without overlap, down to the output files.
  const nlohmann::json exact_none =
      run_report(file, "exact_none", with({"accelerator.order=input"}));
  const nlohmann::json exact_streaming = run_report(
      file, "exact_streaming", with({"accelerator.order=input", "accelerator.overlap=streaming"}));
  EXPECT_EQ(exact_none["numerics"]["bit_exact"], true);
  EXPECT_EQ(exact_streaming["numerics"]["bit_exact"], true);
  EXPECT_LT(exact_streaming["hw"]["cycles_per_step"].get<double>(),
            exact_none["hw"]["cycles_per_step"].get<double>());
  const std::string dir = test_temp_dir();
  for (const char* output : {"nodes_final.csv", "elements_final.csv", "probe.csv"}) {
    const std::string a = file_bytes(dir + "/exact_none/" + output);
    EXPECT_FALSE(a.empty()) << output;
    EXPECT_EQ(a, file_bytes(dir + "/exact_streaming/" + output)) << output;
  }
}

TEST(TimingModels, ReportedStallsAndPhasesEqualAnIndependentReference) {
  // The default scenario in table order, with few banks, an odd number of read ports and
  // II = 2: every cause of stall. The expected figures come from the brute-force reference
  // simulator of the issue rules, run here on the same element table.
  const std::string file = kScenarios + "/push_release.json";
  const nlohmann::json doc = load_scenario_document(file, {});
  const Scenario scenario = read_scenario(ConfigObject(doc, ""));
  const ElementTable table = make_element_table(scenario.object);
  hw::testing::Ends ends;
  for (const ElementRecord& e : table.elements)
    ends.emplace_back(e.start, e.end);
  hw::AcceleratorConfig config;
  config.banks = 5;
  config.node_read_ports = 5;
  config.initiation_interval = 2;
  const std::size_t points = scenario.object.node_count();
  const hw::testing::Reference expected = hw::testing::brute_force(ends, points, config);
  ASSERT_GT(expected.memory_port, 0u);
  ASSERT_GT(expected.raw_hazard, 0u);
  ASSERT_GT(expected.bank_conflict, 0u);
  for (const char* model : {"analytic", "structural"}) {
    const nlohmann::json r =
        run_report(file, std::string("reference_") + model,
                   {"time.duration_s=0.0004", "accelerator.order=input", "accelerator.banks=5",
                    "accelerator.node_read_ports=5", "accelerator.initiation_interval=2",
                    std::string("accelerator.model=") + model});
    ASSERT_TRUE(r.is_object()) << model;
    const auto& stalls = r["hw"]["stall_cycles"];
    const auto& phases = r["hw"]["cycles_by_phase"];
    EXPECT_EQ(stalls["memory_port"].get<double>(), static_cast<double>(expected.memory_port))
        << model;
    EXPECT_EQ(stalls["raw_hazard"].get<double>(), static_cast<double>(expected.raw_hazard))
        << model;
    EXPECT_EQ(stalls["bank_conflict"].get<double>(), static_cast<double>(expected.bank_conflict))
        << model;
    EXPECT_EQ(phases["elements"].get<double>(), static_cast<double>(expected.elements_cycles))
        << model;
    EXPECT_EQ(phases["accumulate"].get<double>(), static_cast<double>(expected.accumulate_cycles))
        << model;
    // ceil(N / Q) - 1 + latency with the defaults Q = 4, latency 40.
    EXPECT_EQ(phases["node_update"].get<double>(), static_cast<double>((points + 3) / 4 - 1 + 40))
        << model;
  }
}

TEST(TimingModels, ResultFifoBackpressureEqualsAnIndependentReference) {
  // The default scenario in the host's colored order on one unit with ten banks and a
  // one-entry result FIFO: a result whose ends share a bank holds its entry two cycles (its end
  // point's update follows its start point's), so the next element waits a cycle under
  // scoreboard control. The figures come from the brute-force reference on the same table.
  const std::string file = kScenarios + "/push_release.json";
  const nlohmann::json doc = load_scenario_document(file, {});
  const Scenario scenario = read_scenario(ConfigObject(doc, ""));
  const ElementTable table = make_element_table(scenario.object);
  const std::size_t points = scenario.object.node_count();
  hw::AcceleratorConfig config;
  config.element_units = 1;
  config.banks = 10;  // points 10 and 100 apart (the lattice's y and z neighbours) share a bank
  config.result_fifo_depth = 1;
  const std::vector<std::uint32_t> order =
      colored_element_order(table.elements, points,
                            {config.element_units, config.initiation_interval,
                             config.adder_latency_cycles, config.banks});
  hw::testing::Ends ends;
  for (std::uint32_t k : order)
    ends.emplace_back(table.elements[k].start, table.elements[k].end);
  const hw::testing::Reference expected = hw::testing::brute_force(ends, points, config);
  ASSERT_GT(expected.backpressure, 100u);
  const std::vector<std::string> sets = {"time.duration_s=0.0004", "accelerator.element_units=1",
                                         "accelerator.banks=10", "accelerator.model=structural"};
  std::vector<std::string> small = sets, deep = sets;
  small.push_back("accelerator.result_fifo_depth=1");
  deep.push_back("accelerator.result_fifo_depth=2");  // as deep as it can fill: unbounded
  const nlohmann::json r = run_report(file, "fifo_small", small);
  ASSERT_TRUE(r.is_object());
  const auto& stalls = r["hw"]["stall_cycles"];
  EXPECT_EQ(stalls["backpressure"].get<double>(), static_cast<double>(expected.backpressure));
  EXPECT_EQ(stalls["raw_hazard"].get<double>(), static_cast<double>(expected.raw_hazard));
  EXPECT_EQ(stalls["bank_conflict"].get<double>(), static_cast<double>(expected.bank_conflict));
  EXPECT_EQ(stalls["memory_port"].get<double>(), static_cast<double>(expected.memory_port));
  EXPECT_EQ(r["hw"]["cycles_by_phase"]["elements"].get<double>(),
            static_cast<double>(expected.elements_cycles));
  EXPECT_EQ(r["hw"]["cycles_by_phase"]["accumulate"].get<double>(),
            static_cast<double>(expected.accumulate_cycles));
  // The analytic model cannot time a finite FIFO: its prediction (an unbounded one) is reported
  // beside the structural figure, and is off by the backpressure.
  EXPECT_EQ(r["timing"]["model"], "structural");
  EXPECT_LT(r["timing"]["analytic_prediction"]["cycles_per_step"].get<double>(),
            r["hw"]["cycles_per_step"].get<double>());
  // A FIFO that can hold what a unit's results ever need is unbounded: the analytic model's
  // figures exactly.
  std::vector<std::string> analytic = sets;
  analytic.back() = "accelerator.model=analytic";
  const nlohmann::json d = run_report(file, "fifo_deep", deep);
  const nlohmann::json a = run_report(file, "fifo_analytic", analytic);
  ASSERT_TRUE(d.is_object() && a.is_object());
  EXPECT_EQ(d["hw"], a["hw"]) << "deep " << d["hw"].dump() << "\nanalytic " << a["hw"].dump();
  EXPECT_EQ(d["hw"]["stall_cycles"]["backpressure"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(d["timing"]["analytic_prediction"]["error"].get<double>(), 0.0);
  // The FIFO changes time only: the numbers of every step are those of the unbounded FIFO.
  EXPECT_EQ(r["numerics"], d["numerics"]);
  EXPECT_EQ(r["numerics"], a["numerics"]);
}

// Arguments added to a command that must refuse them: exit status 2 and the message.
struct Refusal {
  std::vector<std::string> sets;
  const char* message;
};
void expect_refused(const std::vector<std::string>& base, const std::vector<Refusal>& cases) {
  for (const Refusal& c : cases) {
    std::vector<std::string> args = base;
    args.insert(args.end(), c.sets.begin(), c.sets.end());
    const CommandResult r = run_argv(args);
    EXPECT_EQ(r.exit_code, 2) << command_text(c.sets) << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << command_text(c.sets) << "\n"
                                                           << r.output;
  }
}

TEST(TimingModels, ResultFifoIsRefusedWhereItIsNotModelled) {
  const std::vector<std::string> base = {RHEOSIM_EXE, "run", kScenarios + "/push_release.json",
                                         "-q"};
  const std::vector<Refusal> cases = {
      {{"--set", "accelerator.result_fifo_depth=4"},
       "accelerator.result_fifo_depth: a finite result FIFO (and its backpressure) is modelled "
       "by accelerator.model = structural only"},
      {{"--set", "accelerator.result_fifo_depth=4", "--set", "accelerator.model=structural",
        "--set", "accelerator.fabric=spatial"},
       "accelerator.result_fifo_depth: the result FIFO feeds the banked fabric"},
      {{"--set", "accelerator.result_fifo_depth=70000", "--set", "accelerator.model=structural"},
       "accelerator.result_fifo_depth: must be in [0, 65536], got 70000"},
  };
  expect_refused(base, cases);
}

TEST(TimingModels, SwIntegrateDmaOutTimeFollowsFromTheBytesAndTheBus) {
  // sw-integrate: each step the accelerator writes the force table (3 N reals) and the
  // damper-rate table (K reals) to DRAM, in bursts of at most 4096 bytes. Each burst costs the
  // bus's fixed latency plus one beat per 16 bytes at 250 MHz, and DRAM's write latency; the
  // host waits meanwhile, so nothing else is on the bus.
  const std::string file = kScenarios + "/push_release.json";
  for (const char* model : {"analytic", "structural"}) {
    const nlohmann::json r =
        run_report(file, std::string("dma_out_") + model,
                   {"time.duration_s=0.0004", "partition=sw-integrate", "bus.width_bytes=16",
                    "bus.clock_hz=2.5e8", "bus.latency_cycles=8", "dram.write_latency_ns=20",
                    "accelerator.dma_burst_bytes=4096", "accelerator.clock_hz=2e8",
                    std::string("accelerator.model=") + model});
    ASSERT_TRUE(r.is_object()) << model;
    const double points = r["lattice"]["nodes"].get<double>();
    const double elements = r["lattice"]["elements"].get<double>();
    double seconds = 0.0;
    for (const double bytes : {3.0 * points * 8.0, elements * 8.0}) {
      const double bursts = std::ceil(bytes / 4096.0);
      seconds += (bursts * 8.0 + bytes / 16.0) / 2.5e8 + bursts * 20e-9;
    }
    EXPECT_NEAR(r["hw"]["cycles_by_phase"]["dma_out"].get<double>(), seconds * 2e8, 1e-6) << model;
  }
}

// The bus's cost of reading (or writing) `bytes` from DRAM in DMA bursts of at most 4096
// bytes: per burst the fixed latency of 8 cycles, a beat per 16 bytes started, at 250 MHz,
// and DRAM's latency (docs/tlm.md), in accelerator cycles at 200 MHz.
double dma_cycles(double bytes, double dram_latency_s) {
  double seconds = 0.0;
  for (double left = bytes; left > 0; left -= 4096.0) {
    const double chunk = std::min(left, 4096.0);
    seconds += (8.0 + std::ceil(chunk / 16.0)) / 2.5e8 + dram_latency_s;
  }
  return seconds * 2e8;
}

const std::vector<std::string> kBusSettings = {
    "time.duration_s=0.0004",   "bus.width_bytes=16",
    "bus.clock_hz=2.5e8",       "bus.latency_cycles=8",
    "dram.read_latency_ns=50",  "dram.write_latency_ns=20",
    "accelerator.clock_hz=2e8", "accelerator.dma_burst_bytes=4096"};

double phase(const nlohmann::json& r, const char* name) {
  return r["hw"]["cycles_by_phase"][name].get<double>();
}

TEST(TimingModels, ElementTableBeyondLocalMemoryIsStreamedAtTheBusCost) {
  // The analytic model. With local memory for 100 of the default object's elements, every step
  // reads the element records and the damper lengths from DRAM and writes the damper lengths
  // back (sw-integrate: the records alone, D comes with the state), the whole table before and
  // after the pass. The compute phases and the numbers stay as they were; the DMA phases grow by
  // exactly the transfers' bus time (the host waits for the interrupt meanwhile, so nothing
  // competes with them).
  const std::string file = kScenarios + "/push_release.json";
  const double record = static_cast<double>(device::element_record_bytes(8));
  for (const char* partition : {"hw-integrate", "sw-integrate"}) {
    const std::string name = partition;
    std::vector<std::string> sets = kBusSettings;
    sets.push_back(std::string("partition=") + partition);
    const nlohmann::json local = run_report(file, "local_" + name, sets);
    sets.push_back("accelerator.element_capacity=100");
    const nlohmann::json streamed = run_report(file, "streamed_" + name, sets);
    ASSERT_TRUE(local.is_object() && streamed.is_object()) << name;
    const double k = streamed["lattice"]["elements"].get<double>();
    ASSERT_GT(k, 100.0);
    const bool hw = std::string(partition) == "hw-integrate";
    const nlohmann::json& es = streamed["hw"]["element_stream"];
    EXPECT_EQ(es["streamed"], true) << name;
    EXPECT_EQ(local["hw"]["element_stream"]["streamed"], false) << name;
    EXPECT_EQ(es["local_capacity_elements"], 100) << name;
    EXPECT_DOUBLE_EQ(es["bytes_in_per_step"].get<double>(), k * (record + (hw ? 8.0 : 0.0)))
        << name;
    EXPECT_DOUBLE_EQ(es["bytes_out_per_step"].get<double>(), hw ? k * 8.0 : 0.0) << name;
    const double in = dma_cycles(k * record, 50e-9) + (hw ? dma_cycles(k * 8.0, 50e-9) : 0.0);
    const double out = hw ? dma_cycles(k * 8.0, 20e-9) : 0.0;
    EXPECT_NEAR(es["cycles_in_per_step"].get<double>(), in, 1e-6) << name;
    EXPECT_NEAR(es["cycles_out_per_step"].get<double>(), out, 1e-6) << name;
    EXPECT_NEAR(phase(streamed, "dma_in") - phase(local, "dma_in"), in, 1e-6) << name;
    EXPECT_NEAR(phase(streamed, "dma_out") - phase(local, "dma_out"), out, 1e-6) << name;
    for (const char* p : {"elements", "accumulate", "node_update"})
      EXPECT_EQ(phase(streamed, p), phase(local, p)) << name << " " << p;
    EXPECT_EQ(streamed["hw"]["stall_cycles"]["bus"], local["hw"]["stall_cycles"]["bus"]) << name;
    EXPECT_EQ(streamed["numerics"], local["numerics"]) << name;
    EXPECT_EQ(streamed["indenter"], local["indenter"]) << name;
    // It moves the table whole, where the hardware streams it in chunks during the pass: its
    // figure is a prediction.
    EXPECT_EQ(streamed["timing"]["exact"], false) << name;
    EXPECT_EQ(local["timing"]["exact"], true) << name;
  }
}

// The bus cycles of moving `elements` elements of `bytes` each in chunks of `chunk` elements,
// each chunk its own transfer (dma_cycles()).
double chunked_dma_cycles(double elements, double chunk, double bytes, double dram_latency_s) {
  double cycles = 0.0;
  for (double left = elements; left > 0; left -= chunk)
    cycles += dma_cycles(std::min(left, chunk) * bytes, dram_latency_s);
  return cycles;
}

TEST(TimingModels, TheStructuralModelStreamsATableInChunksDuringThePass) {
  // The structural model streams the table through a double buffer of two chunks (half of
  // element_capacity each): each chunk's records (and in a RUN its D) in, its D back out once
  // its results are in, one transfer after the other through the DMA port, while the units work
  // on the other half. The bytes are the analytic model's; the transfers are per chunk; the
  // units wait for chunks (operand_wait), and the numbers come out of the streamed bytes.
  const std::string file = kScenarios + "/push_release.json";
  const double record = static_cast<double>(device::element_record_bytes(8));
  for (const char* partition : {"hw-integrate", "sw-integrate"}) {
    const std::string name = partition;
    std::vector<std::string> sets = kBusSettings;
    sets.push_back(std::string("partition=") + partition);
    sets.push_back("accelerator.model=structural");
    const nlohmann::json local = run_report(file, "s_local_" + name, sets);
    sets.push_back("accelerator.element_capacity=100");
    const nlohmann::json streamed = run_report(file, "s_streamed_" + name, sets);
    ASSERT_TRUE(local.is_object() && streamed.is_object()) << name;
    const double k = streamed["lattice"]["elements"].get<double>();
    const bool hw = std::string(partition) == "hw-integrate";
    const nlohmann::json& es = streamed["hw"]["element_stream"];
    EXPECT_EQ(es["streamed"], true) << name;
    EXPECT_DOUBLE_EQ(es["bytes_in_per_step"].get<double>(), k * (record + (hw ? 8.0 : 0.0)))
        << name;
    EXPECT_DOUBLE_EQ(es["bytes_out_per_step"].get<double>(), hw ? k * 8.0 : 0.0) << name;
    const double in = chunked_dma_cycles(k, 50, record, 50e-9) +
                      (hw ? chunked_dma_cycles(k, 50, 8.0, 50e-9) : 0.0);
    const double out = hw ? chunked_dma_cycles(k, 50, 8.0, 20e-9) : 0.0;
    EXPECT_NEAR(es["cycles_in_per_step"].get<double>(), in, 1e-6 * in) << name;
    EXPECT_NEAR(es["cycles_out_per_step"].get<double>(), out, 1e-6 * (out + 1)) << name;
    // The step waits for chunks in its element phase, not in a DMA phase before it.
    EXPECT_GT(streamed["hw"]["stall_cycles"]["operand_wait"].get<double>(), 0.0) << name;
    EXPECT_EQ(local["hw"]["stall_cycles"]["operand_wait"].get<double>(), 0.0) << name;
    EXPECT_NEAR(phase(streamed, "dma_in"), phase(local, "dma_in"), 1e-6) << name;
    EXPECT_GT(phase(streamed, "elements"), phase(local, "elements")) << name;
    EXPECT_EQ(phase(streamed, "node_update"), phase(local, "node_update")) << name;
    EXPECT_EQ(streamed["numerics"], local["numerics"]) << name;
    EXPECT_EQ(streamed["indenter"], local["indenter"]) << name;
    EXPECT_EQ(streamed["timing"]["exact"], true) << name;
  }
}

TEST(TimingModels, StreamedChunksOverlapTheComputeTheAnalyticModelSerializes) {
  // Chunks of 378 elements (a tenth of the table in local memory): few enough transfers that
  // their fixed costs stay small, so overlapping them with the element circuits shortens the
  // step against the analytic model's serial figure, which is reported as the prediction. Where
  // D goes back to DRAM (hw-integrate) the write-backs share the one bus with the reads, so
  // only the compute hides; where it does not (sw-integrate) the element phase and the reads
  // together take less than the serial model's reads plus its element phase.
  const std::string file = kScenarios + "/push_release.json";
  for (const char* partition : {"hw-integrate", "sw-integrate"}) {
    const std::string name = partition;
    std::vector<std::string> sets = kBusSettings;
    sets.insert(sets.end(),
                {std::string("partition=") + partition, "accelerator.element_capacity=756"});
    std::vector<std::string> structural = sets;
    structural.push_back("accelerator.model=structural");
    const nlohmann::json overlapped = run_report(file, "overlap_" + name, structural);
    const nlohmann::json serial = run_report(file, "serial_" + name, sets);
    ASSERT_TRUE(overlapped.is_object() && serial.is_object()) << name;
    const double cycles = overlapped["hw"]["cycles_per_step"].get<double>();
    EXPECT_LT(cycles, serial["hw"]["cycles_per_step"].get<double>()) << name;
    if (std::string(partition) == "sw-integrate") {
      EXPECT_LT(phase(overlapped, "dma_in") + phase(overlapped, "elements"),
                phase(serial, "dma_in") + phase(serial, "elements"))
          << name;
    }
    // The prediction is the serial rule applied to this run's transfers: within their extra
    // per-chunk fixed costs of the analytic run's own figure, and above the structural one.
    const double predicted =
        overlapped["timing"]["analytic_prediction"]["cycles_per_step"].get<double>();
    EXPECT_NEAR(predicted, serial["hw"]["cycles_per_step"].get<double>(),
                0.03 * serial["hw"]["cycles_per_step"].get<double>())
        << name;
    EXPECT_GT(predicted, cycles) << name;
    EXPECT_NEAR(overlapped["timing"]["analytic_prediction"]["error"].get<double>(),
                (predicted - cycles) / cycles, 1e-12)
        << name;
    EXPECT_EQ(overlapped["numerics"], serial["numerics"]) << name;
  }
}

TEST(TimingModels, FourTimesTheDramLatencyShowsAsWaitingForChunks) {
  // A table ten times local memory: the chunks take longer to come when DRAM answers later,
  // and the issue stage waits for them longer; nothing in a formula adds the latency.
  const std::string file = kScenarios + "/push_release.json";
  std::vector<std::string> sets = {"time.duration_s=0.0004", "accelerator.model=structural",
                                   "accelerator.element_capacity=756"};
  std::vector<std::string> slow = sets;
  slow.push_back("dram.read_latency_ns=200");
  slow.push_back("dram.write_latency_ns=80");
  const nlohmann::json fast_run = run_report(file, "latency_1x", sets);
  const nlohmann::json slow_run = run_report(file, "latency_4x", slow);
  ASSERT_TRUE(fast_run.is_object() && slow_run.is_object());
  EXPECT_GT(slow_run["hw"]["cycles_per_step"].get<double>(),
            fast_run["hw"]["cycles_per_step"].get<double>());
  EXPECT_GT(slow_run["hw"]["stall_cycles"]["operand_wait"].get<double>(),
            fast_run["hw"]["stall_cycles"]["operand_wait"].get<double>());
  EXPECT_GT(slow_run["hw"]["element_stream"]["cycles_in_per_step"].get<double>(),
            fast_run["hw"]["element_stream"]["cycles_in_per_step"].get<double>());
  EXPECT_EQ(slow_run["numerics"], fast_run["numerics"]);
}

TEST(TimingModels, APollingHostCompetesWithTheStreamedTableForTheBus) {
  // A driver that polls IRQ_STATUS every 100 ns puts a register read on the bus while the DMA
  // streams the table: the DMA waits for the bus (stall cycles), and the step grows by that
  // wait: in the analytic model's DMA phases, in the structural model's element phase (the
  // chunks come later).
  const std::string file = kScenarios + "/push_release.json";
  for (const char* model : {"analytic", "structural"}) {
    std::vector<std::string> sets = kBusSettings;
    sets.insert(sets.end(), {"accelerator.element_capacity=100", "bus.arbitration=round-robin",
                             std::string("accelerator.model=") + model});
    const nlohmann::json quiet = run_report(file, std::string("poll_quiet_") + model, sets);
    sets.insert(sets.end(), {"host.completion=poll", "host.poll_interval_s=1e-7"});
    const nlohmann::json polled = run_report(file, std::string("poll_streamed_") + model, sets);
    ASSERT_TRUE(quiet.is_object() && polled.is_object());
    // Without polling the DMA waits only where the host exchanges loads and readings at the
    // haptic period's end.
    const double waits = polled["hw"]["stall_cycles"]["bus"].get<double>();
    const double quiet_waits = quiet["hw"]["stall_cycles"]["bus"].get<double>();
    EXPECT_GT(waits, 10.0 * quiet_waits + 1.0) << model;
    EXPECT_EQ(polled["numerics"], quiet["numerics"]) << model;
    if (std::string(model) == "analytic") {
      // The wait lands in the DMA phases (a transfer takes its bus time plus its wait), and
      // the compute phases are untouched.
      const double dma = phase(polled, "dma_in") + phase(polled, "dma_out");
      const double dma_quiet = phase(quiet, "dma_in") + phase(quiet, "dma_out");
      EXPECT_NEAR(dma - dma_quiet, waits - quiet_waits, 1e-6 * dma);
      EXPECT_EQ(phase(polled, "elements"), phase(quiet, "elements"));
    } else {
      EXPECT_GT(polled["hw"]["stall_cycles"]["operand_wait"].get<double>(),
                quiet["hw"]["stall_cycles"]["operand_wait"].get<double>());
      EXPECT_GT(phase(polled, "elements"), phase(quiet, "elements"));
    }
  }
}

TEST(TimingModels, APollingHostGivesUpOnACommandPastItsTimeout) {
  // LOAD alone takes longer than a microsecond: the run fails naming the setting, and keeps
  // its report.
  const std::string out = test_temp_dir() + "/poll_timeout";
  const CommandResult r =
      run_argv({RHEOSIM_EXE, "run", kScenarios + "/push_release.json", "-q", "--set",
                "host.completion=poll", "--set", "host.poll_timeout_s=1e-6", "--out", out});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("the device did not complete its command within "
                          "host.poll_timeout_s (1e-06 s of polling)"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/report.json"));
}

TEST(TimingModels, AStreamedTableIsRefusedWhereNothingCouldHoldIt) {
  const std::vector<std::string> base = {RHEOSIM_EXE, "run",   kScenarios + "/push_release.json",
                                         "-q",        "--set", "accelerator.element_capacity=100"};
  const std::vector<Refusal> cases = {
      {{"--set", "accelerator.fabric=spatial"},
       "accelerator.element_capacity: the object's 7560 elements exceed "
       "accelerator.element_capacity (100), and the spatial fabric has a circuit per element"},
      {{"--set", "accelerator.overlap=streaming"},
       "accelerator.overlap: the object's 7560 elements exceed accelerator.element_capacity "
       "(100); streaming overlap needs the whole table in local memory"},
  };
  expect_refused(base, cases);
}

TEST(TimingModels, StreamingOnTheSpatialFabricIsRefused) {
  const CommandResult r =
      run_argv({RHEOSIM_EXE, "run", kScenarios + "/push_release.json", "-q", "--set",
                "accelerator.overlap=streaming", "--set", "accelerator.fabric=spatial"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("accelerator.overlap: streaming is modelled for the banked fabric"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace rheosim::testing

namespace rheosim::testing {
namespace {

TEST(TimingModels, StructuralTraceHoldsTheModulesSignals) {
  const std::string dir = test_temp_dir();
  const std::string vcd = dir + "/structural.vcd";
  const CommandResult r = run_argv({RHEOSIM_EXE,
                                    "run",
                                    kScenarios + "/push_release.json",
                                    "-q",
                                    "--out",
                                    dir + "/structural_trace",
                                    "--vcd",
                                    vcd,
                                    "--set",
                                    "accelerator.model=structural",
                                    "--set",
                                    "accelerator.banks=7",
                                    "--set",
                                    "accelerator.node_read_ports=9",
                                    "--set",
                                    "accelerator.initiation_interval=2",
                                    "--set",
                                    "time.duration_s=0.003",
                                    "--set",
                                    "trace.window_s=0.01"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream report_file(dir + "/structural_trace/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file);
  const VcdSignals signals = read_vcd(vcd);
  const std::string compute = "soc.accelerator.compute.";
  auto signal = [&](const std::string& name) -> const VcdChanges& {
    const auto it = signals.find(compute + name);
    EXPECT_NE(it, signals.end()) << name;
    static const VcdChanges none;
    return it == signals.end() ? none : it->second;
  };
  // Each unit's valid, ready, stalled and pipeline fill, each FIFO's fill, each bank's busy.
  std::size_t units = 0, banks = 0, fifos = 0, working_units = 0;
  for (const auto& [name, changes] : signals) {
    const bool unit =
        name.rfind(compute + "unit_", 0) == 0 && name.find(".valid") != std::string::npos;
    const bool bank = name.rfind(compute + "bank_", 0) == 0;
    units += unit;
    banks += bank;
    fifos += name.rfind(compute + "fifo_", 0) == 0;
    if (unit) working_units += changes.size() > 1;
    if (bank) {
      EXPECT_GT(changes.size(), 1u) << name;  // every bank takes updates
    }
  }
  EXPECT_EQ(units, 16u);
  EXPECT_EQ(fifos, 16u);
  EXPECT_EQ(banks, 7u);
  // Nine read ports feed four elements a cycle, and the issue stage turns round the units.
  EXPECT_EQ(working_units, 16u);
  const std::uint64_t period_ps = 5000;  // 2e8 Hz
  const std::int64_t D = report["accelerator"]["pipeline_depth_cycles"].get<std::int64_t>();
  // The first step's force pass: from the first element issued to the node update's start.
  const auto& node_update = signal("node_update.busy");
  const std::vector<std::uint64_t> node_update_starts = vcd_rises(node_update);
  ASSERT_FALSE(node_update_starts.empty());
  const std::uint64_t pass_end = node_update_starts.front();
  const std::vector<std::uint64_t> issued = vcd_rises(signal("issue.issued"));
  ASSERT_FALSE(issued.empty());
  const std::uint64_t pass_start = issued.front();
  const auto& pass = report["hw"]["force_pass_timing"];
  // The force pass as the report has it: elements, then accumulation, on the trace's clock.
  EXPECT_EQ((pass_end - pass_start) / period_ps,
            pass["elements_cycles"].get<std::uint64_t>() +
                pass["accumulate_cycles"].get<std::uint64_t>());
  // A unit's valid is high in the cycle a result leaves it: once per element, the first D - 1
  // cycles after the first issue, the last in the cycle before the report's element phase ends.
  std::uint64_t valid_cycles = 0, first_valid = ~0ull, last_valid = 0;
  for (std::size_t u = 0; u < 16; ++u) {
    const VcdChanges& valid = signal("unit_" + std::to_string(u) + ".valid");
    valid_cycles += vcd_integral(valid, pass_start, pass_end) / period_ps;
    for (std::uint64_t t : vcd_rises(valid, pass_start, pass_end))
      first_valid = std::min(first_valid, t);
    for (std::size_t i = 1; i < valid.size(); ++i)
      if (valid[i].second == 0 && valid[i - 1].second == 1 && valid[i].first <= pass_end)
        last_valid = std::max(last_valid, valid[i].first);
  }
  EXPECT_EQ(valid_cycles, report["lattice"]["elements"].get<std::uint64_t>());
  EXPECT_EQ(first_valid, pass_start + static_cast<std::uint64_t>(D - 1) * period_ps);
  EXPECT_EQ(last_valid, pass_start + pass["elements_cycles"].get<std::uint64_t>() * period_ps);
  // A bank is busy from its first accepted update (D cycles after the first issue) until its
  // last write-back, the last of which ends the accumulation.
  std::uint64_t first_busy = ~0ull, last_idle = 0;
  for (std::size_t b = 0; b < 7; ++b) {
    const VcdChanges& busy = signal("bank_" + std::to_string(b) + ".busy");
    for (std::uint64_t t : vcd_rises(busy, pass_start, pass_end))
      first_busy = std::min(first_busy, t);
    for (std::size_t i = 1; i < busy.size(); ++i)
      if (busy[i].second == 0 && busy[i - 1].second == 1 && busy[i].first <= pass_end)
        last_idle = std::max(last_idle, busy[i].first);
  }
  EXPECT_EQ(first_busy, pass_start + static_cast<std::uint64_t>(D) * period_ps);
  EXPECT_EQ(last_idle, pass_end);
  // By value: the stall-cause waveform of the first step, integrated over time, gives the
  // report's stall cycles per step for each cause (every step has the same timing).
  const auto& stall = signal("issue.stall_cause");
  std::map<std::uint64_t, std::uint64_t> cycles_by_cause;
  for (std::size_t i = 0; i + 1 < stall.size() && stall[i + 1].first <= pass_end; ++i)
    cycles_by_cause[stall[i].second] += (stall[i + 1].first - stall[i].first) / period_ps;
  const auto& expected = report["hw"]["stall_cycles"];
  EXPECT_GT(expected["memory_port"].get<double>() + expected["bank_conflict"].get<double>(), 0.0);
  EXPECT_EQ(cycles_by_cause[1], expected["memory_port"].get<std::uint64_t>());
  EXPECT_EQ(cycles_by_cause[2], expected["raw_hazard"].get<std::uint64_t>());
  EXPECT_EQ(cycles_by_cause[3], expected["bank_conflict"].get<std::uint64_t>());
  // The node update is busy for its cycles per step: the first pulse after the initial value.
  ASSERT_GE(node_update.size(), 3u);
  EXPECT_EQ(node_update[1].second, 1u);
  EXPECT_EQ(node_update[2].second, 0u);
  EXPECT_DOUBLE_EQ(static_cast<double>(node_update[2].first - node_update[1].first) /
                       static_cast<double>(period_ps),
                   report["hw"]["cycles_by_phase"]["node_update"].get<double>());
  // The interrupt rises once per command, when the command ends; the whole run is in the
  // window: a LOAD, then at least a RUN per haptic period (1 kHz for 3 ms).
  const auto& busy = signals.at("soc.accelerator.busy");
  const std::vector<std::uint64_t> irq_rises = vcd_rises(signals.at("soc.irq"));
  std::vector<std::uint64_t> command_ends;
  for (std::size_t i = 1; i < busy.size(); ++i)
    if (busy[i].second == 0 && busy[i - 1].second == 1) command_ends.push_back(busy[i].first);
  EXPECT_EQ(vcd_rises(busy).size(), command_ends.size());
  EXPECT_GE(command_ends.size(), 4u);
  EXPECT_EQ(irq_rises, command_ends);
  // The DMA is on the bus only while a command runs; the host is on it too.
  const auto& dma = signals.at("soc.dma_traffic.transfer");
  const std::vector<std::uint64_t> dma_starts = vcd_rises(dma);
  EXPECT_GE(dma_starts.size(), command_ends.size());
  for (std::uint64_t t : dma_starts)
    EXPECT_EQ(vcd_value_at(busy, t), 1u) << "DMA transfer at " << t << " ps outside a command";
  EXPECT_GT(vcd_rises(signals.at("soc.host_traffic.transfer")).size(), command_ends.size());
}

TEST(TimingModels, StructuralTraceEndsWithItsWindow) {
  const std::string dir = test_temp_dir();
  const std::string vcd = dir + "/window.vcd";
  const CommandResult r = run_argv({RHEOSIM_EXE, "run", kScenarios + "/push_release.json", "-q",
                                    "--vcd", vcd, "--set", "accelerator.model=structural", "--set",
                                    "time.duration_s=0.003", "--set", "trace.window_s=1e-3"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::uint64_t window_ps = 1'000'000'000;
  std::size_t changes = 0, irq_changes = 0;
  for (const auto& [name, list] : read_vcd(vcd))
    for (const auto& [t, value] : list) {
      EXPECT_LT(t, window_ps) << name << " = " << value;
      changes += t > 0;
      irq_changes += t > 0 && name == "soc.irq";
    }
  EXPECT_GT(changes, 1000u);
  EXPECT_GT(irq_changes, 0u);  // the first commands are inside the window
}

TEST(TimingModels, TraceStartPicksTheWindow) {
  // trace.start_s and trace.window_s: both models' traces hold changes of [1 ms, 2 ms) only
  // (besides the initial values at time 0), so a long run's trace stays small.
  for (const char* model : {"analytic", "structural"}) {
    const std::string vcd = test_temp_dir() + "/start_" + model + ".vcd";
    const CommandResult r = run_argv(
        {RHEOSIM_EXE, "run", kScenarios + "/push_release.json", "-q", "--vcd", vcd, "--set",
         std::string("accelerator.model=") + model, "--set", "time.duration_s=0.003", "--set",
         "trace.start_s=1e-3", "--set", "trace.window_s=1e-3"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::uint64_t from_ps = 1'000'000'000, until_ps = 2'000'000'000;
    std::size_t changes = 0;
    for (const auto& [name, list] : read_vcd(vcd))
      for (const auto& [t, value] : list) {
        if (t == 0) continue;
        EXPECT_GE(t, from_ps) << model << " " << name << " = " << value;
        EXPECT_LE(t, until_ps) << model << " " << name << " = " << value;
        ++changes;
      }
    EXPECT_GT(changes, 100u) << model;
    // The stall causes' names for GTKWave, code by code.
    EXPECT_EQ(file_bytes(vcd + ".stall_cause.txt"),
              "0 none\n1 memory_port\n2 raw_hazard\n3 bank_conflict\n4 operand_wait\n"
              "5 backpressure\n6 unit_stalled\n")
        << model;
  }
}

}  // namespace
}  // namespace rheosim::testing

namespace rheosim::testing {
namespace {

std::string run_outputs(const std::string& dir) {
  std::string all;
  for (const char* output : {"nodes_final.csv", "elements_final.csv", "probe.csv"})
    all += file_bytes(dir + "/" + output);
  return all;
}

TEST(TimingModels, FixedPointIsBitExactWithTheZeroTimeDatapathUnderBothControls) {
  // Fixed point sums are exact integers: whatever order the banks accept the updates in, the
  // structural model's numbers are the zero-time fixed datapath's (a separate code path: its
  // batched kernels and exact sums), down to the output files and the saturation counts, on
  // the default object and on a lattice of another size, in input and in colored order.
  const std::string file = kScenarios + "/push_release.json";
  for (const char* order : {"input", "colored"}) {
    for (const char* lattice : {"", "object.lattice.nx=7"}) {
      std::vector<std::string> sets = {"time.duration_s=0.002", "accelerator.number_format=fixed",
                                       std::string("accelerator.order=") + order};
      if (*lattice) sets.push_back(lattice);
      const std::string name = std::string("fixed_") + order + (*lattice ? "_7" : "");
      std::vector<std::string> analytic = sets;
      analytic.push_back("accelerator.model=analytic");
      const nlohmann::json a = run_report(file, name + "_analytic", analytic);
      const std::string expected = run_outputs(test_temp_dir() + "/" + name + "_analytic");
      ASSERT_GT(expected.size(), 10000u) << name;
      for (const char* control : {"scoreboard", "elastic"}) {
        std::vector<std::string> structural = sets;
        structural.push_back("accelerator.model=structural");
        structural.push_back(std::string("accelerator.hazard_control=") + control);
        const std::string run = name + "_" + control;
        const nlohmann::json s = run_report(file, run, structural);
        ASSERT_TRUE(s.is_object()) << run;
        EXPECT_TRUE(run_outputs(test_temp_dir() + "/" + run) == expected) << run;
        EXPECT_EQ(s["numerics"]["overflows"], a["numerics"]["overflows"]) << run;
        EXPECT_EQ(s["numerics"]["max_abs_position_error_m"],
                  a["numerics"]["max_abs_position_error_m"])
            << run;
      }
    }
  }
}

TEST(TimingModels, Float64UnderElasticControlStaysWithinTheDerivedTolerance) {
  // In float64 the banks' acceptance order is the summation order: under elastic control it is
  // not the table's, so the numbers differ from the golden model's by rounding, within the
  // tolerance derived from the format, and the report says which order the sums took.
  const std::string file = kScenarios + "/push_release.json";
  const nlohmann::json s = run_report(
      file, "elastic_float64",
      {"time.duration_s=0.004", "accelerator.order=input", "accelerator.model=structural",
       "accelerator.hazard_control=elastic", "accelerator.result_fifo_depth=2"});
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s["numerics"]["within_tolerance"], true);
  EXPECT_EQ(s["numerics"]["bit_exact"], false);
  EXPECT_EQ(s["numerics"]["expect_bit_exact"], false);
  EXPECT_EQ(s["numerics"]["golden_order"], false);
  EXPECT_NE(s["numerics"]["summation_order"].get<std::string>().find("accepted"),
            std::string::npos);
  EXPECT_GT(s["numerics"]["max_rel_force_error"].get<double>(), 0.0);
  EXPECT_LT(s["numerics"]["max_rel_force_error"].get<double>(), 1e-12);
  // Under scoreboard control the same run is bit-exact: the banks accept in table order.
  const nlohmann::json b =
      run_report(file, "scoreboard_float64",
                 {"time.duration_s=0.0004", "accelerator.order=input",
                  "accelerator.model=structural", "accelerator.result_fifo_depth=2"});
  EXPECT_EQ(b["numerics"]["bit_exact"], true);
}

TEST(TimingModels, EveryShippedScenarioRunsUnderElasticControl) {
  // Elastic control times every shipped run scenario on the structural model, within the
  // numbers' tolerance, with the analytic model's figure reported as its prediction.
  const std::vector<std::string> scenarios = shipped_scenarios(kScenarios);
  ASSERT_GE(scenarios.size(), 4u);
  for (const std::string& file : scenarios) {
    const std::string name = std::filesystem::path(file).stem().string() + "_elastic";
    const nlohmann::json s =
        run_report(file, name,
                   {"time.duration_s=0.002", "accelerator.model=structural",
                    "accelerator.hazard_control=elastic", "accelerator.result_fifo_depth=2"});
    ASSERT_TRUE(s.is_object()) << name;
    EXPECT_EQ(s["status"], "ok") << name;
    EXPECT_GT(s["steps_done"].get<double>(), 0.0) << name;
    EXPECT_NE(s["numerics"]["within_tolerance"], false) << name;
    EXPECT_EQ(s["timing"]["model"], "structural") << name;
    EXPECT_TRUE(s["timing"]["analytic_prediction"]["cycles_per_step"].is_number()) << name;
  }
}

TEST(TimingModels, StructuralSpatialBalancedTreesEqualTheAnalyticModel) {
  // The spatial fabric's pairwise trees add in their own order, the structural fabric the same
  // as the zero-time datapath: the same timing and the same bits.
  const std::string file = kScenarios + "/push_release.json";
  for (const char* format : {"float64", "float32", "fixed"}) {
    const std::string name = std::string("spatial_balanced_") + format;
    const nlohmann::json s =
        expect_models_equal(file, name,
                            {"accelerator.fabric=spatial", "accelerator.adder_tree=balanced",
                             std::string("accelerator.number_format=") + format});
    EXPECT_TRUE(run_outputs(test_temp_dir() + "/" + name + "_structural") ==
                run_outputs(test_temp_dir() + "/" + name + "_analytic"))
        << name;
  }
}

}  // namespace
}  // namespace rheosim::testing
