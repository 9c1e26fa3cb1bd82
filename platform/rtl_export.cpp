#include "platform/rtl_export.hpp"

#include <algorithm>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "hw/datapath/circuits.hpp"
#include "hw/datapath/datapath.hpp"
#include "hw/numerics/operator_graph.hpp"
#include "hw/resources/resource_model.hpp"
#include "hw/rtl/verilog_emitter.hpp"
#include "hw/timing/circuit_schedule.hpp"
#include "sw/device/device_abi.hpp"
#include "sw/golden/element_table.hpp"
#include "sw/golden/step_rules.hpp"

namespace rheosim::platform {

namespace {

using hw::FixedSignal;
using hw::GraphOpKind;
using hw::OperatorGraph;
using Raw = std::int64_t;

// One vector: the fields MSB first, each with its width.
struct Vector {
  std::vector<std::pair<Raw, int>> fields;
  void put(Raw v, int bits) { fields.emplace_back(v, bits); }
  std::string hex() const {
    std::vector<bool> bits;
    for (const auto& [v, w] : fields)
      for (int b = w - 1; b >= 0; --b)
        bits.push_back(b < 64 ? ((static_cast<std::uint64_t>(v) >> b) & 1u) != 0 : v < 0);
    while (bits.size() % 4)
      bits.insert(bits.begin(), false);
    std::string out;
    for (std::size_t i = 0; i < bits.size(); i += 4)
      out += "0123456789abcdef"[(bits[i] << 3) | (bits[i + 1] << 2) | (bits[i + 2] << 1) |
                                static_cast<int>(bits[i + 3])];
    return out;
  }
};

// What a circuit's testbench compares: its outputs in op order (the element circuit's three
// checks replaced by the verdict the datapath reports), then a flag per saturating class.
struct Layout {
  std::vector<int> inputs;  // value ids
  std::vector<int> numeric_outputs;
  bool verdict = false;  // element circuit: 2 bits, 0 none, 1 collapsed, 2 damper out of range
  std::vector<FixedSignal> classes;
};

Layout layout_of(const OperatorGraph& g) {
  Layout l;
  for (int v = 0; v < g.input_count(); ++v)
    l.inputs.push_back(v);
  std::set<int> classes;
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    const hw::GraphOp& op = g.ops[i];
    const bool bit = op.kind == GraphOpKind::less || op.kind == GraphOpKind::positive;
    if (!bit) classes.insert(static_cast<int>(op.signal));
    if (!op.output) continue;
    if (bit)
      l.verdict = true;
    else
      l.numeric_outputs.push_back(g.input_count() + static_cast<int>(i));
  }
  for (int c : classes)
    l.classes.push_back(static_cast<FixedSignal>(c));
  return l;
}

int width_of(const OperatorGraph& g, int v, const hw::FixedPointConfig& f) {
  if (g.is_input(v) && g.inputs[static_cast<std::size_t>(v)].control) return 1;
  return hw::value_format(g, v, f).width();
}

std::string testbench(const OperatorGraph& g, const hw::FixedPointConfig& f, const Layout& l,
                      const std::string& module, std::size_t count, std::uint32_t depth) {
  int in_bits = 0, out_bits = 0;
  for (int v : l.inputs)
    in_bits += width_of(g, v, f);
  for (int v : l.numeric_outputs)
    out_bits += width_of(g, v, f);
  out_bits += (l.verdict ? 2 : 0) + static_cast<int>(l.classes.size());
  const int total = in_bits + out_bits;
  const int stored = (total + 3) / 4 * 4;
  std::ostringstream t;
  t << "// Self-checking testbench of " << module << ": one vector a cycle from " << module
    << "_vectors.hex (inputs,\n"
    << "// then the expected outputs, verdict and saturation flags), every result compared.\n"
    << "`timescale 1ns / 1ps\n`default_nettype none\nmodule tb_" << module << ";\n"
    << "  localparam integer N = " << count << ";\n"
    << "  reg clk = 1'b0;\n  always #5 clk = ~clk;\n"
    << "  reg [" << stored - 1 << ":0] vectors [0:N - 1];\n"
    << "  reg [" << stored - 1 << ":0] issue_vector, want_vector;\n"
    << "  reg in_valid = 1'b0;\n";
  std::string in_concat, connections = "    .clk(clk),\n    .in_valid(in_valid)";
  for (int v : l.inputs) {
    const int w = width_of(g, v, f);
    const std::string n = hw::verilog_port_name(g, v);
    t << "  reg " << (w > 1 ? "signed [" + std::to_string(w - 1) + ":0] " : "") << "in_" << n
      << ";\n";
    in_concat += (in_concat.empty() ? "" : ", ") + std::string("in_") + n;
    connections += ",\n    .in_" + n + "(in_" + n + ")";
  }
  std::string got = "";
  t << "  wire out_valid;\n";
  connections += ",\n    .out_valid(out_valid)";
  for (int v : l.numeric_outputs) {
    const int w = width_of(g, v, f);
    const std::string n = hw::verilog_port_name(g, v);
    t << "  wire signed [" << w - 1 << ":0] out_" << n << ";\n";
    got += (got.empty() ? "" : ", ") + std::string("out_") + n;
    connections += ",\n    .out_" + n + "(out_" + n + ")";
  }
  if (l.verdict) {
    for (const char* n : {"collapsed", "damper_positive", "voigt_positive"}) {
      t << "  wire out_" << n << ";\n";
      connections += ",\n    .out_" + std::string(n) + "(out_" + n + ")";
    }
    t << "  wire [1:0] verdict = out_collapsed ? 2'd1 : "
         "(out_damper_positive && out_voigt_positive) ? 2'd0 : 2'd2;\n";
    got += ", verdict";
  }
  for (FixedSignal c : l.classes) {
    const std::string n = std::string("out_saturated_") + device::to_string(c);
    t << "  wire " << n << ";\n";
    got += ", " + n;
    connections += ",\n    ." + n + "(" + n + ")";
  }
  t << "  " << module << " dut (\n" << connections << "\n  );\n";
  t << "  integer issued = 0, checked = 0, mismatches = 0;\n"
    << "  initial $readmemh(\"" << module << "_vectors.hex\", vectors);\n"
    << "  always @(posedge clk) begin\n"
    << "    if (issued < N) begin\n"
    << "      issue_vector = vectors[issued];\n"
    << "      {" << in_concat << "} <= issue_vector[" << total - 1 << ":" << out_bits << "];\n"
    << "      in_valid <= 1'b1;\n      issued <= issued + 1;\n"
    << "    end else begin\n      in_valid <= 1'b0;\n    end\n"
    << "    if (out_valid) begin\n"
    << "      want_vector = vectors[checked];\n"
    << "      if ({" << got << "} !== want_vector[" << out_bits - 1 << ":0]) begin\n"
    << "        mismatches = mismatches + 1;\n"
    << "        if (mismatches <= 10)\n"
    << "          $display(\"MISMATCH vector %0d: got %h, want %h\", checked, {" << got
    << "}, want_vector[" << out_bits - 1 << ":0]);\n"
    << "      end\n"
    << "      checked = checked + 1;\n"
    << "      if (checked == N) begin\n"
    << "        $display(\"RESULT %0d vectors %0d mismatches\", checked, mismatches);\n"
    << "        $finish;\n      end\n    end\n  end\n"
    << "  initial begin\n    #(10 * (N + " << depth + 20 << "));\n"
    << "    $display(\"RESULT timeout after %0d of %0d vectors\", checked, N);\n    $finish;\n"
    << "  end\nendmodule\n`default_nettype wire\n";
  return t.str();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

Raw ingress(double value, const hw::FixedFormat& f, const hw::FixedMode& mode) {
  return hw::fixed_from_double(value, f, mode).raw;
}

Raw random_raw(std::mt19937_64& rng, const hw::FixedFormat& f) {
  // Uniform over the format's words half the time, small words (a few LSBs to a few units)
  // the rest, so that both saturations and ordinary results come up.
  if (rng() % 2) {
    const std::uint64_t span =
        static_cast<std::uint64_t>(f.max_raw()) - static_cast<std::uint64_t>(f.min_raw());
    const std::uint64_t r = span == ~std::uint64_t{0} ? rng() : rng() % (span + 1);
    return static_cast<Raw>(static_cast<std::uint64_t>(f.min_raw()) + r);
  }
  const int bits = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(f.width() - 1));
  const Raw mag = static_cast<Raw>(rng() >> (64 - bits));
  return rng() % 2 ? -mag : mag;
}

struct CircuitFiles {
  std::string name, module;
  const OperatorGraph* graph;
  hw::CircuitSchedule schedule;
  std::vector<Vector> vectors;
  std::array<std::uint64_t, hw::kFixedSignalCount> saturating{};  // vectors per class
  std::uint64_t collapsed = 0, out_of_range = 0;
};

// The accelerator as its circuits are emitted: saturating (overflow = error is the
// controller's verdict, not the circuits'). Throws std::invalid_argument for a float format.
hw::AcceleratorConfig circuit_config(const PlatformConfig& config) {
  if (config.accelerator.number_format != hw::NumberFormat::fixed)
    throw std::invalid_argument(
        "rheosim rtl emits the fixed-point circuits: set accelerator.number_format = \"fixed\"");
  hw::AcceleratorConfig ac = config.accelerator;
  ac.fixed_point.mode.overflow = hw::Overflow::saturate;
  return ac;
}

// The three circuits, each scheduled for the accelerator's clock (the element circuit to its D).
std::vector<CircuitFiles> circuit_files(const hw::AcceleratorConfig& ac) {
  static const hw::DspShape shape = hw::CostTable::builtin().fixed_point.dsp_shape;
  auto schedule_of = [&](const OperatorGraph& g, std::uint32_t depth) {
    return hw::schedule_circuit(g, ac.fixed_point, ac.operator_library, ac.clock_hz, shape, depth);
  };
  std::vector<CircuitFiles> circuits;
  circuits.push_back({"element_circuit",
                      "rheosim_element_circuit",
                      &hw::element_circuit_graph(),
                      schedule_of(hw::element_circuit_graph(), ac.pipeline_depth_cycles),
                      {},
                      {},
                      0,
                      0});
  circuits.push_back({"bank_adder",
                      "rheosim_bank_adder",
                      &hw::bank_adder_graph(),
                      schedule_of(hw::bank_adder_graph(), 0),
                      {},
                      {},
                      0,
                      0});
  circuits.push_back({"node_update_lane",
                      "rheosim_node_update_lane",
                      &hw::node_update_lane_graph(),
                      schedule_of(hw::node_update_lane_graph(), 0),
                      {},
                      {},
                      0,
                      0});
  return circuits;
}

}  // namespace

std::vector<EmittedCircuit> emit_circuits(const PlatformConfig& config) {
  const hw::AcceleratorConfig ac = circuit_config(config);
  std::vector<EmittedCircuit> out;
  for (const CircuitFiles& cf : circuit_files(ac))
    out.push_back(
        {cf.name, cf.module, hw::emit_circuit_verilog(cf.schedule, ac.fixed_point, cf.module)});
  return out;
}

nlohmann::json export_rtl(const Scenario& scenario, const PlatformConfig& config,
                          const std::string& out_dir, const RtlExportOptions& options) {
  const hw::AcceleratorConfig ac = circuit_config(config);
  const hw::FixedPointConfig& fx = ac.fixed_point;
  const hw::FixedMode mode = fx.mode;
  std::vector<CircuitFiles> circuits = circuit_files(ac);
  std::mt19937_64 rng(options.seed);

  // The element circuit: the datapath's own, on the scenario's state and on random words.
  {
    CircuitFiles& cf = circuits[0];
    const OperatorGraph& g = *cf.graph;
    const Layout lay = layout_of(g);
    const ElementTable table = make_element_table(scenario.object);
    const StepRules rules(scenario);
    MotionState state = rules.initial_state();
    // Materials: the scenario's, then extremes that drive saturations.
    std::vector<MaterialParams> materials = table.materials;
    for (const double k1 : {8.3e6, 3e5, 1e-9})
      for (const double c : {4e6, 1e-3}) {
        MaterialParams m;
        m.k1 = k1;
        m.c1 = c;
        m.c2 = c * 2;
        m.inv_c1_plus_c2 = 1.0 / (m.c1 + m.c2);
        materials.push_back(m);
      }
    auto run_dp = hw::make_fixed_datapath(ac);
    auto eval_dp = hw::make_fixed_datapath(ac);
    std::vector<std::uint8_t> bytes;
    for (const ElementRecord& e : table.elements)
      device::encode(device::ElementTableRecord{e.start, e.end, e.material, e.natural_length}, 8,
                     bytes);
    run_dp->load_elements(bytes, table.elements.size());
    eval_dp->load_elements(bytes, table.elements.size());
    bytes.clear();
    for (const MaterialParams& m : materials)
      device::encode(device::MaterialTableRecord{m.k1, m.c1, m.c2, m.inv_c1_plus_c2}, 8, bytes);
    run_dp->load_materials(bytes, materials.size());
    eval_dp->load_materials(bytes, materials.size());
    bytes.clear();
    const std::size_t n = scenario.object.mass_kg.size();
    for (std::size_t i = 0; i < n; ++i) {
      device::PointTableRecord r;
      r.mass_kg = scenario.object.mass_kg[i];
      for (int c = 0; c < 3; ++c)
        r.x0[c] = scenario.object.position[i][c];
      const PointKind kind = rules.kinds()[i];
      r.mode = kind == PointKind::fixed    ? device::PointMode::fixed
               : kind == PointKind::driven ? device::PointMode::driven
                                           : device::PointMode::free;
      device::encode(r, 8, bytes);
    }
    run_dp->load_points(bytes, n);
    auto state_bytes = [&](const MotionState& s) {
      std::vector<std::uint8_t> b;
      for (std::size_t i = 0; i < n; ++i) {
        device::StateRecord r;
        for (int c = 0; c < 3; ++c) {
          r.x[c] = s.x[i][c];
          r.v[c] = s.v[i][c];
        }
        device::encode(r, 8, b);
      }
      return b;
    };
    auto reals = [](const std::vector<double>& v) {
      std::vector<std::uint8_t> b;
      for (double x : v)
        device::put_real(b, x, 8);
      return b;
    };
    run_dp->load_state(state_bytes(state));
    run_dp->load_damper(reals(state.damper_length));
    std::vector<double> ext;
    for (const Vec3& f : rules.external_forces())
      ext.insert(ext.end(), f.data(), f.data() + 3);
    run_dp->load_external(reals(ext));
    double shortest = 0;
    for (std::size_t k = 0; k < table.elements.size(); ++k) {
      const double l = scenario.object.initial_length(k);
      shortest = k == 0 ? l : std::min(shortest, l);
    }
    const double min_length = scenario.limits.min_length_ratio * shortest;
    const double direction[3] = {0, 0, 0};
    run_dp->set_constants(scenario.time.dt_s, min_length, direction);
    eval_dp->set_constants(scenario.time.dt_s, min_length, direction);
    hw::DatapathCircuits& circuit = eval_dp->circuits();
    const hw::FixedFormat P = fx.format(FixedSignal::position),
                          V = fx.format(FixedSignal::velocity),
                          Dl = fx.format(FixedSignal::damper_length),
                          M = fx.format(FixedSignal::material);
    const Raw dt = ingress(scenario.time.dt_s, M, mode);
    const Raw min_l = ingress(min_length, hw::operator_format("length", fx), mode);
    // One vector: the operands, then what the datapath's element circuit gives.
    auto vector_of = [&](const Raw xs[3], const Raw vs[3], const Raw xe[3], const Raw ve[3],
                         Raw damper, Raw natural, std::uint32_t material) {
      hw::ElementOperands in;
      in.material = material;
      in.damper_length = static_cast<hw::Word>(damper);
      in.natural_length = static_cast<hw::Word>(natural);
      for (int c = 0; c < 3; ++c) {
        in.x_start[c] = static_cast<hw::Word>(xs[c]);
        in.v_start[c] = static_cast<hw::Word>(vs[c]);
        in.x_end[c] = static_cast<hw::Word>(xe[c]);
        in.v_end[c] = static_cast<hw::Word>(ve[c]);
      }
      const hw::FixedOverflowCounts before = eval_dp->overflows();
      hw::ElementResult out;
      circuit.evaluate(in, true, out);
      const hw::FixedOverflowCounts after = eval_dp->overflows();
      const MaterialParams& m = materials[material];
      Vector vec;
      const Raw words[] = {xs[0],
                           xs[1],
                           xs[2],
                           vs[0],
                           vs[1],
                           vs[2],
                           xe[0],
                           xe[1],
                           xe[2],
                           ve[0],
                           ve[1],
                           ve[2],
                           damper,
                           natural,
                           ingress(m.k1, M, mode),
                           ingress(m.c1, M, mode),
                           ingress(m.c2, M, mode),
                           ingress(m.inv_c1_plus_c2, M, mode),
                           dt,
                           min_l};
      for (std::size_t i = 0; i < lay.inputs.size(); ++i)
        vec.put(words[i], width_of(g, lay.inputs[i], fx));
      for (int v : lay.numeric_outputs) {
        const std::string& name = g.op_of(v).name;
        const int c = g.op_of(v).component;
        const Raw r = name == "damper_rate"   ? static_cast<Raw>(out.damper_rate)
                      : name == "damper_next" ? static_cast<Raw>(out.damper_next)
                                              : static_cast<Raw>(out.force[c]);
        vec.put(r, width_of(g, v, fx));
      }
      const int verdict = out.status.code == device::ErrorCode::element_collapsed     ? 1
                          : out.status.code == device::ErrorCode::damper_out_of_range ? 2
                                                                                      : 0;
      cf.collapsed += verdict == 1;
      cf.out_of_range += verdict == 2;
      vec.put(verdict, 2);
      for (FixedSignal s : lay.classes) {
        const bool hit =
            after.by_signal[static_cast<int>(s)] > before.by_signal[static_cast<int>(s)];
        cf.saturating[static_cast<int>(s)] += hit;
        vec.put(hit ? 1 : 0, 1);
      }
      cf.vectors.push_back(vec);
    };
    std::vector<std::uint8_t> out_bytes;
    for (int step = 0; step < options.steps; ++step) {
      run_dp->store_state(out_bytes);
      std::vector<double> xv(out_bytes.size() / 8);
      for (std::size_t j = 0; j < xv.size(); ++j)
        xv[j] = device::get_real(out_bytes.data() + 8 * j, 8);
      run_dp->store_damper(out_bytes);
      std::vector<double> damper(out_bytes.size() / 8);
      for (std::size_t j = 0; j < damper.size(); ++j)
        damper[j] = device::get_real(out_bytes.data() + 8 * j, 8);
      const std::size_t stride = std::max<std::size_t>(
          1, table.elements.size() / static_cast<std::size_t>(options.max_elements_per_step));
      for (std::size_t k = 0; k < table.elements.size(); k += stride) {
        const ElementRecord& e = table.elements[k];
        Raw xs[3], vs[3], xe[3], ve[3];
        for (int c = 0; c < 3; ++c) {
          xs[c] = ingress(xv[6 * e.start + c], P, mode);
          vs[c] = ingress(xv[6 * e.start + 3 + c], V, mode);
          xe[c] = ingress(xv[6 * e.end + c], P, mode);
          ve[c] = ingress(xv[6 * e.end + 3 + c], V, mode);
        }
        vector_of(xs, vs, xe, ve, ingress(damper[k], Dl, mode), ingress(e.natural_length, Dl, mode),
                  e.material);
      }
      if (!run_dp->force_pass().ok() ||
          !run_dp->node_update(static_cast<std::size_t>(step), false).ok())
        break;
    }
    // Random words over the formats, the extreme materials among them.
    for (int r = 0; r < options.random_vectors; ++r) {
      Raw xs[3], vs[3], xe[3], ve[3];
      for (int c = 0; c < 3; ++c) {
        xs[c] = random_raw(rng, P);
        vs[c] = random_raw(rng, V);
        xe[c] = r % 7 == 0 ? xs[c] : random_raw(rng, P);  // now and then a collapse
        ve[c] = random_raw(rng, V);
      }
      // Now and then D at an end of its format, where D + dt Ddot leaves it.
      const Raw damper = r % 11 == 0   ? Dl.max_raw()
                         : r % 13 == 0 ? Dl.min_raw()
                                       : random_raw(rng, Dl);
      vector_of(xs, vs, xe, ve, damper, random_raw(rng, Dl),
                static_cast<std::uint32_t>(rng() % materials.size()));
    }
  }

  // The bank adder: the datapath's read-modify-write, one component at a time.
  {
    CircuitFiles& cf = circuits[1];
    const OperatorGraph& g = *cf.graph;
    auto dp = hw::make_fixed_datapath(ac);
    hw::DatapathCircuits& circuit = dp->circuits();
    const hw::FixedFormat A = fx.format(FixedSignal::accumulator),
                          F = fx.format(FixedSignal::force);
    for (int r = 0; r < options.random_vectors; ++r) {
      const Raw sum = random_raw(rng, A), term = random_raw(rng, F);
      const bool subtract = rng() % 2, first = rng() % 5 == 0;
      hw::Word s[3] = {static_cast<hw::Word>(sum), 0, 0};
      const hw::Word t[3] = {static_cast<hw::Word>(term), 0, 0};
      bool saturated = false;
      circuit.accumulate(s, t, subtract, first, saturated);
      Vector vec;
      vec.put(sum, width_of(g, 0, fx));
      vec.put(term, width_of(g, 1, fx));
      vec.put(subtract, 1);
      vec.put(first, 1);
      vec.put(static_cast<Raw>(s[0]), A.width());
      vec.put(saturated, 1);
      cf.saturating[static_cast<int>(FixedSignal::accumulator)] += saturated;
      cf.vectors.push_back(vec);
    }
  }

  // The node-update lane: the graph's general operations on random words.
  {
    CircuitFiles& cf = circuits[2];
    const OperatorGraph& g = *cf.graph;
    const Layout lay = layout_of(g);
    for (int r = 0; r < options.random_vectors; ++r) {
      std::vector<Raw> in;
      for (int v = 0; v < g.input_count(); ++v)
        in.push_back(random_raw(rng, hw::value_format(g, v, fx)));
      const hw::GraphRawValues values = hw::evaluate_graph_raw(g, in, fx);
      Vector vec;
      for (int v = 0; v < g.input_count(); ++v)
        vec.put(in[static_cast<std::size_t>(v)], width_of(g, v, fx));
      for (int v : lay.numeric_outputs)
        vec.put(values.raw[static_cast<std::size_t>(v)], width_of(g, v, fx));
      for (FixedSignal s : lay.classes) {
        bool hit = false;
        for (std::size_t i = 0; i < g.ops.size(); ++i)
          hit |= g.ops[i].signal == s &&
                 values.saturated[static_cast<std::size_t>(g.input_count()) + i];
        cf.saturating[static_cast<int>(s)] += hit;
        vec.put(hit, 1);
      }
      cf.vectors.push_back(vec);
    }
  }

  nlohmann::json manifest = {{"clock_hz", ac.clock_hz}, {"circuits", nlohmann::json::array()}};
  for (const CircuitFiles& cf : circuits) {
    const std::string base = out_dir + "/" + cf.module;
    write_file(base + ".v", hw::emit_circuit_verilog(cf.schedule, fx, cf.module));
    write_file(out_dir + "/tb_" + cf.module + ".v",
               testbench(*cf.graph, fx, layout_of(*cf.graph), cf.module, cf.vectors.size(),
                         cf.schedule.depth));
    std::string hex;
    for (const Vector& v : cf.vectors)
      hex += v.hex() + "\n";
    write_file(base + "_vectors.hex", hex);
    nlohmann::json saturating = nlohmann::json::object();
    for (int s = 0; s < hw::kFixedSignalCount; ++s)
      if (cf.saturating[static_cast<std::size_t>(s)])
        saturating[device::to_string(static_cast<FixedSignal>(s))] =
            cf.saturating[static_cast<std::size_t>(s)];
    manifest["circuits"].push_back({{"circuit", cf.name},
                                    {"module", cf.module},
                                    {"depth_cycles", cf.schedule.depth},
                                    {"critical_path_cycles", cf.schedule.critical_depth},
                                    {"vectors", cf.vectors.size()},
                                    {"vectors_saturating", saturating},
                                    {"vectors_collapsed", cf.collapsed},
                                    {"vectors_damper_out_of_range", cf.out_of_range}});
  }
  write_file(out_dir + "/rtl.json", manifest.dump(2) + "\n");
  return manifest;
}

}  // namespace rheosim::platform
