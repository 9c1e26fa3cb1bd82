#include "sw/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "sw/mesh/gmsh_reader.hpp"
#include "sw/mesh/mesh_object.hpp"
#include "sw/model/lattice.hpp"
#include "sw/model/point_set.hpp"
#include "sw/model/stability.hpp"
#include "sw/scenario/memory_budget.hpp"

namespace rheosim {

const char* to_string(Integrator integrator) {
  return integrator == Integrator::rk4 ? "rk4" : "semi-implicit-euler";
}

std::int64_t TimeSettings::steps() const {
  return std::llround(duration_s / dt_s);
}

std::int64_t TimeSettings::step_at(double t_s) const {
  const double steps = std::round(t_s / dt_s);
  // 2^63 is exact in double; anything at or beyond it (or NaN) saturates.
  constexpr double kLimit = 9223372036854775808.0;
  if (!(steps < kLimit)) return std::numeric_limits<std::int64_t>::max();
  if (steps <= -kLimit) return std::numeric_limits<std::int64_t>::min();
  return static_cast<std::int64_t>(steps);
}

double Indenter::speed_at(double t_s, bool from_left) const {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const PathPoint& p = path[i - 1];
    const PathPoint& q = path[i];
    const bool inside = from_left ? (p.t_s < t_s && t_s <= q.t_s) : (p.t_s <= t_s && t_s < q.t_s);
    if (inside) return (q.displacement_m - p.displacement_m) / (q.t_s - p.t_s);
  }
  return 0.0;  // held before the first corner and after the last
}

double Indenter::displacement_at(double t_s) const {
  if (t_s <= path.front().t_s) return path.front().displacement_m;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (t_s < path[i].t_s) {
      const PathPoint& p = path[i - 1];
      const PathPoint& q = path[i];
      return p.displacement_m +
             (q.displacement_m - p.displacement_m) * ((t_s - p.t_s) / (q.t_s - p.t_s));
    }
  }
  return path.back().displacement_m;
}

std::int64_t Scenario::probe_every_steps() const {
  return std::max<std::int64_t>(1, std::llround(output.probe_interval_s / time.dt_s));
}

const std::vector<std::string>& scenario_sections() {
  static const std::vector<std::string> sections{"name",  "description", "object", "fixed_nodes",
                                                 "loads", "time",        "output", "limits"};
  return sections;
}

namespace {

NodeId read_node_id(const nlohmann::json& v, const std::string& where) {
  if (!v.is_number_integer() || v.get<std::int64_t>() < 0 ||
      v.get<std::int64_t>() > std::int64_t{0xFFFFFFFE})
    throw ConfigError(where + ": expected a node id (integer >= 0), got " + describe_json(v));
  return static_cast<NodeId>(v.get<std::int64_t>());
}

Box read_box(const ConfigObject& c) {
  Box b{c.vec3("min"), c.vec3("max")};
  c.finish();
  for (int ax = 0; ax < 3; ++ax)
    if (b.min[ax] > b.max[ax])
      throw ConfigError(c.path() + ": min must not exceed max (axis " + std::to_string(ax) + ")");
  return b;
}

// A point set: [ids...], "all", or {"group": "base", "face": "z+", "box": {"min": [...],
// "max": [...]}} (a mesh's physical group; what is given narrows the set).
std::vector<NodeId> read_points(const ConfigObject& parent, const std::string& key,
                                const Object& object) {
  const nlohmann::json& v = parent.value(key);
  const std::string where = parent.key_path(key);
  PointSelector selector;
  if (v.is_array()) {
    if (v.empty()) throw ConfigError(where + ": the list of nodes is empty");
    for (std::size_t i = 0; i < v.size(); ++i)
      selector.ids.push_back(read_node_id(v[i], where + "[" + std::to_string(i) + "]"));
  } else if (v.is_string() && v.get<std::string>() == "all") {
    selector.all = true;
  } else if (v.is_object()) {
    ConfigObject c(v, where);
    if (c.has("group")) selector.group = c.string("group");
    if (c.has("face")) {
      const std::string face = c.string("face");
      selector.face = parse_face(face);
      if (!selector.face) c.fail("face", "'" + face + "' is not one of x-, x+, y-, y+, z-, z+");
    }
    if (auto box = c.optional_object("box")) selector.box = read_box(*box);
    if (auto box = c.optional_object("box_fraction")) {
      selector.relative_box = read_box(*box);
      for (int ax = 0; ax < 3; ++ax) {
        if (selector.relative_box->min[ax] < 0.0)
          box->fail("min", "fractions of the bounding box lie in [0, 1]");
        if (selector.relative_box->max[ax] > 1.0)
          box->fail("max", "fractions of the bounding box lie in [0, 1]");
      }
    }
    selector.all = c.boolean("all", false);
    c.finish();
    if (!selector.group && !selector.face && !selector.box && !selector.relative_box &&
        !selector.all)
      throw ConfigError(where + ": give 'group', 'face', 'box', 'box_fraction' or 'all'");
  } else {
    throw ConfigError(where + ": expected a list of node ids, \"all\" or a selector object, got " +
                      describe_json(v));
  }
  try {
    return select_points(object, selector, where);
  } catch (const ObjectError& e) {
    throw ConfigError(e.what());
  }
}

Material read_material(const ConfigObject& c, const Material* base) {
  Material m = base ? *base : Material{};
  m.k1 = base ? c.number("k1", base->k1) : c.number("k1");
  m.c1 = base ? c.number("c1", base->c1) : c.number("c1");
  m.c2 = base ? c.number("c2", base->c2) : c.number("c2");
  m.damper_share = c.number("damper_share", m.damper_share);
  c.finish();
  return m;
}

Object read_lattice(const ConfigObject& c) {
  LatticeSpec spec;
  spec.nx = static_cast<int>(std::clamp<std::int64_t>(c.integer("nx"), -1, 1 << 20));
  spec.ny = static_cast<int>(std::clamp<std::int64_t>(c.integer("ny"), -1, 1 << 20));
  spec.nz = static_cast<int>(std::clamp<std::int64_t>(c.integer("nz"), -1, 1 << 20));
  spec.spacing_m = c.positive("spacing_m");
  spec.origin_m = c.vec3("origin_m", Vec3::Zero());
  const std::string diag = c.choice("diagonals", {"none", "face", "face+body"}, "face");
  spec.diagonals = diag == "none"   ? Diagonals::none
                   : diag == "face" ? Diagonals::face
                                    : Diagonals::face_and_body;
  if (c.has("total_mass_kg")) spec.total_mass_kg = c.positive("total_mass_kg");
  if (c.has("point_mass_kg")) spec.point_mass_kg = c.positive("point_mass_kg");
  if (!spec.total_mass_kg && !spec.point_mass_kg)
    c.fail("total_mass_kg", "missing: give total_mass_kg or point_mass_kg");
  if (spec.total_mass_kg && spec.point_mass_kg)
    c.fail("point_mass_kg", "give total_mass_kg or point_mass_kg, not both");
  spec.material = read_material(c.object("material"), nullptr);
  if (c.has("regions")) {
    for (const ConfigObject& r : c.objects("regions")) {
      MaterialRegion region;
      region.box = read_box(r.object("box"));
      if (auto m = r.optional_object("material"))
        region.material = read_material(*m, &spec.material);
      if (r.has("point_mass_kg")) region.point_mass_kg = r.positive("point_mass_kg");
      r.finish();
      spec.regions.push_back(region);
    }
  }
  if (auto r = c.optional_object("randomize")) {
    LatticeRandomization rnd;
    rnd.seed = static_cast<std::uint64_t>(r->integer("seed", 1));
    rnd.position_jitter = r->non_negative("position_jitter", 0.0);
    if (rnd.position_jitter >= 0.5) r->fail("position_jitter", "must be < 0.5 (of the spacing)");
    rnd.flip_probability = r->non_negative("flip_probability", 0.0);
    if (rnd.flip_probability > 1.0) r->fail("flip_probability", "must be <= 1");
    rnd.shuffle_elements = r->boolean("shuffle_elements", false);
    r->finish();
    spec.randomization = rnd;
  }
  c.finish();
  // Before anything is allocated: a lattice too large for this machine is refused at once.
  // (Beyond 1e9 points the element count could overflow; the generator refuses those.)
  const double points = static_cast<double>(spec.nx) * spec.ny * spec.nz;
  if (spec.nx >= 1 && spec.ny >= 1 && spec.nz >= 1 && points <= 1e9)
    check_memory(
        points,
        static_cast<double>(lattice_element_count(spec.nx, spec.ny, spec.nz, spec.diagonals)),
        c.path());
  return generate_lattice(spec);
}

// object.mesh: a Gmsh .msh 4.1 file (its path already resolved against the scenario file's
// directory by load_scenario_document) and what to make of it.
MeshObject read_mesh(const ConfigObject& c) {
  MeshObjectSpec spec;
  const std::string file = c.string("file");
  spec.elements = c.choice("elements", {"edges", "edges+diagonals"}, "edges") == "edges"
                      ? MeshElements::edges
                      : MeshElements::edges_and_diagonals;
  spec.density_kg_m3 = c.positive("density_kg_m3");
  spec.scale_m = c.positive("scale_m", 1.0);
  const ConfigObject materials = c.object("materials");
  const nlohmann::json& names = c.value("materials");
  if (names.empty()) c.fail("materials", "give at least one physical group's material");
  for (auto it = names.begin(); it != names.end(); ++it)
    spec.materials[it.key()] = read_material(materials.object(it.key()), nullptr);
  c.finish();
  GmshMesh mesh;
  try {
    mesh = read_gmsh_file(file);
  } catch (const MeshFormatError& e) {
    throw ConfigError(c.key_path("file") + ": " + e.what());
  }
  // The object's size is known once the file is read: refuse one too large for this machine
  // before its elements are built (at most 12 + 12 per hexahedron, 6 per tetrahedron).
  double element_bound = 0.0;
  for (const GmshElement& e : mesh.elements)
    element_bound += e.type == 5   ? (spec.elements == MeshElements::edges ? 12.0 : 24.0)
                     : e.type == 4 ? 6.0
                                   : 0.0;
  check_memory(static_cast<double>(mesh.nodes.size()), element_bound, c.path());
  return build_mesh_object(mesh, spec, c.path());
}

Object read_explicit_object(const ConfigObject& c) {
  Object obj;
  for (const ConfigObject& n : c.objects("nodes")) {
    obj.position.push_back(n.vec3("x"));
    obj.velocity.push_back(n.vec3("v", Vec3::Zero()));
    obj.mass_kg.push_back(n.number("mass"));
    n.finish();
  }
  struct State {
    double value;
    bool is_damper_length;  // else the Voigt fraction a
  };
  std::vector<std::optional<State>> given_state;
  for (const ConfigObject& e : c.objects("elements")) {
    const nlohmann::json& ends = e.value("nodes");
    if (!ends.is_array() || ends.size() != 2)
      e.fail("nodes", "expected [start, end], got " + describe_json(ends));
    Element el;
    el.start = read_node_id(ends[0], e.key_path("nodes") + "[0]");
    el.end = read_node_id(ends[1], e.key_path("nodes") + "[1]");
    el.k1 = e.number("k1");
    el.c1 = e.number("c1");
    el.c2 = e.number("c2");
    const bool has_length = e.has("natural_length");
    const bool has_share = e.has("damper_share");
    if (has_length == has_share)
      e.fail("natural_length", has_length ? "give natural_length or damper_share, not both"
                                          : "missing: give natural_length or damper_share");
    if (has_length) el.natural_length = e.number("natural_length");
    double share = 0.0;
    if (has_share) {
      share = e.number("damper_share");
      if (!(share > 0.0 && share < 1.0)) e.fail("damper_share", "must be in (0, 1)");
    }
    // The initial state: the damper length itself, or the paper's Voigt fraction a.
    if (e.has("a") && e.has("damper_length")) e.fail("a", "give a or damper_length, not both");
    if (e.has("a")) {
      const double a = e.number("a");
      if (!(a > 0.0 && a < 1.0))
        e.fail("a", "must be in (0, 1): both the Voigt part and the damper need a length");
      given_state.push_back(State{a, false});
    } else if (e.has("damper_length")) {
      given_state.push_back(State{e.number("damper_length"), true});
    } else {
      given_state.push_back(std::nullopt);
    }
    e.finish();
    // The end points are checked before the length is taken.
    if (el.start < obj.node_count() && el.end < obj.node_count() && has_share)
      el.natural_length = (1.0 - share) * (obj.position[el.end] - obj.position[el.start]).norm();
    obj.elements.push_back(el);
  }
  obj.damper_length.resize(obj.elements.size());
  for (std::size_t k = 0; k < obj.elements.size(); ++k) {
    const Element& el = obj.elements[k];
    const std::optional<State>& given = given_state[k];
    if (given && given->is_damper_length) {
      obj.damper_length[k] = given->value;
    } else if (el.start < obj.node_count() && el.end < obj.node_count()) {
      const double l0 = obj.initial_length(k);
      // D = (1 - a) l; at rest the Voigt part has its natural length: D = l - L.
      obj.damper_length[k] = given ? (1.0 - given->value) * l0 : l0 - el.natural_length;
    }
  }
  c.finish();
  return obj;
}

Object read_object(const ConfigObject& c, std::optional<MeshStats>& mesh_stats,
                   std::vector<MeshCell>& cells, std::string& kind) {
  const bool lattice = c.has("lattice");
  const bool mesh = c.has("mesh");
  const bool lists = c.has("nodes") || c.has("elements");
  if (lattice + mesh + lists > 1)
    c.fail(lattice ? "lattice" : "mesh",
           "give one of a lattice, a mesh, or nodes and elements, not several");
  if (!lattice && !mesh && !lists)
    throw ConfigError(c.path() + ": give a 'lattice', a 'mesh' or 'nodes' and 'elements'");
  Object obj;
  kind = lattice ? "lattice" : mesh ? "mesh" : "lists";
  if (lattice) {
    obj = read_lattice(c.object("lattice"));
    c.finish();
  } else if (mesh) {
    MeshObject built = read_mesh(c.object("mesh"));
    c.finish();
    obj = std::move(built.object);
    mesh_stats = std::move(built.stats);
    cells = std::move(built.cells);
  } else {
    obj = read_explicit_object(c);
  }
  validate(obj, c.path());
  return obj;
}

Indenter read_indenter(const ConfigObject& c, const Object& object) {
  Indenter ind;
  ind.nodes = read_points(c, "nodes", object);
  const Vec3 dir = c.vec3("direction", Vec3(0, 0, -1));
  if (!(dir.norm() > 0.0)) c.fail("direction", "must not be the zero vector");
  ind.direction = dir / dir.norm();
  const nlohmann::json& path = c.value("path");
  const std::string where = c.key_path("path");
  if (!path.is_array() || path.empty())
    throw ConfigError(where + ": expected a list of [t_s, displacement_m] pairs");
  for (std::size_t i = 0; i < path.size(); ++i) {
    const std::string item = where + "[" + std::to_string(i) + "]";
    const nlohmann::json& p = path[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      throw ConfigError(item + ": expected [t_s, displacement_m], got " + describe_json(p));
    const PathPoint point{p[0].get<double>(), p[1].get<double>()};
    if (!std::isfinite(point.t_s) || !std::isfinite(point.displacement_m))
      throw ConfigError(item + ": must be finite");
    if (i == 0 && point.t_s < 0.0) throw ConfigError(item + ": time must be >= 0");
    if (i > 0 && !(point.t_s > ind.path.back().t_s))
      throw ConfigError(item + ": times must increase strictly");
    ind.path.push_back(point);
  }
  ind.release_s = c.number("release_s", ind.path.back().t_s);
  c.finish();
  return ind;
}

}  // namespace

Scenario read_scenario(const ConfigObject& root) {
  Scenario s;
  s.name = root.string("name", "scenario");
  s.description = root.string("description", "");
  try {
    s.object = read_object(root.object("object"), s.mesh, s.mesh_cells, s.object_kind);
  } catch (const ObjectError& e) {
    throw ConfigError(e.what());
  }

  std::vector<bool> fixed(s.object.node_count(), false);
  if (root.has("fixed_nodes")) {
    s.fixed_nodes = read_points(root, "fixed_nodes", s.object);
    for (NodeId i : s.fixed_nodes)
      fixed[i] = true;
  }

  if (root.has("loads")) {
    const std::vector<ConfigObject> loads = root.objects("loads");
    for (const ConfigObject& c : loads) {
      const std::string type = c.choice("type", {"force", "gravity", "indenter"}, "force");
      if (type == "indenter") {
        if (s.indenter) c.fail("type", "only one indenter is supported");
        s.indenter = read_indenter(c, s.object);
        for (NodeId i : s.indenter->nodes)
          if (fixed[i])
            c.fail("nodes",
                   "node " + std::to_string(i) + " is both fixed and driven by the indenter");
        continue;
      }
      Load load;
      if (type == "force") {
        load.kind = Load::Kind::force;
        load.nodes = read_points(c, "nodes", s.object);
        load.vector = c.vec3("force");
      } else {
        load.kind = Load::Kind::gravity;
        load.nodes = c.has("nodes") ? read_points(c, "nodes", s.object) : std::vector<NodeId>{};
        if (load.nodes.empty()) {
          load.nodes.resize(s.object.node_count());
          for (std::size_t i = 0; i < load.nodes.size(); ++i)
            load.nodes[i] = static_cast<NodeId>(i);
        }
        load.vector = c.vec3("acceleration", Vec3(0, 0, -9.81));
      }
      load.start_s = c.number("start_s", 0.0);
      if (c.has("end_s")) load.end_s = c.number("end_s");
      if (!(load.end_s > load.start_s))
        c.fail("end_s", "must be later than start_s (" + format_double(load.start_s) + ")");
      c.finish();
      s.loads.push_back(std::move(load));
    }
  }

  // Points that integrate: all but the fixed ones (driven points are free after release).
  std::vector<bool> integrated(s.object.node_count());
  for (std::size_t i = 0; i < integrated.size(); ++i)
    integrated[i] = !fixed[i];

  const auto time = root.optional_object("time");
  const nlohmann::json empty = nlohmann::json::object();
  const ConfigObject t = time ? *time : ConfigObject(empty, "time");
  s.time.integrator =
      t.choice("integrator", {"semi-implicit-euler", "rk4"}, "semi-implicit-euler") == "rk4"
          ? Integrator::rk4
          : Integrator::semi_implicit_euler;
  const StabilityEstimate estimate = estimate_stable_dt(s.object, integrated, s.time.integrator);
  // Without a dt, take the largest "round" step (1, 2 or 5 times a power of ten) at or below
  // half the stability estimate.
  double default_dt = 1e-5;
  if (std::isfinite(estimate.max_dt_s)) {
    const double target = 0.5 * estimate.max_dt_s;
    const double decade = std::pow(10.0, std::floor(std::log10(target)));
    default_dt = decade;
    for (double m : {2.0, 5.0})
      if (m * decade <= target) default_dt = m * decade;
  }
  s.time.dt_s = t.positive("dt_s", default_dt);
  s.time.duration_s = t.non_negative("duration_s", 1.0);
  s.time.allow_unstable_dt = t.boolean("allow_unstable_dt", false);
  if (s.time.duration_s / s.time.dt_s > 9e15) t.fail("duration_s", "needs too many steps");
  t.finish();
  if (!(s.time.dt_s < estimate.max_dt_s) && !s.time.allow_unstable_dt)
    throw ConfigError("time.dt_s: " + format_double(s.time.dt_s) + " s is not below the " +
                      to_string(s.time.integrator) + " stability bound " +
                      format_double(estimate.max_dt_s) + " s of " + estimate.limit +
                      "; use a smaller dt_s or set time.allow_unstable_dt = true");

  {
    // Read even when absent, so that the effective configuration lists the defaults.
    const auto output = root.optional_object("output");
    const ConfigObject o = output ? *output : ConfigObject(empty, "output");
    s.output.probe_interval_s = o.positive("probe_interval_s", s.output.probe_interval_s);
    // probe_every_steps() rounds interval / dt to an integer: it must fit one.
    if (o.has("probe_interval_s") && s.output.probe_interval_s / s.time.dt_s > 9e15)
      o.fail("probe_interval_s", "is more than 9e15 steps of " + format_double(s.time.dt_s) +
                                     " s, got " + format_double(s.output.probe_interval_s));
    s.output.frames_every_steps = o.integer("frames_every_steps", 0);
    if (s.output.frames_every_steps < 0) o.fail("frames_every_steps", "must be >= 0");
    s.output.frame_format = o.choice("frame_format", {"vtu", "legacy"}, "vtu") == "legacy"
                                ? OutputSettings::FrameFormat::legacy
                                : OutputSettings::FrameFormat::vtu;
    s.output.raw_fixed = o.boolean("raw_fixed", false);
    o.finish();
  }
  {
    const auto limits = root.optional_object("limits");
    const ConfigObject l = limits ? *limits : ConfigObject(empty, "limits");
    s.limits.min_length_ratio = l.positive("min_length_ratio", s.limits.min_length_ratio);
    if (s.limits.min_length_ratio >= 1.0) l.fail("min_length_ratio", "must be < 1");
    l.finish();
  }
  return s;
}

}  // namespace rheosim
