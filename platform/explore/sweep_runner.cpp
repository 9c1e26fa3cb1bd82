#include "platform/explore/sweep_runner.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "platform/explore/plots.hpp"
#include "platform/explore/process_pool.hpp"
#include "platform/explore/report_columns.hpp"
#include "platform/platform_config.hpp"
#include "sw/io/text_output.hpp"
#include "sw/scenario/config_object.hpp"
#include "sw/scenario/overrides.hpp"

namespace rheosim::explore {

namespace fs = std::filesystem;

std::string shell_quote(const std::string& word) {
  const bool safe = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string("/._-=:+,").find(c) != std::string::npos;
  });
  if (safe) return word;
  const bool control = std::any_of(word.begin(), word.end(), [](char c) {
    return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
  });
  if (!control) {
    std::string q = "'";
    for (char c : word)
      q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  }
  if (word.back() == '\n' || word.back() == '\r')
    throw ConfigError("cannot write '" + summarize_text(word) +
                      "' as one line of a job file: it ends in a line break");
  // printf's %b reads \0NNN as an octal byte and \\ as a backslash; the rest is literal.
  std::string q = "\"$(printf '%b' '";
  for (char c : word) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'') {
      q += "'\\''";
    } else if (c == '\\') {
      q += "\\\\";
    } else if (u < 0x20 || u == 0x7f) {
      char octal[8];
      std::snprintf(octal, sizeof octal, "\\0%03o", u);
      q += octal;
    } else {
      q += c;
    }
  }
  return q + "')\"";
}

DirectoryLock::DirectoryLock(const std::string& dir, const std::string& what) {
  const std::string file = dir + "/.lock";
  // Only a regular file of our own: the holder's note is written into it, and a .lock that is a
  // link or a device must not pass that write on to what it names.
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
  if (fd_ < 0)
    throw ConfigError("cannot lock '" + summarize_text(dir, 4096) + "': " +
                      (errno == ELOOP ? std::string("its .lock is a symbolic link; remove it")
                                      : std::string(std::strerror(errno))));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw ConfigError("cannot lock '" + summarize_text(dir, 4096) +
                      "': its .lock is not a regular file; remove it");
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char holder[512] = {0};
    const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
    std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "";
    while (!who.empty() && (who.back() == '\n' || who.back() == ' '))
      who.pop_back();
    ::close(fd_);
    fd_ = -1;
    throw ConfigError("'" + summarize_text(dir, 4096) + "' is in use by " +
                      (who.empty() ? std::string("another process") : summarize_text(who, 400)) +
                      "; wait for it to finish or use another --out");
  }
  char host[256] = "unknown host";
  ::gethostname(host, sizeof host - 1);
  const std::string holder = what + " (pid " + std::to_string(::getpid()) + " on " + host + ")\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, holder.data(), holder.size(), 0) < 0) {
    // The lock holds without the note; a second sweep then names "another process".
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock; the file stays for the next holder
}

void flatten_report(const nlohmann::json& report, const std::string& prefix,
                    std::vector<std::pair<std::string, nlohmann::json>>& out) {
  for (auto it = report.begin(); it != report.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    // The inputs as run (the document and the effective configuration) are not figures.
    if (key == "scenario_document" || key == "config" || key == "tool") continue;
    if (it.value().is_object()) {
      flatten_report(it.value(), key, out);
    } else if (!it.value().is_array()) {
      out.emplace_back(key, it.value());
    }
  }
}

std::string csv_cell(const nlohmann::json& v) {
  std::string text;
  if (v.is_null()) return "";
  if (v.is_string())
    text = v.get<std::string>();
  else if (v.is_number_float())
    append_double(text, v.get<double>());
  else
    text = v.dump();
  return csv_field(text);
}

namespace {

struct PointState {
  const SweepPoint* point = nullptr;
  fs::path dir;
  bool finished = false;
  std::string status;  // ok, error, failed
  std::string error;
  std::vector<std::pair<std::string, nlohmann::json>> figures;
};

// Our own files (report.json, failure.json, base.json); unreadable or damaged ones read as null.
nlohmann::json read_json(const fs::path& file) {
  return read_json_file_or_null(file.string());
}

// A point is finished when its report (written last, through a rename) or our failure record
// exists.
void load_result(PointState& p) {
  const nlohmann::json report = read_json(p.dir / "report.json");
  // A point stopped by a signal (Ctrl-C on the sweep) is not finished: a resumed sweep runs it
  // again, as one killed before it wrote its report.
  if (report.is_object() && report.value("status", "") != "interrupted") {
    p.finished = true;
    p.status = report.value("status", "error");
    p.error = report.value("error", "");
    p.figures.clear();
    flatten_report(report, "", p.figures);
    return;
  }
  const nlohmann::json failure = read_json(p.dir / "failure.json");
  if (failure.is_object()) {
    p.finished = true;
    p.status = "failed";
    p.error = failure.value("error", "failed");
    p.figures.clear();
  }
}

std::vector<std::string> point_arguments(const SweepSpec& spec, const SweepOptions& o,
                                         const PointState& p, const fs::path& base) {
  std::vector<std::string> args = {o.executable, spec.command, base.string(),
                                   "-q",         "--out",      p.dir.string()};
  for (const auto& [key, value] : p.point->settings) {
    args.push_back("--set");
    args.push_back(key + "=" + value.dump());
  }
  return args;
}

void write_results(const fs::path& file, const std::vector<PointState>& states,
                   const SweepSpec& spec) {
  std::vector<std::string> columns;
  std::set<std::string> seen;
  for (const PointState& s : states)
    for (const auto& [name, _] : s.point->columns)
      if (seen.insert(name).second) columns.push_back(name);
  std::set<std::string> figures;
  for (const PointState& s : states)
    if (s.finished)
      for (const auto& [key, _] : s.figures)
        if (!seen.count(key) && key != "status" && key != "error") figures.insert(key);
  std::string out = "point,status,error";
  for (const std::string& c : columns)
    out += "," + csv_cell(c);
  for (const std::string& f : figures)
    out += "," + csv_cell(f);
  out += "\n";
  for (const PointState& s : states) {
    if (!s.finished) continue;
    std::map<std::string, nlohmann::json> row(s.figures.begin(), s.figures.end());
    for (const auto& [name, value] : s.point->columns)
      row[name] = value;
    out += s.point->id + "," + s.status + "," + csv_cell(s.error);
    for (const std::string& c : columns)
      out += "," + (row.count(c) ? csv_cell(row[c]) : "");
    for (const std::string& f : figures)
      out += "," + (row.count(f) ? csv_cell(row[f]) : "");
    out += "\n";
  }
  (void)spec;
  write_file_atomically(file.string(), out);
}

void progress_line(std::size_t done, std::size_t total, std::size_t failed, std::size_t running,
                   double elapsed, double per_point, int jobs) {
  const std::size_t left = total - done;
  const double eta = per_point * static_cast<double>(left) / std::max(1, jobs);
  std::fprintf(
      stderr,
      "\rsweep: %zu/%zu points done (%zu failed), %zu running, %.0f s elapsed, ~%.0f s left   ",
      done, total, failed, running, elapsed, eta);
  std::fflush(stderr);
}

// Every point's settings checked before any runs, as its command will check them: one bad key
// or value is one clear refusal up front, not a sweep of failed points.
void validate_points(const SweepSpec& spec, const std::vector<PointState>& states,
                     const SweepOptions& o) {
  // A point's settings become arguments of its process: each must fit Linux's limit on one
  // argument (128 KiB) with room to spare.
  constexpr std::size_t kMaxSettingBytes = 65536;
  for (const PointState& s : states) {
    std::string where = "point " + s.point->id;
    std::string shown;
    for (const auto& [key, value] : s.point->columns)
      shown += (shown.empty() ? "" : ", ") + key + "=" + value.dump();
    where += " (" + summarize_text(shown) + ")";
    for (const auto& [key, value] : s.point->settings) {
      const std::string text = value.dump();
      if (key.size() + text.size() > kMaxSettingBytes)
        throw ConfigError(where + ": setting '" + summarize_text(key) + "' is " +
                          std::to_string(key.size() + text.size()) +
                          " bytes long, more than a setting may be (" +
                          std::to_string(kMaxSettingBytes) + "): " + summarize_text(text));
    }
    if (!o.validate_point) continue;
    nlohmann::json document = spec.base;
    try {
      for (const auto& [key, value] : s.point->settings)
        apply_override(document, platform::canonical_override(key + "=" + value.dump()));
      o.validate_point(document);
    } catch (const ConfigError& e) {
      throw ConfigError(where + ": " + e.what());
    }
  }
}

// Every column a plot names must be one results.csv will have: the sweep's own (point, status,
// error, the points' settings) or a figure of the points' reports. Found now, not after the
// last point ran.
void check_plot_columns(const SweepSpec& spec, const std::vector<PointState>& states) {
  std::vector<std::string> own = {"point", "status", "error"};
  for (const PointState& s : states)
    for (const auto& [name, _] : s.point->columns)
      if (std::find(own.begin(), own.end(), name) == own.end()) own.push_back(name);
  std::vector<std::string> known = own;
  for (const std::string& c : report_columns(spec.command))
    if (c.find('*') == std::string::npos) known.push_back(c);
  for (std::size_t i = 0; i < spec.plots.size(); ++i) {
    const PlotSpec& plot = spec.plots[i];
    std::vector<std::pair<std::string, std::string>> named = {{"x", plot.x}};
    for (const std::string& y : plot.y)
      named.emplace_back("y", y);
    for (const std::string& series : plot.series)
      named.emplace_back("series", series);
    if (!plot.transition.empty()) named.emplace_back("transition", plot.transition);
    for (const auto& [role, column] : named) {
      if (std::find(own.begin(), own.end(), column) != own.end() ||
          is_report_column(spec.command, column))
        continue;
      std::string settings;
      for (std::size_t k = 3; k < own.size(); ++k)
        settings += (settings.empty() ? "" : ", ") + own[k];
      throw ConfigError("plots[" + std::to_string(i) + "] ('" + summarize_text(plot.name) +
                        "'): " + role + " '" + summarize_text(column) +
                        "' is not a column results.csv will have" + did_you_mean(column, known) +
                        "; its columns are point, status, error, the points' settings (" +
                        summarize_text(settings, 300) + ") and the figures of a '" + spec.command +
                        "' report (docs/exploration.md)");
    }
  }
}

}  // namespace

SweepSummary run_sweep(const SweepSpec& spec, const SweepOptions& o) {
  const std::uint64_t count = count_points(spec);
  if (count > o.max_points)
    throw ConfigError("the sweep has " + std::to_string(count) + " points, more than " +
                      std::to_string(o.max_points) +
                      " (raise the cap with --max-points if that is meant)");
  const std::vector<SweepPoint> points = expand_points(spec);
  std::vector<PointState> states;
  std::set<std::string> ids;
  const fs::path out = fs::absolute(o.out_dir);
  for (const SweepPoint& p : points)
    if (ids.insert(p.id).second) {
      PointState state;
      state.point = &p;
      state.dir = out / "points" / p.id;
      states.push_back(std::move(state));
    }
  validate_points(spec, states, o);
  check_plot_columns(spec, states);

  std::error_code ec;
  fs::create_directories(out / "points", ec);
  if (ec) throw ConfigError("--out '" + summarize_text(o.out_dir, 4096) + "': " + ec.message());
  const DirectoryLock lock(out.string(), "rheosim sweep " + summarize_text(spec.source, 300));
  // The base scenario is written once; a directory holding another base is not mixed in.
  const fs::path base = out / "base.json";
  const nlohmann::json previous = read_json(base);
  if (previous.is_object() && previous != spec.base)
    throw ConfigError("'" + o.out_dir +
                      "' holds a sweep of a different base scenario: use another --out");
  if (!previous.is_object()) write_file_atomically(base.string(), spec.base.dump(2) + "\n");

  SweepSummary summary;
  summary.points = states.size();
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < states.size(); ++i) {
    PointState& s = states[i];
    if (fs::exists(s.dir, ec)) load_result(s);  // folders exist only for points once started
    // Retried: a point that could not run, and one whose run stopped (a full disk stops a run
    // with a report saying why, as a collapse does).
    if (s.finished && s.status != "ok" && o.retry_failed) {
      fs::remove(s.dir / "failure.json", ec);
      s.finished = false;
    }
    if (s.finished)
      ++summary.already_done;
    else
      pending.push_back(i);
  }
  // A point's folder and its settings, when it is about to run (or be handed out as a job).
  auto prepare = [&](const PointState& s) {
    fs::create_directories(s.dir);
    nlohmann::json settings = nlohmann::json::object();
    for (const auto& [k, v] : s.point->settings)
      settings[k] = v;
    write_file_atomically((s.dir / "point.json").string(), settings.dump(2) + "\n");
  };

  if (o.emit_jobs) {
    std::string jobs;
    for (std::size_t i : pending) {
      std::string line;
      for (const std::string& a : point_arguments(spec, o, states[i], base))
        line += (line.empty() ? "" : " ") + shell_quote(a);
      jobs += line + " > " + shell_quote((states[i].dir / "log.txt").string()) + " 2>&1\n";
    }
    for (std::size_t i : pending)
      prepare(states[i]);
    write_file_atomically(*o.emit_jobs, jobs);
    return summary;
  }

  const fs::path results = out / "results.csv";
  write_results(results, states, spec);
  const auto start = std::chrono::steady_clock::now();
  const int jobs = std::max(1, o.jobs);
  ProcessPool pool(jobs);
  std::size_t finished_now = 0;
  double busy_seconds = 0.0;
  for (std::size_t index : pending) {
    PointState& s = states[index];
    pool.submit(
        point_arguments(spec, o, s, base), (s.dir / "log.txt").string(),
        [&, index](int code, double seconds) {
          PointState& p = states[index];
          busy_seconds += seconds;
          load_result(p);
          if (!p.finished) {
            // No report: the point's process could not read its input or died. Record why.
            const nlohmann::json failure = {
                {"error", "point failed (exit code " + std::to_string(code) +
                              "): " + log_tail((p.dir / "log.txt").string())},
                {"exit_code", code}};
            write_file_atomically((p.dir / "failure.json").string(), failure.dump(2) + "\n");
            load_result(p);
          }
          ++summary.ran;
          ++finished_now;
          write_results(results, states, spec);
          if (o.progress) {
            std::size_t done = 0, failed = 0;
            for (const PointState& q : states)
              done += q.finished, failed += q.finished && q.status != "ok";
            const double elapsed =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            progress_line(done, states.size(), failed, pool.running(), elapsed,
                          busy_seconds / static_cast<double>(finished_now), jobs);
          }
        },
        [&, index] {
          prepare(states[index]);
          std::error_code gone;
          fs::remove(states[index].dir / "report.json", gone);
        });
  }
  pool.run();
  if (o.progress) std::fputc('\n', stderr);
  for (const PointState& s : states)
    summary.failed += s.finished && s.status != "ok";
  PlotFiles plots = draw_plots(spec.plots, results.string(), (out / "plots").string());
  summary.plots = std::move(plots.images);
  summary.plot_failures = std::move(plots.failures);
  return summary;
}

}  // namespace rheosim::explore
