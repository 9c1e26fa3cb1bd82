#include "hw/verilated/verilated_element_circuit.hpp"

#include <systemc>

#include "Vrheosim_element_circuit.h"
#include "hw/numerics/operator_graph.hpp"
#include "hw/rtl/verilog_emitter.hpp"
#include "hw/structural/rtl_element_circuit.hpp"

namespace rheosim::hw::verilated {

// rheosim_emit_element_circuit's record of the compiled circuit (generated at build time).
extern const std::uint64_t kBuiltVerilogHash;
extern const char* const kBuiltFormats;

namespace {

using structural::kRtlElementInputs;
using structural::RtlElementOutputs;

std::uint64_t mask_of(int bits) {
  return bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
}
Word sign_extended(std::uint64_t v, int bits) {
  if (bits >= 64) return v;
  const std::uint64_t sign = std::uint64_t{1} << (bits - 1);
  return ((v & mask_of(bits)) ^ sign) - sign;
}

// The Verilator SystemC model and the signals its unit drives and reads. Port widths are the
// built configuration's: operands are masked to them, results sign-extended from them.
class VerilatedElementCircuit final : public sc_core::sc_module,
                                      public structural::RtlElementCircuit {
 public:
  explicit VerilatedElementCircuit(const sc_core::sc_module_name& name)
      : sc_module(name), circuit_("circuit") {
    const OperatorGraph& g = element_circuit_graph();
    const FixedPointConfig fixed = built_configuration().fixed_point;
    for (int v = 0; v < kRtlElementInputs; ++v)
      in_mask_[v] = mask_of(value_format(g, v, fixed).width());
    const char* outputs[5] = {"force_terms", "force_terms", "force_terms", "damper_rate",
                              "damper_next"};
    for (int i = 0; i < 5; ++i)
      out_bits_[i] = value_format(g, g.find(outputs[i], i < 3 ? i : -1), fixed).width();
    circuit_.clk(clk_);
    circuit_.in_valid(in_valid_);
    sc_core::sc_in<std::uint64_t>* in[kRtlElementInputs] = {&circuit_.in_x_start_0,
                                                            &circuit_.in_x_start_1,
                                                            &circuit_.in_x_start_2,
                                                            &circuit_.in_v_start_0,
                                                            &circuit_.in_v_start_1,
                                                            &circuit_.in_v_start_2,
                                                            &circuit_.in_x_end_0,
                                                            &circuit_.in_x_end_1,
                                                            &circuit_.in_x_end_2,
                                                            &circuit_.in_v_end_0,
                                                            &circuit_.in_v_end_1,
                                                            &circuit_.in_v_end_2,
                                                            &circuit_.in_damper_length,
                                                            &circuit_.in_natural_length,
                                                            &circuit_.in_k1,
                                                            &circuit_.in_c1,
                                                            &circuit_.in_c2,
                                                            &circuit_.in_inv_c1_plus_c2,
                                                            &circuit_.in_dt,
                                                            &circuit_.in_min_length};
    for (int i = 0; i < kRtlElementInputs; ++i)
      (*in[i])(in_[i]);
    circuit_.out_force_terms_0(out_[0]);
    circuit_.out_force_terms_1(out_[1]);
    circuit_.out_force_terms_2(out_[2]);
    circuit_.out_damper_rate(out_[3]);
    circuit_.out_damper_next(out_[4]);
    circuit_.out_valid(out_valid_);
    circuit_.out_collapsed(collapsed_);
    circuit_.out_damper_positive(damper_positive_);
    circuit_.out_voigt_positive(voigt_positive_);
    circuit_.out_saturated_intermediate(saturated_intermediate_);
    circuit_.out_saturated_force(saturated_force_);
    circuit_.out_saturated_damper_length(saturated_damper_length_);
  }
  const char* kind() const override { return "VerilatedElementCircuit"; }

  void drive(bool valid, const Word (&inputs)[kRtlElementInputs]) override {
    in_valid_.write(valid);
    for (int i = 0; i < kRtlElementInputs; ++i)
      in_[i].write(inputs[i] & in_mask_[i]);
  }
  void drive_valid(bool valid) override { in_valid_.write(valid); }
  void clock(bool level) override { clk_.write(level); }
  void read(RtlElementOutputs& o) const override {
    o.valid = out_valid_.read();
    for (int c = 0; c < 3; ++c)
      o.force[c] = sign_extended(out_[c].read(), out_bits_[c]);
    o.damper_rate = sign_extended(out_[3].read(), out_bits_[3]);
    o.damper_next = sign_extended(out_[4].read(), out_bits_[4]);
    o.flags.collapsed = collapsed_.read();
    o.flags.damper_positive = damper_positive_.read();
    o.flags.voigt_positive = voigt_positive_.read();
    o.flags.saturated_intermediate = saturated_intermediate_.read();
    o.flags.saturated_force = saturated_force_.read();
    o.flags.saturated_damper_length = saturated_damper_length_.read();
  }

 private:
  Vrheosim_element_circuit circuit_;
  // Written by the unit's processes and by the issue stage's, which calls the unit's take().
  template <typename T>
  using Driven = sc_core::sc_signal<T, sc_core::SC_MANY_WRITERS>;
  Driven<bool> clk_{"clk"}, in_valid_{"in_valid"};
  Driven<std::uint64_t> in_[kRtlElementInputs];
  sc_core::sc_signal<std::uint64_t> out_[5];  // f e (3), Ddot, D + dt Ddot
  sc_core::sc_signal<bool> out_valid_, collapsed_, damper_positive_, voigt_positive_,
      saturated_intermediate_, saturated_force_, saturated_damper_length_;
  std::uint64_t in_mask_[kRtlElementInputs];
  int out_bits_[5];
};

std::unique_ptr<structural::RtlElementCircuit> make_circuit() {
  return std::make_unique<VerilatedElementCircuit>("rtl_circuit");
}

}  // namespace

bool available() {
  return true;
}

std::string refusal(const AcceleratorConfig& config) {
  if (verilog_hash(emit_element_circuit_verilog(config)) == kBuiltVerilogHash) return {};
  const AcceleratorConfig built = built_configuration();
  return "the verilated element circuit is compiled into this rheosim for one configuration "
         "(the default fixed point: " +
         std::string(kBuiltFormats) + ", rounding nearest, no operators.<name> refined, clock_hz " +
         std::to_string(static_cast<long long>(built.clock_hz)) +
         " Hz, the built-in operator "
         "library, pipeline_depth_cycles " +
         std::to_string(built.pipeline_depth_cycles) +
         "), and this configuration emits a different circuit; use those settings, or "
         "element_circuit = \"model\" (`rheosim rtl` emits this configuration's Verilog for "
         "Verilator or Icarus outside the model)";
}

void install() {
  structural::install_rtl_element_circuit(&make_circuit);
}

}  // namespace rheosim::hw::verilated
