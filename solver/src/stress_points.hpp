// Stress points: by default one per integration cell, at its centroid, weight = cell area
// (docs/solver.md). With `solver.stress_points_per_cell: 4` the Gauss points of each cell
// instead (2 × 2 on a quadrilateral, 3 on a triangle), each with its share of the cell's area.
// Each carries its reference lamina frame (e1, e2 tangent, e3 normal) in which the 2-D RK
// offsets ξ, η are measured. Structure of arrays; `cell[s]` names the cell of point s and the
// points of cell m are cellPoint[m] .. cellPoint[m + 1] − 1 (with one point per cell, s = m).
#pragma once

#include <vector>

#include "shiprk/model.hpp"

namespace shiprk {

struct StressPoints {
  std::vector<double> x, y, z;     ///< reference position (centroid or Gauss point) [m]
  std::vector<double> weight;      ///< area the point integrates [m²]
  std::vector<int> component;      ///< component of the cell
  std::vector<double> e1, e2, e3;  ///< 3 per point: reference lamina frame (e3 = normal)
  std::vector<double> spacing;     ///< local particle spacing Δ_s [m] (sqrt of the cell's area)
  std::vector<int> cell;           ///< the cell each point lies in
  std::vector<int> cellPoint;      ///< per cell + 1: offset of the cell's first point
  std::size_t size() const { return weight.size(); }
  /// More than one point in some cell (the Gauss rule of stress_points_per_cell: 4).
  bool multiplePerCell() const { return !cellPoint.empty() && size() + 1 != cellPoint.size(); }
  /// The cell of point s, and the first point of cell m (s = m where the arrays are not filled:
  /// points made by hand, one per cell).
  int cellOf(std::size_t s) const { return cell.empty() ? static_cast<int>(s) : cell[s]; }
  int firstPoint(std::size_t m) const {
    return cellPoint.empty() ? static_cast<int>(m) : cellPoint[m];
  }
};

/// Builds stress points from the model's cells. e3 is the average fiber of the cell's
/// particles in the cell's component (so it follows the component's orientation); at a Gauss
/// point the cell's fibers interpolated there. `pointsPerCell` is 1 (the centroid) or 4 (the
/// Gauss rule: 2 × 2 points on a quadrilateral, 3 on a triangle, the centroid on other
/// polygons).
StressPoints makeStressPoints(const ParticleModel& model, int pointsPerCell = 1);

}  // namespace shiprk
