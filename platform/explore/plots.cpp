#include "platform/explore/plots.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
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
    bool categorical = false;
    std::vector<std::pair<double, double>> all;
    for (std::size_t r = 1; r < table.size(); ++r) {
      const auto& cells = table[r];
      if (static_cast<int>(cells.size()) != static_cast<int>(header.size()) ||
          cells[status] != "ok")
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
      if (tc >= 0) row.transition = cells[tc];
      std::string key;
      for (std::size_t s = 0; s < sc.size(); ++s)
        key += (s ? ", " : "") + plot.series[s].substr(plot.series[s].rfind('.') + 1) + " = " +
               cells[sc[s]];
      all.emplace_back(row.x, row.y.front());
      auto curve =
          std::find_if(series.begin(), series.end(), [&](const auto& c) { return c.first == key; });
      if (curve == series.end()) curve = series.insert(series.end(), {key, {}});
      curve->second.push_back(row);
    }
    if (series.empty()) continue;
    // Data blocks, one per series (gnuplot "index"), rows sorted by x.
    std::string data;
    std::vector<std::string> titles;
    std::vector<std::string> arrows;
    for (auto& [key, rows] : series) {
      if (!categorical)
        std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.x < b.x; });
      data += "# " + (key.empty() ? plot.y.front() : key) + "\n";
      for (const Row& row : rows) {
        data += categorical ? gp_data_string(row.x_text) : number(row.x);
        for (double v : row.y)
          data += " " + number(v);
        data += "\n";
      }
      data += "\n\n";
      titles.push_back(key);
      if (tc >= 0 && !categorical)
        for (std::size_t i = 1; i < rows.size(); ++i)
          if (rows[i].transition != rows[i - 1].transition) {
            const double at = plot.logx ? std::sqrt(rows[i].x * rows[i - 1].x)
                                        : 0.5 * (rows[i].x + rows[i - 1].x);
            arrows.push_back("set arrow from " + number(at) + ", graph 0 to " + number(at) +
                             ", graph 1 nohead dashtype 2 lw 1.5 lc rgb 'gray30'\nset label " +
                             gp_string(plot.transition.substr(plot.transition.rfind('.') + 1) +
                                       ": " + rows[i - 1].transition + " | " + rows[i].transition) +
                             " at " + number(at) + ", graph 0.95 center front font ',9'\n");
          }
    }
    const std::size_t pareto_index = series.size();
    if (plot.pareto) {
      data += "# Pareto front\n";
      for (const auto& [x, y] : pareto_front(all))
        data += number(x) + " " + number(y) + "\n";
      data += "\n\n";
    }
    const std::string base = (fs::path(out_dir) / plot.name).string();
    std::string body = "set title " + gp_string(plot.title) + "\nset xlabel " +
                       gp_string(plot.xlabel) + "\nset ylabel " + gp_string(plot.ylabel) +
                       "\nset grid\nset key below\n";
    if (plot.logx && !categorical) body += "set logscale x\n";
    if (plot.logy) body += "set logscale y\n";
    for (const std::string& a : arrows)
      body += a;
    if (plot.reference_y) {
      body += "set arrow from graph 0, first " + number(*plot.reference_y) + " to graph 1, first " +
              number(*plot.reference_y) + " nohead dashtype 3 lw 2 lc rgb 'red'\n";
      if (!plot.reference_label.empty())
        body += "set label " + gp_string(plot.reference_label) + " at graph 0.02, first " +
                number(*plot.reference_y) + " offset 0,0.7 tc rgb 'red' font ',9'\n";
    }
    body += "plot ";
    bool first = true;
    for (std::size_t s = 0; s < titles.size(); ++s)
      for (std::size_t y = 0; y < plot.y.size(); ++y) {
        std::string title = titles[s];
        if (plot.y.size() > 1)
          title = (title.empty() ? "" : title + ", ") + plot.y[y].substr(plot.y[y].rfind('.') + 1);
        if (title.empty()) title = plot.ylabel;
        const std::string using_x =
            categorical ? "0:" + std::to_string(y + 2) + ":xtic(1)" : "1:" + std::to_string(y + 2);
        body += std::string(first ? "" : ", \\\n     ") + gp_string(plot.name + ".dat") +
                " index " + std::to_string(s) + " using " + using_x +
                (plot.pareto ? " with points pt 7 ps 1.2" : " with linespoints lw 2 pt 7") +
                " title " + gp_string(title);
        first = false;
      }
    if (plot.pareto)
      body += ", \\\n     " + gp_string(plot.name + ".dat") + " index " +
              std::to_string(pareto_index) +
              " using 1:2 with steps lw 2 lc rgb 'black' title \"Pareto front\"";
    body += "\n";
    const std::string script =
        "set terminal pngcairo size 1000,620 noenhanced font 'Sans,10'\nset output " +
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
