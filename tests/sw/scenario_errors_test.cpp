// Every bad input stops before simulating with a message that names the culprit.

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "sw/scenario/scenario_file.hpp"
#include "tests/support/scenario_builder.hpp"
#include "tests/support/temp_dir.hpp"

namespace rheosim {
namespace {

using testing::scenario_error;

nlohmann::json good() {
  // The explicit example of the issue, accepted as written.
  return nlohmann::json::parse(R"({
    "object": {"nodes": [{"x": [0,0,0], "v": [0,0,0], "mass": 1.0}, {"x": [0.9,0,0], "mass": 0.002}],
               "elements": [{"nodes": [0,1], "k1": 40, "c1": 6, "c2": 20, "natural_length": 0.75}]},
    "fixed_nodes": [0],
    "loads": [{"type": "force", "nodes": [1], "force": [0.5,0,0], "start_s": 0, "end_s": 0.4}],
    "time": {"dt_s": 2e-6, "duration_s": 1.2, "integrator": "semi-implicit-euler"}})");
}

// The message for `doc` after `mutate`, which must mention every one of `expected`.
void expect_error(void (*mutate)(nlohmann::json&), std::initializer_list<const char*> expected) {
  nlohmann::json doc = good();
  mutate(doc);
  const std::string message = scenario_error(doc);
  ASSERT_FALSE(message.empty()) << "accepted: " << doc.dump();
  for (const char* part : expected)
    EXPECT_NE(message.find(part), std::string::npos)
        << "message: " << message << "\nlacks: " << part;
}

TEST(ScenarioErrors, TheIssueExampleIsAccepted) {
  const Scenario s = testing::scenario_from_json(good());
  EXPECT_EQ(s.object.node_count(), 2u);
  // At rest the Voigt part has its natural length: D = l(0) - L.
  EXPECT_DOUBLE_EQ(s.object.damper_length[0], 0.9 - 0.75);
  EXPECT_EQ(s.time.steps(), 600000);
}

TEST(ScenarioErrors, UnknownKeysAreTyposWithSuggestions) {
  expect_error([](auto& d) { d["time"]["dt"] = 1e-6; },
               {"time.dt", "unknown key", "did you mean 'dt_s'"});
  expect_error([](auto& d) { d["fixed_node"] = {0}; },
               {"fixed_node", "unknown key", "'fixed_nodes'"});
  expect_error([](auto& d) { d["object"]["elements"][0]["k2"] = 1; },
               {"object.elements[0].k2", "unknown key"});
  expect_error([](auto& d) { d["loads"][0]["forse"] = 1; },
               {"loads[0].forse", "did you mean 'force'"});
}

TEST(ScenarioErrors, MissingRequiredKeys) {
  expect_error([](auto& d) { d.erase("object"); }, {"object", "missing"});
  expect_error([](auto& d) { d["object"]["elements"][0].erase("k1"); },
               {"object.elements[0].k1", "missing"});
  expect_error([](auto& d) { d["object"]["nodes"][1].erase("mass"); },
               {"object.nodes[1].mass", "missing"});
  expect_error([](auto& d) { d["object"].erase("elements"); }, {"object.elements", "missing"});
  expect_error([](auto& d) { d["object"]["elements"][0].erase("natural_length"); },
               {"object.elements[0].natural_length", "missing"});
}

TEST(ScenarioErrors, WrongTypes) {
  expect_error([](auto& d) { d["time"]["dt_s"] = "2e-6"; },
               {"time.dt_s", "expected a number", "string"});
  expect_error([](auto& d) { d["object"]["nodes"] = 3; }, {"object.nodes", "expected an array"});
  expect_error(
      [](auto& d) {
        d["object"]["nodes"][0]["x"] = {0, 0};
      },
      {"object.nodes[0].x", "3 numbers"});
  expect_error([](auto& d) { d["time"]["integrator"] = "leapfrog"; },
               {"time.integrator", "'leapfrog'", "rk4"});
  expect_error(
      [](auto& d) {
        d["object"]["elements"][0]["nodes"] = {0, 1.5};
      },
      {"object.elements[0].nodes[1]"});
  expect_error([](auto& d) { d["fixed_nodes"] = "base"; }, {"fixed_nodes", "expected a list"});
}

TEST(ScenarioErrors, NonPhysicalValuesNameTheirPointOrElement) {
  expect_error([](auto& d) { d["object"]["nodes"][1]["mass"] = 0; },
               {"object.nodes[1]", "mass must be > 0"});
  expect_error([](auto& d) { d["object"]["nodes"][0]["mass"] = -1; }, {"object.nodes[0]", "mass"});
  expect_error([](auto& d) { d["object"]["elements"][0]["k1"] = 0; },
               {"object.elements[0]", "k1 must be > 0"});
  expect_error([](auto& d) { d["object"]["elements"][0]["c1"] = -0.1; },
               {"object.elements[0]", "c1 must be >= 0"});
  expect_error([](auto& d) { d["object"]["elements"][0]["c2"] = 0; },
               {"object.elements[0]", "c2 must be > 0"});
  expect_error([](auto& d) { d["object"]["elements"][0]["natural_length"] = 0; },
               {"object.elements[0]", "natural_length must be > 0"});
  expect_error(
      [](auto& d) {
        d["object"]["elements"][0]["nodes"] = {0, 2};
      },
      {"object.elements[0]", "end node 2 does not exist"});
  expect_error(
      [](auto& d) {
        d["object"]["elements"][0]["nodes"] = {1, 1};
      },
      {"object.elements[0]", "joins node 1 to itself"});
  expect_error(
      [](auto& d) {
        d["object"]["nodes"][1]["x"] = {0, 0, 0};
      },
      {"object.elements[0]", "zero initial length"});
  expect_error([](auto& d) { d["object"]["elements"][0]["a"] = -0.5; },
               {"object.elements[0].a", "must be in (0, 1)"});
  expect_error([](auto& d) { d["object"]["elements"][0]["a"] = 1.0; },
               {"object.elements[0].a", "must be in (0, 1)"});
  // D must leave the Voigt part a length: l(0) = 0.9.
  expect_error([](auto& d) { d["object"]["elements"][0]["damper_length"] = 0.9; },
               {"object.elements[0]", "damper length must be in (0, l(0) = 0.9"});
  expect_error(
      [](auto& d) {
        d["object"]["elements"][0]["damper_length"] = 0.1;
        d["object"]["elements"][0]["a"] = 0.5;
      },
      {"object.elements[0].a", "not both"});
}

TEST(ScenarioErrors, TimeStep) {
  expect_error([](auto& d) { d["time"]["dt_s"] = 0; }, {"time.dt_s", "must be > 0"});
  expect_error([](auto& d) { d["time"]["dt_s"] = -1e-6; }, {"time.dt_s", "must be > 0"});
  expect_error([](auto& d) { d["time"]["duration_s"] = -1; }, {"time.duration_s", "must be >= 0"});
  // Jury's bound for point 1 (model.md): a = k_eff / m = (40 * 20 / 26) / 0.002, b = 2 c_eff / m
  // = 2 (120 / 26) / 0.002, dt < 8 / (b + sqrt(b^2 + 16 a)) = 8.64e-4 s.
  expect_error([](auto& d) { d["time"]["dt_s"] = 1e-3; },
               {"time.dt_s: 0.001 s", "is not below the semi-implicit-euler stability bound",
                "0.000864", "point 1", "allow_unstable_dt"});
}

TEST(ScenarioErrors, NonFiniteNumbers) {
  // JSON has no NaN or infinity; a number too large for a double is refused as it is read.
  const std::string path = rheosim::testing::test_temp_dir() + "/overflow.json";
  std::ofstream(path) << R"({"object": {"nodes": [{"x": [0,0,0], "mass": 1},)"
                      << "\n"
                      << R"({"x": [1e999,0,0], "mass": 1}], "elements": []}})";
  try {
    load_scenario_document(path, {});
    FAIL() << "an overflowing number was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("1e999"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
  // Values computed from others (here m g with a huge g) are checked too.
  nlohmann::json doc = good();
  doc["time"]["dt_s"] = 1e-320;     // denormal, finite, positive: accepted by the reader...
  doc["time"]["duration_s"] = 1.0;  // ...but a run of 1e320 steps is not
  EXPECT_NE(scenario_error(doc).find("time.duration_s"), std::string::npos) << scenario_error(doc);
}

TEST(ScenarioErrors, LoadsAndSelectors) {
  expect_error([](auto& d) { d["loads"][0]["end_s"] = 0; },
               {"loads[0].end_s", "later than start_s"});
  expect_error([](auto& d) { d["loads"][0]["nodes"] = {7}; },
               {"loads[0].nodes", "node 7 does not exist"});
  expect_error([](auto& d) { d["loads"][0]["nodes"] = nlohmann::json::array(); },
               {"loads[0].nodes", "empty"});
  expect_error(
      [](auto& d) {
        d["loads"][0]["nodes"] = {{"face", "q+"}};
      },
      {"loads[0].nodes.face", "'q+'"});
  expect_error(
      [](auto& d) {
        d["loads"][0]["nodes"] = {{"box", {{"min", {5, 5, 5}}, {"max", {6, 6, 6}}}}};
      },
      {"loads[0].nodes", "selects no points"});
  expect_error([](auto& d) { d["loads"][0]["type"] = "pressure"; },
               {"loads[0].type", "'pressure'"});
  expect_error(
      [](auto& d) {
        d["loads"][0] = {{"type", "indenter"}, {"nodes", {0}}, {"path", {{0, 0}, {0.1, 0.01}}}};
      },
      {"loads[0].nodes", "both fixed and driven"});
  expect_error(
      [](auto& d) {
        d["loads"][0] = {{"type", "indenter"}, {"nodes", {1}}, {"path", {{0, 0}, {0, 0.01}}}};
      },
      {"loads[0].path[1]", "increase"});
  expect_error(
      [](auto& d) {
        d["loads"][0] = {
            {"type", "indenter"}, {"nodes", {1}}, {"direction", {0, 0, 0}}, {"path", {{0, 0}}}};
      },
      {"loads[0].direction", "zero"});
}

TEST(ScenarioErrors, LatticeSpecs) {
  auto lattice = [](nlohmann::json l) {
    nlohmann::json d = {{"object", {{"lattice", l}}}};
    return scenario_error(d);
  };
  nlohmann::json l = {{"nx", 3},
                      {"ny", 3},
                      {"nz", 3},
                      {"spacing_m", 0.01},
                      {"total_mass_kg", 0.1},
                      {"material", {{"k1", 100}, {"c1", 1}, {"c2", 10}}}};
  EXPECT_EQ(lattice(l), "");
  nlohmann::json bad = l;
  bad["nx"] = 0;
  EXPECT_NE(lattice(bad).find("nx"), std::string::npos);
  bad = l, bad["spacing_m"] = -1;
  EXPECT_NE(lattice(bad).find("object.lattice.spacing_m"), std::string::npos);
  bad = l, bad.erase("total_mass_kg");
  EXPECT_NE(lattice(bad).find("total_mass_kg"), std::string::npos);
  bad = l, bad["material"]["c2"] = 0;
  EXPECT_NE(lattice(bad).find("object.lattice.material: c2"), std::string::npos);
  bad = l, bad["diagonals"] = "edge";
  EXPECT_NE(lattice(bad).find("object.lattice.diagonals"), std::string::npos);
  bad = l, bad["material"]["damper_share"] = 1.0;
  EXPECT_NE(lattice(bad).find("damper_share"), std::string::npos);
}

TEST(ScenarioErrors, UnreadableAndMalformedFiles) {
  try {
    load_scenario_document("/nonexistent/scenario.json", {});
    FAIL() << "a missing file was read";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read '/nonexistent/scenario.json'"),
              std::string::npos)
        << e.what();
  }
  const std::string path = rheosim::testing::test_temp_dir() + "/malformed.json";
  std::ofstream(path) << "{\n  \"time\": {\"dt_s\": 1e-5,}\n}\n";
  try {
    load_scenario_document(path, {});
    FAIL() << "malformed JSON was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "[1, 2]";
  EXPECT_THROW(load_scenario_document(path, {}), ConfigError);
}

}  // namespace
}  // namespace rheosim
