#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sw/golden/element_table.hpp"
#include "sw/mesh/mesh_object.hpp"
#include "sw/model/vec3.hpp"
#include "sw/scenario/scenario.hpp"

namespace rheosim {

class ThreadPool;

// nodes_final.csv: node,x,y,z,vx,vy,vz at full precision. Where a pool is given, its threads
// format the rows (the same bytes for any number of threads).
void write_nodes_csv(const std::string& path, const std::vector<Vec3>& x,
                     const std::vector<Vec3>& v, ThreadPool* pool = nullptr);

// elements_final.csv: element,a,damper_length,length, with the Voigt fraction a = 1 - D / l
// derived from the state's damper length D [m].
void write_elements_csv(const std::string& path, const std::vector<ElementRecord>& elements,
                        const std::vector<Vec3>& x, const std::vector<double>& damper_length,
                        ThreadPool* pool = nullptr);

// What frames show besides the state: the points' reference positions (for the displacement),
// and for an object made from a mesh its volume cells, drawn instead of the elements' lines.
struct FrameGeometry {
  std::vector<Vec3> reference;       // x(0) [m]
  std::vector<MeshCell> cells;       // empty: the elements as lines
  std::int64_t expected_frames = 0;  // for the width of the zero-padded frame numbers
};

// The frames of a run in `directory`, each with point data velocity [m/s] and displacement
// x - x(0) [m], and cell data voigt_fraction a = 1 - D / l and damper_length D [m] (for a mesh's
// volume cells, the mean over the elements that are its edges), named frame_NNNNNN with the
// number zero-padded to a common width, and an index of their times that ParaView opens as one
// time series, rewritten after every frame (a run that stops keeps a valid index):
//   - vtu: VTK XML unstructured grids (frame_N.vtu: lines for elements, or VTK_TETRA and
//     VTK_HEXAHEDRON cells) and a frames.pvd collection (ParaView, meshio);
//   - legacy: VTK legacy polydata (frame_N.vtk, the elements as lines) and frames.vtk.series.
class VtkFrames {
 public:
  VtkFrames(std::string directory, OutputSettings::FrameFormat format, FrameGeometry geometry);
  void write(double t_s, const std::vector<ElementRecord>& elements, const std::vector<Vec3>& x,
             const std::vector<Vec3>& v, const std::vector<double>& damper_length);
  // The index file's name in the directory.
  static const char* index_name(OutputSettings::FrameFormat format);

 private:
  std::string frame_name(std::size_t n) const;
  std::string legacy_frame(double t_s, const std::vector<ElementRecord>& elements,
                           const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                           const std::vector<double>& damper_length) const;
  std::string vtu_frame(double t_s, const std::vector<ElementRecord>& elements,
                        const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                        const std::vector<double>& damper_length);

  std::string directory_;
  OutputSettings::FrameFormat format_;
  FrameGeometry geometry_;
  int digits_ = 6;
  // For volume cells: the element of each of a cell's edges, found once (-1: none).
  std::vector<std::int64_t> cell_edges_;
  std::vector<std::pair<std::string, double>> frames_;
};

}  // namespace rheosim
