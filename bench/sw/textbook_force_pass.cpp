#include "bench/sw/textbook_force_pass.hpp"

#include <algorithm>
#include <cmath>

namespace rheosim::bench {

TextbookLattice make_textbook_lattice(int n) {
  TextbookLattice t;
  const double h = 0.01;
  auto id = [n](int i, int j, int k) { return static_cast<std::uint32_t>(i + n * (j + n * k)); };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double wobble = 1e-4 * std::sin(0.7 * i + 1.3 * j + 2.1 * k);
        t.x.push_back(i * h + wobble), t.y.push_back(j * h), t.z.push_back(k * h - wobble);
        t.vx.push_back(1e-3), t.vy.push_back(-2e-3), t.vz.push_back(5e-4);
      }
  t.materials.push_back({200.0, 2.0, 60.0, 1.0 / 62.0});
  auto add = [&](std::uint32_t a, std::uint32_t b) {
    const double l =
        std::sqrt((t.x[b] - t.x[a]) * (t.x[b] - t.x[a]) + (t.y[b] - t.y[a]) * (t.y[b] - t.y[a]) +
                  (t.z[b] - t.z[a]) * (t.z[b] - t.z[a]));
    t.elements.push_back({a, b, 0, 0.5 * l});
    t.damper_length.push_back(0.5 * l * 1.01);
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const std::uint32_t p = id(i, j, k);
        if (i + 1 < n) add(p, id(i + 1, j, k));
        if (j + 1 < n) add(p, id(i, j + 1, k));
        if (k + 1 < n) add(p, id(i, j, k + 1));
        if (i + 1 < n && j + 1 < n)
          add(p, id(i + 1, j + 1, k)), add(id(i + 1, j, k), id(i, j + 1, k));
        if (i + 1 < n && k + 1 < n)
          add(p, id(i + 1, j, k + 1)), add(id(i + 1, j, k), id(i, j, k + 1));
        if (j + 1 < n && k + 1 < n)
          add(p, id(i, j + 1, k + 1)), add(id(i, j + 1, k), id(i, j, k + 1));
      }
  t.fx.assign(t.x.size(), 0.0), t.fy = t.fx, t.fz = t.fx;
  t.damper_rate.assign(t.elements.size(), 0.0);
  return t;
}

void textbook_force_pass(TextbookLattice& t) {
  std::fill(t.fx.begin(), t.fx.end(), 0.0);
  std::fill(t.fy.begin(), t.fy.end(), 0.0);
  std::fill(t.fz.begin(), t.fz.end(), 0.0);
  const std::size_t count = t.elements.size();
  for (std::size_t k = 0; k < count; ++k) {
    const TextbookLattice::Element& e = t.elements[k];
    const TextbookLattice::Material& m = t.materials[e.material];
    const std::uint32_t i = e.start, j = e.end;
    const double dx = t.x[j] - t.x[i], dy = t.y[j] - t.y[i], dz = t.z[j] - t.z[i];
    const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double ldot =
        (dx * (t.vx[j] - t.vx[i]) + dy * (t.vy[j] - t.vy[i]) + dz * (t.vz[j] - t.vz[i])) / l;
    const double rate =
        (m.k1 * (l - t.damper_length[k] - e.natural_length) + m.c1 * ldot) * m.inv_c1_plus_c2;
    t.damper_rate[k] = rate;
    const double f_over_l = -m.c2 * rate / l;
    t.fx[j] += f_over_l * dx, t.fy[j] += f_over_l * dy, t.fz[j] += f_over_l * dz;
    t.fx[i] -= f_over_l * dx, t.fy[i] -= f_over_l * dy, t.fz[i] -= f_over_l * dz;
  }
}

}  // namespace rheosim::bench
