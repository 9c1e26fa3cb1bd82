#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rheosim {

// Reads a scenario file and applies "--set key=value" overrides in order. A scenario without
// a "name" is named after its file. A relative object.mesh.file (given in the file or by an
// override) is made absolute against the scenario file's directory, so that the document can
// be copied elsewhere (sweep points, test directories) and still find its mesh.
nlohmann::json load_scenario_document(const std::string& path,
                                      const std::vector<std::string>& overrides);

// Makes a relative object.mesh.file of `document` absolute against the directory of the file
// `relative_to` names; anything else is left as it is (the reader names what is wrong).
void resolve_scenario_paths(nlohmann::json& document, const std::string& relative_to);

}  // namespace rheosim
