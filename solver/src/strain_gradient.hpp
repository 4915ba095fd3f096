// Strain-gradient ("naturally stabilised") integration of the shell at its one stress point per
// cell (docs/solver.md, "Strain-gradient stabilisation"), after Hillman & Chen (2016, IJNME
// 107:603, NSNI) and the physical stabilisation of Belytschko & Bindeman (1993): the strain
// rate is expanded to first order about the stress point, ε(x) ≈ ε_s + ε,ξ (ξ − ξ_s) +
// ε,η (η − η_s), and the energy is integrated over the cell with its second moments
// M_ij = ∫ (ξ_i − ξ_i,s)(ξ_j − ξ_j,s) dA. The first-order part adds
//
//   R_ξ = C (M_ξξ ε,ξ + M_ξη ε,η),   R_η = C (M_ξη ε,ξ + M_ηη ε,η)
//
// per thickness point: stress-gradient resultants [Pa·m³], stored in the corotational frame of
// the stress point like its stress (ShellState::strainGradient) and advanced in stiffness form
// with the material's own C (elastic, or scaled by the step's tangent ratio φ while loading):
// no free coefficient. Their power Σ_i R_i · ε̇,i dv_g gives the forces.
//
// The strain-rate gradient comes from implicit second derivatives Ψ^ij_I of a quadratic RK basis
// in the tangent coordinates (the implicit gradient of Hillman & Chen: Σ_I Ψ^ij_I f(X_I) =
// f,ij(x) for every quadratic f), so that ε,i vanishes for every linear field and is exact for
// quadratic ones (the Kirchhoff mode of a plate, w quadratic and θ linear, has no transverse-
// shear gradient: no shear locking from it). With L = V J⁻¹ and D = sym L (the code's rate),
//
//   D,i = sym((V,i − L J,i) J⁻¹),   ε̇,i = q D,i qᵀ + q,i D qᵀ + q D q,iᵀ
//
// (J,i, V,i: the columns of J and V differentiated along i; q,i: the derivative of the
// corotational frame). A rigid motion (V = Ω J) gives D = D,i = 0: objective.
#pragma once

#include <span>
#include <vector>

#include "shape_functions.hpp"
#include "shiprk/model.hpp"
#include "stress_points.hpp"

namespace shiprk {

/// Which gradient components are kept (StrainGradientTable::terms).
enum class StrainGradientTerms {
  /// Every component along both directions: the first-order Taylor expansion of the strain.
  kFull,
  /// ε11 and γ13 along η only, ε22 and γ23 along ξ only, γ12 constant: the assumed-strain
  /// selection of the physically stabilised quadrilateral (Belytschko & Bindeman 1993; for shells
  /// Belytschko & Leviathan 1994), which keeps every checkerboard under control (they are
  /// ξη-fields: ε11,η = u,ξη, ε22,ξ = v,ηξ, γ13,η = w,ξη, …) but drops the parasitic
  /// gradients (ε11,ξ, γ12,·, …) that make a fully integrated bilinear element lock in bending.
  kDirectional,
};

/// Per direction (ξ: 0…4, η: 5…9) whether a component of [ε11, ε22, γ12, γ13, γ23] is kept.
inline constexpr bool kDirectionalTerms[10] = {false, true,  false, false, true,
                                               true,  false, false, true,  false};

/// Doubles of ShellState::strainGradient per (stress point, thickness point): R_ξ, R_η as
/// [R11, R22, R12, R13, R23] each, in the stress point's corotational frame.
inline constexpr int kStrainGradientResultants = 10;

struct StrainGradientTable {
  /// Per CSR slot of the stress-point table: implicit second derivatives Ψ^ξξ, Ψ^ξη, Ψ^ηη [1/m²].
  std::vector<double> Nxx, Nxy, Nyy;
  /// 3 per stress point: M_ξξ, M_ξη, M_ηη about the stress point [m⁴]; zero where the point is
  /// not stabilised (its quadratic moment matrix is singular).
  std::vector<double> moment;
  /// Stress points whose quadratic moment matrix is singular (fewer than 6 independent
  /// neighbours): they keep no stabilisation.
  std::size_t singular = 0;
  StrainGradientTerms terms = StrainGradientTerms::kDirectional;
};

/// Implicit second derivatives at x over `neighbours` (the same window and support as
/// evaluateShapeFunctions, basis [1, ξ, η, ξ², ξη, η²] scaled by the support): writes Ψ^ξξ,
/// Ψ^ξη, Ψ^ηη. Returns the reciprocal condition number of the moment matrix (0 with fewer than 6
/// neighbours in the window); below kMinMomentRcond nothing is written.
double implicitSecondDerivatives(const ParticleModel& model, const Vec3& x, const Vec3& e1,
                                 const Vec3& e2, double support, std::span<const int> neighbours,
                                 std::span<double> Nxx, std::span<double> Nxy,
                                 std::span<double> Nyy);

/// Second moments of cell s about its stress point in the point's lamina coordinates (the cell
/// projected on e1, e2), scaled to the stress point's weight: M_ξξ, M_ξη, M_ηη [m⁴].
void cellSecondMoments(const ParticleModel& model, const StressPoints& points, std::size_t s,
                       double M[3]);

/// The table for every stress point of `table` (its neighbours), support = supportFactor × the
/// stress point's support spacing, as stressPointShapeFunctions.
StrainGradientTable strainGradientTable(const ParticleModel& model, const StressPoints& points,
                                        const ShapeFunctionTable& table, double supportFactor);

/// Derivative dq of the corotational frame (rows e1, e2, e3 from the tangents t1, t2: e1 ∝ t1,
/// e3 ∝ e1 × t2, e2 = e3 × e1) when the tangents change by dt1, dt2.
void frameDerivative(const double t1[3], const double t2[3], const double dt1[3],
                     const double dt2[3], double dq[3][3]);

/// Local strain-rate gradient along one direction as a 5-vector [ε11, ε22, 2ε12, 2ε13, 2ε23],
/// from L = V J⁻¹ (L), J⁻¹ (inv), the derivative columns of J and V (dJ[c], dV[c]: column c),
/// D = sym L, the frame q and its derivative dq.
void strainRateGradient(const double L[3][3], const double inv[3][3], const double dJ[3][3],
                        const double dV[3][3], const double D[3][3], const double q[3][3],
                        const double dq[3][3], double out[5]);

/// The forces of a stress-gradient resultant R (local 5-vector) along one direction at one
/// thickness point (the transpose of strainRateGradient): adds to Pa, Pb (z-weighted) the part
/// conjugate to V and to P2a, P2b the part conjugate to V,i. inv = J⁻¹, dJ the derivative
/// columns of J, dv = det J × the thickness weight.
void strainGradientForce(const double R[5], const double q[3][3], const double dq[3][3],
                         const double inv[3][3], const double dJ[3][3], double dv, double z,
                         double Pa[3][3], double Pb[3][3], double P2a[3][3], double P2b[3][3]);

}  // namespace shiprk
