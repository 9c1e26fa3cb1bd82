#include "sw/scenario/config_object.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>

#include "sw/io/input_file.hpp"

namespace rheosim {

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

const char* type_name(const nlohmann::json& v) {
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

// Line and column (from 1) of byte `at` of `text`.
std::string position_of(const std::string& text, std::size_t at) {
  const auto line =
      1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  const auto line_start = text.rfind('\n', at);
  const auto column = at - (line_start == std::string::npos ? 0 : line_start + 1) + 1;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// The offset of the first '[' or '{' nested deeper than `limit` (outside strings), or npos.
// The parser itself is iterative, but dumping, comparing and copying a value recurse: a file
// of 70,000 '[' would overflow the stack long after it was read.
std::size_t too_deep_at(const std::string& text, int limit) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::string::npos;
}

// A key given twice in one object: the dotted path of the object ("" at the top), the key, and
// the offsets of both.
struct RepeatedKey {
  std::string object, key;
  std::size_t first = 0, second = 0;
};

// The first key that appears twice in one object of `text`, which must be valid JSON (the
// parser has read it). One pass with a stack of the objects and arrays open.
std::optional<RepeatedKey> first_repeated_key(const std::string& text) {
  struct Open {
    bool object;
    std::string path;
    std::map<std::string, std::size_t> keys;  // key -> offset
    bool expect_key;
    std::string key;  // the member being read
    std::size_t index = 0;
  };
  std::vector<Open> open;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      std::size_t end = i + 1;
      while (end < text.size() && text[end] != '"')
        end += text[end] == '\\' ? 2 : 1;
      if (!open.empty() && open.back().object && open.back().expect_key) {
        Open& o = open.back();
        const std::string raw = text.substr(i, end - i + 1);
        std::string key = raw.substr(1, raw.size() - 2);
        // An escaped key is compared as the parser reads it. The text has been parsed whole,
        // so this cannot fail; were the scan ever out of step, the key stays as written
        // rather than ending the program.
        if (raw.find('\\') != std::string::npos) {
          const nlohmann::json decoded = nlohmann::json::parse(raw, nullptr, false);
          if (decoded.is_string()) key = decoded.get<std::string>();
        }
        const auto [at, added] = o.keys.emplace(key, i);
        if (!added) return RepeatedKey{o.path, key, at->second, i};
        o.key = key;
        o.expect_key = false;
      }
      i = end;
    } else if (c == '{' || c == '[') {
      std::string path;
      if (!open.empty()) {
        const Open& parent = open.back();
        path = parent.object ? (parent.path.empty() ? parent.key : parent.path + "." + parent.key)
                             : parent.path + "[" + std::to_string(parent.index) + "]";
      }
      open.push_back({c == '{', path, {}, c == '{', "", 0});
    } else if (c == '}' || c == ']') {
      if (!open.empty()) open.pop_back();
    } else if (c == ',' && !open.empty()) {
      if (open.back().object)
        open.back().expect_key = true;
      else
        ++open.back().index;
    }
  }
  return std::nullopt;
}

// A parser's message may quote the token it choked on, which may be huge.
std::string summarize_long(const std::string& message) {
  if (message.size() <= 300) return message;
  return message.substr(0, 200) + "... (" + std::to_string(message.size()) + " bytes)";
}

}  // namespace

namespace {

thread_local ConfigRecord* t_record = nullptr;

}  // namespace

void ConfigRecord::note(const std::string& key, nlohmann::json value, nlohmann::json default_value,
                        bool given) {
  std::string source = "default";
  if (given) {
    source = "scenario";
    for (const std::string& k : override_keys_)
      if (key == k ||
          (key.size() > k.size() && key.compare(0, k.size(), k) == 0 && key[k.size()] == '.'))
        source = "--set";
  }
  const auto [at, added] = index_.emplace(key, entries_.size());
  if (added) {
    entries_.push_back({key, std::move(value), std::move(default_value), std::move(source)});
    return;
  }
  ConfigEntry& e = entries_[at->second];
  e.value = std::move(value);
  e.default_value = std::move(default_value);
  e.source = std::move(source);
}

void ConfigRecord::set_derived(const std::string& key, nlohmann::json value) {
  const auto at = index_.find(key);
  if (at == index_.end()) {
    index_.emplace(key, entries_.size());
    entries_.push_back({key, std::move(value), nullptr, "derived"});
    return;
  }
  ConfigEntry& e = entries_[at->second];
  if (e.source != "default") return;
  e.value = std::move(value);
  e.source = "derived";
}

nlohmann::json ConfigRecord::to_json() const {
  nlohmann::json out = nlohmann::json::object();
  for (const ConfigEntry& e : entries_)
    out[e.key] = {{"value", e.value}, {"default", e.default_value}, {"source", e.source}};
  return out;
}

ConfigRecord ConfigRecord::only(const std::vector<std::string>& prefixes) const {
  ConfigRecord kept(override_keys_);
  for (const ConfigEntry& e : entries_)
    for (const std::string& p : prefixes)
      if (e.key.compare(0, p.size(), p) == 0) {
        kept.index_.emplace(e.key, kept.entries_.size());
        kept.entries_.push_back(e);
        break;
      }
  return kept;
}

ConfigRecording::ConfigRecording(ConfigRecord& record) : previous_(t_record) {
  t_record = &record;
}

ConfigRecording::~ConfigRecording() {
  t_record = previous_;
}

void ConfigObject::note(const std::string& key, const nlohmann::json& value,
                        const nlohmann::json& default_value) const {
  if (!t_record || path_.find('[') != std::string::npos) return;
  t_record->note(key_path(key), value, default_value, has(key));
}

std::string summarize_text(const std::string& text, std::size_t shown) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < shown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    out += c < 0x20 || c == 0x7f ? '?' : text[i];
  }
  if (text.size() > shown) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

std::string describe_json(const nlohmann::json& v) {
  // A string that came in as raw bytes (an override that is not JSON) need not be UTF-8; it
  // is shown with replacement characters rather than thrown over (found by the fuzzer).
  std::string text = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return std::string(type_name(v)) + " (" + text + ")";
}

ConfigObject::ConfigObject(const nlohmann::json& json, std::string path)
    : json_(&json), path_(std::move(path)) {
  if (!json.is_object()) {
    throw ConfigError((path_.empty() ? std::string("the scenario") : path_) +
                      ": expected an object, got " + describe_json(json));
  }
}

std::string ConfigObject::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool ConfigObject::has(const std::string& key) const {
  return json_->contains(key);
}

void ConfigObject::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(key_path(key) + ": " + message);
}

const nlohmann::json& ConfigObject::required(const std::string& key) const {
  known_.insert(key);
  auto it = json_->find(key);
  if (it == json_->end()) fail(key, "missing (required)");
  return *it;
}

const nlohmann::json& ConfigObject::value(const std::string& key) const {
  return required(key);
}

double ConfigObject::to_number(const nlohmann::json& v, const std::string& key) const {
  if (!v.is_number()) fail(key, "expected a number, got " + describe_json(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(key, "must be finite, got " + format_double(d));
  return d;
}

double ConfigObject::number(const std::string& key) const {
  const double v = to_number(required(key), key);
  note(key, v, nullptr);
  return v;
}

double ConfigObject::number(const std::string& key, double fallback) const {
  known_.insert(key);
  const double v = has(key) ? number(key) : fallback;
  note(key, v, fallback);
  return v;
}

std::int64_t ConfigObject::integer(const std::string& key) const {
  const nlohmann::json& v = required(key);
  std::int64_t n = 0;
  if (v.is_number_integer()) {
    n = v.get<std::int64_t>();
  } else {
    // 1e3 is a fine way to write an integer; 2.5 is not.
    const double d = to_number(v, key);
    if (d != std::floor(d) || std::abs(d) > 9e15)
      fail(key, "expected an integer, got " + describe_json(v));
    n = static_cast<std::int64_t>(d);
  }
  note(key, n, nullptr);
  return n;
}

std::int64_t ConfigObject::integer(const std::string& key, std::int64_t fallback) const {
  known_.insert(key);
  const std::int64_t n = has(key) ? integer(key) : fallback;
  note(key, n, fallback);
  return n;
}

bool ConfigObject::boolean(const std::string& key, bool fallback) const {
  known_.insert(key);
  bool b = fallback;
  if (has(key)) {
    const nlohmann::json& v = json_->at(key);
    if (!v.is_boolean()) fail(key, "expected true or false, got " + describe_json(v));
    b = v.get<bool>();
  }
  note(key, b, fallback);
  return b;
}

std::string ConfigObject::string(const std::string& key) const {
  const nlohmann::json& v = required(key);
  if (!v.is_string()) fail(key, "expected a string, got " + describe_json(v));
  note(key, v, nullptr);
  return v.get<std::string>();
}

std::string ConfigObject::string(const std::string& key, const std::string& fallback) const {
  known_.insert(key);
  std::string s = has(key) ? string(key) : fallback;
  note(key, s, fallback);
  return s;
}

std::string ConfigObject::choice(const std::string& key, std::initializer_list<const char*> options,
                                 const std::string& fallback) const {
  const std::string s = string(key, fallback);
  for (const char* o : options)
    if (s == o) return s;
  std::string list;
  for (const char* o : options)
    list += std::string(list.empty() ? "" : ", ") + "'" + o + "'";
  fail(key, "'" + summarize_text(s) + "' is not one of " + list);
}

Vec3 ConfigObject::vec3(const std::string& key) const {
  const nlohmann::json& v = required(key);
  if (!v.is_array() || v.size() != 3)
    fail(key, "expected an array of 3 numbers, got " + describe_json(v));
  Vec3 out;
  for (int i = 0; i < 3; ++i)
    out[i] = to_number(v[i], key + "[" + std::to_string(i) + "]");
  note(key, {out.x(), out.y(), out.z()}, nullptr);
  return out;
}

Vec3 ConfigObject::vec3(const std::string& key, const Vec3& fallback) const {
  known_.insert(key);
  const Vec3 v = has(key) ? vec3(key) : fallback;
  note(key, {v.x(), v.y(), v.z()}, {fallback.x(), fallback.y(), fallback.z()});
  return v;
}

std::vector<double> ConfigObject::numbers(const std::string& key) const {
  const nlohmann::json& v = required(key);
  if (!v.is_array()) fail(key, "expected an array of numbers, got " + describe_json(v));
  std::vector<double> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    out.push_back(to_number(v[i], key + "[" + std::to_string(i) + "]"));
  return out;
}

std::vector<std::string> ConfigObject::strings(const std::string& key,
                                               const std::vector<std::string>& fallback) const {
  known_.insert(key);
  std::vector<std::string> out = fallback;
  if (has(key)) {
    const nlohmann::json& v = json_->at(key);
    if (!v.is_array()) fail(key, "expected an array of strings, got " + describe_json(v));
    out.clear();
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string())
        fail(key + "[" + std::to_string(i) + "]", "expected a string, got " + describe_json(v[i]));
      out.push_back(v[i].get<std::string>());
    }
  }
  note(key, out, fallback);
  return out;
}

ConfigObject ConfigObject::object(const std::string& key) const {
  const nlohmann::json& v = required(key);
  if (!v.is_object()) fail(key, "expected an object, got " + describe_json(v));
  return ConfigObject(v, key_path(key));
}

std::optional<ConfigObject> ConfigObject::optional_object(const std::string& key) const {
  known_.insert(key);
  if (!has(key)) return std::nullopt;
  return object(key);
}

std::vector<ConfigObject> ConfigObject::objects(const std::string& key) const {
  const nlohmann::json& v = required(key);
  if (!v.is_array()) fail(key, "expected an array of objects, got " + describe_json(v));
  std::vector<ConfigObject> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string item = key_path(key) + "[" + std::to_string(i) + "]";
    if (!v[i].is_object())
      throw ConfigError(item + ": expected an object, got " + describe_json(v[i]));
    out.emplace_back(v[i], item);
  }
  return out;
}

void ConfigObject::finish() const {
  for (auto it = json_->begin(); it != json_->end(); ++it) {
    if (known_.count(it.key())) continue;
    throw ConfigError(
        key_path(summarize_text(it.key())) + ": unknown key" +
        did_you_mean(it.key(), std::vector<std::string>(known_.begin(), known_.end())));
  }
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const std::string& k : known) {
    const std::size_t d = edit_distance(word, k);
    if (d < best_distance) best_distance = d, best = k;
  }
  if (!best.empty() && best_distance <= std::max<std::size_t>(2, best.size() / 3))
    return " (did you mean '" + best + "'?)";
  return "";
}

double ConfigObject::positive(const std::string& key) const {
  const double v = number(key);
  if (!(v > 0.0)) fail(key, "must be > 0, got " + format_double(v));
  return v;
}

double ConfigObject::positive(const std::string& key, double fallback) const {
  known_.insert(key);
  const double v = has(key) ? positive(key) : fallback;
  note(key, v, fallback);
  return v;
}

double ConfigObject::non_negative(const std::string& key, double fallback) const {
  const double v = number(key, fallback);
  if (!(v >= 0.0)) fail(key, "must be >= 0, got " + format_double(v));
  return v;
}

std::string read_config_text(const std::string& file, std::size_t max_bytes) {
  try {
    return read_input_file(file, max_bytes);
  } catch (const InputFileError& e) {
    using Problem = InputFileError::Problem;
    const std::string limit = byte_size_text(max_bytes);
    switch (e.problem) {
      case Problem::directory:
        throw ConfigError("'" + file + "' is a directory, not a JSON file");
      case Problem::not_regular:
        throw ConfigError("'" + file +
                          "' is not a regular file (a FIFO, device or socket); give a JSON file");
      case Problem::too_large:
        throw ConfigError("'" + file + "' is " + std::to_string(e.size) +
                          " bytes, more than a configuration file may hold (" + limit + ")");
      default:
        throw ConfigError("cannot read '" + file + "': " + e.reason());
    }
  }
}

nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  // The parser takes a NUL byte for the end of its input and would accept a file cut short
  // there, silently dropping what follows (and the repeated-key scan would then read text the
  // parser never checked). JSON text has no NUL outside an escape, so it is refused here.
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos)
    throw ConfigError(source + " is not valid JSON: " + position_of(text, nul) +
                      ": a NUL byte (JSON text has none; inside a string write \\u0000)");
  if (kMaxJsonDepth > 0) {
    const std::size_t at = too_deep_at(text, kMaxJsonDepth);
    if (at != std::string::npos)
      throw ConfigError(source + " is not accepted: " + position_of(text, at) +
                        ": arrays and objects nested deeper than " + std::to_string(kMaxJsonDepth) +
                        " levels");
  }
  nlohmann::json value;
  try {
    value = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what =
        e.what();  // "[json.exception.parse_error.101] parse error at line L, column C: ..."
    const auto tag = what.find("] ");
    if (tag != std::string::npos) what = what.substr(tag + 2);
    throw ConfigError(source + " is not valid JSON: " + summarize_long(what));
  } catch (const nlohmann::json::exception& e) {
    // A number too large for a double carries no position: find its text to give one.
    std::string what = e.what();
    const auto tag = what.find("] ");
    if (tag != std::string::npos) what = what.substr(tag + 2);
    std::string where;
    const auto q1 = what.find('\''), q2 = what.rfind('\'');
    if (q1 != std::string::npos && q2 > q1) {
      const auto at = text.find(what.substr(q1 + 1, q2 - q1 - 1));
      if (at != std::string::npos) where = position_of(text, at) + ": ";
    }
    throw ConfigError(source + " is not valid JSON: " + where + summarize_long(what));
  }
  // The parser keeps the last of a repeated key; the user meant one of them, we cannot know
  // which.
  if (const std::optional<RepeatedKey> twice = first_repeated_key(text))
    throw ConfigError(
        source + " is not accepted: key \"" + summarize_text(twice->key) + "\" appears twice in " +
        (twice->object.empty() ? std::string("the top-level object")
                               : "'" + summarize_text(twice->object, 200) + "'") +
        ": at " + position_of(text, twice->first) + " and at " + position_of(text, twice->second));
  return value;
}

nlohmann::json read_json_file_or_null(const std::string& file) {
  try {
    return read_json_file(file);
  } catch (const ConfigError&) {
    return nullptr;
  }
}

nlohmann::json read_json_file(const std::string& file) {
  return parse_json_text(read_config_text(file), "'" + file + "'");
}

}  // namespace rheosim
