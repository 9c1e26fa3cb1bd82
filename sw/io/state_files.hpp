#pragma once

#include <string>
#include <vector>

#include "sw/golden/element_table.hpp"
#include "sw/model/vec3.hpp"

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

// Legacy VTK polydata frames (points, elements as lines, velocity, a and D) plus a
// "frames.vtk.series" index with their times, which ParaView opens as one time series.
class VtkFrames {
 public:
  explicit VtkFrames(std::string directory);
  void write(double t_s, const std::vector<ElementRecord>& elements, const std::vector<Vec3>& x,
             const std::vector<Vec3>& v, const std::vector<double>& damper_length);

 private:
  std::string directory_;
  std::vector<std::pair<std::string, double>> frames_;
};

}  // namespace rheosim
