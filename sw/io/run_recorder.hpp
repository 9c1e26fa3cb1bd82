#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sw/golden/element_table.hpp"
#include "sw/io/output_set.hpp"
#include "sw/io/state_files.hpp"
#include "sw/io/text_output.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim {

// The indenter's dent over a run: deepest, at the end (residual), and how much came back [m],
// and the largest reaction force [N].
struct IndenterSummary {
  double max_displacement_m = 0, residual_displacement_m = 0, return_displacement_m = 0;
  double max_reaction_force_N = 0;
  nlohmann::json to_json() const;
};

// An output of a run that could not be written (a full disk): the message names the file in
// the output directory. The run stops and reports it.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What a run leaves in its output directory, whoever computed it (golden model or
// co-simulation), as one OutputSet whose marker is report.json: probe.csv streamed as it goes,
// VTK frames when asked, the final state, and report.json. Until report() they are in the
// set's staging folder, where probe.csv grows under its own name (flushed at least once a
// second of wall time, and with set_probe_flush_every() at least every that much simulated
// time), so that a long run can be followed (tail -f DIR/.rheosim-staging-*/probe.csv);
// report() moves them into the directory together, after removing an earlier run's. Without a
// directory it only keeps the indenter summary.
class RunRecorder {
 public:
  // The scenario's output settings say whether frames are written (a complete set then has
  // them) and in which format; its object gives them their reference positions and a mesh's
  // cells.
  RunRecorder(std::optional<std::string> out_dir, const Scenario& scenario);

  // probe.csv is flushed when a row is `simulated_s` or more after the last flushed one (the
  // co-simulation: every haptic period).
  void set_probe_flush_every(double simulated_s) { probe_flush_every_s_ = simulated_s; }
  // Where probe.csv grows during the run ("" without a directory).
  std::string live_probe_path() const;

  // The files of a run's set in its directory (for OutputSet::check before a run).
  static const std::vector<std::string>& output_files();

  // One probe sample: time, indenter displacement [m], reaction force [N].
  void probe(double t_s, double displacement_m, double reaction_N);
  void frame(double t_s, const std::vector<ElementRecord>& elements, const std::vector<Vec3>& x,
             const std::vector<Vec3>& v, const std::vector<double>& damper_length);
  // The final state files; a pool's threads, where given, format them.
  void final_state(const std::vector<ElementRecord>& elements, const std::vector<Vec3>& x,
                   const std::vector<Vec3>& v, const std::vector<double>& damper_length,
                   ThreadPool* pool = nullptr);
  // A file of the set only some runs write (the co-simulation's element_order.csv, the raw
  // fixed-point state): `write` gets its path in the staging folder. A run that will write it
  // says so with expect() first, so that a run that stopped before lists it as missing.
  static const std::vector<std::string>& optional_files();
  void expect(const std::string& member);
  void extra_file(const std::string& member, const std::function<void(const std::string&)>& write);
  // probe(), frame(), final_state() and extra_file() throw OutputError when a file cannot be
  // written; nothing more is written then, and report() says so.

  // Commits probe.csv, writes report.json and publishes the set. A report whose set lacks a
  // file of a complete run (the run stopped, or a file could not be written) gets
  // "outputs_missing" listing them, and "status": "error" if it said "ok" or "interrupted". Throws
  // std::runtime_error when report.json itself cannot be written: the directory then keeps
  // what it held before the run.
  void report(const nlohmann::json& report);
  // The first output that could not be written ("" when all were).
  const std::string& output_error() const { return output_error_; }

  // Largest displacement, what remains at the last sample, and the difference.
  IndenterSummary indenter() const;
  nlohmann::json indenter_summary() const { return indenter().to_json(); }
  bool has_samples() const { return samples_ > 0; }
  const std::optional<std::string>& out_dir() const { return out_dir_; }

 private:
  template <class Write>
  void output(Write&& write);

  std::optional<std::string> out_dir_;
  bool frames_expected_ = false;
  OutputSettings::FrameFormat frame_format_ = OutputSettings::FrameFormat::vtu;
  FrameGeometry geometry_;
  double probe_flush_every_s_ = 0;
  double last_flushed_t_s_ = 0;
  std::unique_ptr<OutputSet> set_;
  std::unique_ptr<CsvStream> probe_;
  std::unique_ptr<VtkFrames> frames_;
  std::string output_error_;  // the first output that failed
  std::vector<std::string> expected_optional_;
  std::size_t samples_ = 0;
  double max_displacement_m_ = 0.0;
  double last_displacement_m_ = 0.0;
  double max_reaction_N_ = 0.0;
};

}  // namespace rheosim
