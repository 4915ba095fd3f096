// Reproducing-kernel shape functions (docs/solver.md): bilinear basis [1, ξ, η, ξη], cubic B-spline
// window of radius a = ĉ·Δ, neighbours cut by component. Lagrangian kernel: computed once in
// the reference configuration and stored in CSR order.
#pragma once

#include <span>
#include <vector>

#include "shiprk/model.hpp"
#include "stress_points.hpp"

namespace shiprk {

/// CSR table: evaluation point p has neighbours particle[offset[p] .. offset[p+1]).
struct ShapeFunctionTable {
  std::vector<int> offset;     ///< size P+1
  std::vector<int> particle;   ///< neighbour particle index
  std::vector<double> N;       ///< N_I(p)
  std::vector<double> dNdXi;   ///< ∂N_I/∂ξ (along e1) [1/m]; empty if values only
  std::vector<double> dNdEta;  ///< ∂N_I/∂η (along e2) [1/m]
  std::size_t numPoints() const { return offset.empty() ? 0 : offset.size() - 1; }
};

/// Cubic B-spline window w(r), r = distance / a (docs/solver.md); zero for r ≥ 1.
double cubicSplineWindow(double r);

/// Values and first derivatives at stress points. Throws shiprk::Error naming the stress point
/// and its position when its moment matrix is singular (too few or collinear neighbours).
/// quadratic: the complete quadratic basis [1, ξ, η, ξ², ξη, η²] in the point's tangent
/// coordinates instead of the bilinear one (solver.shape_function_basis, docs/solver.md).
ShapeFunctionTable stressPointShapeFunctions(const ParticleModel& model, const StressPoints& points,
                                             double supportFactor, bool quadratic = false);

/// Values N_J(X_I) at the particles themselves (in each particle's first component), used for
/// physical values (û_I = Σ_J N_J(X_I) u_J) and for essential boundary conditions.
ShapeFunctionTable particleShapeFunctions(const ParticleModel& model, double supportFactor);

// --- building blocks, exposed for tests and for point loads ------------------------------------

/// Support spacing Δ [m] of each stress point: Δ_s = √2 · max_k |X_k − X_s| over the cell's
/// nodes k, i.e. the radius of the cell's smallest centroid-centred circumcircle scaled so that
/// a square cell of side h gives Δ = h (a rectangle dx × dy gives sqrt((dx²+dy²)/2)). It follows
/// graded clouds cell by cell, and with ĉ > 1/√2 every cell's own nodes lie inside its support,
/// which keeps a quad cell's moment matrix regular.
std::vector<double> stressPointSupportSpacing(const ParticleModel& model,
                                              const StressPoints& points);

/// Support spacing Δ_I [m] of each particle: the largest Δ of the cells around it in its first
/// component (the model's nominalSpacing for a particle without such a cell).
std::vector<double> particleSupportSpacing(const ParticleModel& model);

/// Evaluates the RK shape functions at an arbitrary point x [m] with lamina axes e1, e2 (unit,
/// orthogonal) and support radius a [m] over the candidate particles `neighbours` (they should
/// be those strictly within a; any others get N = 0). Writes N[k] for neighbours[k] and, when
/// dNdXi and dNdEta are not empty, the derivatives with respect to the evaluation point moved
/// along e1 and e2 [1/m]. The window uses the 3-D distance |X_I − x| (the same as the lamina
/// distance on flat components, and the kd-tree's sphere contains the whole support exactly).
/// Returns the reciprocal condition number of the (scale-normalised) moment matrix, 0 when it
/// is singular or there are fewer than 4 neighbours; then N is not written. Never throws and
/// never allocates.
double evaluateShapeFunctions(const ParticleModel& model, const Vec3& x, const Vec3& e1,
                              const Vec3& e2, double support, std::span<const int> neighbours,
                              std::span<double> N, std::span<double> dNdXi,
                              std::span<double> dNdEta, bool quadratic = false);

/// Moment matrices with a reciprocal condition number below this are rejected.
inline constexpr double kMinMomentRcond = 1e-12;

}  // namespace shiprk
