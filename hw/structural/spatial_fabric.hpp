#pragma once

// The spatial fabric (paper Fig. 4; docs/microarchitecture.md, "Spatial fabric"): a circuit per
// element, all taking their element in cycle 0 and delivering in cycle D, and per point an adder
// network over its terms in table order (a chain from +0, or a balanced pairwise tree), A cycles
// a level; the deepest network finishes last and the node-update unit starts then. The number
// of circuits is the loaded table's, known only at LOAD, after elaboration: they are this one
// module, which evaluates them all on the cycle they deliver.

#include <cstdint>
#include <utility>
#include <vector>

#include <systemc>

#include "hw/accelerator_config.hpp"
#include "hw/datapath/circuits.hpp"
#include "hw/structural/accumulator_bank.hpp"
#include "hw/structural/clock.hpp"
#include "hw/structural/element_memory.hpp"
#include "hw/structural/pass_record.hpp"
#include "hw/structural/point_memory.hpp"

namespace rheosim::hw::structural {

class SpatialFabric : public sc_core::sc_module {
 public:
  sc_core::sc_port<ElementSourceIf> elements;
  sc_core::sc_port<ElementStateIf> state;
  sc_core::sc_port<PointReadIf> points;
  sc_core::sc_port<SumsIf> sums;

  SpatialFabric(const sc_core::sc_module_name& name, AcceleratorClock& clock,
                const AcceleratorConfig& config, PassFaults& faults);
  const char* kind() const override { return "SpatialFabric"; }

  void load(DatapathCircuits& circuits,
            const std::vector<std::pair<std::uint32_t, std::uint32_t>>& ends,
            std::size_t point_count);
  void begin_pass(bool advance);
  std::int64_t circuits_cycles() const { return ends_.empty() ? 0 : depth_; }
  std::int64_t networks_cycles() const;

 private:
  void fabric_method();
  void deliver(std::int64_t cycle);

  AcceleratorClock& clock_;
  PhaseProcess process_;
  const AcceleratorConfig config_;
  PassFaults& faults_;
  DatapathCircuits* circuits_ = nullptr;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ends_;
  std::vector<std::vector<std::uint32_t>> incidence_;  // per point: (k << 1) | is its end
  std::uint32_t deepest_ = 0;
  std::int64_t depth_ = 0;
  bool advance_ = false, delivered_ = false;
  std::vector<Word> terms_;  // 3 words per element, the circuits' outputs
};

}  // namespace rheosim::hw::structural
