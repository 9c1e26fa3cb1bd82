#include "platform/explore/plots.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <unistd.h>

#include "platform/explore/process_pool.hpp"
#include "sw/io/csv_reader.hpp"
#include "sw/io/output_set.hpp"
#include "sw/io/text_output.hpp"
#include "sw/util/format.hpp"

namespace rheosim::explore {

namespace fs = std::filesystem;

std::vector<std::vector<std::string>> read_csv_file(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  try {
    for (CsvRecord& record : parse_csv(read_text_file(path)))
      rows.push_back(std::move(record.cells));
  } catch (const std::runtime_error&) {
    // An unreadable file is an empty table: callers check the rows they need.
  }
  return rows;
}

std::vector<std::pair<double, double>> pareto_front(std::vector<std::pair<double, double>> points) {
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : a.second > b.second;
  });
  std::vector<std::pair<double, double>> front;
  for (const auto& p : points)
    if (front.empty() || p.second > front.back().second) front.push_back(p);
  return front;
}

namespace {

std::string number(double v) {
  std::string s;
  append_double(s, v);
  return s;
}

// A gnuplot string constant holding `s` as plain text. Single quotes, because gnuplot runs
// `backquoted` commands inside double quotes (and titles come from shared sweep files); a
// single quote is written twice; control characters, which would end the command, become
// spaces.
std::string gp_string(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += '\'';
    q += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
  }
  return q + "'";
}

// A text field of a gnuplot data file: double-quoted (data files are not commands, so nothing
// in them is run), with the characters that would end it replaced.
std::string gp_data_string(const std::string& s) {
  std::string q = "\"";
  for (char c : s)
    q += c == '"' ? '\'' : static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
  return q + "\"";
}

bool numeric(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

bool have_gnuplot() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && ::access((dir + "/gnuplot").c_str(), X_OK) == 0) return true;
  return false;
}

// The first `head` and the last `tail` bytes of a file ("" for a part it does not have).
std::pair<std::string, std::string> ends_of(const std::string& path, std::size_t head,
                                            std::size_t tail) {
  std::ifstream in(path, std::ios::binary);
  std::string first(head, '\0'), last(tail, '\0');
  if (!in.read(first.data(), static_cast<std::streamsize>(head))) first.clear();
  in.clear();
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < static_cast<std::streamoff>(tail)) return {first, ""};
  in.seekg(size - static_cast<std::streamoff>(tail));
  if (!in.read(last.data(), static_cast<std::streamsize>(tail))) last.clear();
  return {first, last};
}

// Why an image gnuplot says it wrote is not whole ("" when it is): gnuplot exits 0 on a full
// disk, leaving a file cut anywhere. A PNG ends with its IEND chunk, an SVG with </svg>.
std::string image_problem(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "was not written";
  if (path.size() > 4 && path.compare(path.size() - 4, 4, ".png") == 0) {
    const auto [head, tail] = ends_of(path, 8, 12);
    if (head != std::string("\x89PNG\r\n\x1a\n", 8)) return "is not a PNG file";
    if (tail != std::string("\0\0\0\0IEND\xAE\x42\x60\x82", 12))
      return "is cut short (no PNG end chunk): a full disk?";
    return "";
  }
  auto [head, tail] = ends_of(path, 0, std::min<std::uintmax_t>(64, fs::file_size(path, ec)));
  while (!tail.empty() && std::isspace(static_cast<unsigned char>(tail.back())))
    tail.pop_back();
  if (tail.size() < 6 || tail.compare(tail.size() - 6, 6, "</svg>") != 0)
    return "is cut short (no closing </svg>): a full disk?";
  return "";
}

// One plot: NAME.dat and NAME.gp written, gnuplot run on the script (in the folder, argv, no
// shell, its remarks to NAME.log), and the images checked, all in the staging folder of an
// OutputSet published into `out_dir` together: an earlier plot of this name never stays beside
// new data. A failed plot still publishes its data, script and log (not its images) and
// returns why, naming the file; "" when both images are whole.
std::string gnuplot_plot(const std::string& out_dir, const std::string& name,
                         const std::string& data, const std::string& script) {
  const std::vector<std::string> images = {name + ".png", name + ".svg"};
  OutputSet set(out_dir, {name + ".dat", name + ".gp", name + ".log", images[0], images[1]}, "");
  const std::string shown = (fs::path(out_dir) / name).string();
  std::string problem;
  try {
    write_file_atomically(set.path(name + ".dat"), data);
    write_file_atomically(set.path(name + ".gp"), script);
  } catch (const std::runtime_error& e) {
    return set.in_final_terms(e.what());
  }
  const int code = run_process({"gnuplot", name + ".gp"}, set.staging(), set.path(name + ".log"));
  if (code != 0) {
    problem = "gnuplot failed (exit code " + std::to_string(code) + ") on " + shown + ".gp";
  } else {
    for (const std::string& image : images) {
      const std::string why = image_problem(set.path(image));
      if (why.empty()) continue;
      problem = "'" + (fs::path(out_dir) / image).string() + "' " + why;
      break;
    }
  }
  if (!problem.empty()) {
    for (const std::string& image : images)
      std::remove(set.path(image).c_str());
    problem += " (see " + shown + ".log)";
  }
  try {
    set.publish();
  } catch (const std::runtime_error& e) {
    return set.in_final_terms(e.what());
  }
  return problem;
}

struct Row {
  std::string x_text;
  double x = 0;
  std::vector<double> y;
  std::string transition;
};

}  // namespace

namespace {

// A reference line of a plot: horizontal (at y) or vertical (at x).
struct RefLine {
  bool vertical = false;
  double at = 0;
  std::string label, color;
};

// Seconds shown in the unit that suits their size: the factor and the unit's name.
struct TimeScale {
  double factor = 1;
  std::string unit = "s";
};

bool is_seconds_column(const std::string& c) {
  auto ends = [&](const std::string& t) {
    return c.size() >= t.size() && c.compare(c.size() - t.size(), t.size(), t) == 0;
  };
  return ends("_s") && !ends("_per_s");
}

TimeScale time_scale(double largest) {
  if (!(largest > 0) || !std::isfinite(largest)) return {};
  if (largest < 1e-6) return {1e9, "ns"};
  if (largest < 1e-3) return {1e6, "µs"};
  if (largest < 1) return {1e3, "ms"};
  return {};
}

// The label with its "[s]" in the scale's unit (appended when it names none).
std::string scaled_label(const std::string& label, const TimeScale& scale) {
  if (scale.unit == "s") return label;
  const std::size_t at = label.find("[s]");
  if (at == std::string::npos) return label + " [" + scale.unit + "]";
  return label.substr(0, at) + "[" + scale.unit + "]" + label.substr(at + 3);
}

// The one value a column holds in the drawn rows, if it holds one.
std::optional<double> constant_column(const std::vector<std::vector<std::string>>& table,
                                      const std::vector<std::size_t>& rows, int c) {
  if (c < 0) return std::nullopt;
  std::optional<double> value;
  for (std::size_t r : rows) {
    double v = 0;
    if (!numeric(table[r][c], v)) return std::nullopt;
    if (value && *value != v) return std::nullopt;
    value = v;
  }
  return value;
}

}  // namespace

std::string engineering_text(double v, const std::string& unit) {
  static const char* const kPrefixes[] = {"a", "f", "p", "n", "µ", "m", "", "k", "M", "G", "T"};
  char buffer[64];
  if (v == 0 || !std::isfinite(v)) {
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return std::string(buffer) + (unit.empty() ? "" : " " + unit);
  }
  int exponent3 = static_cast<int>(std::floor(std::log10(std::abs(v)) / 3.0));
  double mantissa = v / std::pow(10.0, 3 * exponent3);
  // Rounding to four digits can carry into the next prefix (999.96 -> 1000).
  std::snprintf(buffer, sizeof buffer, "%.4g", mantissa);
  if (std::abs(std::strtod(buffer, nullptr)) >= 1000) ++exponent3, mantissa /= 1000;
  if (exponent3 < -6 || exponent3 > 4) {
    std::snprintf(buffer, sizeof buffer, "%.4g", v);
    return std::string(buffer) + (unit.empty() ? "" : " " + unit);
  }
  std::snprintf(buffer, sizeof buffer, "%.4g", mantissa);
  const std::string prefix = kPrefixes[exponent3 + 6];
  if (unit.empty())
    return std::string(buffer) + (exponent3 ? "e" + std::to_string(3 * exponent3) : "");
  return std::string(buffer) + " " + prefix + unit;
}

PlotFiles draw_plots(const std::vector<PlotSpec>& plots, const std::string& results_csv,
                     const std::string& out_dir) {
  PlotFiles written;
  if (plots.empty()) return written;
  if (!have_gnuplot()) {
    std::fprintf(stderr,
                 "sweep: gnuplot is not installed (Debian package gnuplot-nox); no plots drawn\n");
    return written;
  }
  const auto table = read_csv_file(results_csv);
  if (table.size() < 2) return written;
  const std::vector<std::string>& header = table.front();
  auto column = [&](const std::string& name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  fs::create_directories(out_dir);
  for (const PlotSpec& plot : plots) {
    const int xc = column(plot.x), status = column("status"), tc = column(plot.transition);
    const int mc = plot.marked_column.empty() ? -1 : column(plot.marked_column);
    std::vector<int> yc, sc;
    for (const auto& y : plot.y)
      yc.push_back(column(y));
    for (const auto& s : plot.series)
      sc.push_back(column(s));
    if (xc < 0 || std::count(yc.begin(), yc.end(), -1) || std::count(sc.begin(), sc.end(), -1)) {
      std::fprintf(stderr, "sweep: plot '%s' names a column results.csv does not have; skipped\n",
                   plot.name.c_str());
      continue;
    }
    // Curves in the order their first point appears (the sweep's own order), not sorted as text.
    std::vector<std::pair<std::string, std::vector<Row>>> series;
    std::vector<Row> marked;
    std::vector<std::size_t> drawn_rows;
    bool categorical = false;
    std::vector<std::pair<double, double>> all;
    for (std::size_t r = 1; r < table.size(); ++r) {
      const auto& cells = table[r];
      if (static_cast<int>(cells.size()) != static_cast<int>(header.size()) ||
          (status >= 0 && std::find(plot.statuses.begin(), plot.statuses.end(), cells[status]) ==
                              plot.statuses.end()))
        continue;
      Row row;
      row.x_text = cells[xc];
      if (!numeric(row.x_text, row.x)) categorical = true;
      bool good = true;
      for (int c : yc) {
        double v = 0;
        good = good && numeric(cells[c], v);
        row.y.push_back(v);
      }
      if (!good) continue;
      drawn_rows.push_back(r);
      if (tc >= 0) row.transition = cells[tc];
      std::string key;
      for (std::size_t s = 0; s < sc.size(); ++s)
        key += (s ? ", " : "") + plot.series[s].substr(plot.series[s].rfind('.') + 1) + " = " +
               cells[sc[s]];
      all.emplace_back(row.x, row.y.front());
      if (mc >= 0 && cells[mc] == plot.marked_value) marked.push_back(row);
      auto curve =
          std::find_if(series.begin(), series.end(), [&](const auto& c) { return c.first == key; });
      if (curve == series.end()) curve = series.insert(series.end(), {key, {}});
      curve->second.push_back(row);
    }
    if (series.empty()) continue;

    // Seconds in a unit of their size, per axis.
    TimeScale xs, ys;
    {
      double largest_x = 0, largest_y = 0;
      for (const auto& [_, rows] : series)
        for (const Row& row : rows) {
          largest_x = std::max(largest_x, std::abs(row.x));
          for (double v : row.y)
            largest_y = std::max(largest_y, std::abs(v));
        }
      if (!categorical && is_seconds_column(plot.x)) xs = time_scale(largest_x);
      if (std::all_of(plot.y.begin(), plot.y.end(), is_seconds_column)) ys = time_scale(largest_y);
    }

    // Reference lines: the spec's, then those the data define.
    std::vector<RefLine> lines;
    if (plot.reference_y) lines.push_back({false, *plot.reference_y, plot.reference_label, "red"});
    if (plot.reference_x)
      lines.push_back({true, *plot.reference_x, plot.reference_x_label, "dark-orange"});
    auto constant = [&](const std::string& name) {
      return constant_column(table, drawn_rows, column(name));
    };
    // A resource axis: the device's capacity, the estimate over its utilisation (the same for
    // every row of one device).
    auto device_limit = [&](const std::string& axis, bool vertical) {
      static const std::map<std::string, std::pair<std::string, std::string>> kResources = {
          {"resources.dsp", {"dsp", "DSP blocks"}},
          {"resources.lut", {"lut", "LUTs"}},
          {"resources.ff", {"ff", "flip-flops"}},
          {"resources.block_ram_bits", {"block_ram", "bits of block RAM"}}};
      const auto it = kResources.find(axis);
      if (it == kResources.end()) return;
      const int used = column(axis),
                share = column("resources.fit.utilization." + it->second.first);
      const int device = column("resources.fit.device");
      if (used < 0 || share < 0) return;
      std::optional<double> limit;
      std::string name;
      for (std::size_t r : drawn_rows) {
        double u = 0, f = 0;
        if (!numeric(table[r][used], u) || !numeric(table[r][share], f) || !(f > 0)) continue;
        const double capacity = u / f;
        const std::string d = device >= 0 ? table[r][device] : "";
        if (limit && (std::abs(capacity - *limit) > 1e-6 * *limit || d != name)) return;
        limit = capacity, name = d;
      }
      if (!limit) return;
      lines.push_back({vertical, std::round(*limit),
                       (name.empty() ? "device" : name) + ": " + number(std::round(*limit)) + " " +
                           it->second.second,
                       "dark-orange"});
    };
    device_limit(plot.x, true);
    if (plot.y.size() == 1) device_limit(plot.y.front(), false);
    if (plot.y.size() == 1 && !plot.reference_y) {
      const std::string& y = plot.y.front();
      // dt: the golden model's column, or a run's dt / latency times its latency.
      std::optional<double> dt = constant("time.dt_s");
      const int factor = column("timing.realtime_factor"),
                latency = column("timing.step_latency_s");
      if (!dt && factor >= 0 && latency >= 0)
        for (std::size_t r : drawn_rows) {
          double f = 0, l = 0;
          if (!numeric(table[r][factor], f) || !numeric(table[r][latency], l) || !(f * l > 0)) {
            dt.reset();
            break;
          }
          if (dt && std::abs(f * l - *dt) > 1e-9 * *dt) {
            dt.reset();
            break;
          }
          dt = f * l;
        }
      if (y == "timing.steps_per_s" && dt && *dt > 0)
        lines.push_back({false, 1.0 / *dt,
                         "real time: 1/dt = " + engineering_text(1.0 / *dt, "") + " steps/s",
                         "red"});
      if (y == "timing.step_latency_s" && dt && *dt > 0)
        lines.push_back(
            {false, *dt, "real time: a step within dt = " + engineering_text(*dt, "s"), "red"});
      if (y == "timing.realtime_factor")
        lines.push_back({false, 1.0, "real time: dt / step latency = 1", "red"});
      const std::optional<double> rate = constant("timing.haptic_rate_hz");
      if (y == "timing.max_haptic_rate_hz" && rate)
        lines.push_back(
            {false, *rate, "deadline: haptic rate " + engineering_text(*rate, "Hz"), "red"});
    }

    // Independent runs are points: a Pareto plot, a scatter, or a series with two runs at one x.
    bool points_only = plot.scatter || plot.pareto;
    if (!categorical)
      for (const auto& [_, rows] : series) {
        std::vector<double> xs_seen;
        for (const Row& row : rows)
          xs_seen.push_back(row.x);
        std::sort(xs_seen.begin(), xs_seen.end());
        if (std::adjacent_find(xs_seen.begin(), xs_seen.end()) != xs_seen.end()) points_only = true;
      }

    // Data blocks, one per series (gnuplot "index"), rows sorted by x.
    std::string data;
    std::vector<std::string> titles;
    std::vector<std::string> arrows;
    for (auto& [key, rows] : series) {
      if (!categorical)
        std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.x < b.x; });
      data += "# " + (key.empty() ? plot.y.front() : key) + "\n";
      for (const Row& row : rows) {
        data += categorical ? gp_data_string(row.x_text) : number(row.x * xs.factor);
        for (double v : row.y)
          data += " " + number(v * ys.factor);
        data += "\n";
      }
      data += "\n\n";
      const auto named = plot.series_titles.find(key);
      titles.push_back(named == plot.series_titles.end() ? key : named->second);
      if (tc >= 0 && !categorical)
        for (std::size_t i = 1; i < rows.size(); ++i)
          if (rows[i].transition != rows[i - 1].transition) {
            const double at = (plot.logx ? std::sqrt(rows[i].x * rows[i - 1].x)
                                         : 0.5 * (rows[i].x + rows[i - 1].x)) *
                              xs.factor;
            arrows.push_back("set arrow from " + number(at) + ", graph 0 to " + number(at) +
                             ", graph 1 nohead dashtype 2 lw 1.5 lc rgb 'gray30'\nset label " +
                             gp_string(plot.transition.substr(plot.transition.rfind('.') + 1) +
                                       ": " + rows[i - 1].transition + " | " + rows[i].transition) +
                             " at " + number(at) + ", graph 0.95 center front font ',9'\n");
          }
    }
    std::size_t next_index = series.size();
    const std::size_t pareto_index = next_index;
    if (plot.pareto) {
      data += "# Pareto front\n";
      for (const auto& [x, y] : pareto_front(all))
        data += number(x * xs.factor) + " " + number(y * ys.factor) + "\n";
      data += "\n\n";
      ++next_index;
    }
    const std::size_t marked_index = next_index;
    const bool mark = !marked.empty() && !categorical;
    if (mark) {
      data += "# " + plot.marked_label + "\n";
      for (const Row& row : marked)
        data += number(row.x * xs.factor) + " " + number(row.y.front() * ys.factor) + "\n";
      data += "\n\n";
    }
    const std::string base = (fs::path(out_dir) / plot.name).string();
    std::string body = "set title " + gp_string(plot.title) + "\nset xlabel " +
                       gp_string(scaled_label(plot.xlabel, xs)) + "\nset ylabel " +
                       gp_string(scaled_label(plot.ylabel, ys)) + "\nset grid\nset key below\n";
    if (plot.logx && !categorical) body += "set logscale x\n";
    if (plot.logy) body += "set logscale y\n";
    for (const std::string& a : arrows)
      body += a;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const RefLine& l = lines[i];
      const double at = l.at * (l.vertical ? xs.factor : ys.factor);
      const std::string color = gp_string(l.color);
      if (l.vertical) {
        body += "set arrow from first " + number(at) + ", graph 0 to first " + number(at) +
                ", graph 1 nohead dashtype 3 lw 2 lc rgb " + color + "\n";
        if (!l.label.empty())
          body += "set label " + gp_string(l.label) + " at first " + number(at) + ", graph " +
                  number(0.9 - 0.06 * static_cast<double>(i)) + " right offset -0.5,0 tc rgb " +
                  color + " font ',9'\n";
      } else {
        body += "set arrow from graph 0, first " + number(at) + " to graph 1, first " + number(at) +
                " nohead dashtype 3 lw 2 lc rgb " + color + "\n";
        if (!l.label.empty())
          body += "set label " + gp_string(l.label) + " at graph 0.02, first " + number(at) +
                  " offset 0,0.7 tc rgb " + color + " font ',9'\n";
      }
    }
    // The y range covers the reference lines, so that a line beyond the data still shows.
    {
      double low = 0, high = 0;
      bool any = false;
      for (const auto& [_, rows] : series)
        for (const Row& row : rows)
          for (double v : row.y) {
            low = any ? std::min(low, v) : v, high = any ? std::max(high, v) : v;
            any = true;
          }
      bool extend = false;
      for (const RefLine& l : lines)
        if (!l.vertical && any && (l.at < low || l.at > high) && (!plot.logy || l.at > 0))
          low = std::min(low, l.at), high = std::max(high, l.at), extend = true;
      if (extend && high > low) {
        const double pad_low = plot.logy ? low / 2 : low - 0.05 * (high - low);
        const double pad_high = plot.logy ? high * 2 : high + 0.05 * (high - low);
        body += "set yrange [" + number(pad_low * ys.factor) + ":" + number(pad_high * ys.factor) +
                "]\n";
      }
    }
    // And the x range the vertical ones (a device's limit beyond every design).
    if (!categorical) {
      double low = 0, high = 0;
      bool any = false;
      for (const auto& [_, rows] : series)
        for (const Row& row : rows) {
          low = any ? std::min(low, row.x) : row.x, high = any ? std::max(high, row.x) : row.x;
          any = true;
        }
      bool extend = false;
      for (const RefLine& l : lines)
        if (l.vertical && any && (l.at < low || l.at > high) && (!plot.logx || l.at > 0))
          low = std::min(low, l.at), high = std::max(high, l.at), extend = true;
      if (extend && high > low) {
        const double pad_low = plot.logx ? low / 1.2 : low - 0.05 * (high - low);
        const double pad_high = plot.logx ? high * 1.2 : high + 0.05 * (high - low);
        body += "set xrange [" + number(pad_low * xs.factor) + ":" + number(pad_high * xs.factor) +
                "]\n";
      }
    }
    // Markers and dashes per series, smaller as they go: a series drawn over another that
    // coincides with it leaves the earlier one's marker showing around its own.
    static const int kPointTypes[] = {7, 5, 9, 11, 13, 15, 6, 4, 8, 10, 12, 14};
    std::vector<std::vector<std::pair<double, double>>> curves;
    std::vector<std::string> curve_titles;
    body += "plot ";
    bool first = true;
    std::size_t curve = 0;
    for (std::size_t s = 0; s < titles.size(); ++s)
      for (std::size_t y = 0; y < plot.y.size(); ++y, ++curve) {
        std::string title = titles[s];
        if (plot.y.size() > 1)
          title = (title.empty() ? "" : title + ", ") + column_label(plot.y[y]);
        if (title.empty()) title = plot.ylabel;
        std::vector<std::pair<double, double>> points;
        for (const Row& row : series[s].second)
          points.emplace_back(row.x, row.y[y]);
        for (std::size_t earlier = 0; earlier < curves.size(); ++earlier)
          if (curves[earlier] == points) {
            title += " (coincides with " + curve_titles[earlier] + ")";
            break;
          }
        curves.push_back(points);
        curve_titles.push_back(title);
        const int pt = kPointTypes[curve % std::size(kPointTypes)];
        const double ps = std::max(0.6, 1.5 - 0.25 * static_cast<double>(curve));
        const std::string using_x =
            categorical ? "0:" + std::to_string(y + 2) + ":xtic(1)" : "1:" + std::to_string(y + 2);
        const std::string style =
            points_only ? " with points pt " + std::to_string(pt) + " ps " + number(ps)
                        : " with linespoints lw 2 dashtype " + std::to_string(1 + curve % 5) +
                              " pt " + std::to_string(pt) + " ps " + number(ps);
        body += std::string(first ? "" : ", \\\n     ") + gp_string(plot.name + ".dat") +
                " index " + std::to_string(s) + " using " + using_x + style + " title " +
                gp_string(title);
        first = false;
      }
    if (plot.pareto)
      body += ", \\\n     " + gp_string(plot.name + ".dat") + " index " +
              std::to_string(pareto_index) +
              " using 1:2 with steps lw 2 lc rgb 'black' title \"Pareto front\"";
    if (mark)
      body += ", \\\n     " + gp_string(plot.name + ".dat") + " index " +
              std::to_string(marked_index) + " using 1:2 with points pt 6 ps 3.5 lw 2.5 lc rgb " +
              "'black' title " + gp_string(plot.marked_label);
    body += "\n";
    const std::string script =
        "set encoding utf8\nset terminal pngcairo size 1000,620 noenhanced font 'Sans,10'\n"
        "set output " +
        gp_string(plot.name + ".png") + "\n" + body +
        "set terminal svg size 1000,620 noenhanced font 'Sans,10'\nset output " +
        gp_string(plot.name + ".svg") + "\nreplot\n";
    // gnuplot runs in the plot directory with the script as its argument: no shell, so no
    // directory name can be taken for a command.
    const std::string problem = gnuplot_plot(out_dir, plot.name, data, script);
    if (!problem.empty()) {
      written.failures.push_back("plot '" + plot.name + "': " + problem);
      continue;
    }
    written.images.push_back(base + ".png");
    written.images.push_back(base + ".svg");
  }
  return written;
}

std::vector<std::size_t> plotted_rows(const std::vector<double>& measured,
                                      const std::vector<double>& fitted, std::size_t buckets) {
  const std::size_t n = measured.size();
  std::vector<std::size_t> rows;
  if (n <= 3 * buckets) {
    for (std::size_t i = 0; i < n; ++i)
      rows.push_back(i);
    return rows;
  }
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t begin = b * n / buckets, end = (b + 1) * n / buckets;
    std::size_t low = begin, high = begin, worst = begin;
    for (std::size_t i = begin; i < end; ++i) {
      if (measured[i] < measured[low]) low = i;
      if (measured[i] > measured[high]) high = i;
      if (std::abs(fitted[i] - measured[i]) > std::abs(fitted[worst] - measured[worst])) worst = i;
    }
    std::size_t kept[] = {low, high, worst};
    std::sort(std::begin(kept), std::end(kept));
    for (std::size_t i : kept)
      if (rows.empty() || rows.back() != i) rows.push_back(i);
  }
  if (rows.back() != n - 1) rows.push_back(n - 1);
  return rows;
}

PlotFiles draw_fit_plot(const std::string& out_dir, const std::string& name,
                        const std::string& title, const std::string& ylabel,
                        const std::vector<double>& t_s, const std::vector<double>& measured,
                        const std::vector<double>& fitted) {
  PlotFiles written;
  if (!have_gnuplot()) {
    std::fprintf(stderr,
                 "fit: gnuplot is not installed (Debian package gnuplot-nox); no plot drawn\n");
    return written;
  }
  std::string data = "# t_s measured fitted residual\n";
  for (std::size_t i : plotted_rows(measured, fitted, kFitPlotBuckets))
    data += number(t_s[i]) + " " + number(measured[i]) + " " + number(fitted[i]) + " " +
            number(fitted[i] - measured[i]) + "\n";
  const std::string dat = gp_string(name + ".dat");
  const std::string body =
      "set multiplot title " + gp_string(title) +
      "\nset grid\nset lmargin 12\nset key top left\nset xlabel 't [s]'\nset ylabel " +
      gp_string(ylabel) + "\nset size 1,0.68\nset origin 0,0.3\nplot " + dat +
      " using 1:2 with points pt 7 ps 0.5 lc rgb 'gray40' title 'measured', \\\n     " + dat +
      " using 1:3 with lines lw 2 lc rgb 'red' title 'fitted'\nset size 1,0.3\nset origin "
      "0,0\nset ylabel 'residual'\nunset key\nplot " +
      dat + " using 1:4 with impulses lc rgb 'blue'\nunset multiplot\n";
  const std::string script =
      "set terminal pngcairo size 1000,700 noenhanced font 'Sans,10'\nset output " +
      gp_string(name + ".png") + "\n" + body +
      "set terminal svg size 1000,700 noenhanced font 'Sans,10'\nset output " +
      gp_string(name + ".svg") + "\n" + body;
  // As for the sweep plots: gnuplot runs in the directory with argv, no shell.
  const std::string problem = gnuplot_plot(out_dir, name, data, script);
  if (!problem.empty()) {
    written.failures.push_back("plot '" + name + "': " + problem);
    return written;
  }
  const std::string base = (fs::path(out_dir) / name).string();
  written.images.push_back(base + ".png");
  written.images.push_back(base + ".svg");
  return written;
}

}  // namespace rheosim::explore
