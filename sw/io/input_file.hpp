#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rheosim {

// Why a file the program was given cannot be read. Each reader words its own message from
// problem and reason() (what() is a plain "'FILE': reason").
struct InputFileError : std::runtime_error {
  enum class Problem { cannot_open, directory, not_regular, too_large, cannot_read };
  InputFileError(const std::string& path, Problem problem, int error, std::uint64_t size,
                 std::uint64_t max_bytes);
  // "No such file or directory", "it is a directory", "it is not a regular file (a FIFO,
  // device or socket)", "it is 70000000 bytes, more than 64 MiB".
  std::string reason() const;

  std::string path;
  Problem problem;
  int error = 0;           // errno, for cannot_open and cannot_read
  std::uint64_t size = 0;  // for too_large: the bytes found
  std::uint64_t max_bytes = 0;
};

// Caps on what a file may hold (docs/scenarios.md, "Limits on input").
inline constexpr std::size_t kMaxDataFileBytes = std::size_t{1} << 30;  // CSV curves, meshes

// "64 MiB", "1 GiB".
std::string byte_size_text(std::uint64_t bytes);

// The one way the program reads a file it is given (scenarios, sweeps, suites, baselines, cost
// tables, CSV curves, meshes, and its own files in an output directory that someone else may
// have touched): opened without blocking (a FIFO would wait for a writer), refused unless it
// is a regular file (a device such as /dev/zero never ends) of at most max_bytes, then read
// whole, the cap held while reading too (a file may grow). Throws InputFileError.
std::string read_input_file(const std::string& path, std::uint64_t max_bytes);

}  // namespace rheosim
