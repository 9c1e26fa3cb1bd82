#pragma once
// A Value Change Dump read back for tests: every signal under its dotted hierarchical name
// (nested $scope sections joined with '.', SystemC's outer "SystemC" scope dropped), with its
// changes in file order (time in the file's units, value). Initial values ($dumpvars) are
// changes at time 0.

#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace rheosim::testing {

using VcdChanges = std::vector<std::pair<std::uint64_t, std::uint64_t>>;
using VcdSignals = std::map<std::string, VcdChanges>;

inline VcdSignals read_vcd(const std::string& path) {
  std::ifstream in(path);
  std::map<std::string, std::string> names;  // id -> dotted name
  VcdSignals signals;
  std::vector<std::string> scopes;
  std::string line;
  std::uint64_t now = 0;
  auto scope_name = [&] {
    std::string s;
    for (const std::string& part : scopes) {
      if (s.empty() && part == "SystemC") continue;
      s += (s.empty() ? "" : ".") + part;
    }
    return s;
  };
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string first;
    words >> first;
    if (first == "$scope") {
      std::string kind, name;
      words >> kind >> name;
      scopes.push_back(name);
    } else if (first == "$upscope") {
      if (!scopes.empty()) scopes.pop_back();
    } else if (first == "$var") {
      std::string type, width, id, name;
      words >> type >> width >> id >> name;
      const std::string scope = scope_name();
      names[id] = scope.empty() ? name : scope + "." + name;
    } else if (!first.empty() && first[0] == '#') {
      now = std::stoull(first.substr(1));
    } else if (!first.empty() && first[0] == 'b') {
      std::string id;
      words >> id;
      signals[names.at(id)].emplace_back(now, std::stoull(first.substr(1), nullptr, 2));
    } else if (!first.empty() && (first[0] == '0' || first[0] == '1') &&
               names.count(first.substr(1))) {
      signals[names.at(first.substr(1))].emplace_back(now, first[0] == '1' ? 1 : 0);
    }
  }
  return signals;
}

// The value a signal holds at time t (the last change at or before t; 0 before any).
inline std::uint64_t vcd_value_at(const VcdChanges& changes, std::uint64_t t) {
  std::uint64_t value = 0;
  for (const auto& [time, v] : changes) {
    if (time > t) break;
    value = v;
  }
  return value;
}

// The integral of a signal's value over [from, to), in time units: for a 1-bit signal, the
// time it is high; for a count held a cycle at a time, the sum of counts times a period.
inline std::uint64_t vcd_integral(const VcdChanges& changes, std::uint64_t from, std::uint64_t to) {
  std::uint64_t total = 0, value = 0, since = from;
  for (const auto& [time, v] : changes) {
    if (time >= to) break;
    if (time > since) total += value * (time - since), since = time;
    value = v;
  }
  if (to > since) total += value * (to - since);
  return total;
}

// Time points in [from, to) at which a 1-bit signal goes from 0 to 1.
inline std::vector<std::uint64_t> vcd_rises(const VcdChanges& changes, std::uint64_t from = 0,
                                            std::uint64_t to = UINT64_MAX) {
  std::vector<std::uint64_t> rises;
  std::uint64_t value = 0;
  for (const auto& [time, v] : changes) {
    if (v != 0 && value == 0 && time >= from && time < to) rises.push_back(time);
    value = v;
  }
  return rises;
}

}  // namespace rheosim::testing
