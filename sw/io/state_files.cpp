#include "sw/io/state_files.hpp"

#include <filesystem>

#include "sw/io/text_output.hpp"

namespace rheosim {

void write_nodes_csv(const std::string& path, const std::vector<Vec3>& x,
                     const std::vector<Vec3>& v, ThreadPool* pool) {
  AtomicFileWriter file(path);
  file.write("node,x,y,z,vx,vy,vz\n");
  write_rows(file, x.size(), pool, [&](std::size_t begin, std::size_t end, std::string& out) {
    for (std::size_t i = begin; i < end; ++i) {
      append_index(out, i);
      for (int c = 0; c < 3; ++c)
        out += ',', append_double(out, x[i][c]);
      for (int c = 0; c < 3; ++c)
        out += ',', append_double(out, v[i][c]);
      out += '\n';
    }
  });
  file.commit();
}

void write_elements_csv(const std::string& path, const std::vector<ElementRecord>& elements,
                        const std::vector<Vec3>& x, const std::vector<double>& damper_length,
                        ThreadPool* pool) {
  AtomicFileWriter file(path);
  file.write("element,a,damper_length,length\n");
  write_rows(file, elements.size(), pool,
             [&](std::size_t begin, std::size_t end, std::string& out) {
               for (std::size_t k = begin; k < end; ++k) {
                 const double l = (x[elements[k].end] - x[elements[k].start]).norm();
                 append_index(out, k);
                 out += ',', append_double(out, 1.0 - damper_length[k] / l);
                 out += ',', append_double(out, damper_length[k]);
                 out += ',', append_double(out, l);
                 out += '\n';
               }
             });
  file.commit();
}

VtkFrames::VtkFrames(std::string directory) : directory_(std::move(directory)) {
  std::filesystem::create_directories(directory_);
}

void VtkFrames::write(double t_s, const std::vector<ElementRecord>& elements,
                      const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                      const std::vector<double>& damper_length) {
  const std::string name = "frame_" + std::to_string(frames_.size()) + ".vtk";
  std::string out = "# vtk DataFile Version 3.0\nrheosim t = ";
  append_double(out, t_s);
  out += " s\nASCII\nDATASET POLYDATA\nPOINTS " + std::to_string(x.size()) + " double\n";
  auto vec = [&](const Vec3& p) {
    append_double(out, p.x()), out += ' ', append_double(out, p.y()), out += ' ';
    append_double(out, p.z()), out += '\n';
  };
  for (const Vec3& p : x)
    vec(p);
  out +=
      "LINES " + std::to_string(elements.size()) + " " + std::to_string(3 * elements.size()) + "\n";
  for (const ElementRecord& e : elements)
    out += "2 " + std::to_string(e.start) + " " + std::to_string(e.end) + "\n";
  out += "POINT_DATA " + std::to_string(x.size()) + "\nVECTORS velocity double\n";
  for (const Vec3& p : v)
    vec(p);
  out += "CELL_DATA " + std::to_string(elements.size()) +
         "\nSCALARS voigt_fraction double 1\nLOOKUP_TABLE default\n";
  for (std::size_t k = 0; k < elements.size(); ++k)
    append_double(out, 1.0 - damper_length[k] / (x[elements[k].end] - x[elements[k].start]).norm()),
        out += '\n';
  out += "SCALARS damper_length double 1\nLOOKUP_TABLE default\n";
  for (double d : damper_length)
    append_double(out, d), out += '\n';
  write_file_atomically(directory_ + "/" + name, out);

  frames_.emplace_back(name, t_s);
  std::string series = "{\n  \"file-series-version\": \"1.0\",\n  \"files\": [\n";
  for (std::size_t f = 0; f < frames_.size(); ++f) {
    series += "    {\"name\": \"" + frames_[f].first + "\", \"time\": ";
    append_double(series, frames_[f].second);
    series += f + 1 < frames_.size() ? "},\n" : "}\n";
  }
  series += "  ]\n}\n";
  write_file_atomically(directory_ + "/frames.vtk.series", series);
}

}  // namespace rheosim
