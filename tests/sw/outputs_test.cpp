// The files a run leaves behind: complete, exact, and readable by other tools.

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <nlohmann/json.hpp>

#include "sw/golden/golden_model.hpp"
#include "sw/golden/golden_run.hpp"
#include "sw/io/run_recorder.hpp"
#include "sw/util/progress.hpp"
#include "tests/support/read_files.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim {
namespace {

nlohmann::json pressed() {
  nlohmann::json doc = testing::cube(3, 0.01, 1e-3, 200.0, 2.0, 60.0);
  doc["fixed_nodes"] = {{"face", "z-"}};
  doc["loads"] = {{{"type", "indenter"},
                   {"nodes", {{"face", "z+"}}},
                   {"path", {{0.0, 0.0}, {0.004, 0.001}}},
                   {"release_s", 0.006}}};
  doc["time"] = {{"dt_s", 2e-5}, {"duration_s", 0.02}};
  doc["output"] = {
      {"probe_interval_s", 1e-4}, {"frames_every_steps", 300}, {"frame_format", "legacy"}};
  return doc;
}

class Outputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::test_temp_dir() + "/out";
    scenario_ = testing::scenario_from_json(pressed());
    GoldenRunOptions options;
    options.out_dir = dir_;
    report_ = run_golden(scenario_, options, pressed());
    ASSERT_EQ(report_["status"], "ok") << report_.dump(2);
  }
  std::string dir_;
  Scenario scenario_;
  nlohmann::json report_;
};

TEST_F(Outputs, FinalStateIsWrittenAtFullPrecision) {
  GoldenModel m(scenario_);
  for (std::int64_t n = 0; n < scenario_.time.steps(); ++n)
    m.step();
  const auto nodes = testing::csv_cells(dir_ + "/nodes_final.csv");
  ASSERT_EQ(nodes.size(), 1 + scenario_.object.node_count());
  EXPECT_EQ(nodes[0], (std::vector<std::string>{"node", "x", "y", "z", "vx", "vy", "vz"}));
  for (std::size_t i = 0; i < scenario_.object.node_count(); ++i) {
    const auto& row = nodes[i + 1];
    ASSERT_EQ(row.size(), 7u);
    EXPECT_EQ(std::stoul(row[0]), i);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(std::strtod(row[1 + c].c_str(), nullptr), m.positions()[i][c]) << "point " << i;
      EXPECT_EQ(std::strtod(row[4 + c].c_str(), nullptr), m.velocities()[i][c]) << "point " << i;
    }
  }
  const auto elements = testing::csv_cells(dir_ + "/elements_final.csv");
  ASSERT_EQ(elements.size(), 1 + scenario_.object.element_count());
  EXPECT_EQ(elements[0], (std::vector<std::string>{"element", "a", "damper_length", "length"}));
  for (std::size_t k = 0; k < scenario_.object.element_count(); ++k) {
    const ElementRecord& e = m.element_table().elements[k];
    const double l = (m.positions()[e.end] - m.positions()[e.start]).norm();
    const double d = m.damper_lengths()[k];
    EXPECT_EQ(std::strtod(elements[k + 1][1].c_str(), nullptr), 1.0 - d / l) << "element " << k;
    EXPECT_EQ(std::strtod(elements[k + 1][2].c_str(), nullptr), d) << "element " << k;
    EXPECT_EQ(std::strtod(elements[k + 1][3].c_str(), nullptr), l) << "element " << k;
  }
}

TEST_F(Outputs, ProbeHasOneRowPerIntervalAndTheEnd) {
  const auto probe = testing::csv_cells(dir_ + "/probe.csv");
  // 1000 steps, a row every 5 steps: rows at steps 0, 5, ..., 995, and one at the end.
  ASSERT_EQ(probe.size(), 1u + 200u + 1u);
  EXPECT_EQ(probe[0], (std::vector<std::string>{"t_s", "displacement_m", "reaction_force_N"}));
  EXPECT_EQ(std::strtod(probe[1][0].c_str(), nullptr), 0.0);
  EXPECT_EQ(std::strtod(probe[2][0].c_str(), nullptr), 5 * 2e-5);
  EXPECT_EQ(std::strtod(probe.back()[0].c_str(), nullptr), 1000 * 2e-5);
  // Pressing along -z by 1 mm: the displacement grows to 1 mm while driven.
  double max_d = 0.0;
  for (std::size_t r = 1; r < probe.size(); ++r)
    max_d = std::max(max_d, std::strtod(probe[r][1].c_str(), nullptr));
  EXPECT_NEAR(max_d, 0.001, 1e-12);
}

TEST_F(Outputs, ReportHoldsSizesSpeedAndTheIndenterSummary) {
  std::ifstream in(dir_ + "/report.json");
  const nlohmann::json r = nlohmann::json::parse(in);
  EXPECT_EQ(r["lattice"]["nodes"], 27);
  EXPECT_EQ(r["lattice"]["elements"], scenario_.object.element_count());
  EXPECT_EQ(r["steps"], 1000);
  EXPECT_GT(r["wall"]["seconds"].get<double>(), 0.0);
  EXPECT_GT(r["wall"]["element_evaluations_per_s"].get<double>(), 0.0);
  // The summary against the probe file and an independent run: the largest displacement
  // sampled, what remains at the end, and the difference.
  const auto probe = testing::csv_cells(dir_ + "/probe.csv");
  double max_sampled = 0.0;
  for (std::size_t row = 1; row < probe.size(); ++row)
    max_sampled = std::max(max_sampled, std::strtod(probe[row][1].c_str(), nullptr));
  GoldenModel m(scenario_);
  while (m.step_index() < scenario_.time.steps())
    m.step();
  const auto& ind = r["indenter"];
  const double max = ind["max_displacement_m"], residual = ind["residual_displacement_m"];
  EXPECT_NEAR(max, 0.001, 1e-12);  // the path's deepest point, driven
  EXPECT_EQ(max, max_sampled);
  EXPECT_EQ(residual, m.indenter_displacement_m());
  EXPECT_EQ(residual, std::strtod(probe.back()[1].c_str(), nullptr));
  EXPECT_EQ(ind["return_displacement_m"].get<double>(), max - residual);
  EXPECT_GT(residual, 0.0);
  EXPECT_LT(residual, max);
  EXPECT_EQ(r["scenario_document"], pressed());
}

// The numbers that follow `header` in a legacy VTK file, `count` of them.
std::vector<double> vtk_block(const std::string& text, const std::string& header,
                              std::size_t count) {
  const std::size_t at = text.find(header + "\n");
  EXPECT_NE(at, std::string::npos) << "no '" << header << "'";
  std::vector<double> values;
  if (at == std::string::npos) return values;
  std::istringstream in(text.substr(at + header.size() + 1));
  if (header.rfind("SCALARS", 0) == 0) {
    std::string lookup, name;
    in >> lookup >> name;  // LOOKUP_TABLE default
  }
  for (double v; values.size() < count && in >> v;)
    values.push_back(v);
  EXPECT_EQ(values.size(), count) << header;
  return values;
}

TEST_F(Outputs, VtkFramesHoldTheStateAtTheirTimes) {
  // Frames at steps 0, 300, 600, 900 and the end, each compared value by value with an
  // independent run stopped at that step.
  std::ifstream series(dir_ + "/frames/frames.vtk.series");
  const nlohmann::json index = nlohmann::json::parse(series);
  ASSERT_EQ(index["files"].size(), 5u);
  const std::size_t n = scenario_.object.node_count(), k = scenario_.object.element_count();
  GoldenModel m(scenario_);
  const std::int64_t frame_steps[] = {0, 300, 600, 900, 1000};
  for (std::size_t f = 0; f < 5; ++f) {
    while (m.step_index() < frame_steps[f])
      m.step();
    EXPECT_DOUBLE_EQ(index["files"][f]["time"].get<double>(),
                     static_cast<double>(frame_steps[f]) * 2e-5);
    std::ifstream frame(dir_ + "/frames/" + index["files"][f]["name"].get<std::string>());
    const std::string text((std::istreambuf_iterator<char>(frame)),
                           std::istreambuf_iterator<char>());
    const auto x = vtk_block(text, "POINTS 27 double", 3 * n);
    const auto v = vtk_block(text, "VECTORS velocity double", 3 * n);
    const auto lines =
        vtk_block(text, "LINES " + std::to_string(k) + " " + std::to_string(3 * k), 3 * k);
    const auto a = vtk_block(text, "SCALARS voigt_fraction double 1", k);
    const auto d = vtk_block(text, "SCALARS damper_length double 1", k);
    if (x.size() < 3 * n || v.size() < 3 * n || lines.size() < 3 * k || a.size() < k ||
        d.size() < k)
      continue;
    for (std::size_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(x[3 * i + c], m.positions()[i][c]) << "frame " << f << " point " << i;
        EXPECT_EQ(v[3 * i + c], m.velocities()[i][c]) << "frame " << f << " point " << i;
      }
    const std::vector<double> a_model = m.voigt_fractions();
    for (std::size_t e = 0; e < k; ++e) {
      const ElementRecord& rec = m.element_table().elements[e];
      EXPECT_EQ(lines[3 * e], 2.0);
      EXPECT_EQ(lines[3 * e + 1], rec.start) << "element " << e;
      EXPECT_EQ(lines[3 * e + 2], rec.end) << "element " << e;
      EXPECT_EQ(a[e], a_model[e]) << "frame " << f << " element " << e;
      EXPECT_EQ(d[e], m.damper_lengths()[e]) << "frame " << f << " element " << e;
    }
  }
}

// An interrupted run keeps its outputs whole; when probe.csv cannot be committed at the end the
// run failed, and its report says "error" while still saying which signal stopped it.
TEST(RunRecorderReport, AnInterruptedRunWhoseProbeCannotBeCommittedIsAnError) {
  std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead
  const std::string out = testing::test_temp_dir() + "/out";
  RunRecorder recorder(out, testing::scenario_from_json(testing::small_pressed_cube(0.002, 0.004)));
  // About 40 KB of rows, held in probe.csv's buffer (flushed at 64 KiB) until the commit.
  for (int i = 0; i < 2000; ++i)
    recorder.probe(i * 1e-5, 1e-4, 0.5);
  const rlimit limit{4096, 4096};  // room for report.json, not for the rows
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
  recorder.report({{"status", "interrupted"}, {"interrupted_by", "SIGINT"}});
  EXPECT_TRUE(recorder.output_error().find("probe.csv") != std::string::npos)
      << recorder.output_error();
  std::ifstream in(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["status"], "error") << report.dump(2);
  EXPECT_EQ(report["interrupted_by"], "SIGINT");
  EXPECT_TRUE(report.value("error", "").find("probe.csv") != std::string::npos) << report.dump(2);
}

// The progress line's time left: whole seconds, h:mm:ss past 99 s, never an exponent.
TEST(Progress, TimeLeftReadsAsWholeSecondsOrHoursMinutesSeconds) {
  EXPECT_EQ(ProgressMeter::time_left_text(0.0), "0 s");
  EXPECT_EQ(ProgressMeter::time_left_text(42.4), "42 s");
  EXPECT_EQ(ProgressMeter::time_left_text(99.4), "99 s");
  EXPECT_EQ(ProgressMeter::time_left_text(1234.0), "0:20:34");  // 20 min 34 s
  EXPECT_EQ(ProgressMeter::time_left_text(2 * 3600 + 61.0), "2:01:01");
  EXPECT_EQ(ProgressMeter::time_left_text(-1.0), "0 s");
  EXPECT_EQ(ProgressMeter::time_left_text(std::nan("")), "0 s");
}

}  // namespace
}  // namespace rheosim
