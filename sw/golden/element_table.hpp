#pragma once

#include "sw/model/element_table.hpp"

namespace rheosim {

// Materials are shared by elements with exactly equal k1, c1 and c2, numbered in order of
// first use.
ElementTable make_element_table(const Object& object);

}  // namespace rheosim
