// The rules every output and input goes through: a single file is renamed into place only over
// a regular file or a missing path (a link followed, a device or FIFO written through), a run's
// files are published as a set, and a file is read only when it is a regular one under a cap.

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "sw/io/csv_reader.hpp"
#include "sw/io/input_file.hpp"
#include "sw/io/output_file.hpp"
#include "sw/io/output_set.hpp"
#include "sw/scenario/config_object.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim {
namespace {

namespace fs = std::filesystem;

std::string dir_of(const std::string& name) {
  const std::string dir = testing::test_temp_dir() + "/" + name;
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void put(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::vector<std::string> names_under(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    names.push_back(e.path().lexically_relative(dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(OutputRule, ALinkIsFollowedToItsTargetExistingOrNot) {
  const std::string dir = dir_of("links");
  put(dir + "/target.txt", "old\n");
  fs::create_symlink("target.txt", dir + "/link.txt");  // relative, as users make them
  write_file_atomically(dir + "/link.txt", "new\n");
  EXPECT_TRUE(fs::is_symlink(dir + "/link.txt"));
  EXPECT_EQ(read_text(dir + "/target.txt"), "new\n");
  fs::create_symlink(dir + "/sub/created.txt", dir + "/dangling.txt");
  fs::create_directories(dir + "/sub");
  write_file_atomically(dir + "/dangling.txt", "made\n");
  EXPECT_TRUE(fs::is_symlink(dir + "/dangling.txt"));
  EXPECT_EQ(read_text(dir + "/sub/created.txt"), "made\n");
  // A chain of links, and no temporary file left beside any of them.
  fs::create_symlink("link.txt", dir + "/chain.txt");
  write_file_atomically(dir + "/chain.txt", "third\n");
  EXPECT_EQ(read_text(dir + "/target.txt"), "third\n");
  EXPECT_EQ(names_under(dir), (std::vector<std::string>{"chain.txt", "dangling.txt", "link.txt",
                                                        "sub", "sub/created.txt", "target.txt"}));
}

TEST(OutputRule, AFifoIsWrittenThroughNeverReplaced) {
  const std::string fifo = dir_of("fifo") + "/out.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_EQ(resolve_output_target(fifo).mode, OutputTarget::Mode::write_through);
  check_output_file(fifo);  // opens nothing: no reader is needed, none sees an end
  // Held open for reading and writing: the writer below never waits, and a writer that
  // replaced the FIFO instead leaves it empty rather than hanging the test.
  const int fd = ::open(fifo.c_str(), O_RDWR | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  AtomicFileWriter out(fifo);
  EXPECT_TRUE(out.writes_through());
  out.write("through ");
  out.write("the pipe\n");
  out.commit();
  char buffer[256];
  const ssize_t n = ::read(fd, buffer, sizeof buffer);
  ::close(fd);
  EXPECT_EQ(std::string(buffer, n > 0 ? static_cast<std::size_t>(n) : 0), "through the pipe\n");
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST(OutputRule, ADeviceIsWrittenThroughAndItsErrorNamed) {
  if (geteuid() != 0) GTEST_SKIP() << "making device nodes (mknod) needs root";
  const std::string dir = dir_of("devices");
  const std::string null_node = dir + "/null", full_node = dir + "/full";
  ASSERT_EQ(mknod(null_node.c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);
  ASSERT_EQ(mknod(full_node.c_str(), S_IFCHR | 0666, makedev(1, 7)), 0);
  write_file_atomically(null_node, "gone\n");
  try {
    write_file_atomically(full_node, std::string(10000, 'x'));
    ADD_FAILURE() << "a write to a full device succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write '" + full_node + "': No space left on device");
  }
  for (const std::string& node : {null_node, full_node}) {
    struct stat st {};
    ASSERT_EQ(::lstat(node.c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode)) << node << " was replaced";
  }
  EXPECT_EQ(names_under(dir), (std::vector<std::string>{"full", "null"}));
}

TEST(OutputRule, DirectoriesAndMissingFoldersAreRefusedNamingWhy) {
  const std::string dir = dir_of("refused");
  try {
    check_output_file(dir);
    ADD_FAILURE();
  } catch (const OutputPathError& e) {
    EXPECT_EQ(e.reason, "it is a directory; give a file name");
  }
  try {
    check_output_file(dir + "/no/such/folder/file.txt");
    ADD_FAILURE();
  } catch (const OutputPathError& e) {
    EXPECT_EQ(e.reason, "cannot create a file there: No such file or directory");
  }
  put(dir + "/a_file", "x");
  try {
    check_output_file(dir + "/a_file/below");
    ADD_FAILURE();
  } catch (const OutputPathError& e) {
    EXPECT_EQ(e.reason, "Not a directory");
  }
  EXPECT_EQ(names_under(dir), std::vector<std::string>{"a_file"}) << "the check leaves nothing";
}

// An earlier run's set: two of its frames, its report; beside them a file of someone else.
void earlier_run(const std::string& dir) {
  put(dir + "/report.json", "earlier report");
  put(dir + "/probe.csv", "earlier probe");
  put(dir + "/final.csv", "earlier final");
  put(dir + "/frames/frame_0.vtk", "earlier 0");
  put(dir + "/frames/frame_1.vtk", "earlier 1");
  put(dir + "/frames/notes.txt", "a user's notes");
  put(dir + "/log.txt", "a sweep's log");
}

const std::vector<std::string> kMembers = {"report.json", "probe.csv", "final.csv",
                                           "frames/frame_*.vtk"};

TEST(OutputSet, PublishingReplacesEveryMemberAndNothingElse) {
  const std::string dir = dir_of("publish");
  earlier_run(dir);
  OutputSet set(dir, kMembers, "report.json");
  put(set.path("probe.csv"), "new probe");
  put(set.path("frames/frame_0.vtk"), "new 0");
  EXPECT_EQ(read_text(dir + "/report.json"), "earlier report") << "nothing moves before publish";
  EXPECT_EQ(set.missing(), std::vector<std::string>{"final.csv"});
  put(set.path("report.json"), "new report");
  set.publish();
  EXPECT_EQ(names_under(dir),
            (std::vector<std::string>{"frames", "frames/frame_0.vtk", "frames/notes.txt", "log.txt",
                                      "probe.csv", "report.json"}))
      << "the earlier final.csv and frame_1.vtk must go, the others' files stay";
  EXPECT_EQ(read_text(dir + "/report.json"), "new report");
  EXPECT_EQ(read_text(dir + "/frames/frame_0.vtk"), "new 0");
  EXPECT_EQ(read_text(dir + "/log.txt"), "a sweep's log");
}

TEST(OutputSet, ASetNotPublishedLeavesTheDirectoryAsItWas) {
  const std::string dir = dir_of("unpublished");
  earlier_run(dir);
  const std::vector<std::string> before = names_under(dir);
  {
    OutputSet set(dir, kMembers, "report.json");
    put(set.path("report.json"), "new report");
    put(set.path("frames/frame_5.vtk"), "new 5");
  }
  EXPECT_EQ(names_under(dir), before);
  EXPECT_EQ(read_text(dir + "/report.json"), "earlier report");
}

TEST(OutputSet, AMemberLinkIsFollowedAndADeviceOrFolderRefusedUpFront) {
  const std::string dir = dir_of("members");
  put(dir + "/elsewhere/report.json", "earlier report");
  fs::create_symlink(dir + "/elsewhere/report.json", dir + "/report.json");
  OutputSet::check(dir, kMembers);
  {
    OutputSet set(dir, kMembers, "report.json");
    put(set.path("report.json"), "new report");
    set.publish();
  }
  EXPECT_TRUE(fs::is_symlink(dir + "/report.json"));
  EXPECT_EQ(read_text(dir + "/elsewhere/report.json"), "new report");
  ASSERT_EQ(mkfifo((dir + "/probe.csv").c_str(), 0644), 0);
  EXPECT_THROW(OutputSet::check(dir, kMembers), OutputPathError);
  fs::remove(dir + "/probe.csv");
  fs::create_directories(dir + "/final.csv");
  EXPECT_THROW(OutputSet::check(dir, kMembers), OutputPathError);
  fs::remove(dir + "/final.csv");
  put(dir + "/frames", "a file where the frames' folder goes");
  EXPECT_THROW(OutputSet::check(dir, kMembers), OutputPathError);
}

TEST(OutputSet, TheStagingOfAProcessThatEndedIsRemovedAndALiveOnesKept) {
  const std::string dir = dir_of("stale");
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);  // a pid that no longer runs
  const std::string ended =
      std::string(".rheosim-staging-") + host + "-" + std::to_string(child) + "-0";
  const std::string alive =
      std::string(".rheosim-staging-") + host + "-" + std::to_string(getppid()) + "-0";
  put(dir + "/" + ended + "/probe.csv.tmp.1.0", "cut");
  put(dir + "/" + alive + "/probe.csv.tmp.1.0", "being written");
  { OutputSet set(dir, kMembers, "report.json"); }
  EXPECT_FALSE(fs::exists(dir + "/" + ended));
  EXPECT_TRUE(fs::exists(dir + "/" + alive)) << "another run's staging, still running";
}

TEST(InputFile, OnlyARegularFileUnderItsCapIsRead) {
  alarm(20);  // a reader that waits on the FIFO ends the test instead of hanging it
  const std::string dir = dir_of("inputs");
  const std::string fifo = dir + "/in.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  put(dir + "/ten.txt", "0123456789");
  EXPECT_EQ(read_input_file(dir + "/ten.txt", 10), "0123456789");
  const std::vector<std::pair<std::string, std::string>> refused = {
      {fifo, "it is not a regular file (a FIFO, device or socket)"},
      {"/dev/zero", "it is not a regular file (a FIFO, device or socket)"},
      {dir, "it is a directory"},
      {dir + "/ten.txt", "it is 10 bytes, more than 9 bytes"},
      {dir + "/none.txt", "No such file or directory"}};
  for (const auto& [path, why] : refused) {
    try {
      read_input_file(path, path == dir + "/ten.txt" ? 9 : 1 << 20);
      ADD_FAILURE() << path << " was read";
    } catch (const InputFileError& e) {
      EXPECT_EQ(e.reason(), why) << path;
      EXPECT_EQ(std::string(e.what()), "'" + path + "': " + why);
    }
  }
}

TEST(CsvText, AByteOrderMarkIsNotPartOfTheFirstCell) {
  const auto records = parse_csv("\xEF\xBB\xBFt_s,force_N\n0,1\n");
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].cells, (std::vector<std::string>{"t_s", "force_N"}));
  // Only at the start: elsewhere it is text.
  EXPECT_EQ(parse_csv("a,\xEF\xBB\xBF"
                      "b\n")[0]
                .cells[1],
            "\xEF\xBB\xBF"
            "b");
}

// What parse_json_text says of `text` read as 'f.json', or "accepted".
std::string refusal_of(const std::string& text) {
  try {
    parse_json_text(text, "'f.json'");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(JsonText, AKeyGivenTwiceNamesItsObjectAndBothPlaces) {
  const std::string text =
      "{\"loads\": [{\"a\": 1}, {\"type\": \"x\",\n \"path\": [], \"t\\u0079pe\": \"y\"}]}";
  EXPECT_EQ(refusal_of(text),
            "'f.json' is not accepted: key \"type\" appears twice in 'loads[1]': at line 1, "
            "column 23 and at line 2, column 14");
  // The same key in different objects, and a key inside a string, are fine.
  EXPECT_NO_THROW(parse_json_text(
      "{\"a\": {\"k\": 1}, \"b\": {\"k\": 2}, \"c\": \"\\\"k\\\": 1, \\\"k\\\": 2\"}", "s"));
  EXPECT_NO_THROW(parse_json_text("[{\"k\": 1}, {\"k\": 2}]", "s"));
}

TEST(JsonText, ANulByteIsRefusedWhereItIsNotTakenForTheEndOfTheText) {
  // The parser alone stops at a NUL and accepts what came before; the text after it (here a
  // repeated key and an invalid escape, which the fuzzer found) must not pass unread.
  const std::string cut("{\"a\": 1}\n\0{\"b\" [\\]", 18);
  EXPECT_EQ(refusal_of(cut),
            "'f.json' is not valid JSON: line 2, column 1: a NUL byte (JSON text has none; "
            "inside a string write \\u0000)");
  // Inside a string too, and written as the escape it is fine.
  EXPECT_THROW(parse_json_text(std::string("{\"a\": \"x\0y\"}", 12), "s"), ConfigError);
  EXPECT_EQ(parse_json_text("{\"a\": \"x\\u0000y\"}", "s")["a"].get<std::string>(),
            std::string("x\0y", 3));
}

}  // namespace
}  // namespace rheosim
