#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sw/mesh/mesh_object.hpp"
#include "sw/model/integrator.hpp"
#include "sw/model/object.hpp"
#include "sw/scenario/config_object.hpp"

namespace rheosim {

struct TimeSettings {
  double dt_s = 0.0;
  double duration_s = 0.0;
  Integrator integrator = Integrator::semi_implicit_euler;
  bool allow_unstable_dt = false;  // run even beyond the stability estimate

  // steps = round(duration_s / dt_s); step n starts at t = n * dt_s.
  std::int64_t steps() const;
  double time_of_step(std::int64_t n) const { return static_cast<double>(n) * dt_s; }
  // The step that starts at t_s, round(t_s / dt_s), clamped to the int64 range (an infinite
  // time is the largest step). Every switch time of a scenario goes through this once, so that
  // no load is switched by comparing n * dt_s with a time in floating point.
  std::int64_t step_at(double t_s) const;
};

// A force on every point of a set, or gravity (force m_i g) on a set, acting in the steps n
// with round(start_s / dt) <= n < round(end_s / dt) (model.md, "Time integration").
struct Load {
  enum class Kind { force, gravity };
  Kind kind = Kind::force;
  std::vector<NodeId> nodes;
  Vec3 vector = Vec3::Zero();  // force per point [N], or gravitational acceleration [m/s^2]
  double start_s = 0.0;
  double end_s = std::numeric_limits<double>::infinity();

  bool active_in_step(std::int64_t n, const TimeSettings& time) const {
    return time.step_at(start_s) <= n && n < time.step_at(end_s);
  }
};

// One (time, displacement) corner of the indenter's piecewise-linear path.
struct PathPoint {
  double t_s = 0.0;
  double displacement_m = 0.0;
};

// A set of points driven along `direction` by a piecewise-linear displacement path (held at
// its last value) in the steps before round(release_s / dt), then set free. Its reaction force
// is probed.
struct Indenter {
  std::vector<NodeId> nodes;
  Vec3 direction = Vec3(0, 0, -1);  // unit vector, the sense of pressing
  std::vector<PathPoint> path;
  double release_s = 0.0;

  double displacement_at(double t_s) const;
  // The path's slope at t_s [m/s]. At a corner the path has two slopes: `from_left` takes the
  // one of the segment ending there (the end of a step), else the one starting there.
  double speed_at(double t_s, bool from_left) const;
  bool driven_in_step(std::int64_t n, const TimeSettings& time) const {
    return n < time.step_at(release_s);
  }
};

struct OutputSettings {
  double probe_interval_s = 1e-4;       // probe.csv row spacing (rounded to whole steps)
  std::int64_t frames_every_steps = 0;  // VTK frames; 0: none
  // The frames' format: VTK XML unstructured grids with a .pvd collection (ParaView, meshio),
  // or legacy VTK polydata with a .vtk.series index.
  enum class FrameFormat { vtu, legacy } frame_format = FrameFormat::vtu;
  // The fixed-point datapath's final state also as raw words (hex two's complement), beside
  // the float64 outputs; the co-simulation with a fixed-point format only.
  bool raw_fixed = false;
};

struct Limits {
  // An element shorter than this fraction of the shortest initial element has collapsed.
  double min_length_ratio = 0.01;
};

struct Scenario {
  std::string name;
  std::string description;
  Object object;
  std::string object_kind;           // "lattice", "mesh" or "lists" (explicit nodes and elements)
  std::optional<MeshStats> mesh;     // when the object was made from a mesh file
  std::vector<MeshCell> mesh_cells;  // its volume cells, which frames draw
  std::vector<NodeId> fixed_nodes;
  std::vector<Load> loads;
  std::optional<Indenter> indenter;
  TimeSettings time;
  OutputSettings output;
  Limits limits;

  std::int64_t probe_every_steps() const;
};

// Reads the physical sections of a scenario (name, description, object, fixed_nodes, loads,
// time, output, limits) from `root`; other sections are the caller's, and the caller calls
// root.finish(). Checks everything in model.md and the stability estimate. Throws ConfigError
// naming the culprit.
Scenario read_scenario(const ConfigObject& root);

// The top-level keys read_scenario understands.
const std::vector<std::string>& scenario_sections();

}  // namespace rheosim
