#pragma once

#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sw/model/vec3.hpp"
#include "sw/util/format.hpp"

namespace rheosim {

// A configuration value that is missing, mistyped, out of range or unknown. The message
// always starts with the dotted path of the culprit, e.g. "time.dt_s: must be > 0, got -1".
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The effective configuration of a run: every parameter a reader asked for (ConfigObject's
// getters, while a ConfigRecording is alive on the thread), with the value it took, its default
// (null: none, the key must be given or is derived) and where the value came from: "default",
// "scenario" (the file), "--set" (an override of the key or of an object holding it) or
// "derived" (computed from others where the scenario leaves it unset).
// Values inside arrays (loads, explicit points and elements) are the scenario's content, not
// parameters, and are not recorded.
struct ConfigEntry {
  std::string key;
  nlohmann::json value, default_value;
  std::string source;
};

class ConfigRecord {
 public:
  // `override_keys`: the dotted keys of the --set overrides applied to the document.
  explicit ConfigRecord(std::vector<std::string> override_keys = {})
      : override_keys_(std::move(override_keys)) {}
  // `given`: the key is in the document.
  void note(const std::string& key, nlohmann::json value, nlohmann::json default_value, bool given);
  // A parameter whose effective value is derived after reading when unset (a tolerance from the
  // number format): its value, source "derived"; a value given is kept.
  void set_derived(const std::string& key, nlohmann::json value);
  const std::vector<ConfigEntry>& entries() const { return entries_; }
  // {"key": {"value": ..., "default": ..., "source": ...}, ...} in reading order.
  nlohmann::json to_json() const;
  // The entries whose key starts with one of `prefixes` ("accelerator." or "partition").
  ConfigRecord only(const std::vector<std::string>& prefixes) const;

 private:
  std::vector<std::string> override_keys_;
  std::vector<ConfigEntry> entries_;
  std::map<std::string, std::size_t> index_;
};

// Records the getters' values of this thread into `record` while alive.
class ConfigRecording {
 public:
  explicit ConfigRecording(ConfigRecord& record);
  ~ConfigRecording();
  ConfigRecording(const ConfigRecording&) = delete;
  ConfigRecording& operator=(const ConfigRecording&) = delete;

 private:
  ConfigRecord* previous_;
};

// A strict view of one JSON object of a configuration. Every getter checks the type and
// records the key as known; finish() then rejects every key nobody asked for, with a
// suggestion for likely typos. Defaults live at the call site, next to their meaning.
class ConfigObject {
 public:
  ConfigObject(const nlohmann::json& json, std::string path);

  const std::string& path() const { return path_; }
  std::string key_path(const std::string& key) const;
  bool has(const std::string& key) const;

  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  std::int64_t integer(const std::string& key) const;
  std::int64_t integer(const std::string& key, std::int64_t fallback) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  // A string that must be one of `options`.
  std::string choice(const std::string& key, std::initializer_list<const char*> options,
                     const std::string& fallback) const;
  Vec3 vec3(const std::string& key) const;
  Vec3 vec3(const std::string& key, const Vec3& fallback) const;
  std::vector<double> numbers(const std::string& key) const;
  // An array of strings, or `fallback` when the key is absent.
  std::vector<std::string> strings(const std::string& key,
                                   const std::vector<std::string>& fallback) const;

  ConfigObject object(const std::string& key) const;
  std::optional<ConfigObject> optional_object(const std::string& key) const;
  std::vector<ConfigObject> objects(const std::string& key) const;  // an array of objects
  // The raw value (marked as known), for values of more than one shape.
  const nlohmann::json& value(const std::string& key) const;

  // Throws ConfigError for the first key that no getter asked for.
  void finish() const;

  // Helpers for checks that callers make on values they have read.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  double positive(const std::string& key) const;
  double positive(const std::string& key, double fallback) const;
  double non_negative(const std::string& key, double fallback) const;

 private:
  const nlohmann::json& required(const std::string& key) const;
  // Records the value a getter returns for `key` in the thread's ConfigRecord, if any.
  void note(const std::string& key, const nlohmann::json& value,
            const nlohmann::json& default_value) const;
  double to_number(const nlohmann::json& v, const std::string& key) const;

  const nlohmann::json* json_;
  std::string path_;
  mutable std::set<std::string> known_;
};

// " (did you mean 'k'?)" naming the one of `known` closest to `word`, when it is close enough
// to be a typo of it; else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& known);

// Renders a JSON value briefly for error messages.
std::string describe_json(const nlohmann::json& v);

// A user's text as it may appear in a message: at most `shown` characters, control characters
// shown as '?', and the size said when cut ("abc... (200000 bytes)").
std::string summarize_text(const std::string& text, std::size_t shown = 60);

// Limits on what a configuration file may hold, so that hostile or careless input is refused
// within moments instead of exhausting the stack, memory or time (docs/scenarios.md).
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{64} << 20;  // 64 MiB
#ifndef RHEOSIM_MAX_JSON_DEPTH
#define RHEOSIM_MAX_JSON_DEPTH 64
#endif
// Arrays and objects nested deeper than this are refused (0: no limit, for the fuzz harness's
// demonstration that the limit is what stops the recursive crash).
inline constexpr int kMaxJsonDepth = RHEOSIM_MAX_JSON_DEPTH;

// Parses JSON text from `source` (a file name, or "--set 'key=...'" for a value); errors name
// the source and the line and column of a syntax error, of the first level too deep, or of
// both places of a key given twice in one object (which the parser would let the last win).
nlohmann::json parse_json_text(const std::string& text, const std::string& source);

// Reads and parses a JSON file; errors name the file and the line and column of a syntax error.
// Directories, FIFOs, devices and files over kMaxConfigFileBytes are refused before reading.
nlohmann::json read_json_file(const std::string& file);

// A file of the program's own (a report, a record of a finished run, a base it wrote) that
// someone may have damaged or replaced: read as read_json_file does, and null when it is
// missing or fails any check.
nlohmann::json read_json_file_or_null(const std::string& file);

// Reads a whole regular file of at most `max_bytes`, with the same refusals; throws
// ConfigError naming the file.
std::string read_config_text(const std::string& file, std::size_t max_bytes = kMaxConfigFileBytes);

}  // namespace rheosim
