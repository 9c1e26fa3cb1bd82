// Traces and frames as other tools read them: FST through GTKWave's own converter, the signal
// filter, the bus's transactions as CSV and as Chrome trace-event JSON, and VTK XML frames
// through meshio.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sw/golden/golden_model.hpp"
#include "tests/support/rheosim_cli.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/vcd_reader.hpp"

namespace rheosim::testing {
namespace {

namespace fs = std::filesystem;

const std::string kSource = RHEOSIM_SOURCE_DIR;

nlohmann::json short_cube() {
  nlohmann::json doc = small_pressed_cube(0.002, 0.004);
  doc["check"] = {{"every_steps", 0}};
  return doc;
}

// Each signal's values in time order, repeats of a value dropped (a format may keep or drop
// a change to the same value).
std::map<std::string, VcdChanges> changes(const VcdSignals& signals) {
  std::map<std::string, VcdChanges> out;
  for (const auto& [name, list] : signals) {
    VcdChanges& kept = out[name];
    for (const auto& c : list)
      if (kept.empty() || kept.back().second != c.second) {
        if (!kept.empty() && kept.back().first == c.first)
          kept.back().second = c.second;
        else
          kept.push_back(c);
      }
  }
  return out;
}

// GTKWave's fst2vcd turns the FST back into a VCD.
VcdSignals fst_signals(const std::string& fst) {
  const std::string vcd = fst + ".back.vcd";
  const CommandResult r = run_program({"/usr/bin/fst2vcd", "-f", fst, "-o", vcd});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_vcd(vcd);
}

// --fst holds the same signals and changes as --vcd, for both timing models (the structural
// one also with --fst alone, where the VCD is a file of the program's own), with the translate
// files beside it.
TEST(Traces, FstHoldsTheSameChangesAsTheVcd) {
  ASSERT_TRUE(fs::exists("/usr/bin/fst2vcd")) << "gtkwave is installed by scripts/setup.sh";
  const std::string file = write_scenario("fst", short_cube());
  const std::string tmp = test_temp_dir() + "/tmp";
  fs::create_directories(tmp);
  ::setenv("TMPDIR", tmp.c_str(), 1);
  for (const char* model : {"analytic", "structural"}) {
    const std::string base = test_temp_dir() + "/" + model;
    const std::string set = std::string("accelerator.model=") + model;
    const CommandResult both = run_program({RHEOSIM_EXE, "run", file, "-q", "--set", set, "--vcd",
                                            base + ".vcd", "--fst", base + ".fst"});
    ASSERT_EQ(both.exit_code, 0) << both.output;
    const auto from_vcd = changes(read_vcd(base + ".vcd"));
    EXPECT_GE(from_vcd.size(), 7u) << model;
    EXPECT_EQ(changes(fst_signals(base + ".fst")), from_vcd) << model;
    EXPECT_TRUE(contains(read_text(base + ".fst.stall_cause.txt"), "2 raw_hazard\n"))
        << read_text(base + ".fst.stall_cause.txt");
    const CommandResult alone =
        run_program({RHEOSIM_EXE, "run", file, "-q", "--set", set, "--fst", base + "_alone.fst"});
    ASSERT_EQ(alone.exit_code, 0) << alone.output;
    EXPECT_EQ(changes(fst_signals(base + "_alone.fst")), from_vcd) << model << ", --fst alone";
  }
  // Nothing of the runs' is left in the temporary folder.
  for (const auto& e : fs::recursive_directory_iterator(tmp))
    ADD_FAILURE() << "left behind: " << e.path();
}

// trace.signals keeps the signals whose names match its globs, in both models, and a pattern
// that matches nothing is refused naming it.
TEST(Traces, SignalFilterKeepsWhatMatches) {
  const std::string file = write_scenario("filter", short_cube());
  for (const char* model : {"analytic", "structural"}) {
    const std::string vcd = test_temp_dir() + "/" + model + ".vcd";
    const CommandResult r = run_program(
        {RHEOSIM_EXE, "run", file, "-q", "--set", std::string("accelerator.model=") + model,
         "--set", "trace.signals=[\"soc.accelerator.*\", \"soc.irq\"]", "--vcd", vcd});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const VcdSignals signals = read_vcd(vcd);
    EXPECT_TRUE(signals.count("soc.irq")) << model;
    EXPECT_TRUE(signals.count("soc.accelerator.busy")) << model;
    for (const auto& [name, _] : signals)
      EXPECT_TRUE(name == "soc.irq" || name.rfind("soc.accelerator.", 0) == 0)
          << model << ": " << name;
    EXPECT_FALSE(signals.count("soc.host_traffic.transfer")) << model;
  }
  const CommandResult bad = run_program({RHEOSIM_EXE, "run", file, "-q", "--set",
                                         "trace.signals=[\"soc.*\", \"soc.accelerator.nothing*\"]",
                                         "--vcd", test_temp_dir() + "/bad.vcd"});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output,
                       "trace.signals[1]: 'soc.accelerator.nothing*' matches no "
                       "signal of the trace (analytic model): soc.accelerator.busy"))
      << bad.output;
  EXPECT_FALSE(fs::exists(test_temp_dir() + "/bad.vcd"));
}

// A refused trace.signals pattern under the structural model (whose trace file exists before
// the signals are known) leaves the files the user named as they were, and nothing behind in
// the temporary folder.
TEST(Traces, RefusedSignalPatternLeavesTheOutputsAsTheyWere) {
  const std::string file = write_scenario("refused", short_cube());
  const std::string tmp = test_temp_dir() + "/tmp";
  fs::create_directories(tmp);
  ::setenv("TMPDIR", tmp.c_str(), 1);
  const std::string vcd = test_temp_dir() + "/kept.vcd", fst = test_temp_dir() + "/kept.fst";
  std::ofstream(vcd) << "the user's VCD\n";
  std::ofstream(fst) << "the user's FST\n";
  for (const bool with_fst : {false, true}) {
    std::vector<std::string> argv{RHEOSIM_EXE, "run",
                                  file,        "-q",
                                  "--set",     "accelerator.model=structural",
                                  "--set",     "trace.signals=[\"soc.accelerator.nothing*\"]",
                                  "--vcd",     vcd};
    if (with_fst) argv.insert(argv.end(), {"--fst", fst});
    const CommandResult r = run_program(argv);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_TRUE(contains(r.output,
                         "trace.signals[0]: 'soc.accelerator.nothing*' matches no "
                         "signal of the trace (structural model)"))
        << r.output;
    EXPECT_EQ(read_text(vcd), "the user's VCD\n") << "with --fst: " << with_fst;
    EXPECT_EQ(read_text(fst), "the user's FST\n") << "with --fst: " << with_fst;
    std::vector<std::string> left;
    for (const auto& entry : fs::directory_iterator(test_temp_dir()))
      if (entry.path().filename().string().find("partial") != std::string::npos)
        left.push_back(entry.path().string());
    for (const auto& entry : fs::recursive_directory_iterator(tmp))
      left.push_back(entry.path().string());
    EXPECT_TRUE(left.empty()) << "left behind: " << left.front();
  }
}

// A trace that cannot be finished (here vcd2fst fails) is a failed run, and the report, written
// after the traces, says so.
TEST(Traces, ATraceThatFailsAtTheEndMakesTheReportAnError) {
#if defined(__SANITIZE_ADDRESS__)
  // The failure is a throw on the main stack after SystemC's coroutines ran, where
  // AddressSanitizer finds stale poison on stacks never announced to it and aborts: the
  // report of a failed trace is checked in the plain build.
  GTEST_SKIP() << "a throw after SystemC's coroutines is not followed by AddressSanitizer";
#endif
  const std::string bin = test_temp_dir() + "/bin";
  fs::create_directories(bin);
  // It says where its input is: in a folder of the run's own that no one else can enter.
  std::ofstream(bin + "/vcd2fst")
      << "#!/bin/sh\nd=$(dirname \"$2\")\n"
         "echo \"input in $(basename \"$(dirname \"$d\")\")/$(basename \"$d\" | cut -c1-8) "
         "mode $(stat -c %a \"$d\")\"\n"
         "echo 'cannot convert today' >&2\nexit 1\n";
  fs::permissions(bin + "/vcd2fst", fs::perms::owner_all);
  ::setenv("PATH", (bin + ":" + std::string(std::getenv("PATH"))).c_str(), 1);
  const std::string tmp = test_temp_dir() + "/tmp";
  fs::create_directories(tmp);
  ::setenv("TMPDIR", tmp.c_str(), 1);
  const std::string file = write_scenario("vcd2fst_fails", short_cube());
  const std::string out = test_temp_dir() + "/out";
  const CommandResult r = run_program(
      {RHEOSIM_EXE, "run", file, "-q", "--out", out, "--fst", test_temp_dir() + "/trace.fst"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "vcd2fst failed")) << r.output;
  const nlohmann::json report = nlohmann::json::parse(read_text(out + "/report.json"));
  EXPECT_EQ(report["status"], "error");
  EXPECT_TRUE(contains(report.value("error", ""), "--fst: vcd2fst failed")) << report.dump(2);
  EXPECT_TRUE(contains(report.value("error", ""), "cannot convert today")) << report.dump(2);
  EXPECT_TRUE(contains(r.output, "input in tmp/rheosim- mode 700")) << r.output;
  EXPECT_TRUE(fs::is_empty(tmp)) << "the run's temporary folder is removed";
}

// Two outputs naming one file, or an output naming the scenario, would overwrite each other:
// refused before anything runs, naming both options; the scenario is left as it was.
TEST(Traces, OutputsThatNameTheSameFileAreRefused) {
  const std::string file = write_scenario("same_outputs", short_cube());
  const std::string scenario_text = read_text(file);
  const std::string dir = test_temp_dir();
  const std::string x = dir + "/x.trace";
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--vcd", x, "--fst", dir + "/./x.trace"}, "--vcd and --fst name the same file"},
      {{"--vcd", x, "--tlm-trace", dir + "//x.trace"}, "--vcd and --tlm-trace name the same file"},
      {{"--tlm-trace", file}, "--tlm-trace '" + file + "': it is the scenario file"},
      {{"--vcd", dir + "/../" + fs::path(dir).filename().string() + "/same_outputs.json"},
       "it is the scenario file"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv{RHEOSIM_EXE, "run", file, "-q"};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const CommandResult r = run_program(argv);
    EXPECT_EQ(r.exit_code, 2) << c.message << ": " << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << r.output;
    EXPECT_FALSE(fs::exists(x)) << c.message;
    EXPECT_EQ(read_text(file), scenario_text) << c.message;
  }
  // A link to the scenario is the scenario.
  const std::string link = dir + "/link.json";
  fs::create_symlink(file, link);
  const CommandResult r = run_program({RHEOSIM_EXE, "run", file, "-q", "--vcd", link});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "it is the scenario file")) << r.output;
  EXPECT_EQ(read_text(file), scenario_text);
}

std::vector<std::map<std::string, std::string>> csv_rows(const std::string& path) {
  const std::vector<std::vector<std::string>> cells = csv_cells(path);
  std::vector<std::map<std::string, std::string>> rows;
  for (std::size_t r = 1; r < cells.size(); ++r) {
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < cells[r].size() && c < cells[0].size(); ++c)
      row[cells[0][c]] = cells[r][c];
    rows.push_back(row);
  }
  return rows;
}

// The CSV transaction trace: every transaction in the window, each no faster than the bus's
// documented cost (docs/tlm.md: latency_cycles + one beat per width_bytes, at the bus clock,
// plus DRAM's latency), the uncontended ones exactly at it, bursts within their limits, and
// the targets as the address map has them.
TEST(Traces, TransactionsAsCsvCostWhatTheBusCharges) {
  const std::string file = write_scenario("tlm", short_cube());
  const std::string csv = test_temp_dir() + "/bus.csv";
  const CommandResult r = run_program({RHEOSIM_EXE, "run", file, "-q", "--tlm-trace", csv, "--set",
                                       "trace.window_s=0.002", "--out", test_temp_dir() + "/out"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = csv_rows(csv);
  ASSERT_GT(rows.size(), 50u);
  const double cycle_ns = 1e9 / 2.5e8, width = 16, latency_cycles = 8;
  std::size_t exact = 0;
  std::set<std::string> initiators;
  for (const auto& row : rows) {
    const double start = std::stod(row.at("start_ns")), latency = std::stod(row.at("latency_ns"));
    const double length = std::stod(row.at("length_bytes"));
    const std::uint64_t address = std::stoull(row.at("address"), nullptr, 16);
    const bool dram = address >= 0x80000000ull;
    EXPECT_EQ(row.at("target"), dram ? "dram" : "accelerator") << row.at("address");
    EXPECT_LT(start, 2e6) << "outside the window";
    EXPECT_EQ(row.at("response"), "OK");
    double cost = (latency_cycles + std::ceil(length / width)) * cycle_ns;
    if (dram) cost += row.at("command") == "read" ? 50.0 : 20.0;
    EXPECT_GE(latency, cost - 1e-9) << row.at("initiator") << " " << row.at("address");
    exact += std::abs(latency - cost) < 1e-9;
    EXPECT_LE(length, row.at("initiator") == "dma" ? 4096.0 : 256.0);
    initiators.insert(row.at("initiator"));
  }
  EXPECT_GT(exact, rows.size() / 2) << "most transfers meet no other";
  EXPECT_EQ(initiators, (std::set<std::string>{"dma", "host"}));
}

// The JSON trace opens in a trace viewer: a track per initiator, the accelerator's phases, each
// element phase as long as the report's element cycles at the accelerator clock.
TEST(Traces, TransactionsAsChromeTraceEventsWithThePhases) {
  const std::string file = write_scenario("tlm", short_cube());
  const std::string json = test_temp_dir() + "/bus.json";
  const std::string out = test_temp_dir() + "/out";
  const CommandResult r =
      run_program({RHEOSIM_EXE, "run", file, "-q", "--tlm-trace", json, "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json trace = read_json_file(json);
  const nlohmann::json report = read_json_file(out + "/report.json");
  std::map<int, std::string> tracks;
  for (const auto& e : trace["traceEvents"])
    if (e["ph"] == "M" && e["name"] == "thread_name")
      tracks[e["tid"].get<int>()] = e["args"]["name"];
  std::set<std::string> names;
  for (const auto& [_, name] : tracks)
    names.insert(name);
  EXPECT_EQ(names, (std::set<std::string>{"bus: host", "bus: dma", "accelerator: phases",
                                          "accelerator: commands"}));
  const double element_us = report["hw"]["cycles_by_phase"]["elements"].get<double>() /
                            report["accelerator"]["clock_hz"].get<double>() * 1e6;
  int element_spans = 0, dma_spans = 0;
  for (const auto& e : trace["traceEvents"]) {
    if (e["ph"] != "X") continue;
    EXPECT_GE(e["dur"].get<double>(), 0.0);
    const std::string& track = tracks[e["tid"].get<int>()];
    if (track == "accelerator: phases" && e["name"] == "elements") {
      EXPECT_NEAR(e["dur"].get<double>(), element_us, 1e-6);
      ++element_spans;
    }
    dma_spans += track == "bus: dma";
  }
  // 200 steps, all in the default window (ten haptic periods and 2 ms).
  EXPECT_EQ(element_spans, 200);
  EXPECT_GT(dma_spans, 10);
}

// ------------------------------------------------------------------------------- frames

// meshio (Debian's python3-meshio), an independent reader, reads each .vtu: its points, cells
// and data as JSON.
nlohmann::json meshio_read(const std::string& vtu) {
  const std::string script =
      "import json, sys, meshio\n"
      "m = meshio.read(sys.argv[1])\n"
      "print(json.dumps({'points': m.points.tolist(),\n"
      "  'cells': [[c.type, c.data.tolist()] for c in m.cells],\n"
      "  'point_data': {k: v.tolist() for k, v in m.point_data.items()},\n"
      "  'cell_data': {k: [a.tolist() for a in v] for k, v in m.cell_data.items()}}))\n";
  const CommandResult r = run_program({"/usr/bin/python3", "-c", script, vtu});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return nlohmann::json::parse(r.output, nullptr, false);
}

// Why meshio cannot run here, or empty when it can: the frames' tests skip, naming the missing
// piece, only where python3 or its meshio module is absent (scripts/setup.sh installs both, so
// CI runs them).
std::string meshio_missing() {
  if (!fs::exists("/usr/bin/python3")) return "python3 is not installed (/usr/bin/python3)";
  const CommandResult r = run_program({"/usr/bin/python3", "-c", "import meshio"});
  if (r.exit_code != 0) return "the Python module meshio is not installed (python3-meshio)";
  return "";
}

// The .pvd collection: (file, time) in order, as an XML reader (Python's) finds them.
std::vector<std::pair<std::string, double>> pvd_frames(const std::string& pvd) {
  const std::string script =
      "import sys, xml.etree.ElementTree as ET\n"
      "for d in ET.parse(sys.argv[1]).getroot().iter('DataSet'):\n"
      "    print(d.get('file'), d.get('timestep'))\n";
  const CommandResult r = run_program({"/usr/bin/python3", "-c", script, pvd});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::pair<std::string, double>> frames;
  std::istringstream in(r.output);
  std::string name, time;
  while (in >> name >> time)
    frames.emplace_back(name, std::stod(time));
  return frames;
}

// Lattice frames: lines for the elements, the state of the golden model (computed here) at the
// frame's time, point displacement x - x(0), and the element's Voigt fraction and D as cell
// data; the collection lists the frames in time order, their names zero-padded so that they
// sort the same way.
TEST(Frames, MeshioReadsTheLatticesStateAtEachFrame) {
  if (const std::string why = meshio_missing(); !why.empty()) GTEST_SKIP() << why;
  nlohmann::json doc = short_cube();
  doc["output"] = {{"frames_every_steps", 100}};
  const std::string file = write_scenario("frames", doc);
  const std::string out = test_temp_dir() + "/out";
  const CommandResult r = run_program({RHEOSIM_EXE, "golden", file, "-q", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto frames = pvd_frames(out + "/frames/frames.pvd");
  ASSERT_EQ(frames.size(), 3u);  // steps 0, 100, 200
  nlohmann::json physics = doc;
  physics.erase("check");
  const Scenario scenario = scenario_from_json(physics);
  GoldenModel model(scenario);
  const auto& elements = model.element_table().elements;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    EXPECT_EQ(frames[f].second, scenario.time.time_of_step(static_cast<std::int64_t>(100 * f)));
    if (f > 0) {
      EXPECT_LT(frames[f - 1].first, frames[f].first) << "names sort as times";
    }
    while (model.step_index() < static_cast<std::int64_t>(100 * f))
      model.step();
    const nlohmann::json m = meshio_read(out + "/frames/" + frames[f].first);
    ASSERT_TRUE(m.is_object()) << frames[f].first;
    ASSERT_EQ(m["points"].size(), scenario.object.node_count());
    ASSERT_EQ(m["cells"].size(), 1u);
    EXPECT_EQ(m["cells"][0][0], "line");
    ASSERT_EQ(m["cells"][0][1].size(), elements.size());
    const auto& a = m["cell_data"]["voigt_fraction"][0];
    const auto& d = m["cell_data"]["damper_length"][0];
    for (std::size_t i = 0; i < scenario.object.node_count(); ++i)
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(m["points"][i][c].get<double>(), model.positions()[i][c]) << i;
        ASSERT_EQ(m["point_data"]["velocity"][i][c].get<double>(), model.velocities()[i][c]);
        ASSERT_EQ(m["point_data"]["displacement"][i][c].get<double>(),
                  model.positions()[i][c] - scenario.object.position[i][c]);
      }
    const std::vector<double> fractions = model.voigt_fractions();
    for (std::size_t k = 0; k < elements.size(); ++k) {
      ASSERT_EQ(m["cells"][0][1][k][0], elements[k].start) << k;
      ASSERT_EQ(m["cells"][0][1][k][1], elements[k].end) << k;
      ASSERT_EQ(a[k].get<double>(), fractions[k]) << k;
      ASSERT_EQ(d[k].get<double>(), model.damper_lengths()[k]) << k;
    }
  }
}

// Mesh frames: the mesh's own tetrahedra, each with the mean Voigt fraction and D of the
// elements that are its six edges (from the legacy frame's lines of the same run, read back).
TEST(Frames, MeshioReadsAMeshsTetrahedraWithTheirEdgesMeans) {
  if (const std::string why = meshio_missing(); !why.empty()) GTEST_SKIP() << why;
  const std::string bean = kSource + "/scenarios/press_bean.json";
  std::map<std::string, std::string> dir;
  for (const char* format : {"vtu", "legacy"}) {
    dir[format] = test_temp_dir() + "/" + format;
    const CommandResult r =
        run_program({RHEOSIM_EXE, "golden", bean, "-q", "--out", dir[format], "--set",
                     "time.duration_s=0.0004", "--set", "output.frames_every_steps=10", "--set",
                     std::string("output.frame_format=") + format});
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const nlohmann::json report = read_json_file(dir["vtu"] + "/report.json");
  const nlohmann::json m = meshio_read(dir["vtu"] + "/frames/frame_000001.vtu");
  ASSERT_TRUE(m.is_object());
  ASSERT_EQ(m["cells"].size(), 1u);
  EXPECT_EQ(m["cells"][0][0], "tetra");
  const auto& cells = m["cells"][0][1];
  EXPECT_EQ(cells.size(), report["object"]["mesh"]["tetrahedra"].get<std::size_t>());
  // In VTK's point order (as Gmsh's): points 0, 1, 2 turn right-handed about the direction of
  // point 3, so each cell's signed volume is positive; a swapped pair keeps the edges but
  // turns the cell inside out.
  const auto& points = m["points"];
  for (std::size_t c = 0; c < cells.size(); ++c) {
    double e[3][3];
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i)
        e[k][i] = points[cells[c][k + 1].get<int>()][i].get<double>() -
                  points[cells[c][0].get<int>()][i].get<double>();
    const double six_volume = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                              e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                              e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
    ASSERT_GT(six_volume, 0.0) << "cell " << c << " is inside out";
  }
  // The legacy frame: LINES k, then start end per element; a and D per element.
  const std::string legacy = read_text(dir["legacy"] + "/frames/frame_000001.vtk");
  std::istringstream in(legacy.substr(legacy.find("LINES ")));
  std::string word;
  std::size_t lines = 0, size = 0;
  in >> word >> lines >> size;
  std::map<std::pair<int, int>, std::size_t> element_of;
  for (std::size_t k = 0; k < lines; ++k) {
    int two = 0, a = 0, b = 0;
    in >> two >> a >> b;
    element_of[{std::min(a, b), std::max(a, b)}] = k;
  }
  auto scalars = [&](const std::string& name) {
    const std::string header = "SCALARS " + name + " double 1\nLOOKUP_TABLE default\n";
    std::istringstream s(legacy.substr(legacy.find(header) + header.size()));
    std::vector<double> v(lines);
    for (double& x : v)
      s >> x;
    return v;
  };
  const std::vector<double> a = scalars("voigt_fraction"), d = scalars("damper_length");
  const int edges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
  for (std::size_t c = 0; c < cells.size(); ++c) {
    double sum_a = 0, sum_d = 0;
    for (const auto& e : edges) {
      const int p = cells[c][e[0]], q = cells[c][e[1]];
      const auto it = element_of.find({std::min(p, q), std::max(p, q)});
      ASSERT_NE(it, element_of.end()) << "cell " << c << ": an edge that is no element";
      sum_a += a[it->second];
      sum_d += d[it->second];
    }
    ASSERT_NEAR(m["cell_data"]["voigt_fraction"][0][c].get<double>(), sum_a / 6, 1e-15) << c;
    ASSERT_NEAR(m["cell_data"]["damper_length"][0][c].get<double>(), sum_d / 6, 1e-18) << c;
  }
}

}  // namespace
}  // namespace rheosim::testing
