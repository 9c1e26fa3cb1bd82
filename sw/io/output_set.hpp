#pragma once

#include <string>
#include <vector>

namespace rheosim {

// The files of one run in an output directory, which appear there as a set: a run writes them
// into a staging folder of its own inside the directory (DIR/.rheosim-staging-HOST-PID-N/,
// the same file system, so that moving is a rename), and publish() moves them in. It first
// removes every file of the set an earlier run left in DIR (the marker, the file whose presence
// says that a set is complete, first), then moves the new files in (the marker last). So DIR
// never holds an earlier run's files beside new ones, a reader who finds the marker finds the
// rest, and a process killed part way leaves a set without a marker. Files of DIR that are not
// members (a sweep's log.txt beside a point's outputs) are left alone.
//
// A set destroyed without publish() removes its staging folder and leaves DIR as it was. A
// staging folder of a process that no longer runs on this host is removed by the next set made
// in the same directory.
class OutputSet {
 public:
  // `members`: the set's files, relative to `dir`; a '*' in the last part of a name matches
  // any characters ("frames/frame_*.vtk"). `marker`: the member that completes the set (e.g.
  // "report.json"), or "" for none. Creates `dir` and the staging folder; throws
  // std::runtime_error naming `dir` when it cannot.
  OutputSet(std::string dir, std::vector<std::string> members, std::string marker);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // The check before a run of what publish() will replace in `dir`: each member there must be a
  // regular file, missing, or a symbolic link to one of those (links are followed, as for any
  // output), and the folders of members must be folders. Throws OutputPathError naming the
  // member otherwise (a directory, a FIFO or a device where a member goes is never replaced).
  static void check(const std::string& dir, const std::vector<std::string>& members);

  const std::string& dir() const { return dir_; }
  const std::string& staging() const { return staging_; }
  // Where `member` is written now: in the staging folder (its folder created).
  std::string path(const std::string& member) const;
  bool staged(const std::string& member) const;
  // Members without a '*' that are not staged (the files a complete set would have more).
  std::vector<std::string> missing() const;
  // `message` with the staging folder's path replaced by the output directory's: what a writer
  // said of a staged file, in the names the user knows.
  std::string in_final_terms(std::string message) const;

  // Moves the set into the directory as described above. Throws std::runtime_error naming the
  // file that could not be removed or moved.
  void publish();
  // Removes the staging folder; the directory stays as it was.
  void discard();

 private:
  std::string dir_, staging_, marker_;
  std::vector<std::string> members_;
  bool done_ = false;
};

}  // namespace rheosim
