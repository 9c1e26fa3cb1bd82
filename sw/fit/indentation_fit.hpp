#pragma once

#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

#include "sw/fit/least_squares.hpp"
#include "sw/fit/measured_curve.hpp"
#include "sw/fit/three_element.hpp"

namespace rheosim {

// Where the fitted material lives in the scenario `document`, as keys: object.lattice.material,
// or object.mesh.materials.<group>: `group`, or the mesh's only material when `group` is empty.
// Throws ConfigError naming the key (and the groups there are) when there is no such material.
std::vector<std::string> fitted_material_path(const nlohmann::json& document,
                                              const std::string& group = "");

// The indenter's reaction force at times t_s (within the run) when the scenario `document`
// runs on the golden model with the fitted material's k1, c1, c2 replaced by p (its
// damper_share and everything else kept). The force is sampled at every step's start and
// interpolated linearly. Throws ConfigError for a document that p makes invalid (e.g. a time
// step beyond the stability estimate) and SimulationError for a run that fails.
std::vector<double> simulate_indenter_force(const nlohmann::json& document,
                                            const ThreeElementParams& p,
                                            const std::vector<double>& t_s,
                                            const std::string& material_group = "");

struct IndentationFit {
  FitResult fit;
  std::string material_key;                // e.g. "object.mesh.materials.bean"
  double damper_share = 0;                 // the scenario's, unchanged by the fit
  std::size_t samples_used = 0;            // those within the scenario's duration
  std::size_t samples_beyond = 0;          // after time.duration_s: left out
  double max_displacement_mismatch_m = 0;  // |measured - the indenter path| while driven
  double path_max_m = 0;                   // largest |displacement| of the path
  std::size_t simulations = 0;
};

// Fits k1, c1, c2 of the material fitted_material_path names in the (checked) scenario
// `document` (object.lattice.material, or a mesh's material group) so that the
// golden model's indenter reaction matches the curve's force column. Starts from the scenario's
// material and from it scaled by the ratio of the measured to the simulated peak force. Throws
// ConfigError when the scenario has no indenter or no such material, CurveError when fewer
// than 6 samples lie within its duration.
IndentationFit fit_indentation(const nlohmann::json& document, const MeasuredCurve& curve,
                               const std::string& material_group = "");

}  // namespace rheosim
