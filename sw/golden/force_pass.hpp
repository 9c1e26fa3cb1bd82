#pragma once

#include <vector>

#include "sw/golden/element_table.hpp"
#include "sw/model/force_accumulation.hpp"
#include "sw/model/point_update.hpp"

namespace rheosim {

// The golden model's accumulation order, which the accelerator reproduces when asked to be
// bit-exact: every point's internal force starts at +0 and receives its elements' terms in
// ascending element index, -f e for a start point and +f e for an end point.
// Writes `force` (resized to the point count) and `damper_rate`; returns the smallest lengths
// seen.
PassExtremes accumulate_internal_forces(const ElementTable& table, const std::vector<Vec3>& x,
                                        const std::vector<Vec3>& v,
                                        const std::vector<double>& damper_length,
                                        std::vector<Vec3>& force, std::vector<double>& damper_rate);

}  // namespace rheosim
