#include "sw/model/lattice.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

namespace rheosim {

namespace {

struct Offset {
  int di, dj, dk;
};

// Each undirected neighbour pair appears once: offsets point "forward" in the first non-zero
// component.
constexpr std::array<Offset, 3> kEdges{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
constexpr std::array<Offset, 6> kFaceDiagonals{
    {{1, 1, 0}, {1, -1, 0}, {1, 0, 1}, {1, 0, -1}, {0, 1, 1}, {0, 1, -1}}};
constexpr std::array<Offset, 4> kBodyDiagonals{{{1, 1, 1}, {1, 1, -1}, {1, -1, 1}, {1, -1, -1}}};

void check_material(const Material& m, const std::string& where) {
  auto bad = [&](const char* what) { throw ObjectError(where + ": " + what); };
  if (!(m.k1 > 0.0) || !std::isfinite(m.k1)) bad("k1 must be a finite number > 0");
  if (!(m.c1 >= 0.0) || !std::isfinite(m.c1)) bad("c1 must be a finite number >= 0");
  if (!(m.c2 > 0.0) || !std::isfinite(m.c2)) bad("c2 must be a finite number > 0");
  if (!(m.damper_share > 0.0 && m.damper_share < 1.0)) bad("damper_share must be in (0, 1)");
}

bool inside(const Box& b, const Vec3& p) {
  for (int ax = 0; ax < 3; ++ax)
    if (p[ax] < b.min[ax] || p[ax] > b.max[ax]) return false;
  return true;
}

// Uniform in [-1, 1) from 53 random bits: independent of the standard library's distribution
// implementation, so a seed gives the same lattice everywhere.
double symmetric_unit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-52 - 1.0;
}

double unit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

}  // namespace

std::size_t lattice_element_count(int nx, int ny, int nz, Diagonals diagonals) {
  auto count = [&](const Offset& o) {
    const auto span = [](int n, int d) {
      return static_cast<std::size_t>(std::max(0, n - std::abs(d)));
    };
    return span(nx, o.di) * span(ny, o.dj) * span(nz, o.dk);
  };
  std::size_t total = 0;
  for (const Offset& o : kEdges)
    total += count(o);
  if (diagonals != Diagonals::none)
    for (const Offset& o : kFaceDiagonals)
      total += count(o);
  if (diagonals == Diagonals::face_and_body)
    for (const Offset& o : kBodyDiagonals)
      total += count(o);
  return total;
}

Object generate_lattice(const LatticeSpec& spec) {
  const std::string where = "object.lattice";
  if (spec.nx < 1 || spec.ny < 1 || spec.nz < 1)
    throw ObjectError(where + ": nx, ny and nz must be >= 1");
  if (static_cast<long long>(spec.nx) * spec.ny * spec.nz < 2)
    throw ObjectError(where + ": a lattice needs at least 2 points");
  if (static_cast<long long>(spec.nx) * spec.ny * spec.nz > 50'000'000)
    throw ObjectError(where + ": more than 5e7 points is beyond what this tool is sized for");
  if (!(spec.spacing_m > 0.0) || !std::isfinite(spec.spacing_m))
    throw ObjectError(where + ".spacing_m: must be a finite number > 0");
  if (spec.total_mass_kg.has_value() == spec.point_mass_kg.has_value())
    throw ObjectError(where + ": give exactly one of total_mass_kg and point_mass_kg");
  check_material(spec.material, where + ".material");
  for (std::size_t r = 0; r < spec.regions.size(); ++r)
    if (spec.regions[r].material)
      check_material(*spec.regions[r].material,
                     where + ".regions[" + std::to_string(r) + "].material");

  const std::size_t n = static_cast<std::size_t>(spec.nx) * spec.ny * spec.nz;
  const double default_mass =
      spec.point_mass_kg ? *spec.point_mass_kg : *spec.total_mass_kg / static_cast<double>(n);
  if (!(default_mass > 0.0) || !std::isfinite(default_mass))
    throw ObjectError(where + ": point mass must be > 0 kg");

  std::optional<std::mt19937_64> rng;
  if (spec.randomization) rng.emplace(spec.randomization->seed);

  Object obj;
  obj.position.resize(n);
  obj.velocity.assign(n, Vec3::Zero());
  obj.mass_kg.assign(n, default_mass);
  auto id = [&](int i, int j, int k) {
    return static_cast<NodeId>(i + spec.nx * (j + static_cast<std::size_t>(spec.ny) * k));
  };
  for (int k = 0; k < spec.nz; ++k)
    for (int j = 0; j < spec.ny; ++j)
      for (int i = 0; i < spec.nx; ++i) {
        Vec3 p = spec.origin_m + spec.spacing_m * Vec3(i, j, k);
        obj.position[id(i, j, k)] = p;
      }
  // Region masses follow the regular grid positions, before any jitter.
  for (const MaterialRegion& region : spec.regions) {
    if (!region.point_mass_kg) continue;
    for (std::size_t i = 0; i < n; ++i)
      if (inside(region.box, obj.position[i])) obj.mass_kg[i] = *region.point_mass_kg;
  }
  if (rng && spec.randomization->position_jitter > 0.0) {
    const double amp = spec.randomization->position_jitter * spec.spacing_m;
    for (Vec3& p : obj.position)
      for (int ax = 0; ax < 3; ++ax)
        p[ax] += amp * symmetric_unit(*rng);
  }

  std::vector<Offset> offsets(kEdges.begin(), kEdges.end());
  if (spec.diagonals != Diagonals::none)
    offsets.insert(offsets.end(), kFaceDiagonals.begin(), kFaceDiagonals.end());
  if (spec.diagonals == Diagonals::face_and_body)
    offsets.insert(offsets.end(), kBodyDiagonals.begin(), kBodyDiagonals.end());

  std::vector<double> share;  // damper share per element, for L = (1 - share) l(0)
  obj.elements.reserve(lattice_element_count(spec.nx, spec.ny, spec.nz, spec.diagonals));
  for (int k = 0; k < spec.nz; ++k)
    for (int j = 0; j < spec.ny; ++j)
      for (int i = 0; i < spec.nx; ++i)
        for (const Offset& o : offsets) {
          const int i2 = i + o.di, j2 = j + o.dj, k2 = k + o.dk;
          if (i2 < 0 || i2 >= spec.nx || j2 < 0 || j2 >= spec.ny || k2 < 0 || k2 >= spec.nz)
            continue;
          const Vec3 mid = spec.origin_m + spec.spacing_m * 0.5 * Vec3(i + i2, j + j2, k + k2);
          const Material* mat = &spec.material;
          for (const MaterialRegion& region : spec.regions)
            if (region.material && inside(region.box, mid)) mat = &*region.material;
          Element e;
          e.start = id(i, j, k);
          e.end = id(i2, j2, k2);
          e.k1 = mat->k1;
          e.c1 = mat->c1;
          e.c2 = mat->c2;
          obj.elements.push_back(e);
          share.push_back(mat->damper_share);
        }

  if (rng) {
    const LatticeRandomization& rnd = *spec.randomization;
    if (rnd.flip_probability > 0.0)
      for (Element& e : obj.elements)
        if (unit(*rng) < rnd.flip_probability) std::swap(e.start, e.end);
    if (rnd.shuffle_elements) {
      // Fisher-Yates with our own index draw, for the same reason as symmetric_unit.
      for (std::size_t a = obj.elements.size(); a > 1; --a) {
        const std::size_t b = static_cast<std::size_t>(unit(*rng) * static_cast<double>(a));
        std::swap(obj.elements[a - 1], obj.elements[b]);
        std::swap(share[a - 1], share[b]);
      }
    }
  }

  // At rest: the Voigt part at its natural length, the damper taking the rest.
  obj.damper_length.resize(obj.elements.size());
  for (std::size_t e = 0; e < obj.elements.size(); ++e) {
    const double l0 = obj.initial_length(e);
    obj.elements[e].natural_length = (1.0 - share[e]) * l0;
    obj.damper_length[e] = l0 - obj.elements[e].natural_length;
  }
  validate(obj, "object");
  return obj;
}

}  // namespace rheosim
