// Files written in pieces appear whole or not at all, and a large state file is every row.

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sw/io/state_files.hpp"
#include "sw/io/text_output.hpp"
#include "sw/util/thread_pool.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim {
namespace {

namespace fs = std::filesystem;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> names_in(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicFileWriter, PiecesBecomeTheFileOnlyAtCommit) {
  const std::string dir = testing::test_temp_dir() + "/pieces";
  fs::create_directories(dir);
  const std::string path = dir + "/out.csv";
  AtomicFileWriter file(path);
  file.write("abc,");
  file.write("defgh\n");
  EXPECT_FALSE(fs::exists(path)) << "a reader must not see a half-written file";
  EXPECT_EQ(names_in(dir).size(), 1u);  // the temporary file
  file.commit();
  EXPECT_EQ(read_text(path), "abc,defgh\n");
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"out.csv"});
}

TEST(AtomicFileWriter, AWriterGoneBeforeCommitLeavesTheEarlierFile) {
  const std::string dir = testing::test_temp_dir() + "/abandoned";
  fs::create_directories(dir);
  const std::string path = dir + "/out.csv";
  write_file_atomically(path, "complete\n");
  {
    AtomicFileWriter file(path);
    file.write("half of a new");
  }
  EXPECT_EQ(read_text(path), "complete\n");
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"out.csv"});
}

TEST(AtomicFileWriter, AFailedWriteNamesTheFileAndLeavesNothing) {
  const std::string dir = testing::test_temp_dir() + "/full";
  fs::create_directories(dir);
  const std::string path = dir + "/out.csv";
  // A file size limit fails writes as a full disk does (SIGXFSZ ignored, EFBIG returned). Each
  // test runs in a process of its own, so the limit ends with it.
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit limit{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &limit), 0);
  limit.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
  try {
    AtomicFileWriter file(path);
    file.write(std::string(3000, 'x'));
    file.write(std::string(3000, 'y'));
    FAIL() << "the write past the limit went unnoticed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '" + path + "': File too large"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(names_in(dir), std::vector<std::string>{});
}

TEST(StateFiles, ALargeNodeFileHoldsEveryRowAtFullPrecision) {
  // Several megabytes, written in many pieces, and on 2 and 3 threads in rounds of pieces
  // (40000 rows: the last round is a partial one on either).
  const std::size_t points = 40000;
  std::vector<Vec3> x, v;
  for (std::size_t i = 0; i < points; ++i) {
    const double t = static_cast<double>(i);
    x.emplace_back(t / 3.0, -t / 7.0, 1.0 / (t + 1.0));
    v.emplace_back(std::sqrt(t), -1e-300 * t, 3.0);
  }
  for (unsigned threads : {1u, 2u, 3u}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    ThreadPool pool(threads);
    const std::string path = testing::test_temp_dir() + "/nodes_final.csv";
    write_nodes_csv(path, x, v, threads > 1 ? &pool : nullptr);
    ASSERT_GT(fs::file_size(path), std::size_t{3} << 20);
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "node,x,y,z,vx,vy,vz");
    std::size_t rows = 0;
    while (std::getline(in, line)) {
      std::stringstream row(line);
      std::string field;
      std::getline(row, field, ',');
      ASSERT_EQ(std::stoul(field), rows) << "row " << rows;
      for (int c = 0; c < 6; ++c) {
        std::getline(row, field, ',');
        const double want = c < 3 ? x[rows][c] : v[rows][c - 3];
        ASSERT_EQ(std::strtod(field.c_str(), nullptr), want) << "row " << rows << " field " << c;
      }
      ++rows;
    }
    EXPECT_EQ(rows, points);
  }
}

TEST(StateFiles, ElementRowsFormattedOnThreadsComeInOrderWithTheirOwnValues) {
  // A chain of points along x, element k from point k to k + 1 with length k + 1 and damper
  // length (k + 1) / 4: a = 3/4 in every row. 20000 rows: three pieces, so a round of two
  // threads ends with a partial round.
  const std::size_t elements = 20000;
  std::vector<Vec3> x(1, Vec3(0, 0, 0));
  std::vector<ElementRecord> table;
  std::vector<double> damper_length;
  for (std::size_t k = 0; k < elements; ++k) {
    x.emplace_back(x.back().x() + static_cast<double>(k + 1), 0.0, 0.0);
    ElementRecord e{};
    e.start = static_cast<std::uint32_t>(k);
    e.end = static_cast<std::uint32_t>(k + 1);
    table.push_back(e);
    damper_length.push_back(static_cast<double>(k + 1) / 4.0);
  }
  ThreadPool pool(2);
  const std::string path = testing::test_temp_dir() + "/elements_final.csv";
  write_elements_csv(path, table, x, damper_length, &pool);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "element,a,damper_length,length");
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    const std::string k = std::to_string(rows);
    std::stringstream row(line);
    std::string field[4];
    for (std::string& f : field)
      std::getline(row, f, ',');
    ASSERT_EQ(field[0], k) << line;
    ASSERT_EQ(std::strtod(field[1].c_str(), nullptr), 0.75) << line;
    ASSERT_EQ(std::strtod(field[2].c_str(), nullptr), static_cast<double>(rows + 1) / 4.0) << line;
    ASSERT_EQ(std::strtod(field[3].c_str(), nullptr), static_cast<double>(rows + 1)) << line;
    ++rows;
  }
  EXPECT_EQ(rows, elements);
}

}  // namespace
}  // namespace rheosim
