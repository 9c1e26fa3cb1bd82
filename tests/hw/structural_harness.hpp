#pragma once

// The structural model's blocks carry numbers, so a test of their timing on a random table
// (tests/hw/random_tables.hpp) needs a datapath loaded with a table they can compute on: points
// at random distinct positions with small velocities, every element a little stretched from its
// natural length with its damper at a third of its length, two materials. The values are
// physical in every format (fixed point's default formats hold them), so no pass fails.

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "hw/datapath/circuits.hpp"
#include "hw/datapath/datapath.hpp"
#include "sw/device/device_abi.hpp"
#include "sw/model/element_kernel.hpp"
#include "tests/hw/random_tables.hpp"

namespace rheosim::hw::testing {

struct LoadedState {
  std::vector<double> x, v;  // 3 per point [m], [m/s]
  std::vector<double> damper;
  std::vector<double> natural_length;
  std::vector<std::uint32_t> material;
  std::vector<rheosim::MaterialParams> materials;
  std::vector<double> mass;
  double dt = 1e-5;
};

// Loads `c`'s table into a datapath of `config`'s format (LOAD's unpacking, as the DMA would);
// `state` receives the values it was given.
inline std::unique_ptr<Datapath> loaded_datapath(const Case& c, const AcceleratorConfig& config,
                                                 unsigned seed, LoadedState* state = nullptr) {
  using namespace device;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const unsigned rb = real_bytes(config.number_format);
  LoadedState s;
  const std::size_t n = c.points, K = c.ends.size();
  // Positions on a jittered grid 1 cm apart: distinct, so no element has length 0.
  const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(n))));
  for (std::size_t i = 0; i < n; ++i) {
    const double grid[3] = {static_cast<double>(i % side), static_cast<double>(i / side % side),
                            static_cast<double>(i / side / side)};
    for (int d = 0; d < 3; ++d) {
      s.x.push_back(0.01 * (grid[d] + 0.2 * unit(rng)));
      s.v.push_back(0.01 * (unit(rng) - 0.5));
    }
    s.mass.push_back(1e-3 * (1.0 + unit(rng)));
  }
  s.materials = {rheosim::make_material_params(200.0, 0.5, 3.0),
                 rheosim::make_material_params(900.0, 2.0, 0.7)};
  for (const auto& [a, b] : c.ends) {
    double l2 = 0;
    for (int d = 0; d < 3; ++d) {
      const double diff = s.x[3 * b + d] - s.x[3 * a + d];
      l2 += diff * diff;
    }
    const double l = std::sqrt(l2);
    s.damper.push_back(l / 3.0);
    s.natural_length.push_back(0.6 * l * (1.0 + 0.1 * unit(rng)));
    s.material.push_back(static_cast<std::uint32_t>(rng() % 2));
  }
  std::vector<std::uint8_t> elements, materials, points, states, damper, external, probes;
  for (std::size_t k = 0; k < K; ++k)
    encode(
        ElementTableRecord{c.ends[k].first, c.ends[k].second, s.material[k], s.natural_length[k]},
        rb, elements);
  for (const rheosim::MaterialParams& m : s.materials)
    encode(MaterialTableRecord{m.k1, m.c1, m.c2, m.inv_c1_plus_c2}, rb, materials);
  for (std::size_t i = 0; i < n; ++i) {
    PointTableRecord p;
    p.mass_kg = s.mass[i];
    StateRecord st;
    for (int d = 0; d < 3; ++d) {
      p.x0[d] = st.x[d] = s.x[3 * i + d];
      st.v[d] = s.v[3 * i + d];
    }
    encode(p, rb, points);
    encode(st, rb, states);
    for (int d = 0; d < 3; ++d)
      put_real(external, 0.0, rb);
  }
  for (double d : s.damper)
    put_real(damper, d, rb);
  std::unique_ptr<Datapath> datapath = make_datapath(config);
  datapath->load_points(points, n);
  datapath->load_elements(elements, K);
  datapath->load_materials(materials, s.materials.size());
  datapath->load_state(states);
  datapath->load_damper(damper);
  datapath->load_external(external);
  datapath->load_probe_list(probes, 0);
  const double direction[3] = {0, 0, -1};
  datapath->set_constants(s.dt, 1e-9, direction);
  if (state) *state = s;
  return datapath;
}

}  // namespace rheosim::hw::testing
