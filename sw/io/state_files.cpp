#include "sw/io/state_files.hpp"

#include <algorithm>
#include <filesystem>
#include <unordered_map>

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

namespace {

// A cell's edges in VTK's point order: a tetrahedron's six, a hexahedron's twelve.
constexpr int kTetEdges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
constexpr int kHexEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                  {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
constexpr std::size_t kEdgesPerCell = 12;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

void append_vec(std::string& out, const Vec3& p) {
  append_double(out, p.x()), out += ' ', append_double(out, p.y()), out += ' ';
  append_double(out, p.z()), out += '\n';
}

double voigt_fraction(const std::vector<ElementRecord>& elements, const std::vector<Vec3>& x,
                      const std::vector<double>& damper_length, std::size_t k) {
  return 1.0 - damper_length[k] / (x[elements[k].end] - x[elements[k].start]).norm();
}

// The index of a time series: ParaView's .pvd collection, or its .vtk.series for legacy files.
std::string index_text(OutputSettings::FrameFormat format,
                       const std::vector<std::pair<std::string, double>>& frames) {
  std::string out;
  if (format == OutputSettings::FrameFormat::vtu) {
    out =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
        "byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (const auto& [name, t] : frames) {
      out += "    <DataSet timestep=\"";
      append_double(out, t);
      out += "\" group=\"\" part=\"0\" file=\"" + name + "\"/>\n";
    }
    return out + "  </Collection>\n</VTKFile>\n";
  }
  out = "{\n  \"file-series-version\": \"1.0\",\n  \"files\": [\n";
  for (std::size_t f = 0; f < frames.size(); ++f) {
    out += "    {\"name\": \"" + frames[f].first + "\", \"time\": ";
    append_double(out, frames[f].second);
    out += f + 1 < frames.size() ? "},\n" : "}\n";
  }
  return out + "  ]\n}\n";
}

}  // namespace

const char* VtkFrames::index_name(OutputSettings::FrameFormat format) {
  return format == OutputSettings::FrameFormat::vtu ? "frames.pvd" : "frames.vtk.series";
}

VtkFrames::VtkFrames(std::string directory, OutputSettings::FrameFormat format,
                     FrameGeometry geometry)
    : directory_(std::move(directory)), format_(format), geometry_(std::move(geometry)) {
  std::filesystem::create_directories(directory_);
  // Zero-padded to the largest frame number, so that names sort as times do; at least 6.
  for (std::int64_t last = std::max<std::int64_t>(0, geometry_.expected_frames - 1);
       last >= 1000000; last /= 10)
    ++digits_;
}

std::string VtkFrames::frame_name(std::size_t n) const {
  std::string number = std::to_string(n);
  if (number.size() < static_cast<std::size_t>(digits_))
    number.insert(0, static_cast<std::size_t>(digits_) - number.size(), '0');
  return "frame_" + number + (format_ == OutputSettings::FrameFormat::vtu ? ".vtu" : ".vtk");
}

std::string VtkFrames::legacy_frame(double t_s, const std::vector<ElementRecord>& elements,
                                    const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                                    const std::vector<double>& damper_length) const {
  std::string out = "# vtk DataFile Version 3.0\nrheosim t = ";
  append_double(out, t_s);
  out += " s\nASCII\nDATASET POLYDATA\nPOINTS " + std::to_string(x.size()) + " double\n";
  for (const Vec3& p : x)
    append_vec(out, p);
  out +=
      "LINES " + std::to_string(elements.size()) + " " + std::to_string(3 * elements.size()) + "\n";
  for (const ElementRecord& e : elements)
    out += "2 " + std::to_string(e.start) + " " + std::to_string(e.end) + "\n";
  out += "POINT_DATA " + std::to_string(x.size()) + "\nVECTORS velocity double\n";
  for (const Vec3& p : v)
    append_vec(out, p);
  out += "VECTORS displacement double\n";
  for (std::size_t i = 0; i < x.size(); ++i)
    append_vec(out, x[i] - geometry_.reference[i]);
  out += "CELL_DATA " + std::to_string(elements.size()) +
         "\nSCALARS voigt_fraction double 1\nLOOKUP_TABLE default\n";
  for (std::size_t k = 0; k < elements.size(); ++k)
    append_double(out, voigt_fraction(elements, x, damper_length, k)), out += '\n';
  out += "SCALARS damper_length double 1\nLOOKUP_TABLE default\n";
  for (double d : damper_length)
    append_double(out, d), out += '\n';
  return out;
}

std::string VtkFrames::vtu_frame(double t_s, const std::vector<ElementRecord>& elements,
                                 const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                                 const std::vector<double>& damper_length) {
  const bool volume = !geometry_.cells.empty();
  if (volume && cell_edges_.empty()) {
    std::unordered_map<std::uint64_t, std::int64_t> element_of;
    element_of.reserve(elements.size());
    for (std::size_t k = 0; k < elements.size(); ++k)
      element_of.emplace(edge_key(elements[k].start, elements[k].end),
                         static_cast<std::int64_t>(k));
    cell_edges_.assign(geometry_.cells.size() * kEdgesPerCell, -1);
    for (std::size_t c = 0; c < geometry_.cells.size(); ++c) {
      const MeshCell& cell = geometry_.cells[c];
      const bool tet = cell.vtk_type == kVtkTetra;
      for (std::size_t e = 0; e < (tet ? 6u : 12u); ++e) {
        const int* ends = tet ? kTetEdges[e] : kHexEdges[e];
        const auto it = element_of.find(edge_key(cell.points[ends[0]], cell.points[ends[1]]));
        if (it != element_of.end()) cell_edges_[c * kEdgesPerCell + e] = it->second;
      }
    }
  }
  const std::size_t cells = volume ? geometry_.cells.size() : elements.size();
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
      "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n"
      "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" "
      "NumberOfTuples=\"1\" format=\"ascii\">";
  append_double(out, t_s);
  out += "</DataArray>\n    </FieldData>\n    <Piece NumberOfPoints=\"" + std::to_string(x.size()) +
         "\" NumberOfCells=\"" + std::to_string(cells) +
         "\">\n      <PointData Vectors=\"velocity\">\n";
  auto vectors = [&](const char* name, auto&& value) {
    out += "        <DataArray type=\"Float64\" Name=\"" + std::string(name) +
           "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < x.size(); ++i)
      append_vec(out, value(i));
    out += "        </DataArray>\n";
  };
  vectors("velocity", [&](std::size_t i) { return v[i]; });
  vectors("displacement", [&](std::size_t i) { return Vec3(x[i] - geometry_.reference[i]); });
  out += "      </PointData>\n      <CellData Scalars=\"voigt_fraction\">\n";
  // A volume cell's figures: the mean over the elements that are its edges.
  auto cell_mean = [&](std::size_t c, auto&& of_element) {
    double sum = 0.0;
    int n = 0;
    for (std::size_t e = 0; e < kEdgesPerCell; ++e) {
      const std::int64_t k = cell_edges_[c * kEdgesPerCell + e];
      if (k >= 0) sum += of_element(static_cast<std::size_t>(k)), ++n;
    }
    return n > 0 ? sum / n : 0.0;
  };
  auto scalars = [&](const char* name, auto&& of_element) {
    out += "        <DataArray type=\"Float64\" Name=\"" + std::string(name) +
           "\" format=\"ascii\">\n";
    for (std::size_t c = 0; c < cells; ++c)
      append_double(out, volume ? cell_mean(c, of_element) : of_element(c)), out += '\n';
    out += "        </DataArray>\n";
  };
  scalars("voigt_fraction",
          [&](std::size_t k) { return voigt_fraction(elements, x, damper_length, k); });
  scalars("damper_length", [&](std::size_t k) { return damper_length[k]; });
  out +=
      "      </CellData>\n      <Points>\n        <DataArray type=\"Float64\" "
      "NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : x)
    append_vec(out, p);
  out +=
      "        </DataArray>\n      </Points>\n      <Cells>\n        <DataArray "
      "type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < cells; ++c) {
    if (volume) {
      const MeshCell& cell = geometry_.cells[c];
      for (std::size_t p = 0; p < cell.point_count; ++p)
        out += (p ? " " : "") + std::to_string(cell.points[p]);
    } else {
      out += std::to_string(elements[c].start) + " " + std::to_string(elements[c].end);
    }
    out += '\n';
  }
  out +=
      "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
      "format=\"ascii\">\n";
  std::uint64_t offset = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    offset += volume ? geometry_.cells[c].point_count : 2;
    append_index(out, offset), out += '\n';
  }
  out +=
      "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" "
      "format=\"ascii\">\n";
  for (std::size_t c = 0; c < cells; ++c)
    out += std::to_string(volume ? geometry_.cells[c].vtk_type : 3) + "\n";  // 3: VTK_LINE
  out += "        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

void VtkFrames::write(double t_s, const std::vector<ElementRecord>& elements,
                      const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                      const std::vector<double>& damper_length) {
  if (geometry_.reference.size() != x.size()) geometry_.reference = x;  // none given: the first
  const std::string name = frame_name(frames_.size());
  write_file_atomically(directory_ + "/" + name,
                        format_ == OutputSettings::FrameFormat::vtu
                            ? vtu_frame(t_s, elements, x, v, damper_length)
                            : legacy_frame(t_s, elements, x, v, damper_length));
  frames_.emplace_back(name, t_s);
  write_file_atomically(directory_ + "/" + index_name(format_), index_text(format_, frames_));
}

}  // namespace rheosim
