#include "sw/golden/external_forces.hpp"

namespace rheosim {

ExternalForces::ExternalForces(const std::vector<Load>& loads, const std::vector<double>& mass_kg,
                               const TimeSettings& time)
    : loads_(&loads),
      mass_kg_(&mass_kg),
      time_(&time),
      active_(loads.size(), 0),
      forces_(mass_kg.size(), Vec3::Zero()) {}

bool ExternalForces::update(std::int64_t n) {
  bool changed = first_;
  for (std::size_t l = 0; l < loads_->size(); ++l) {
    const char now = (*loads_)[l].active_in_step(n, *time_) ? 1 : 0;
    if (now != active_[l]) changed = true;
    active_[l] = now;
  }
  first_ = false;
  if (!changed) return false;
  for (Vec3& f : forces_)
    f = Vec3::Zero();
  for (std::size_t l = 0; l < loads_->size(); ++l) {
    if (!active_[l]) continue;
    const Load& load = (*loads_)[l];
    for (NodeId i : load.nodes)
      forces_[i] +=
          load.kind == Load::Kind::gravity ? Vec3((*mass_kg_)[i] * load.vector) : load.vector;
  }
  return true;
}

namespace {

std::vector<Vec3> gather(const Indenter& indenter, const std::vector<Vec3>& all) {
  std::vector<Vec3> own;
  own.reserve(indenter.nodes.size());
  for (NodeId i : indenter.nodes)
    own.push_back(all[i]);
  return own;
}

}  // namespace

double indenter_displacement_of(const Indenter& indenter, const std::vector<Vec3>& own_x,
                                const std::vector<Vec3>& x0) {
  double sum = 0.0;
  for (std::size_t j = 0; j < indenter.nodes.size(); ++j)
    sum += (own_x[j] - x0[indenter.nodes[j]]).dot(indenter.direction);
  return sum / static_cast<double>(indenter.nodes.size());
}

double indenter_displacement(const Indenter& indenter, const std::vector<Vec3>& x,
                             const std::vector<Vec3>& x0) {
  return indenter_displacement_of(indenter, gather(indenter, x), x0);
}

double indenter_reaction_of(const Indenter& indenter, const std::vector<Vec3>& own_force) {
  double along = 0.0;
  for (const Vec3& f : own_force)
    along += f.dot(indenter.direction);
  return 0.0 - along;  // not -along: no negative zero in the probe file
}

double indenter_reaction(const Indenter& indenter, const std::vector<Vec3>& internal_force) {
  return indenter_reaction_of(indenter, gather(indenter, internal_force));
}

}  // namespace rheosim
