// Stress points: one per integration cell, at its centroid, weight = cell area (docs/solver.md).
// Each carries its reference lamina frame (e1, e2 tangent, e3 normal) in which the 2-D RK
// offsets ξ, η are measured. Structure of arrays, indexed like the model's cells.
#pragma once

#include <vector>

#include "shiprk/model.hpp"

namespace shiprk {

struct StressPoints {
  std::vector<double> x, y, z;     ///< reference centroid [m]
  std::vector<double> weight;      ///< cell area [m²]
  std::vector<int> component;      ///< component of the cell
  std::vector<double> e1, e2, e3;  ///< 3 per point: reference lamina frame (e3 = normal)
  std::vector<double> spacing;     ///< local particle spacing Δ_s [m] (sqrt of cell area)
  std::size_t size() const { return weight.size(); }
};

/// Builds stress points from the model's cells. e3 is the average fiber of the cell's
/// particles in the cell's component (so it follows the component's orientation).
StressPoints makeStressPoints(const ParticleModel& model);

}  // namespace shiprk
