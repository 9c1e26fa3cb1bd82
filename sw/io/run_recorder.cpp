#include "sw/io/run_recorder.hpp"

#include <algorithm>

namespace rheosim {

const std::vector<std::string>& RunRecorder::optional_files() {
  static const std::vector<std::string> files = {"element_order.csv", "nodes_final_raw.csv",
                                                 "elements_final_raw.csv"};
  return files;
}

const std::vector<std::string>& RunRecorder::output_files() {
  static const std::vector<std::string> files = [] {
    std::vector<std::string> all = {"report.json",        "probe.csv",
                                    "nodes_final.csv",    "elements_final.csv",
                                    "frames/frame_*.vtu", "frames/frames.pvd",
                                    "frames/frame_*.vtk", "frames/frames.vtk.series"};
    all.insert(all.end(), optional_files().begin(), optional_files().end());
    return all;
  }();
  return files;
}

void RunRecorder::expect(const std::string& member) {
  expected_optional_.push_back(member);
}

void RunRecorder::extra_file(const std::string& member,
                             const std::function<void(const std::string&)>& write) {
  if (!set_) return;
  output([&] { write(set_->path(member)); });
}

RunRecorder::RunRecorder(std::optional<std::string> out_dir, const Scenario& scenario)
    : out_dir_(std::move(out_dir)),
      frames_expected_(scenario.output.frames_every_steps > 0),
      frame_format_(scenario.output.frame_format) {
  if (!out_dir_) return;
  if (frames_expected_) {
    geometry_.reference = scenario.object.position;
    geometry_.cells = scenario.mesh_cells;
    geometry_.expected_frames = scenario.time.steps() / scenario.output.frames_every_steps + 2;
  }
  set_ = std::make_unique<OutputSet>(*out_dir_, output_files(), "report.json");
  output([&] {
    probe_ =
        std::make_unique<CsvStream>(set_->path("probe.csv"), "t_s,displacement_m,reaction_force_N",
                                    AtomicFileWriter::InStagingFolder{});
  });
}

std::string RunRecorder::live_probe_path() const {
  return set_ ? set_->path("probe.csv") : "";
}

template <class Write>
void RunRecorder::output(Write&& write) {
  if (!output_error_.empty()) throw OutputError(output_error_);
  try {
    write();
  } catch (const std::runtime_error& e) {
    output_error_ = set_->in_final_terms(e.what());
    throw OutputError(output_error_);
  }
}

void RunRecorder::probe(double t_s, double displacement_m, double reaction_N) {
  max_displacement_m_ =
      samples_ == 0 ? displacement_m : std::max(max_displacement_m_, displacement_m);
  max_reaction_N_ = samples_ == 0 ? reaction_N : std::max(max_reaction_N_, reaction_N);
  last_displacement_m_ = displacement_m;
  ++samples_;
  if (!probe_) return;
  output([&] {
    probe_->row({t_s, displacement_m, reaction_N});
    if (probe_flush_every_s_ > 0 && t_s - last_flushed_t_s_ >= probe_flush_every_s_) {
      probe_->flush();
      last_flushed_t_s_ = t_s;
    }
  });
}

void RunRecorder::frame(double t_s, const std::vector<ElementRecord>& elements,
                        const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                        const std::vector<double>& damper_length) {
  if (!set_) return;
  output([&] {
    if (!frames_)
      frames_ = std::make_unique<VtkFrames>(set_->staging() + "/frames", frame_format_, geometry_);
    frames_->write(t_s, elements, x, v, damper_length);
  });
}

void RunRecorder::final_state(const std::vector<ElementRecord>& elements,
                              const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                              const std::vector<double>& damper_length, ThreadPool* pool) {
  if (!set_) return;
  output([&] {
    write_nodes_csv(set_->path("nodes_final.csv"), x, v, pool);
    write_elements_csv(set_->path("elements_final.csv"), elements, x, damper_length, pool);
  });
}

void RunRecorder::report(const nlohmann::json& report) {
  if (!set_) return;
  if (output_error_.empty() && probe_) {
    try {
      probe_->commit();
    } catch (const std::runtime_error& e) {
      output_error_ = set_->in_final_terms(e.what());
    }
  }
  probe_.reset();  // a failed stream has removed its file; a committed one is done
  nlohmann::json written = report;
  std::vector<std::string> missing;
  const std::string frame_index = std::string("frames/") + VtkFrames::index_name(frame_format_);
  for (const std::string& file : set_->missing())
    if (std::find(optional_files().begin(), optional_files().end(), file) !=
        optional_files().end()) {
      if (std::find(expected_optional_.begin(), expected_optional_.end(), file) !=
          expected_optional_.end())
        missing.push_back(file);
    } else if (file.rfind("frames/", 0) != 0 || (frames_expected_ && file == frame_index)) {
      missing.push_back(file);
    }
  if (!output_error_.empty() || !missing.empty()) {
    // An interrupted run's outputs were to be kept whole: one that failed makes it an error
    // too (interrupted_by stays, saying why it ended early).
    const std::string status = written.value("status", "");
    if (status == "ok" || status == "interrupted") {
      written["status"] = "error";
      written["error"] = output_error_.empty() ? "outputs missing" : output_error_;
    }
    written["outputs_missing"] = missing;
  }
  try {
    write_file_atomically(set_->path("report.json"), written.dump(2) + "\n");
  } catch (const std::runtime_error& e) {
    set_->discard();
    throw std::runtime_error(set_->in_final_terms(e.what()) + " (the output directory keeps " +
                             "what it held before this run)");
  }
  set_->publish();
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
