#include "sw/io/run_recorder.hpp"

#include <algorithm>
#include <filesystem>

namespace rheosim {

RunRecorder::RunRecorder(std::optional<std::string> out_dir) : out_dir_(std::move(out_dir)) {
  if (!out_dir_) return;
  std::error_code ec;
  std::filesystem::create_directories(*out_dir_, ec);
  if (ec)
    throw std::runtime_error("cannot create output directory '" + *out_dir_ + "': " + ec.message());
  probe_ =
      std::make_unique<CsvStream>(*out_dir_ + "/probe.csv", "t_s,displacement_m,reaction_force_N");
}

void RunRecorder::probe(double t_s, double displacement_m, double reaction_N) {
  max_displacement_m_ =
      samples_ == 0 ? displacement_m : std::max(max_displacement_m_, displacement_m);
  max_reaction_N_ = samples_ == 0 ? reaction_N : std::max(max_reaction_N_, reaction_N);
  last_displacement_m_ = displacement_m;
  ++samples_;
  if (probe_) probe_->row({t_s, displacement_m, reaction_N});
}

void RunRecorder::frame(double t_s, const std::vector<ElementRecord>& elements,
                        const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                        const std::vector<double>& damper_length) {
  if (!out_dir_) return;
  if (!frames_) frames_ = std::make_unique<VtkFrames>(*out_dir_ + "/frames");
  frames_->write(t_s, elements, x, v, damper_length);
}

void RunRecorder::final_state(const std::vector<ElementRecord>& elements,
                              const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                              const std::vector<double>& damper_length, ThreadPool* pool) {
  if (!out_dir_) return;
  write_nodes_csv(*out_dir_ + "/nodes_final.csv", x, v, pool);
  write_elements_csv(*out_dir_ + "/elements_final.csv", elements, x, damper_length, pool);
}

void RunRecorder::report(const nlohmann::json& report) {
  if (probe_) probe_->commit();
  if (out_dir_) write_file_atomically(*out_dir_ + "/report.json", report.dump(2) + "\n");
}

nlohmann::json IndenterSummary::to_json() const {
  return {{"max_displacement_m", max_displacement_m},
          {"residual_displacement_m", residual_displacement_m},
          {"return_displacement_m", return_displacement_m},
          {"max_reaction_force_N", max_reaction_force_N}};
}

IndenterSummary RunRecorder::indenter() const {
  return {max_displacement_m_, last_displacement_m_, max_displacement_m_ - last_displacement_m_,
          max_reaction_N_};
}

}  // namespace rheosim
