// The accelerator as a bus target and a bus master: register misuse answers TLM errors, and a
// failing DMA ends in the error bit, the interrupt and a clear message from the driver.

#include <gtest/gtest.h>

#include "hw/accelerator.hpp"
#include "platform/host_cpu.hpp"
#include "sw/driver/accelerator_driver.hpp"
#include "tests/support/sc_test.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tlm/interconnect.hpp"
#include "tlm/memory.hpp"
#include "tlm/testing/fault_target.hpp"

namespace rheosim::hw {
namespace {

using namespace device;
using tlmlib::testkit::FaultRule;

constexpr std::uint64_t kRegs = 0x4000'0000, kDram = 0x8000'0000, kDramSize = 1 << 24;

// Host CPU and accelerator on one interconnect; DRAM behind a fault injector.
struct Bench : sc_core::sc_module {
  platform::HostCpu host;
  tlmlib::Interconnect bus;
  tlmlib::testkit::FaultTarget faults;
  tlmlib::Memory dram;
  Accelerator accelerator;
  sc_core::sc_signal<bool> irq;

  static platform::HostCpuConfig host_config() {
    platform::HostCpuConfig c;
    c.device_base = kRegs;
    c.device_size = 0x1000;
    return c;
  }
  static tlmlib::InterconnectConfig bus_config() {
    tlmlib::InterconnectConfig c;
    c.width_bytes = 16;
    c.clock_hz = 250e6;
    c.regions = {{"accelerator", kRegs, 0x1000, 1, 0}, {"dram", kDram, kDramSize, 0, 0}};
    return c;
  }
  static tlmlib::MemoryConfig dram_config() {
    tlmlib::MemoryConfig c;
    c.size_bytes = kDramSize;
    c.dmi_enabled = false;
    return c;
  }
  explicit Bench(const sc_core::sc_module_name& name, const AcceleratorConfig& acc = {})
      : sc_module(name),
        host("host", host_config()),
        bus("bus", bus_config()),
        faults("faults", {}),
        dram("dram", dram_config()),
        accelerator("accelerator", acc,
                    tlmlib::InitiatorConfig{sc_core::sc_time(1, sc_core::SC_US), 4096, false}),
        irq("irq") {
    host.out.bind(bus.in);
    accelerator.out.bind(bus.in);
    bus.out.bind(faults.in);
    faults.out.bind(dram.in);
    bus.out.bind(accelerator.in);
    accelerator.irq.bind(irq);
    host.irq.bind(irq);
  }
};

Scenario small_scenario() {
  nlohmann::json doc = testing::cube(3, 0.01, 1e-3, 100.0, 1.0, 10.0);
  doc["time"] = {{"dt_s", 1e-5}, {"duration_s", 0.001}};
  return testing::scenario_from_json(doc);
}

class AcceleratorTest : public test::ScTest {};

TEST_F(AcceleratorTest, RegisterMisuseAnswersTlmErrors) {
  Bench bench("bench");
  std::vector<std::pair<std::string, tlm::tlm_response_status>> seen;
  test::run_in_thread([&] {
    platform::HostCpu& h = bench.host;
    auto status_of = [&](auto&& access) {
      try {
        access();
        return tlm::TLM_OK_RESPONSE;
      } catch (const DeviceBusError& e) {
        const std::string what = e.what();
        if (what.find("ADDRESS_ERROR") != std::string::npos) return tlm::TLM_ADDRESS_ERROR_RESPONSE;
        if (what.find("COMMAND_ERROR") != std::string::npos) return tlm::TLM_COMMAND_ERROR_RESPONSE;
        if (what.find("BURST_ERROR") != std::string::npos) return tlm::TLM_BURST_ERROR_RESPONSE;
        return tlm::TLM_GENERIC_ERROR_RESPONSE;
      }
    };
    seen.emplace_back("read ID",
                      status_of([&] { EXPECT_EQ(h.read32(kRegs + reg::kId), kDeviceId); }));
    seen.emplace_back("write ID", status_of([&] { h.write32(kRegs + reg::kId, 1); }));
    seen.emplace_back("misaligned", status_of([&] { h.read32(kRegs + reg::kStatus + 2); }));
    seen.emplace_back("64-bit read of a 32-bit register",
                      status_of([&] { h.read64(kRegs + reg::kStatus); }));
    seen.emplace_back("no register there", status_of([&] { h.read32(kRegs + 0x0F0); }));
    seen.emplace_back("unknown command",
                      status_of([&] { h.write32(kRegs + reg::kControl, 9 | kStart); }));
    seen.emplace_back("write the step counter",
                      status_of([&] { h.write64(kRegs + reg::kStepCounter, 5); }));
  });
  const std::vector<std::pair<std::string, tlm::tlm_response_status>> expected = {
      {"read ID", tlm::TLM_OK_RESPONSE},
      {"write ID", tlm::TLM_COMMAND_ERROR_RESPONSE},
      {"misaligned", tlm::TLM_ADDRESS_ERROR_RESPONSE},
      {"64-bit read of a 32-bit register", tlm::TLM_BURST_ERROR_RESPONSE},
      {"no register there", tlm::TLM_ADDRESS_ERROR_RESPONSE},
      {"unknown command", tlm::TLM_COMMAND_ERROR_RESPONSE},
      {"write the step counter", tlm::TLM_COMMAND_ERROR_RESPONSE}};
  EXPECT_EQ(seen, expected);
}

TEST_F(AcceleratorTest, ConfigurationCannotChangeUnderARunningCommand) {
  Bench bench("bench");
  const Scenario s = small_scenario();
  std::string refused;
  test::run_in_thread([&] {
    AcceleratorDriver d(bench.host, {kRegs, kDram, kDramSize});
    StepRules rules(s);
    rules.begin_step(0);
    d.load(s, rules, ElementOrder::input, rules.initial_state(), 100);
    // Start a long RUN by hand, then try to move a table while it runs.
    bench.host.write32(kRegs + reg::kSteps, 100);
    bench.host.write32(kRegs + reg::kControl, static_cast<std::uint32_t>(Command::run) | kStart);
    EXPECT_TRUE(bench.host.read32(kRegs + reg::kStatus) & kBusy);
    try {
      bench.host.write64(kRegs + reg::kStateTable, kDram);
    } catch (const DeviceBusError& e) {
      refused += e.what();
    }
    try {
      bench.host.write32(kRegs + reg::kControl,
                         static_cast<std::uint32_t>(Command::store) | kStart);
    } catch (const DeviceBusError& e) {
      refused += e.what();
    }
    bench.host.wait_for_interrupt();
    EXPECT_TRUE(bench.host.read32(kRegs + reg::kStatus) & kDone);
    EXPECT_EQ(bench.host.read64(kRegs + reg::kStepCounter), 100u);
    EXPECT_EQ(bench.host.read32(kRegs + reg::kIrqStatus), kIrqDone);
    bench.host.write32(kRegs + reg::kIrqStatus, kIrqDone);  // write one to clear
    EXPECT_EQ(bench.host.read32(kRegs + reg::kIrqStatus), 0u);
  });
  EXPECT_NE(refused.find("write of 8 bytes"), std::string::npos) << refused;
  EXPECT_NE(refused.find("write of 4 bytes"), std::string::npos) << refused;
  EXPECT_FALSE(bench.irq.read()) << "the interrupt drops once acknowledged";
}

TEST_F(AcceleratorTest, DmaBusErrorSetsTheErrorBitRaisesTheInterruptAndUsesNoData) {
  Bench bench("bench");
  const Scenario s = small_scenario();
  std::string message;
  std::uint32_t code = 0, status = 0;
  std::uint64_t address = 0;
  std::vector<std::uint8_t> forces_before, forces_after;
  test::run_in_thread([&] {
    AcceleratorDriver d(bench.host, {kRegs, kDram, kDramSize});
    StepRules rules(s);
    rules.begin_step(0);
    const MotionState state = rules.initial_state();
    d.load(s, rules, ElementOrder::input, state, 10);
    Rates rates;
    d.evaluate(state, rates);  // a good pass fills the force table
    const std::uint64_t force_table = bench.host.read64(kRegs + reg::kForceTable);
    const std::uint64_t state_table = bench.host.read64(kRegs + reg::kStateTable);
    forces_before.resize(s.object.node_count() * 24);
    bench.dram.peek(force_table - kDram, forces_before.data(), forces_before.size());
    // Now the DMA's next read of the state table fails.
    FaultRule rule;
    rule.first = state_table - kDram;
    rule.last = state_table - kDram + 63;
    rule.command = tlm::TLM_READ_COMMAND;
    rule.status = tlm::TLM_GENERIC_ERROR_RESPONSE;
    rule.nth = 1;  // the DMA's read; the host's later reads of the table go through
    bench.faults.add_rule(rule);
    MotionState moved = state;
    moved.x[5].x() += 1e-3;  // would change the forces, if the data were used
    try {
      d.evaluate(moved, rates);
      ADD_FAILURE() << "the failed DMA went unnoticed";
    } catch (const DriverError& e) {
      message = e.what();
      EXPECT_EQ(e.code, ErrorCode::bus_error);
    }
    status = bench.host.read32(kRegs + reg::kStatus);
    code = bench.host.read32(kRegs + reg::kErrorCode);
    address = bench.host.read64(kRegs + reg::kErrorAddress);
    forces_after.resize(forces_before.size());
    bench.dram.peek(force_table - kDram, forces_after.data(), forces_after.size());
    // The device's own memories kept the last good state: STORE gives it back unchanged.
    const MotionState kept = d.store();
    EXPECT_EQ(kept.x, state.x) << "the failed transfer's data reached the local memories";
    EXPECT_EQ(kept.damper_length, state.damper_length);
  });
  EXPECT_TRUE(status & kError);
  EXPECT_FALSE(status & kDone);
  EXPECT_EQ(code, static_cast<std::uint32_t>(ErrorCode::bus_error));
  EXPECT_GE(bench.host.interrupts(), 3u) << "LOAD, EVALUATE and the failed EVALUATE each interrupt";
  EXPECT_NE(message.find("accelerator EVALUATE failed: bus error during DMA at address 0x"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("no data from the failed transfer was used"), std::string::npos)
      << message;
  EXPECT_GE(address, kDram);
  EXPECT_EQ(forces_before, forces_after) << "no force table was written from stale state";
}

// A table beyond local memory is streamed each step; when the write-back of step 3's damper
// lengths fails, the command ends with a bus error naming the address, after that step: the
// step counter says 3 and STORE gives the state a fault-free device has after 3 steps.
TEST_F(AcceleratorTest, AFailedStreamWriteBackEndsTheRunAfterItsStep) {
  AcceleratorConfig small;
  small.element_capacity = 10;
  Bench bench("bench", small);
  const Scenario s = small_scenario();
  ASSERT_GT(s.object.element_count(), 10u);
  std::string message;
  std::int64_t steps = -1;
  std::uint64_t damper_table = 0, address = 0;
  MotionState kept, expected;
  test::run_in_thread([&] {
    StepRules rules(s);
    rules.begin_step(0);
    const MotionState state = rules.initial_state();
    AcceleratorDriver d(bench.host, {kRegs, kDram, kDramSize});
    d.load(s, rules, ElementOrder::input, state, 10);  // a fault-free run first
    d.run(3, nullptr, nullptr);
    expected = d.store();
    d.load(s, rules, ElementOrder::input, state, 10);
    damper_table = bench.host.read64(kRegs + reg::kDamperTable);
    FaultRule rule;
    rule.first = damper_table - kDram;
    rule.last = damper_table - kDram + 7;
    rule.command = tlm::TLM_WRITE_COMMAND;
    rule.status = tlm::TLM_GENERIC_ERROR_RESPONSE;
    rule.nth = 3;  // the third write-back
    bench.faults.add_rule(rule);
    try {
      d.run(5, nullptr, nullptr);
      ADD_FAILURE() << "the failed write-back went unnoticed";
    } catch (const DriverError& e) {
      message = e.what();
      EXPECT_EQ(e.code, ErrorCode::bus_error);
    }
    steps = d.device_steps();
    address = bench.host.read64(kRegs + reg::kErrorAddress);
    kept = d.store();  // the fourth write of the table: it goes through
  });
  EXPECT_EQ(steps, 3) << message;
  EXPECT_EQ(address, damper_table) << message;
  EXPECT_EQ(kept.x, expected.x);
  EXPECT_EQ(kept.damper_length, expected.damper_length);
}

TEST_F(AcceleratorTest, RunBeforeLoadIsABadCommand) {
  Bench bench("bench");
  std::uint32_t status = 0, code = 0;
  test::run_in_thread([&] {
    bench.host.write32(kRegs + reg::kIrqEnable, kIrqDone | kIrqError);
    bench.host.write32(kRegs + reg::kSteps, 1);
    bench.host.write32(kRegs + reg::kControl, static_cast<std::uint32_t>(Command::run) | kStart);
    bench.host.wait_for_interrupt();
    status = bench.host.read32(kRegs + reg::kStatus);
    code = bench.host.read32(kRegs + reg::kErrorCode);
    EXPECT_EQ(bench.host.read32(kRegs + reg::kIrqStatus), kIrqError);
  });
  EXPECT_TRUE(status & kError);
  EXPECT_EQ(code, static_cast<std::uint32_t>(ErrorCode::bad_command));
}

TEST_F(AcceleratorTest, ObjectWithMorePointsThanPointMemoryIsRefusedByTheDriver) {
  AcceleratorConfig small;
  small.point_capacity = 10;
  Bench bench("bench", small);
  const Scenario s = small_scenario();  // 27 points
  std::string message;
  test::run_in_thread([&] {
    AcceleratorDriver d(bench.host, {kRegs, kDram, kDramSize});
    StepRules rules(s);
    try {
      d.load(s, rules, ElementOrder::input, rules.initial_state(), 10);
    } catch (const DriverError& e) {
      message = e.what();
    }
  });
  EXPECT_NE(message.find("27 points do not fit the accelerator's point memory (10 points)"),
            std::string::npos)
      << message;
}

}  // namespace
}  // namespace rheosim::hw
