#pragma once

// `rheosim rtl`: the fixed-point circuits of a scenario's accelerator as Verilog-2005 (the
// element circuit, the bank adder, a node-update lane: hw/rtl/verilog_emitter.hpp) with a
// self-checking testbench each and its vector file. The element circuit's vectors are the C++
// fixed datapath's own (its element circuit on the scenario's state in its first steps, and on
// words that drive every saturation class, collapses and dampers out of range); the bank
// adder's are the datapath's read-modify-write; the node-update lane's come from the graph's
// general fixed-point operations (hw/numerics/operator_graph.hpp), on random words.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "platform/platform_config.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim::platform {

struct RtlExportOptions {
  int steps = 3;  // the scenario's first steps whose elements give vectors
  int max_elements_per_step = 500;
  int random_vectors = 400;  // per circuit, on random words over every format's range
  std::uint64_t seed = 26;
};

// The circuits' Verilog alone, as export_rtl writes it (<module>.v): for synthesis. Throws
// std::invalid_argument when the number format is not fixed.
struct EmittedCircuit {
  std::string circuit, module, verilog;
};
std::vector<EmittedCircuit> emit_circuits(const PlatformConfig& config);

// Writes into `out_dir` (which exists): <circuit>.v, tb_<circuit>.v and <circuit>_vectors.hex
// for each circuit, and rtl.json (depths, formats, vector counts, saturations covered). Returns
// rtl.json's content. Throws std::invalid_argument when the number format is not fixed.
nlohmann::json export_rtl(const Scenario& scenario, const PlatformConfig& config,
                          const std::string& out_dir, const RtlExportOptions& options = {});

}  // namespace rheosim::platform
