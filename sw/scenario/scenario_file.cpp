#include "sw/scenario/scenario_file.hpp"

#include <filesystem>

#include "sw/scenario/config_object.hpp"
#include "sw/scenario/overrides.hpp"

namespace rheosim {

nlohmann::json load_scenario_document(const std::string& path,
                                      const std::vector<std::string>& overrides) {
  nlohmann::json document = read_json_file(path);
  if (!document.is_object())
    throw ConfigError("'" + path + "': a scenario must be a JSON object, got " +
                      describe_json(document));
  for (const std::string& assignment : overrides)
    apply_override(document, assignment);
  if (!document.contains("name")) document["name"] = std::filesystem::path(path).stem().string();
  resolve_scenario_paths(document, path);
  return document;
}

void resolve_scenario_paths(nlohmann::json& document, const std::string& relative_to) {
  if (!document.is_object()) return;
  const auto object = document.find("object");
  if (object == document.end() || !object->is_object()) return;
  const auto mesh = object->find("mesh");
  if (mesh == object->end() || !mesh->is_object()) return;
  const auto file = mesh->find("file");
  if (file == mesh->end() || !file->is_string()) return;
  const std::filesystem::path given = file->get<std::string>();
  if (given.empty() || given.is_absolute()) return;
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::path(relative_to).parent_path();
  const std::filesystem::path absolute = std::filesystem::absolute(dir / given, ec);
  if (!ec) *file = absolute.lexically_normal().string();
}

}  // namespace rheosim
