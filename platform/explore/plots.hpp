#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "platform/explore/sweep_spec.hpp"

namespace rheosim::explore {

// A CSV table as text cells (quoted cells unquoted), header first.
std::vector<std::vector<std::string>> read_csv_file(const std::string& path);

// What drawing plots gave: the image files written, and one message per plot that failed,
// naming its file.
struct PlotFiles {
  std::vector<std::string> images;
  std::vector<std::string> failures;
};

// Draws each plot from the sweep's results.csv with gnuplot, as PNG and SVG next to a data
// file and a script. Read at a glance: axes in seconds are scaled to ns, µs or ms; each series
// has its own marker and dash, smaller as they go so that coinciding ones stay visible, and a
// series equal to an earlier one says so in the key; independent runs (`scatter`, a Pareto
// plot, or a series with two points at one x) are points, not joined; a resource axis
// (resources.dsp, .lut, .ff, .block_ram_bits) gets its device's limit and a rate axis
// (timing.steps_per_s, .step_latency_s, .realtime_factor, .max_haptic_rate_hz) the real-time
// line or the haptic deadline, where results.csv holds what they are computed from; the marked
// rows are circled and labelled. Further, (so a plot can be restyled by hand) and gnuplot's log. A
// plot's files are written in a staging folder, the images checked (gnuplot's exit status, the
// format's end: a PNG's IEND chunk, an SVG's </svg>), and moved into `out_dir` together
// (OutputSet); a plot that fails there leaves its data, script and log but no images, and is named
// in failures. Without gnuplot it says so on standard error and draws nothing.
PlotFiles draw_plots(const std::vector<PlotSpec>& plots, const std::string& results_csv,
                     const std::string& out_dir);

// A fit's plot: the measured and the fitted curve against time, and below them the residual,
// drawn with gnuplot as OUT_DIR/NAME.png and .svg next to NAME.dat and NAME.gp, as above. A
// long curve is drawn from at most about 3 kFitPlotBuckets of its samples (plotted_rows): the
// fit uses every one, the picture needs no more. Without gnuplot it says so and draws nothing.
PlotFiles draw_fit_plot(const std::string& out_dir, const std::string& name,
                        const std::string& title, const std::string& ylabel,
                        const std::vector<double>& t_s, const std::vector<double>& measured,
                        const std::vector<double>& fitted);
inline constexpr std::size_t kFitPlotBuckets = 2000;

// The samples a plot of a long curve draws: all of them up to 3 `buckets`; beyond, in each of
// `buckets` runs of consecutive samples the lowest and the highest measured value and the
// largest residual, and the last sample, in order. The curve's shape, its spread and its worst
// misfits survive; the file stays small.
std::vector<std::size_t> plotted_rows(const std::vector<double>& measured,
                                      const std::vector<double>& fitted, std::size_t buckets);

// `v` in engineering notation with an SI prefix: 1e-06, "m" -> "1 µm"; 2.5e3, "Hz" -> "2.5 kHz".
// Up to four significant digits; 0 and values beyond the prefixes in plain form.
std::string engineering_text(double v, const std::string& unit);

// The points of (x, y) not dominated by another: no other point has x <= and y >= with one
// strict. Sorted by x. (Least resources for most speed.)
std::vector<std::pair<double, double>> pareto_front(std::vector<std::pair<double, double>> points);

}  // namespace rheosim::explore
