// The element circuit compiled by Verilator (hw/verilated) in a SystemC testbench of its own,
// against the C++ fixed datapath's element circuit (DatapathCircuits::evaluate) on random
// words over the formats and extreme materials, so that every saturation class, collapses and
// dampers out of range come up: its words bit for bit, and the verdict and saturation counts
// the datapath forms from its flags (judge_element) equal to evaluate()'s own.

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "hw/datapath/circuits.hpp"
#include "hw/datapath/datapath.hpp"
#include "hw/structural/rtl_element_circuit.hpp"
#include "hw/verilated/verilated_element_circuit.hpp"
#include "sw/device/device_abi.hpp"
#include "tests/support/sc_test.hpp"

namespace rheosim::hw {
namespace {

using structural::kRtlElementInputs;
using structural::rtl_element_inputs;
using structural::RtlElementOutputs;
using Raw = std::int64_t;

Raw random_raw(std::mt19937_64& rng, const FixedFormat& f) {
  // Uniform over the format's words half the time, small words (a few LSBs to a few units) the
  // rest, so that both saturations and ordinary results come up.
  if (rng() % 2) {
    const std::uint64_t span =
        static_cast<std::uint64_t>(f.max_raw()) - static_cast<std::uint64_t>(f.min_raw());
    return static_cast<Raw>(static_cast<std::uint64_t>(f.min_raw()) + rng() % (span + 1));
  }
  const int bits = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(f.width() - 1));
  const Raw mag = static_cast<Raw>(rng() >> (64 - bits));
  return rng() % 2 ? -mag : mag;
}

// Words that differ between what the circuit gave and what the datapath computed.
int mismatches(const std::vector<ElementResult>& want, const std::vector<ElementResult>& got) {
  int n = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    const ElementResult &a = want[i], &b = got[i];
    bool same = a.damper_rate == b.damper_rate && a.damper_next == b.damper_next &&
                a.status.code == b.status.code && a.status.index == b.status.index &&
                a.damper_status.code == b.damper_status.code;
    for (int c = 0; c < 3; ++c)
      same = same && a.force[c] == b.force[c];
    n += same ? 0 : 1;
  }
  return n;
}

TEST(VerilatedElementCircuit, MatchesTheDatapathBitForBitWithEverySaturationClass) {
  if (!verilated::available()) GTEST_SKIP() << "rheosim was built without Verilator";
  test::ScReportGuard guard;
  const AcceleratorConfig config = verilated::built_configuration();
  ASSERT_TRUE(verilated::refusal(config).empty());
  const FixedPointConfig& fx = config.fixed_point;
  // Materials: an ordinary one and extremes that drive saturations.
  std::vector<std::uint8_t> bytes;
  std::size_t materials = 0;
  for (const double k1 : {2e3, 8.3e6, 3e5, 1e-9})
    for (const double c : {40.0, 4e6, 1e-3}) {
      device::encode(device::MaterialTableRecord{k1, c, 2 * c, 1 / (3 * c)}, 8, bytes);
      ++materials;
    }
  auto model = make_fixed_datapath(config), judged = make_fixed_datapath(config);
  const double direction[3] = {0, 0, 0};
  for (Datapath* d : {model.get(), judged.get()}) {
    d->load_materials(bytes, materials);
    d->set_constants(1e-5, 2e-3, direction);
  }
  DatapathCircuits& circuits = model->circuits();
  DatapathCircuits& judge = judged->circuits();

  std::mt19937_64 rng(26);
  const FixedFormat P = fx.format(FixedSignal::position), V = fx.format(FixedSignal::velocity),
                    Dl = fx.format(FixedSignal::damper_length);
  constexpr int kVectors = 1500;
  std::vector<ElementOperands> operands(kVectors);
  std::vector<ElementResult> want(kVectors), got(kVectors);
  std::vector<ElementCircuitFlags> flags(kVectors);
  for (int i = 0; i < kVectors; ++i) {
    ElementOperands& in = operands[static_cast<std::size_t>(i)];
    in.element = static_cast<std::uint32_t>(i);
    in.material = static_cast<std::uint32_t>(rng() % materials);
    for (int c = 0; c < 3; ++c) {
      in.x_start[c] = static_cast<Word>(random_raw(rng, P));
      in.v_start[c] = static_cast<Word>(random_raw(rng, V));
      in.x_end[c] = i % 7 == 0 ? in.x_start[c] : static_cast<Word>(random_raw(rng, P));
      in.v_end[c] = static_cast<Word>(random_raw(rng, V));
    }
    in.damper_length = static_cast<Word>(i % 11 == 0   ? Dl.max_raw()
                                         : i % 13 == 0 ? Dl.min_raw()
                                                       : random_raw(rng, Dl));
    in.natural_length = static_cast<Word>(random_raw(rng, Dl));
    circuits.evaluate(in, true, want[static_cast<std::size_t>(i)]);
  }

  std::unique_ptr<structural::RtlElementCircuit> rtl;
  verilated::install();
  rtl = structural::rtl_element_circuit_factory()();
  std::size_t results = 0;
  test::TestThread bench("bench", [&] {
    // One element a cycle, II = 1; a result leaves D edges after its own.
    for (int edge = 0; edge < kVectors + static_cast<int>(config.pipeline_depth_cycles) + 2;
         ++edge) {
      if (edge < kVectors) {
        Word w[kRtlElementInputs];
        rtl_element_inputs(operands[static_cast<std::size_t>(edge)], circuits, w);
        rtl->drive(true, w);
      } else {
        rtl->drive_valid(false);
      }
      rtl->clock(true);
      sc_core::wait(1, sc_core::SC_NS);
      rtl->clock(false);
      sc_core::wait(1, sc_core::SC_NS);
      RtlElementOutputs o;
      rtl->read(o);
      if (!o.valid) continue;
      const int k = edge - static_cast<int>(config.pipeline_depth_cycles) + 1;
      ASSERT_GE(k, 0) << "out_valid before D edges";
      ASSERT_LT(k, kVectors);
      ASSERT_EQ(static_cast<std::size_t>(k), results) << "results out of order";
      ElementResult& r = got[static_cast<std::size_t>(k)];
      for (int c = 0; c < 3; ++c)
        r.force[c] = o.force[c];
      r.damper_rate = o.damper_rate;
      r.damper_next = o.damper_next;
      judge.judge_element(static_cast<std::uint32_t>(k), true, o.flags, r);
      flags[static_cast<std::size_t>(k)] = o.flags;
      ++results;
    }
  });
  test::run_simulation({&bench});
  ASSERT_EQ(results, static_cast<std::size_t>(kVectors));
  EXPECT_EQ(mismatches(want, got), 0);
  // Every class the element circuit saturates came up, and the counts from the RTL's flags are
  // evaluate()'s.
  const FixedOverflowCounts a = model->overflows(), b = judged->overflows();
  for (const FixedSignal s :
       {FixedSignal::intermediate, FixedSignal::force, FixedSignal::damper_length}) {
    EXPECT_GT(a.by_signal[static_cast<int>(s)], 10u) << device::to_string(s);
    EXPECT_EQ(a.by_signal[static_cast<int>(s)], b.by_signal[static_cast<int>(s)])
        << device::to_string(s);
  }
  int collapsed = 0, out_of_range = 0;
  for (const ElementResult& r : want) {
    collapsed += r.status.code == device::ErrorCode::element_collapsed;
    out_of_range += r.status.code == device::ErrorCode::damper_out_of_range;
  }
  EXPECT_GT(collapsed, 10);
  EXPECT_GT(out_of_range, 10);
  // With overflow = error the first saturation is the element's failure, naming the lowest
  // class that saturated: the same verdicts from the flags as from evaluate().
  AcceleratorConfig strict = config;
  strict.fixed_point.mode.overflow = Overflow::error;
  auto strict_model = make_fixed_datapath(strict), strict_judged = make_fixed_datapath(strict);
  for (Datapath* d : {strict_model.get(), strict_judged.get()}) {
    d->load_materials(bytes, materials);
    d->set_constants(1e-5, 2e-3, direction);
  }
  int failures = 0;
  for (int i = 0; i < kVectors; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    ElementResult a, b = got[k];
    strict_model->circuits().evaluate(operands[k], true, a);
    strict_judged->circuits().judge_element(operands[k].element, true, flags[k], b);
    failures += a.status.code == device::ErrorCode::fixed_overflow;
    EXPECT_EQ(a.status.code, b.status.code) << "vector " << i;
    EXPECT_EQ(a.status.detail, b.status.detail) << "vector " << i;
    EXPECT_EQ(a.damper_status.code, b.damper_status.code) << "vector " << i;
    EXPECT_EQ(a.damper_status.detail, b.damper_status.detail) << "vector " << i;
  }
  EXPECT_GT(failures, 100);
  // The comparison sees one flipped bit of one result.
  std::vector<ElementResult> flipped = got;
  flipped[static_cast<std::size_t>(kVectors / 2)].force[1] ^= 1;
  EXPECT_EQ(mismatches(want, flipped), 1);
}

}  // namespace
}  // namespace rheosim::hw
