#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sw/golden/element_table.hpp"
#include "sw/io/state_files.hpp"
#include "sw/io/text_output.hpp"

namespace rheosim {

// The indenter's dent over a run: deepest, at the end (residual), and how much came back [m],
// and the largest reaction force [N].
struct IndenterSummary {
  double max_displacement_m = 0, residual_displacement_m = 0, return_displacement_m = 0;
  double max_reaction_force_N = 0;
  nlohmann::json to_json() const;
};

// What a run leaves in its output directory, whoever computed it (golden model or
// co-simulation): probe.csv streamed as it goes, VTK frames when asked, the final state, and
// report.json. Without a directory it only keeps the indenter summary.
class RunRecorder {
 public:
  explicit RunRecorder(std::optional<std::string> out_dir);

  // One probe sample: time, indenter displacement [m], reaction force [N].
  void probe(double t_s, double displacement_m, double reaction_N);
  void frame(double t_s, const std::vector<ElementRecord>& elements, const std::vector<Vec3>& x,
             const std::vector<Vec3>& v, const std::vector<double>& damper_length);
  // The final state files; a pool's threads, where given, format them.
  void final_state(const std::vector<ElementRecord>& elements, const std::vector<Vec3>& x,
                   const std::vector<Vec3>& v, const std::vector<double>& damper_length,
                   ThreadPool* pool = nullptr);
  // Commits probe.csv (written as probe.csv.partial until then) and writes report.json.
  void report(const nlohmann::json& report);

  // Largest displacement, what remains at the last sample, and the difference.
  IndenterSummary indenter() const;
  nlohmann::json indenter_summary() const { return indenter().to_json(); }
  bool has_samples() const { return samples_ > 0; }
  const std::optional<std::string>& out_dir() const { return out_dir_; }

 private:
  std::optional<std::string> out_dir_;
  std::unique_ptr<CsvStream> probe_;
  std::unique_ptr<VtkFrames> frames_;
  std::size_t samples_ = 0;
  double max_displacement_m_ = 0.0;
  double last_displacement_m_ = 0.0;
  double max_reaction_N_ = 0.0;
};

}  // namespace rheosim
