#include "platform/explore/regression_suite.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "platform/explore/process_pool.hpp"
#include "platform/explore/sweep_runner.hpp"
#include "platform/platform_config.hpp"
#include "sw/io/text_output.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/scenario.hpp"
#include "sw/scenario/scenario_file.hpp"
#include "sw/util/format.hpp"

namespace rheosim::explore {

namespace fs = std::filesystem;

namespace {

// A case name as a file name: letters, digits, '.', '_' and '-' kept, anything else '_'; never
// hidden, never empty.
std::string file_stem_of(const std::string& name) {
  std::string stem;
  for (char c : name)
    stem +=
        std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ? c : '_';
  if (stem.empty() || stem.front() == '.') stem.insert(stem.begin(), '_');
  return stem;
}

std::map<std::string, double> read_tolerances(const ConfigObject& parent, const char* key,
                                              std::map<std::string, double> tolerances) {
  if (!parent.has(key)) return tolerances;
  const ConfigObject c = parent.object(key);
  const std::vector<std::string>& known = baseline_figure_keys();
  for (auto it = parent.value(key).begin(); it != parent.value(key).end(); ++it) {
    if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
      std::string list;
      for (const std::string& k : known)
        list += (list.empty() ? "" : ", ") + k;
      c.fail(it.key(), "is not a timing figure of a baseline (" + list + ")");
    }
    tolerances[it.key()] = c.non_negative(it.key(), 0.0);
  }
  c.finish();
  return tolerances;
}

// The scenario as the case runs it, checked as `rheosim run` checks it.
nlohmann::json case_document(const RegressionCase& rc) {
  std::vector<std::string> overrides;
  for (const auto& [key, value] : rc.settings)
    overrides.push_back(key + "=" + value.dump());
  nlohmann::json document =
      load_scenario_document(rc.scenario_path, platform::canonical_overrides(overrides));
  const ConfigObject root(document, "");
  read_scenario(root);
  // The golden model ignores the co-simulation's sections but checks them too.
  platform::read_platform_config(root);
  root.finish();
  return document;
}

}  // namespace

RegressionSuite read_regression_suite(const std::string& file) {
  const nlohmann::json json = read_json_file(file);
  if (!json.is_object()) throw ConfigError(file + ": a suite is a JSON object");
  const ConfigObject root(json, "");
  RegressionSuite suite;
  suite.file = file;
  suite.name = root.string("name", fs::path(file).stem().string());
  root.string("description", "");  // for people
  const std::map<std::string, double> suite_tolerance =
      read_tolerances(root, "timing_tolerance", {});
  const fs::path folder = fs::path(file).parent_path();
  std::set<std::string> names, stems;
  const std::vector<ConfigObject> cases = root.objects("cases");
  if (cases.empty()) root.fail("cases", "holds no case");
  for (const ConfigObject& c : cases) {
    RegressionCase rc;
    rc.name = c.string("name");
    if (rc.name.empty()) c.fail("name", "is empty");
    if (rc.name.size() > kMaxCaseNameBytes)
      c.fail("name", "'" + summarize_text(rc.name) + "' is " + std::to_string(rc.name.size()) +
                         " bytes long, more than a case name may be (" +
                         std::to_string(kMaxCaseNameBytes) +
                         "): it names the case's folder and baseline file");
    if (!names.insert(rc.name).second) c.fail("name", "'" + rc.name + "' names two cases");
    rc.file_stem = file_stem_of(rc.name);
    if (!stems.insert(rc.file_stem).second)
      c.fail("name", "'" + rc.name + "' has the file name '" + rc.file_stem +
                         "' of another case: names differing only in punctuation collide");
    rc.scenario = c.string("scenario");
    rc.scenario_path =
        (fs::path(rc.scenario).is_absolute() ? fs::path(rc.scenario) : folder / rc.scenario)
            .lexically_normal()
            .string();
    rc.command = c.choice("command", {"run", "golden"}, "run");
    c.string("description", "");
    if (c.has("set")) {
      const nlohmann::json& set = c.value("set");
      if (!set.is_object()) c.fail("set", "must be an object of dotted keys and values");
      for (auto it = set.begin(); it != set.end(); ++it) {
        if (it.key().empty() || it.key().find('=') != std::string::npos)
          c.fail("set", "'" + it.key() + "' is not a dotted key");
        rc.settings.emplace_back(it.key(), it.value());
      }
    }
    rc.timing_tolerance = read_tolerances(c, "timing_tolerance", suite_tolerance);
    c.finish();
    try {
      rc.document = case_document(rc);
    } catch (const std::exception& e) {  // ConfigError, ObjectError: they name the key
      throw ConfigError(c.path() + " ('" + rc.name + "'): " + rc.scenario_path + ": " + e.what());
    }
    suite.cases.push_back(std::move(rc));
  }
  root.finish();
  return suite;
}

nlohmann::json baseline_figures(const nlohmann::json& report) {
  std::vector<std::pair<std::string, nlohmann::json>> flat;
  flatten_report(report, "", flat);
  nlohmann::json figures = nlohmann::json::object();
  for (const std::string& key : baseline_figure_keys())
    for (const auto& [k, v] : flat)
      if (k == key && v.is_number()) figures[key] = v;
  return figures;
}

namespace {

// Our own files (report.json, result.json): damaged or replaced ones read as null.
nlohmann::json read_json(const fs::path& file) {
  return read_json_file_or_null(file.string());
}

// A string member of a report of ours, or `fallback` where it is missing or not a string.
std::string text_at(const nlohmann::json& object, const char* key, const std::string& fallback) {
  if (!object.is_object()) return fallback;
  const auto it = object.find(key);
  return it != object.end() && it->is_string() ? it->get<std::string>() : fallback;
}

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", s);
  return text;
}

void write_summary_csv(const fs::path& file, const std::vector<CaseResult>& results,
                       const std::vector<bool>& done) {
  std::string out = "case,result,failure_type,exit_code,seconds,reused,message";
  for (const std::string& k : baseline_figure_keys())
    out += "," + k;
  out += "\n";
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (!done[i]) continue;
    const CaseResult& r = results[i];
    out += csv_field(r.regression_case->name) + "," + (r.passed ? "passed" : "failed") + "," +
           r.failure_type + "," + std::to_string(r.exit_code) + "," + seconds_text(r.seconds) +
           "," + (r.reused ? "yes" : "no") + "," + csv_field(r.message);
    for (const std::string& k : baseline_figure_keys())
      out += "," + (r.figures.contains(k) ? format_double(r.figures[k].get<double>()) : "");
    out += "\n";
  }
  write_file_atomically(file.string(), out);
}

std::vector<std::string> case_arguments(const RegressionCase& rc, const RegressOptions& o,
                                        const fs::path& dir) {
  std::vector<std::string> args = {o.executable, rc.command, rc.scenario_path,
                                   "-q",         "--out",    dir.string()};
  for (const auto& [key, value] : rc.settings) {
    args.push_back("--set");
    args.push_back(key + "=" + value.dump());
  }
  return args;
}

void add_failure(CaseResult& r, const std::string& type, const std::string& message) {
  if (r.failure_type.empty()) r.failure_type = type;
  r.message += (r.message.empty() ? "" : "; ") + message;
  r.passed = false;
}

// Judges a finished case from its exit code, its report and the baseline.
void judge(CaseResult& r, const fs::path& dir, const RegressOptions& o) {
  const RegressionCase& rc = *r.regression_case;
  const nlohmann::json report = read_json(dir / "report.json");
  r.passed = true;
  r.failure_type.clear();
  r.message.clear();
  r.figures = report.is_object() ? baseline_figures(report) : nlohmann::json::object();
  const std::string log = (dir / "log.txt").string();
  switch (r.exit_code) {
    case 0:
      break;
    case 3:
      add_failure(r, "numerics",
                  "numerics out of tolerance: " +
                      (report.is_object() && report.contains("numerics")
                           ? text_at(report["numerics"], "tolerance_failure", "")
                           : log_tail(log)));
      break;
    case 1:
      add_failure(r, "run", "run stopped: " + text_at(report, "error", log_tail(log)));
      break;
    case 2:  // the suite checked the scenario; the case's process still refused it
      add_failure(r, "input", "bad input: " + log_tail(log));
      break;
    default:
      add_failure(r, "crash",
                  "exited with code " + std::to_string(r.exit_code) + ": " + log_tail(log));
  }
  if (!o.baseline_dir || o.update_baseline || text_at(report, "status", "") != "ok") return;
  const fs::path file = fs::path(*o.baseline_dir) / (rc.file_stem + ".json");
  nlohmann::json baseline;
  try {
    baseline = read_baseline(file.string());
  } catch (const BaselineError& e) {
    add_failure(r, "baseline", e.what());
    return;
  }
  // A figure the baseline holds as text ("NaN", "abc") is the file's fault: named with it.
  for (auto it = baseline.begin(); it != baseline.end();) {
    if (it.value().is_number()) {
      ++it;
      continue;
    }
    add_failure(r, "baseline",
                "baseline '" + file.string() + "': " + summarize_text(it.key()) + ": " +
                    summarize_text(it.value().dump()) + " is not a number");
    it = baseline.erase(it);
  }
  const std::vector<std::string> differences =
      compare_figures(r.figures, baseline, rc.timing_tolerance);
  for (const std::string& d : differences)
    add_failure(r, "timing", d);
}

void write_baseline(const RegressionCase& rc, const CaseResult& r, const fs::path& file) {
  nlohmann::json settings = nlohmann::json::object();
  for (const auto& [k, v] : rc.settings)
    settings[k] = v;
  // Only "figures" is compared; the rest says what the figures are of.
  const nlohmann::json baseline = {{"case", rc.name},
                                   {"scenario", rc.scenario},
                                   {"command", rc.command},
                                   {"set", settings},
                                   {"figures", r.figures}};
  write_file_atomically(file.string(), baseline.dump(2) + "\n");
}

}  // namespace

RegressSummary run_regression(const RegressionSuite& suite, const RegressOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path out = fs::absolute(o.out_dir);
  std::error_code ec;
  fs::create_directories(out / "cases", ec);
  if (ec) throw ConfigError("--out: cannot create '" + o.out_dir + "': " + ec.message());
  // As a sweep's: two suites writing one folder would read each other's half-written cases.
  const DirectoryLock lock(out.string(), "rheosim regress " + summarize_text(suite.file, 300));
  if (o.update_baseline && !o.baseline_dir)
    throw ConfigError("--update-baseline needs --baseline DIR to write to");
  if (o.baseline_dir && o.update_baseline) {
    fs::create_directories(*o.baseline_dir, ec);
    if (ec)
      throw ConfigError("--baseline: cannot create '" + *o.baseline_dir + "': " + ec.message());
  } else if (o.baseline_dir && !fs::is_directory(*o.baseline_dir)) {
    throw ConfigError("--baseline: '" + *o.baseline_dir +
                      "' is not a directory (write one with --update-baseline)");
  }

  RegressSummary summary;
  summary.cases.resize(suite.cases.size());
  std::vector<bool> done(suite.cases.size(), false);
  std::vector<fs::path> dirs;
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < suite.cases.size(); ++i) {
    const RegressionCase& rc = suite.cases[i];
    CaseResult& r = summary.cases[i];
    r.regression_case = &rc;
    dirs.push_back(out / "cases" / rc.file_stem);
    fs::create_directories(dirs[i]);
    // result.json is written after the case's process ended; its inputs must be today's. Only
    // a run that passed is reused, with its report: one that failed may have failed for a
    // reason outside it (a full disk, a kill) and runs again.
    const nlohmann::json previous = read_json(dirs[i] / "result.json");
    const nlohmann::json previous_report = read_json(dirs[i] / "report.json");
    if (text_at(previous, "command", "") == rc.command && previous.contains("document") &&
        previous["document"] == rc.document && previous.contains("exit_code") &&
        previous["exit_code"] == 0 && text_at(previous_report, "status", "") == "ok") {
      r.reused = true;
      r.exit_code = 0;
      r.seconds = previous["seconds"].is_number() ? previous["seconds"].get<double>() : 0.0;
      judge(r, dirs[i], o);
      done[i] = true;
      ++summary.reused;
    } else {
      fs::remove(dirs[i] / "result.json");
      fs::remove(dirs[i] / "report.json");
      pending.push_back(i);
    }
  }
  const fs::path summary_csv = out / "summary.csv";
  write_summary_csv(summary_csv, summary.cases, done);

  const int jobs = std::max(1, o.jobs);
  ProcessPool pool(jobs);
  for (std::size_t index : pending) {
    const RegressionCase& rc = suite.cases[index];
    pool.submit(
        case_arguments(rc, o, dirs[index]), (dirs[index] / "log.txt").string(),
        [&, index](int code, double seconds) {
          CaseResult& r = summary.cases[index];
          r.exit_code = code;
          r.seconds = seconds;
          judge(r, dirs[index], o);
          done[index] = true;
          // Killed or crashed cases are run again next time; finished ones are kept.
          if (code < 128 && code != 127) {
            const nlohmann::json result = {{"exit_code", code},
                                           {"seconds", seconds},
                                           {"command", suite.cases[index].command},
                                           {"document", suite.cases[index].document}};
            write_file_atomically((dirs[index] / "result.json").string(), result.dump(2) + "\n");
          }
          write_summary_csv(summary_csv, summary.cases, done);
          if (o.progress) {
            std::size_t finished = 0, failed = 0;
            for (std::size_t k = 0; k < done.size(); ++k)
              finished += done[k], failed += done[k] && !summary.cases[k].passed;
            const double elapsed =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            std::fprintf(stderr,
                         "\rregress: %zu/%zu cases done (%zu failed), %zu running, %.0f s "
                         "elapsed   ",
                         finished, done.size(), failed, pool.running(), elapsed);
            std::fflush(stderr);
          }
        });
  }
  pool.run();
  if (o.progress && !pending.empty()) std::fputc('\n', stderr);

  for (std::size_t i = 0; i < summary.cases.size(); ++i) {
    const CaseResult& r = summary.cases[i];
    if (r.passed)
      ++summary.passed;
    else
      ++summary.failed;
    if (o.update_baseline && r.exit_code == 0) {
      const fs::path file = fs::path(*o.baseline_dir) / (suite.cases[i].file_stem + ".json");
      write_baseline(suite.cases[i], r, file);
      summary.baselines_written.push_back(file.string());
    }
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

std::string xml_escape(const std::string& text) {
  std::string out;
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  const char* const replacement = "\xEF\xBF\xBD";  // U+FFFD
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = s[i];
    if (c < 0x80) {
      switch (c) {
        case '&':
          out += "&amp;";
          break;
        case '<':
          out += "&lt;";
          break;
        case '>':
          out += "&gt;";
          break;
        case '"':
          out += "&quot;";
          break;
        case '\'':
          out += "&apos;";
          break;
        case '\t':
          out += "&#9;";
          break;  // kept as tab in attributes too
        case '\n':
          out += "&#10;";
          break;
        case '\r':
          out += "&#13;";
          break;
        default:
          out += c < 0x20 || c == 0x7F ? replacement : std::string(1, static_cast<char>(c));
      }
      ++i;
      continue;
    }
    // A well-formed UTF-8 sequence of a character XML allows, or U+FFFD for each bad byte.
    std::size_t length = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c < 0xE0 ? 2 : 0;
    if (c >= 0xF5) length = 0;
    std::uint32_t code = length == 2 ? c & 0x1F : length == 3 ? c & 0x0F : c & 0x07;
    bool ok = length > 0 && i + length <= n;
    for (std::size_t k = 1; ok && k < length; ++k) {
      ok = (s[i + k] & 0xC0) == 0x80;
      code = (code << 6) | (s[i + k] & 0x3F);
    }
    ok = ok && !(length == 3 && code < 0x800) && !(length == 4 && code < 0x10000) &&
         code <= 0x10FFFF && !(code >= 0xD800 && code <= 0xDFFF) && code != 0xFFFE &&
         code != 0xFFFF;
    if (ok) {
      out.append(text, i, length);
      i += length;
    } else {
      out += replacement;
      ++i;
    }
  }
  return out;
}

std::string junit_xml(const RegressionSuite& suite, const RegressSummary& summary) {
  const std::string tests = std::to_string(summary.cases.size());
  const std::string failures = std::to_string(summary.failed);
  const std::string name = xml_escape(suite.name);
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  xml += "<testsuites name=\"" + name + "\" tests=\"" + tests + "\" failures=\"" + failures +
         "\" errors=\"0\" time=\"" + seconds_text(summary.seconds) + "\">\n";
  xml += "  <testsuite name=\"" + name + "\" tests=\"" + tests + "\" failures=\"" + failures +
         "\" errors=\"0\" skipped=\"0\" time=\"" + seconds_text(summary.seconds) + "\">\n";
  for (const CaseResult& r : summary.cases) {
    xml += "    <testcase name=\"" + xml_escape(r.regression_case->name) + "\" classname=\"" +
           name + "\" time=\"" + seconds_text(r.seconds) + "\"";
    if (r.passed) {
      xml += "/>\n";
      continue;
    }
    xml += ">\n      <failure type=\"" + xml_escape(r.failure_type) + "\" message=\"" +
           xml_escape(r.message) + "\">" + xml_escape(r.message) + "</failure>\n    </testcase>\n";
  }
  xml += "  </testsuite>\n</testsuites>\n";
  return xml;
}

}  // namespace rheosim::explore
