// Erosion (tearing): a stress point whose every thickness point has failed by its material's
// failure criterion (shiprk/material_model.hpp, FailureCriterion; solver/materials/failure_*.cpp)
// carries no force from then on.
//
// Why this rule. Without it a blast that tears the plating in reality (the seed's warship: a
// 5.0 m × 2.67 m hole) stretches the cells until they invert and the run stops. Removing a
// failed stress point is the meshfree counterpart of element deletion in explicit FE codes.
// Requiring *all* thickness points (not the outer fibre alone) erodes where the section tears
// through, not where a plastic hinge only bends it: bending alone never erodes.
//
// No state of its own: the predicate reads the thickness points' states (plastic strain, the
// criterion's history such as RTCL's damage), which stop changing once the point is eroded (it
// is skipped), so it stays true, and checkpoints and restarts carry it without a new field.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "material_state.hpp"
#include "shiprk/material_model.hpp"
#include "shiprk/model.hpp"

namespace shiprk {

/// What the erosion test needs of one stress point: its material and criterion (nullptr: it
/// cannot fail), the criterion's parameters and history slot, the shell thickness and the
/// element length (the stress point's local spacing).
struct PointFailure {
  const Material* material = nullptr;
  const FailureCriterion* criterion = nullptr;
  const double* parameters = nullptr;
  int historySlot = kHistorySlot;
  double thickness = 0.0, length = 0.0;

  FailurePoint point(const double* p, double plasticStrainIncrement = 0.0) const {
    FailurePoint f;
    f.stress = p + kStressSlot;
    f.plasticStrain = p[kPlasticStrainSlot];
    f.plasticStrainIncrement = plasticStrainIncrement;
    f.thickness = thickness;
    f.length = length;
    f.parameters = parameters;
    return f;
  }
  /// Has thickness point p (its state, stride doubles) failed?
  bool failed(const double* p) const {
    return criterion && criterion->failed(*material, point(p), p + historySlot);
  }
};

/// True when stress point s (states s·nz … s·nz + nz − 1) can fail and every one of its
/// thickness points has failed.
inline bool isEroded(const PointFailure& f, const MaterialStates& states, std::size_t s, int nz) {
  if (!f.criterion) return false;
  for (int g = 0; g < nz; ++g)
    if (!f.failed(states.point(s * static_cast<std::size_t>(nz) + g))) return false;
  return true;
}

/// The same for a material on its own (tests): the failure history follows the material's
/// model history, thickness and length as given.
inline bool isEroded(const Material& mat, const MaterialStates& states, std::size_t s, int nz,
                     double thickness = 0.0, double length = 0.0) {
  PointFailure f;
  f.material = &mat;
  f.criterion = failureCriterionOf(mat);
  if (!f.criterion) return false;
  const std::vector<double> parameters = failureParameterValues(mat, *f.criterion);
  f.parameters = parameters.data();
  f.historySlot = kHistorySlot + materialModelOf(mat).historySize();
  f.thickness = thickness;
  f.length = length;
  return isEroded(f, states, s, nz);
}

/// Area ratio of a stress point's lamina, current over reference: (a1 × a2) · ŷ, a1, a2 the
/// derivatives of the position along the local coordinates (unit and orthogonal in the
/// reference configuration: the RK derivatives reproduce linear fields) and ŷ the direction
/// of the interpolated fiber c. True when it is at most 0.1 (collapsed or inverted) or at
/// least 10 (a support particle torn away): a failing material's point is then eroded
/// whatever its plastic strain (the explicit FE codes' deletion of distorted elements). Without
/// it, a point next to a hole whose support particles flew off inverted and blew the warship
/// run up at 111 ms (docs/erosion.md).
inline bool distortedBeyondRepair(const double a1[3], const double a2[3], const double c[3]) {
  const double n[3] = {a1[1] * a2[2] - a1[2] * a2[1], a1[2] * a2[0] - a1[0] * a2[2],
                       a1[0] * a2[1] - a1[1] * a2[0]};
  const double cl = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  if (!(cl > 0.0)) return true;
  const double j = (n[0] * c[0] + n[1] * c[1] + n[2] * c[2]) / cl;
  return !(j > 0.1 && j < 10.0);
}

}  // namespace shiprk
