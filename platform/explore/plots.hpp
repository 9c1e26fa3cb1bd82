#pragma once

#include <string>
#include <vector>

#include "platform/explore/sweep_spec.hpp"

namespace rheosim::explore {

// A CSV table as text cells (quoted cells unquoted), header first.
std::vector<std::vector<std::string>> read_csv_file(const std::string& path);

// Draws each plot from the sweep's results.csv with gnuplot, as PNG and SVG next to a data
// file and a script (so a plot can be restyled by hand). Returns the image files written;
// without gnuplot it says so on standard error and draws nothing.
std::vector<std::string> draw_plots(const std::vector<PlotSpec>& plots,
                                    const std::string& results_csv, const std::string& out_dir);

// A fit's plot: the measured and the fitted curve against time, and below them the residual,
// drawn with gnuplot as OUT_DIR/NAME.png and .svg next to NAME.dat and NAME.gp. Returns the
// image files written; without gnuplot it says so on standard error and draws nothing.
std::vector<std::string> draw_fit_plot(const std::string& out_dir, const std::string& name,
                                       const std::string& title, const std::string& ylabel,
                                       const std::vector<double>& t_s,
                                       const std::vector<double>& measured,
                                       const std::vector<double>& fitted);

// The points of (x, y) not dominated by another: no other point has x <= and y >= with one
// strict. Sorted by x. (Least resources for most speed.)
std::vector<std::pair<double, double>> pareto_front(std::vector<std::pair<double, double>> points);

}  // namespace rheosim::explore
