#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rheosim::platform {

// A minimal Value Change Dump writer (IEEE 1364 format) that GTKWave opens. Changes may be
// added in any order; write() sorts them. Times are in picoseconds.
class VcdWriter {
 public:
  // Keeps only signals whose dotted name (scope.name) matches one of `patterns` (fnmatch
  // globs); empty keeps all. Applies to the signals declared after it.
  void keep_only(std::vector<std::string> patterns) { patterns_ = std::move(patterns); }
  // Declares a signal of `width` bits in `scope` (dotted: nested scopes); returns its handle, or
  // -1 for a signal the filter leaves out (whose changes are then ignored).
  int add_signal(const std::string& scope, const std::string& name, unsigned width);
  void change(std::uint64_t time_ps, int signal, std::uint64_t value);
  // The dotted names of the signals declared, kept or not.
  const std::vector<std::string>& declared() const { return declared_; }
  // Throws std::runtime_error if the file cannot be written.
  void write(const std::string& path) const;

 private:
  struct Signal {
    std::string scope, name, id;
    unsigned width;
  };
  struct Change {
    std::uint64_t time_ps;
    std::uint64_t order;  // insertion order, so later changes at one time win
    int signal;
    std::uint64_t value;
  };
  std::vector<Signal> signals_;
  std::vector<Change> changes_;
  std::vector<std::string> patterns_, declared_;
};

}  // namespace rheosim::platform
