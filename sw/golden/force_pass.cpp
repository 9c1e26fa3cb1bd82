#include "sw/golden/force_pass.hpp"

namespace rheosim {

// Points are Eigen 3-vectors, stored without padding: an array of them is the flat array of
// reals the shared force pass reads.
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays must be contiguous reals");

PassExtremes accumulate_internal_forces(const ElementTable& table, const std::vector<Vec3>& x,
                                        const std::vector<Vec3>& v,
                                        const std::vector<double>& damper_length,
                                        std::vector<Vec3>& force,
                                        std::vector<double>& damper_rate) {
  force.assign(x.size(), Vec3::Zero());
  damper_rate.resize(table.size());
  return scatter_element_forces(table.elements.data(), table.size(), table.materials.data(),
                                x.front().data(), v.front().data(), damper_length.data(),
                                force.front().data(), damper_rate.data());
}

}  // namespace rheosim
