#include "platform/explore/plots.hpp"

#include <algorithm>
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

struct Row {
  std::string x_text;
  double x = 0;
  std::vector<double> y;
  std::string transition;
};

}  // namespace

std::vector<std::string> draw_plots(const std::vector<PlotSpec>& plots,
                                    const std::string& results_csv, const std::string& out_dir) {
  std::vector<std::string> written;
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
    write_file_atomically(base + ".dat", data);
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
    write_file_atomically(base + ".gp", script);
    // gnuplot runs in the plot directory with the script as its argument: no shell, so no
    // directory name can be taken for a command. Its remarks go to a log beside the plot.
    if (run_process({"gnuplot", plot.name + ".gp"}, out_dir, base + ".log") != 0) {
      std::fprintf(stderr, "sweep: gnuplot failed on %s.gp (see %s.log)\n", base.c_str(),
                   base.c_str());
      continue;
    }
    written.push_back(base + ".png");
    written.push_back(base + ".svg");
  }
  return written;
}

std::vector<std::string> draw_fit_plot(const std::string& out_dir, const std::string& name,
                                       const std::string& title, const std::string& ylabel,
                                       const std::vector<double>& t_s,
                                       const std::vector<double>& measured,
                                       const std::vector<double>& fitted) {
  std::vector<std::string> written;
  if (!have_gnuplot()) {
    std::fprintf(stderr,
                 "fit: gnuplot is not installed (Debian package gnuplot-nox); no plot drawn\n");
    return written;
  }
  std::string data = "# t_s measured fitted residual\n";
  for (std::size_t i = 0; i < t_s.size(); ++i)
    data += number(t_s[i]) + " " + number(measured[i]) + " " + number(fitted[i]) + " " +
            number(fitted[i] - measured[i]) + "\n";
  const std::string base = (fs::path(out_dir) / name).string();
  write_file_atomically(base + ".dat", data);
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
  write_file_atomically(base + ".gp", script);
  // As for the sweep plots: gnuplot runs in the directory with argv, no shell.
  if (run_process({"gnuplot", name + ".gp"}, out_dir, base + ".log") != 0) {
    std::fprintf(stderr, "fit: gnuplot failed on %s.gp (see %s.log)\n", base.c_str(), base.c_str());
    return written;
  }
  written.push_back(base + ".png");
  written.push_back(base + ".svg");
  return written;
}

}  // namespace rheosim::explore
