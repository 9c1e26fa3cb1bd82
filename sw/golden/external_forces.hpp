#pragma once

#include <vector>

#include "sw/scenario/scenario.hpp"

namespace rheosim {

// Per-point external force of a scenario's loads. A load acts in whole steps (see Load); the
// sum per point starts at +0 and adds the active loads in scenario order, so that host
// software reproducing it gets the same bits.
class ExternalForces {
 public:
  ExternalForces(const std::vector<Load>& loads, const std::vector<double>& mass_kg,
                 const TimeSettings& time);

  // Brings forces() up to date for step n; true if they changed.
  bool update(std::int64_t n);
  const std::vector<Vec3>& forces() const { return forces_; }

 private:
  const std::vector<Load>* loads_;
  const std::vector<double>* mass_kg_;
  const TimeSettings* time_;
  std::vector<char> active_;
  bool first_ = true;
  std::vector<Vec3> forces_;
};

// The indenter's displacement: the mean of its points' displacements along the press direction.
// `x` holds every point's position.
double indenter_displacement(const Indenter& indenter, const std::vector<Vec3>& x,
                             const std::vector<Vec3>& x0);
// The same from the positions of the indenter's own points, in the order of indenter.nodes.
double indenter_displacement_of(const Indenter& indenter, const std::vector<Vec3>& own_x,
                                const std::vector<Vec3>& x0);

// The force the object exerts on the indenter against the press direction [N]:
// -sum over its points of (internal force . direction), in point order. Positive while the
// object resists the press. `internal_force` holds every point's force.
double indenter_reaction(const Indenter& indenter, const std::vector<Vec3>& internal_force);
// The same from the forces on the indenter's own points, in the order of indenter.nodes.
double indenter_reaction_of(const Indenter& indenter, const std::vector<Vec3>& own_force);

}  // namespace rheosim
