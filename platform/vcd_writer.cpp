#include "platform/vcd_writer.hpp"

#include <fnmatch.h>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sw/io/text_output.hpp"

namespace rheosim::platform {

int VcdWriter::add_signal(const std::string& scope, const std::string& name, unsigned width) {
  const std::string full = scope + "." + name;
  declared_.push_back(full);
  if (!patterns_.empty() &&
      std::none_of(patterns_.begin(), patterns_.end(), [&](const std::string& p) {
        return ::fnmatch(p.c_str(), full.c_str(), 0) == 0;
      }))
    return -1;
  // Identifiers are short strings of printable characters '!'..'~'.
  std::string id;
  for (std::size_t n = signals_.size() + 1; n > 0; n /= 94)
    id += static_cast<char>('!' + n % 94);
  signals_.push_back({scope, name, id, width});
  return static_cast<int>(signals_.size() - 1);
}

void VcdWriter::change(std::uint64_t time_ps, int signal, std::uint64_t value) {
  if (signal < 0) return;
  changes_.push_back({time_ps, changes_.size(), signal, value});
}

void VcdWriter::write(const std::string& path) const {
  // Built in memory and written through a rename: a full disk leaves no cut trace behind.
  std::ostringstream out;
  out << "$date rheosim $end\n$version rheosim co-simulation trace $end\n$timescale 1ps $end\n";
  // Dotted scopes as nested $scope sections, in name order (a scope's parents before it).
  std::map<std::vector<std::string>, std::vector<const Signal*>> scopes;
  for (const Signal& s : signals_) {
    std::vector<std::string> parts;
    std::stringstream dotted(s.scope);
    for (std::string part; std::getline(dotted, part, '.');)
      parts.push_back(part);
    scopes[parts].push_back(&s);
  }
  std::vector<std::string> open;
  for (const auto& [parts, list] : scopes) {
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common])
      ++common;
    for (; open.size() > common; open.pop_back())
      out << "$upscope $end\n";
    for (; open.size() < parts.size(); open.push_back(parts[open.size()]))
      out << "$scope module " << parts[open.size()] << " $end\n";
    for (const Signal* s : list)
      out << "$var wire " << s->width << " " << s->id << " " << s->name << " $end\n";
  }
  for (; !open.empty(); open.pop_back())
    out << "$upscope $end\n";
  out << "$enddefinitions $end\n";
  std::vector<Change> sorted = changes_;
  std::sort(sorted.begin(), sorted.end(), [](const Change& a, const Change& b) {
    return a.time_ps != b.time_ps ? a.time_ps < b.time_ps : a.order < b.order;
  });
  auto emit = [&](const Signal& s, std::uint64_t value) {
    if (s.width == 1) {
      out << (value ? '1' : '0') << s.id << "\n";
      return;
    }
    out << 'b';
    bool leading = true;
    for (int bit = static_cast<int>(s.width) - 1; bit >= 0; --bit) {
      const bool one = (value >> bit) & 1u;
      if (one) leading = false;
      if (!leading || bit == 0) out << (one ? '1' : '0');
    }
    out << ' ' << s.id << "\n";
  };
  out << "#0\n$dumpvars\n";
  for (const Signal& s : signals_)
    emit(s, 0);
  out << "$end\n";
  std::uint64_t now = 0;
  for (const Change& c : sorted) {
    if (c.time_ps != now) {
      out << '#' << c.time_ps << "\n";
      now = c.time_ps;
    }
    emit(signals_[static_cast<std::size_t>(c.signal)], c.value);
  }
  write_file_atomically(path, out.str());
}

}  // namespace rheosim::platform
