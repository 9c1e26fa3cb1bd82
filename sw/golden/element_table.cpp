#include "sw/golden/element_table.hpp"

#include <map>
#include <tuple>

namespace rheosim {

ElementTable make_element_table(const Object& object) {
  ElementTable table;
  table.elements.reserve(object.element_count());
  std::map<std::tuple<double, double, double>, std::uint32_t> index;
  // Neighbouring elements mostly share a material: the last one found is tried first.
  std::uint32_t last = 0;
  std::tuple<double, double, double> last_key;
  for (const Element& e : object.elements) {
    const auto key = std::make_tuple(e.k1, e.c1, e.c2);
    if (table.materials.empty() || key != last_key) {
      auto it = index.find(key);
      if (it == index.end()) {
        it = index.emplace(key, static_cast<std::uint32_t>(table.materials.size())).first;
        table.materials.push_back(make_material_params(e.k1, e.c1, e.c2));
      }
      last = it->second, last_key = key;
    }
    table.elements.push_back({e.start, e.end, last, e.natural_length});
  }
  return table;
}

}  // namespace rheosim
