#pragma once

#include <string>

namespace rheosim {

// The program's version (CMake's project version) and the source commit it was built from
// ("unknown" outside a git checkout; "-modified" appended when tracked files differed from it).
const char* version();
const char* source_commit();

// "rheosim VERSION (source COMMIT)", for --version.
std::string version_text();

}  // namespace rheosim
