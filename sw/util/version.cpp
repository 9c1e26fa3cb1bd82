#include "sw/util/version.hpp"

#include "rheosim_source_version.hpp"  // generated at build time (cmake/source_version.cmake)

namespace rheosim {

const char* version() {
  return RHEOSIM_VERSION;
}

const char* source_commit() {
  return RHEOSIM_SOURCE_COMMIT;
}

std::string version_text() {
  return std::string("rheosim ") + version() + " (source " + source_commit() + ")";
}

}  // namespace rheosim
