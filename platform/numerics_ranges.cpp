#include "platform/numerics_ranges.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hw/numerics/operator_graph.hpp"
#include "sw/golden/element_table.hpp"
#include "sw/model/element_kernel.hpp"

namespace rheosim::platform {

namespace {

// A double that records the magnitude of every arithmetic result into *largest: the element
// kernel instantiated on it reports its largest intermediate. Negation records nothing (it
// keeps the magnitude, and the datapath fuses it into the multiply: -c2 is no value there).
struct RecordingReal {
  double value = 0;
  double* largest = nullptr;

  RecordingReal() = default;
  RecordingReal(double v, double* l = nullptr) : value(v), largest(l) {}  // NOLINT: Real(1)

  static RecordingReal result(double v, const RecordingReal& a, const RecordingReal& b) {
    double* l = a.largest ? a.largest : b.largest;
    if (l) *l = std::max(*l, std::abs(v));
    return {v, l};
  }
  friend RecordingReal operator+(const RecordingReal& a, const RecordingReal& b) {
    return result(a.value + b.value, a, b);
  }
  friend RecordingReal operator-(const RecordingReal& a, const RecordingReal& b) {
    return result(a.value - b.value, a, b);
  }
  friend RecordingReal operator*(const RecordingReal& a, const RecordingReal& b) {
    return result(a.value * b.value, a, b);
  }
  friend RecordingReal operator/(const RecordingReal& a, const RecordingReal& b) {
    return result(a.value / b.value, a, b);
  }
  friend RecordingReal operator-(const RecordingReal& a) { return {-a.value, a.largest}; }
  friend RecordingReal sqrt(const RecordingReal& a) { return result(std::sqrt(a.value), a, a); }
};

double max_abs3(const double* p) {
  return std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
}

}  // namespace

RangeTracker::RangeTracker(const Scenario& scenario)
    : scenario_(scenario),
      table_(make_element_table(scenario.object)),
      external_(scenario.loads, scenario.object.mass_kg, scenario.time) {
  const Object& o = scenario.object;
  point_force_.assign(3 * o.node_count(), 0.0);
  // The constants the datapath holds in the material format: k1, c1, c2, 1/(c1 + c2), dt,
  // dt/m per point and the indenter's direction (a unit vector).
  for (const MaterialParams& p : table_.materials)
    material_ = std::max(
        {material_, std::abs(p.k1), std::abs(p.c1), std::abs(p.c2), std::abs(p.inv_c1_plus_c2)});
  material_ = std::max(material_, scenario.time.dt_s);
  for (double m : o.mass_kg)
    if (m > 0) dt_over_m_ = std::max(dt_over_m_, scenario.time.dt_s / m);
  material_ = std::max(material_, dt_over_m_);
  if (scenario.indenter) {
    material_ = std::max(material_, max_abs3(scenario.indenter->direction.data()));
    for (const PathPoint& corner : scenario.indenter->path)
      position_ = std::max(position_, std::abs(corner.displacement_m));
  }
  // The element memory's natural lengths share the damper-length format.
  for (const ElementRecord& e : table_.elements)
    damper_length_ = std::max(damper_length_, std::abs(e.natural_length));
  // The initial state.
  for (std::size_t i = 0; i < o.node_count(); ++i) {
    position_ = std::max(position_, max_abs3(o.position[i].data()));
    velocity_ = std::max(velocity_, max_abs3(o.velocity[i].data()));
  }
  for (double d : o.damper_length)
    damper_length_ = std::max(damper_length_, std::abs(d));
  // Where each of the element circuit's inputs comes from, found once.
  const hw::OperatorGraph& g = hw::element_circuit_graph();
  const std::pair<const char*, GraphSource::Kind> names[] = {
      {"x_start", GraphSource::x_start},
      {"v_start", GraphSource::v_start},
      {"x_end", GraphSource::x_end},
      {"v_end", GraphSource::v_end},
      {"damper_length", GraphSource::damper_length},
      {"natural_length", GraphSource::natural_length},
      {"k1", GraphSource::k1},
      {"c1", GraphSource::c1},
      {"c2", GraphSource::c2},
      {"inv_c1_plus_c2", GraphSource::inv_c1_plus_c2},
      {"dt", GraphSource::dt}};
  for (const hw::GraphInput& in : g.inputs) {
    GraphSource source{GraphSource::none, std::max(0, in.component)};
    for (const auto& [name, kind] : names)
      if (in.name == name) source.kind = kind;
    // The collapse length is the one input a range run leaves at 0 (it never reaches a product);
    // any other unknown input would make the operators' ranges wrong without a word.
    if (source.kind == GraphSource::none && in.name != "min_length")
      throw std::logic_error("numerics ranges: the element circuit's input '" + in.name +
                             "' has no source");
    graph_source_.push_back(source);
  }
  graph_values_.assign(static_cast<std::size_t>(g.value_count()), 0.0);
  operator_max_.assign(g.ops.size(), 0.0);
}

template <class DamperOf>
void RangeTracker::observe(std::int64_t steps_done, const double* x, const double* v,
                           DamperOf damper) {
  ++steps_seen_;
  const std::size_t n = scenario_.object.node_count();
  for (std::size_t j = 0; j < 3 * n; ++j) {
    position_ = std::max(position_, std::abs(x[j]));
    velocity_ = std::max(velocity_, std::abs(v[j]));
  }
  std::fill(point_force_.begin(), point_force_.end(), 0.0);
  const double dt = scenario_.time.dt_s;
  for (std::size_t k = 0; k < table_.elements.size(); ++k) {
    const ElementRecord& e = table_.elements[k];
    const MaterialParams& m = table_.materials[e.material];
    double* rec = &intermediate_;
    RecordingReal xi[3], vi[3], xj[3], vj[3];
    for (int c = 0; c < 3; ++c) {
      xi[c] = {x[3 * e.start + c], rec}, vi[c] = {v[3 * e.start + c], rec};
      xj[c] = {x[3 * e.end + c], rec}, vj[c] = {v[3 * e.end + c], rec};
    }
    const double d_k = damper(k);
    const MaterialParamsT<RecordingReal> p{
        {m.k1, rec}, {m.c1, rec}, {m.c2, rec}, {m.inv_c1_plus_c2, rec}};
    const ElementOutputT<RecordingReal> out = evaluate_element(
        xi, vi, xj, vj, RecordingReal{d_k, rec}, RecordingReal{e.natural_length, rec}, p);
    damper_length_ = std::max(damper_length_, std::abs(d_k));
    const double l = out.length.value;
    min_length_m_ = std::min(min_length_m_, l);
    inverse_length_ = std::max(inverse_length_, 1.0 / l);
    const double f = -m.c2 * out.damper_rate.value;
    f_over_l_ = std::max(f_over_l_, std::abs(f / l));
    damper_rate_ = std::max(damper_rate_, std::abs(out.damper_rate.value));
    damper_increment_ = std::max(damper_increment_, std::abs(dt * out.damper_rate.value));
    // Each refinable operation's own magnitude, from the graph the datapath computes.
    const hw::OperatorGraph& g = hw::element_circuit_graph();
    for (std::size_t i = 0; i < graph_source_.size(); ++i) {
      const int c = graph_source_[i].component;
      double value = 0;
      switch (graph_source_[i].kind) {
        case GraphSource::x_start:
          value = x[3 * e.start + c];
          break;
        case GraphSource::v_start:
          value = v[3 * e.start + c];
          break;
        case GraphSource::x_end:
          value = x[3 * e.end + c];
          break;
        case GraphSource::v_end:
          value = v[3 * e.end + c];
          break;
        case GraphSource::damper_length:
          value = d_k;
          break;
        case GraphSource::natural_length:
          value = e.natural_length;
          break;
        case GraphSource::k1:
          value = m.k1;
          break;
        case GraphSource::c1:
          value = m.c1;
          break;
        case GraphSource::c2:
          value = m.c2;
          break;
        case GraphSource::inv_c1_plus_c2:
          value = m.inv_c1_plus_c2;
          break;
        case GraphSource::dt:
          value = dt;
          break;
        case GraphSource::none:
          break;  // the collapse length: compared only
      }
      graph_values_[i] = value;
    }
    hw::evaluate_graph_in_place(g, graph_values_);
    const std::size_t first_op = graph_source_.size();
    for (std::size_t i = 0; i < operator_max_.size(); ++i)
      operator_max_[i] = std::max(operator_max_[i], std::abs(graph_values_[first_op + i]));
    const double fe[3] = {out.fe_x.value, out.fe_y.value, out.fe_z.value};
    for (int c = 0; c < 3; ++c) {
      force_ = std::max(force_, std::abs(fe[c]));
      point_force_[3 * e.end + c] += fe[c];
      point_force_[3 * e.start + c] -= fe[c];
    }
  }
  // The fabric's sums, and the node update's F + F_ext, in the accumulator format. The loads
  // acting in the step just done are those of step steps_done - 1.
  external_.update(std::max<std::int64_t>(0, steps_done - 1));
  const std::vector<Vec3>& ext = external_.forces();
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const double internal = point_force_[3 * i + c];
      const double external = i < ext.size() ? ext[i][c] : 0.0;
      internal_force_ = std::max(internal_force_, std::abs(internal));
      external_force_ = std::max(external_force_, std::abs(external));
      accumulator_ = std::max(
          {accumulator_, std::abs(internal), std::abs(external), std::abs(internal + external)});
    }
}

void RangeTracker::after_device_step(std::int64_t steps_done, const hw::DatapathView& view,
                                     const std::vector<std::uint32_t>& order) {
  // The view's damper lengths are in table order (or its own); the tracker's element table in
  // scenario order.
  std::vector<double> damper(order.size());
  for (std::size_t j = 0; j < order.size(); ++j)
    damper[order[view.table_index(j)]] = (*view.damper_length)[j];
  observe(steps_done, view.x->data(), view.v->data(), [&](std::size_t k) { return damper[k]; });
}

void RangeTracker::after_host_step(std::int64_t steps_done, const MotionState& state) {
  const std::size_t n = state.x.size();
  std::vector<double> x(3 * n), v(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      x[3 * i + c] = state.x[i][c], v[3 * i + c] = state.v[i][c];
  observe(steps_done, x.data(), v.data(), [&](std::size_t k) { return state.damper_length[k]; });
}

nlohmann::json RangeTracker::to_json() const {
  // The intermediate class holds the element circuit's internal results; the datapath also
  // rounds the collapse length l_min and the damper increments into it / the damper format.
  const double intermediate = std::max(intermediate_, inverse_length_);
  nlohmann::json operators = nlohmann::json::object();
  const hw::OperatorGraph& g = hw::element_circuit_graph();
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    if (!g.ops[i].refinable || steps_seen_ == 0) continue;
    const double largest = operator_max_[i];
    operators[g.ops[i].name] = std::max(operators.value(g.ops[i].name, 0.0), largest);
  }
  return {{"steps_observed", steps_seen_},
          {"operators_max_abs", operators},
          {"max_abs",
           {{"position", position_},
            {"velocity", velocity_},
            {"damper_length", std::max(damper_length_, damper_increment_)},
            {"force", force_},
            {"accumulator", accumulator_},
            {"material", material_},
            {"intermediate", intermediate}}},
          {"figures",
           {{"max_internal_point_force_N", internal_force_},
            {"max_external_force_N", external_force_},
            {"min_element_length_m", steps_seen_ > 0 ? nlohmann::json(min_length_m_) : nullptr},
            {"max_inverse_length_per_m", inverse_length_},
            {"max_f_over_l_N_per_m", f_over_l_},
            {"max_damper_rate_m_per_s", damper_rate_},
            {"max_dt_over_mass_s_per_kg", dt_over_m_},
            {"dt_s", scenario_.time.dt_s}}}};
}

}  // namespace rheosim::platform
