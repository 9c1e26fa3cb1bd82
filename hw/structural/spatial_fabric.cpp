#include "hw/structural/spatial_fabric.hpp"

#include <algorithm>
#include <array>

#include "hw/timing/step_timing.hpp"

namespace rheosim::hw::structural {

SpatialFabric::SpatialFabric(const sc_core::sc_module_name& name, AcceleratorClock& clock,
                             const AcceleratorConfig& config, PassFaults& faults)
    : sc_module(name),
      elements("elements"),
      state("state"),
      points("points"),
      sums("sums"),
      clock_(clock),
      process_(clock, AcceleratorClock::banks),
      config_(config),
      faults_(faults),
      depth_(config.pipeline_depth_cycles) {
  SC_HAS_PROCESS(SpatialFabric);
  SC_METHOD(fabric_method);
  sensitive << process_.wake_event();
  dont_initialize();
}

void SpatialFabric::load(DatapathCircuits& circuits,
                         const std::vector<std::pair<std::uint32_t, std::uint32_t>>& ends,
                         std::size_t point_count) {
  circuits_ = &circuits;
  ends_ = ends;
  incidence_.assign(point_count, {});
  for (std::size_t k = 0; k < ends.size(); ++k) {
    incidence_[ends[k].first].push_back(static_cast<std::uint32_t>(k << 1));
    incidence_[ends[k].second].push_back(static_cast<std::uint32_t>(k << 1) | 1u);
  }
  deepest_ = 0;
  for (const auto& terms : incidence_)
    deepest_ = std::max(
        deepest_, adder_tree_depth(static_cast<std::uint32_t>(terms.size()), config_.adder_tree));
  terms_.assign(3 * ends.size(), 0);
}

std::int64_t SpatialFabric::networks_cycles() const {
  return ends_.empty() ? 0 : std::int64_t{deepest_} * config_.adder_latency_cycles;
}

void SpatialFabric::begin_pass(bool advance) {
  advance_ = advance;
  delivered_ = false;
  if (!ends_.empty()) process_.wake();
}

// Cycle D: every circuit's result; the networks' sums, written when the deepest finishes.
void SpatialFabric::deliver(std::int64_t cycle) {
  for (std::size_t k = 0; k < ends_.size(); ++k) {
    ElementOperands op;
    const auto e = static_cast<std::uint32_t>(k);
    elements->read_record(e, op);
    op.damper_length = elements->read_damper(e, 0);
    points->read_pair(0, op);
    ElementResult r;
    circuits_->evaluate(op, advance_, r);
    state->write_back(e, 0, r);
    std::copy(r.force, r.force + 3, &terms_[3 * k]);
  }
  const std::int64_t written = cycle + networks_cycles();
  std::vector<std::array<Word, 3>> level;
  for (std::size_t p = 0; p < incidence_.size(); ++p) {
    const std::vector<std::uint32_t>& terms = incidence_[p];
    if (terms.empty()) continue;
    Word sum[3] = {0, 0, 0};
    bool saturated = false;
    if (config_.adder_tree == AdderTree::chain) {
      // From +0, one adder after the other in table order.
      for (std::size_t j = 0; j < terms.size(); ++j)
        circuits_->accumulate(sum, &terms_[3 * (terms[j] >> 1)], (terms[j] & 1) == 0, j == 0,
                              saturated);
    } else {
      level.resize(terms.size());
      for (std::size_t j = 0; j < terms.size(); ++j)
        circuits_->term_to_sum(&terms_[3 * (terms[j] >> 1)], (terms[j] & 1) == 0, level[j].data(),
                               saturated);
      while (level.size() > 1) {
        std::size_t out = 0;
        for (std::size_t j = 0; j + 1 < level.size(); j += 2)
          circuits_->add_sums(level[j].data(), level[j + 1].data(), level[out++].data(), saturated);
        if (level.size() % 2) level[out++] = level.back();
        level.resize(out);
      }
      std::copy(level[0].begin(), level[0].end(), sum);
    }
    circuits_->write_sum(static_cast<std::uint32_t>(p), sum);
    if (saturated) faults_.sum(circuits_->note_sum_saturation(static_cast<std::uint32_t>(p)));
    sums->sum_complete(static_cast<std::uint32_t>(p), 0, written);
  }
}

void SpatialFabric::fabric_method() {
  if (process_.woken()) return;
  const std::int64_t t = clock_.cycle();
  if (delivered_) return process_.sleep();
  if (t < depth_) return process_.again();
  delivered_ = true;
  deliver(t);
  process_.sleep();
}

}  // namespace rheosim::hw::structural
