#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace rheosim {

// The rule by which the program writes every single-file output: --vcd, --junit, --emit-jobs
// and each file of an output directory (docs/scenarios.md, "Outputs"):
//   - a regular file or a missing path is written to a temporary file beside it and renamed
//     over it when complete: a reader never sees half a file, and a failed write leaves the
//     earlier file as it was;
//   - a symbolic link is followed (to a missing target too, which is then created) and the
//     rule applied to what it names; the link itself stays;
//   - a character device or a FIFO (/dev/stdout, /dev/null, a pipe to a viewer) is written
//     through: opened and written, never replaced by a file;
//   - a directory, a block device or a socket is refused.
struct OutputTarget {
  enum class Mode { replace, write_through };
  std::string target;  // what is renamed over or written: symbolic links followed
  Mode mode = Mode::replace;
};

// An output path the rule refuses, or one that cannot be written at all.
struct OutputPathError : std::runtime_error {
  OutputPathError(const std::string& path, const std::string& reason);
  std::string path, reason;  // what() is "'PATH': reason"
};

// Applies the rule to `path`; throws OutputPathError.
OutputTarget resolve_output_target(const std::string& path);

// The check made before a run for every output path it will write, so that a path that
// cannot be written is bad input (exit 2) before anything runs, not a lost run at the end:
// resolve_output_target, then for a file to be replaced that a file can be created in its
// folder, for a device or FIFO that it may be written. Opens nothing a reader could see (the
// reader of a FIFO would take the check's close for the end of the data). Throws
// OutputPathError.
void check_output_file(const std::string& path);

// A single-file output written in pieces by the rule above, so that a large one is never held
// whole in memory: write() appends a piece, commit() closes, checks and (for a file) renames.
// The temporary file is TARGET.tmp.PID.N beside the target. Every write, the flush and the
// close are checked; a failure (e.g. "No space left on device") throws std::runtime_error
// "cannot write 'PATH': why" and removes the temporary file. A writer destroyed before
// commit() removes its temporary file and leaves the earlier file.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::string path);
  // A new file in a folder of the writer's own that no reader takes for finished (an
  // OutputSet's staging folder): written under its name as it grows, so that it can be followed
  // there (tail -f); commit() closes it. A failure, or a writer destroyed before commit(),
  // removes it as it would a temporary file.
  struct InStagingFolder {};
  AtomicFileWriter(std::string path, InStagingFolder);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::string_view piece);
  void commit();
  bool writes_through() const { return tmp_.empty(); }

 private:
  [[noreturn]] void fail(int error);

  std::string path_, target_, tmp_;  // tmp_ empty: written through; == target_: in staging
  int fd_ = -1;
};

// The whole of `content` as one output, by the same rule.
void write_file_atomically(const std::string& path, const std::string& content);

// The file `from` (a temporary of ours) copied, in pieces, to the output `path` by the same
// rule; throws std::runtime_error naming the file that failed.
void copy_to_output(const std::string& from, const std::string& path);

}  // namespace rheosim
