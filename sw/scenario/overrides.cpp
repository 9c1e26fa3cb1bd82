#include "sw/scenario/overrides.hpp"

#include <cctype>

#include "sw/scenario/config_object.hpp"

namespace rheosim {

namespace {

bool is_index(const std::string& part) {
  if (part.empty() || part.size() > 9) return false;
  for (char c : part)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

}  // namespace

void apply_override(nlohmann::json& document, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set '" + summarize_text(assignment) + "': expected dotted.key=value");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  // Messages quote the key and a summary of the value: a value may be huge.
  const std::string quoted = "--set '" + summarize_text(key) + "=" + summarize_text(text) + "'";

  nlohmann::json value = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded())
    value = text;
  else if (value.is_structured())
    value = parse_json_text(text, quoted);  // refuses nesting beyond the depth limit

  nlohmann::json* node = &document;
  std::string walked;
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = key.find('.', begin);
    const std::string part =
        key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    if (part.empty()) throw ConfigError(quoted + ": empty key component");
    const std::string parent = walked.empty() ? std::string("the scenario") : "'" + walked + "'";
    walked += (walked.empty() ? "" : ".") + part;
    nlohmann::json* child = nullptr;
    if (node->is_array()) {
      if (!is_index(part))
        throw ConfigError(quoted + ": '" + walked + "' is an array; use an index");
      const std::size_t index = std::stoul(part);
      if (index >= node->size())
        throw ConfigError(quoted + ": index " + part + " is past the end of " + parent + " (" +
                          std::to_string(node->size()) + " entries)");
      child = &(*node)[index];
    } else {
      if (node->is_null()) *node = nlohmann::json::object();
      if (!node->is_object())
        throw ConfigError(quoted + ": cannot set '" + part + "' inside " + parent + ", which is " +
                          describe_json(*node));
      child = &(*node)[part];
    }
    if (dot == std::string::npos) {
      *child = value;
      return;
    }
    node = child;
    begin = dot + 1;
  }
}

}  // namespace rheosim
