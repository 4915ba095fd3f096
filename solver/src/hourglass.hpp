// Hourglass control of the one-stress-point-per-cell RKPM shell (docs/solver.md, "Hourglass
// modes and their control").
//
// On a regular grid the checkerboard c_I = (−1)^{i+j} of any generalised dof has zero RK
// derivative and zero RK value at every cell centroid (it is odd in ξ and in η about the
// centroid; N is even, ∂N/∂ξ odd in ξ and even in η), so membrane, transverse-shear and bending
// strains all miss it. This is the Belytschko–Lin–Tsay (1984) remedy, taken over unchanged from
// the 4-node shell: per quad cell, with its 4 corner particles a (counter-clockwise) and their
// in-plane coordinates x_a, y_a in the cell's corotational frame,
//
//   h = (1, −1, 1, −1),   b = centroid derivatives of the bilinear FE shape functions [1/m],
//   γ_a = h_a − (h·x) b_x,a − (h·y) b_y,a          (Flanagan–Belytschko 1981),
//
// γ is orthogonal to every field linear in x, y (Σ γ_a = Σ γ_a x_a = Σ γ_a y_a = 0), so rigid
// motions and linear fields do no hourglass work. The hourglass "stresses" of the cell
// (2 membrane, 1 transverse, 2 bending), stored in its corotational frame, are advanced
// incrementally (stiffness form):
//
//   q̇_m,α = Q E t A (b·b)/8 · γ·v_α,   q̇_w = Q κG t³ (b·b)/12 · γ·v_3,
//   q̇_b,α = Q E t³ A (b·b)/192 · γ·ω_α       (α = 1, 2 in-plane; v, ω local components),
//
// and give the corner forces f_a = γ_a qᵀ(q_m,1, q_m,2, q_w) and moments m_a = γ_a qᵀ(q_b,1,
// q_b,2, 0), q the frame (rows e1, e2, e3). The coefficients are those of LS-DYNA's
// Belytschko–Tsay shell (hourglass types 4/5, stiffness form); Q is solver.hourglass_coefficient.
// They act on the generalised (not physical) dofs of the corners, which is what the checkerboard
// lives in; RK reproduces linear fields in generalised values too, so linear fields stay free.
//
// Plasticity: the stiffness follows the material's current tangent (HourglassTangent below).
// The hourglass resultants stand for what one centroid stress point misses: the cell integrals
// of the part of the stress field that varies linearly over the cell (the "hourglass stresses"
// of assumed-strain / physical stabilisation: Belytschko & Bindeman 1993; Zeng & Combescure
// 1998, the QEPH shell of the FE reference runs). Their rate is therefore the material tangent
// applied to the hourglass strain rate, ∫ C_t ε̇_hg dV, not the elastic C: with the elastic C
// the resultant of a yielded cell keeps growing in proportion to the hourglass part of its
// deformation, while the stresses it stands for are capped by the yield surface, so the control
// resists plastic flow that the material itself does not resist. We approximate C_t at each
// thickness point g by a scalar, C_t ≈ φ_g C with φ_g = E_t/E, E_t the uniaxial tangent modulus of
// the step just taken (each material model reports its own φ_g; the j2 model's):
//
//   φ_g = 1                      (elastic step, or unloading)
//   φ_g = H/(E + H), H = Ep + H′ (plastic step: the slope E H/(E + H) of a uniaxial test;
//                                 0 for perfectly plastic; rate effects not included)
//
// and integrate through the thickness as the stiffnesses above do: the membrane and transverse
// stiffnesses (∝ ∫ C dz) get φ_m = Σ w_g φ_g / Σ w_g, the bending stiffness (∝ ∫ C z² dz)
// φ_b = Σ w_g ζ_g² φ_g / Σ w_g ζ_g² (Gauss weights w_g, points ζ_g). Only the increments are
// scaled (stiffness form): a cell that yields keeps its hourglass resultants, and gets the elastic
// stiffness back as soon as its points unload — the hourglass "stress" behaves like the
// material's own. The scalar choice is the simplification: the exact plastic tangent is softer
// only along the flow direction (C_t = C − C n nᵀ C /(nᵀ C n + κ² H)), so φ_g underestimates the
// stiffness of hourglass strains orthogonal to the flow; for the elastic-stiffness estimate of
// the stable step (ShellForces::applyStiffness) φ = 1. φ_m, φ_b are kept at least kFloor: a
// yielded cell with φ ≈ 0 has no hourglass stiffness left, and a coarse plate far beyond
// collapse folded a corner cell. Measured effect: docs/solver.md, "Plasticity: the stiffness
// follows the material tangent"; the rates are corotational (corotationalHourglassRate).
#pragma once

#include <algorithm>
#include <cmath>

#include "shiprk/model.hpp"

namespace shiprk {

/// Number of hourglass resultants stored per stress point: q_m,1, q_m,2, q_w, q_b,1, q_b,2.
inline constexpr int kHourglassResultants = 5;

/// Hourglass shape of a quad from its corners' in-plane local coordinates (counter-clockwise).
/// Writes γ (4) and returns the area A [m²] and b·b [1/m²]; returns false for a cell with
/// non-positive area (inverted or collapsed), which then gets no hourglass force.
inline bool hourglassShape(const double x[4], const double y[4], double gamma[4], double& area,
                           double& bb) {
  area = 0.5 * ((x[2] - x[0]) * (y[3] - y[1]) + (x[1] - x[3]) * (y[2] - y[0]));
  if (!(area > 0.0)) return false;
  const double s = 0.5 / area;
  const double bx[4] = {s * (y[1] - y[3]), s * (y[2] - y[0]), s * (y[3] - y[1]), s * (y[0] - y[2])};
  const double by[4] = {s * (x[3] - x[1]), s * (x[0] - x[2]), s * (x[1] - x[3]), s * (x[2] - x[0])};
  const double h[4] = {1.0, -1.0, 1.0, -1.0};
  double hx = 0.0, hy = 0.0;
  bb = 0.0;
  for (int a = 0; a < 4; ++a) {
    hx += h[a] * x[a];
    hy += h[a] * y[a];
    bb += bx[a] * bx[a] + by[a] * by[a];
  }
  for (int a = 0; a < 4; ++a) gamma[a] = h[a] - hx * bx[a] - hy * by[a];
  return true;
}

/// Hourglass stiffnesses of a cell [N/m for membrane and transverse, N·m for bending]:
/// k[0] membrane (both in-plane directions), k[1] transverse, k[2] bending.
inline void hourglassStiffness(double Q, double E, double nu, double shearCorrection, double t,
                               double area, double bb, double k[3]) {
  const double G = E / (2.0 * (1.0 + nu));
  k[0] = Q * E * t * area * bb / 8.0;
  k[1] = Q * shearCorrection * G * t * t * t * bb / 12.0;
  k[2] = Q * E * t * t * t * area * bb / 192.0;
}

/// Corotational (objective) rate of the translational hourglass "displacement" H = Σ γ_I x_I of
/// a stress point with a fixed (reference-configuration) hourglass vector γ: the components of H
/// in the stress point's frame change by g = (q_end H_end − q_start H_start)/dt over the step,
/// H_start = H_end − dt Σ γ_I v_I. The plain projection q Σ γ_I v_I is not objective: once the
/// stencil carries a non-linear deformation (H ≠ 0, e.g. the kink of a plastic hinge), a rigid
/// rotation ω of it gives q (ω × H) ≠ 0 and the stored resultants grow under pure rotation (a
/// rotating hinge with transverse hourglass content H₃ e₃ feeds the membrane resultants). Rows of
/// qEnd, qStart are the frame vectors e1, e2, e3 at the end and the start of the step.
inline void corotationalHourglassRate(const double qEnd[3][3], const double qStart[3][3],
                                      const double H[3], const double Hv[3], double dt,
                                      double g[3]) {
  for (int c = 0; c < 3; ++c) {
    double end = 0.0, start = 0.0;
    for (int d = 0; d < 3; ++d) {
      end += qEnd[c][d] * H[d];
      start += qStart[c][d] * (H[d] - dt * Hv[d]);
    }
    g[c] = (end - start) / dt;
  }
}

/// Objective rate of H over the step from the stencil's own rigid spin ω_s (HourglassMomentFree::
/// spin): g = q (Ḣ − ω_s × H_mid), components in the stress point's end frame q (rows e1, e2, e3).
/// Why not the frame's spin (corotationalHourglassRate): the resultants F live in the frame, but
/// the moment-free correction cancels the torque H × F for the stencil's spin, so the forces'
/// power is F·(Ḣ − ω_s × H). With g defined with the same ω_s the stored energy Σ q_c²/(2 k_c)
/// changes by exactly that power (elastic increments, trapezoid rule), whatever the frame does;
/// with the frame's spin the difference (H × F)·(ω_s − ω_frame) is energy made from nothing
/// wherever a crushed or torn stencil (H ≠ 0) turns otherwise than its stress point's frame
/// (in-plane shear alone does: the frame follows ∂x/∂ξ, the stencil the mean spin). It created
/// 10⁸ J in the full warship (docs/ship-models.md). Rigid motion: Ḣ = ω × H, ω_s = ω, g = 0.
inline void stencilHourglassRate(const double q[3][3], const double Hv[3], const double Hmid[3],
                                 const double w[3], double g[3]) {
  const double r[3] = {Hv[0] - (w[1] * Hmid[2] - w[2] * Hmid[1]),
                       Hv[1] - (w[2] * Hmid[0] - w[0] * Hmid[2]),
                       Hv[2] - (w[0] * Hmid[1] - w[1] * Hmid[0])};
  for (int c = 0; c < 3; ++c) g[c] = q[c][0] * r[0] + q[c][1] * r[1] + q[c][2] * r[2];
}

/// Moment-free hourglass forces. The force system f_I = γ_I F of a hourglass resultant F (global
/// force per unit γ) has no net force (Σ γ_I = 0) but a net moment Σ (x_I − x̄) × γ_I F = H × F,
/// H = Σ γ_I x_I, which vanishes only while the stencil's deformation is linear (H = 0, or H ∥ F
/// as for a purely elastic resultant). Once a crushed or folded stencil carries H ≠ 0 and F has
/// turned away from it (the resultant is path-dependent: tangent-scaled increments, corotational
/// updates), the hourglass forces exert a torque on the cell and a spinning cell gains energy from
/// them: in the full warship (docs/ship-models.md) the hourglass work of the torn bottom's
/// spinning debris reached −1.9e8 J (as large as all the stress work) by 40 ms, and the kinetic
/// energy doubled. This adds the correction f_I^c = −α × d_I, d_I = x_I − x̄ (x̄ the plain mean
/// of the stencil), with J α = H × F, J = Σ (|d_I|² 1 − d_I d_Iᵀ) the stencil's (unit-weight)
/// inertia tensor: it has no net force, its moment is −H × F, and with it the hourglass forces
/// do no work on any rigid rotation. It is zero on every linear field (H = 0).
struct HourglassMomentFree {
  double centre[3] = {0, 0, 0};
  double J[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  int count = 0;
  double wsum = 0.0;
  // Weights w(x) = (1 − |x − p0|²/r²)², p0 the stencil's centroid and r 1.25 × its farthest
  // point: the correction forces −w α × d, the torque J_w α with J_w = Σ w (|d|² I − d ⊗ d)
  // about the weighted centre, and the spin ω_w = J_w⁻¹ Σ w d × v. Still exact for a rigid
  // motion and energy-consistent (the rate uses the same ω_w: stencilHourglassRate), but the
  // spin is that of the stencil's middle, near the stress point, not the least-squares spin
  // of all its points. Why: on the curved, strongly turning stencils of the §4.4 hemisphere
  // the unweighted spin put the meshes 6.9 % and the load orientations 4.6 % apart
  // (criteria 5 % and 2 %); weighted, 2.5 % and 1.2 % at 30 F0 (docs/validation.md).
  bool weighted = false;
  double p0[3] = {0, 0, 0}, r2max = 1.0;
  double weight(const double x[3]) const {
    if (!weighted) return 1.0;
    double r2 = 0.0;
    for (int d = 0; d < 3; ++d) r2 += (x[d] - p0[d]) * (x[d] - p0[d]);
    const double u = 1.0 - r2 / r2max;
    return u > 0.0 ? u * u : 0.0;
  }
  void setWeights(const double* X, const int* particles, int n) {
    weighted = true;
    for (int d = 0; d < 3; ++d) p0[d] = 0.0;
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) p0[d] += X[3 * particles[i] + d] / n;
    double m = 0.0;
    for (int i = 0; i < n; ++i) {
      double r2 = 0.0;
      for (int d = 0; d < 3; ++d)
        r2 += (X[3 * particles[i] + d] - p0[d]) * (X[3 * particles[i] + d] - p0[d]);
      m = std::max(m, r2);
    }
    r2max = 1.5625 * m + 1e-300;
  }
  /// setWeights, and each point's weight(x) in w[0, n) (the force loop's hot path: the weights
  /// computed once instead of in addPoint, spin and force, the divisions two at a time). The
  /// same arithmetic as setWeights and weight(), so the same bits.
  void setWeights(const double* X, const int* particles, int n, double* w) {
    typedef double V2 __attribute__((vector_size(16)));
    weighted = true;
    const V2 nn = {static_cast<double>(n), static_cast<double>(n)};
    V2 pxy = {0.0, 0.0};
    double pz = 0.0;
    int i = 0;
    for (; i + 1 < n; i += 2) {
      const double* a = &X[3 * particles[i]];
      const double* b = &X[3 * particles[i + 1]];
      const V2 qa = V2{a[0], a[1]} / nn, qb = V2{b[0], b[1]} / nn, qz = V2{a[2], b[2]} / nn;
      pxy += qa;
      pz += qz[0];
      pxy += qb;
      pz += qz[1];
    }
    if (i < n) {
      const double* a = &X[3 * particles[i]];
      pxy += V2{a[0], a[1]} / nn;
      pz += a[2] / n;
    }
    p0[0] = pxy[0], p0[1] = pxy[1], p0[2] = pz;
    double m = 0.0;
    for (i = 0; i < n; ++i) {
      const double* x = &X[3 * particles[i]];
      double r2 = 0.0;
      for (int d = 0; d < 3; ++d) r2 += (x[d] - p0[d]) * (x[d] - p0[d]);
      w[i] = r2;
      m = std::max(m, r2);
    }
    r2max = 1.5625 * m + 1e-300;
    const V2 rr = {r2max, r2max}, one = {1.0, 1.0};
    for (i = 0; i + 1 < n; i += 2) {
      const V2 u = one - V2{w[i], w[i + 1]} / rr;
      w[i] = u[0] > 0.0 ? u[0] * u[0] : 0.0;
      w[i + 1] = u[1] > 0.0 ? u[1] * u[1] : 0.0;
    }
    if (i < n) {
      const double u = 1.0 - w[i] / r2max;
      w[i] = u > 0.0 ? u * u : 0.0;
    }
  }

  void addPoint(const double x[3]) { addPoint(x, weight(x)); }
  /// addPoint with the point's weight given (weight(x)).
  void addPoint(const double x[3], double w) {
    for (int d = 0; d < 3; ++d) centre[d] += w * x[d];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) J[a][b] += w * x[a] * x[b];  // second moments about the origin
    wsum += w;
    ++count;
  }
  /// After all points: J about the centre (parallel axes) in the inertia form.
  bool finish() {
    if (count < 3) return false;
    for (int d = 0; d < 3; ++d) centre[d] /= wsum;
    double S[3][3];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) S[a][b] = J[a][b] - wsum * centre[a] * centre[b];
    const double tr = S[0][0] + S[1][1] + S[2][2];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) J[a][b] = (a == b ? tr : 0.0) - S[a][b];
    return true;
  }
  /// a = J⁻¹ m; false (a = 0) for a degenerate (collinear) stencil.
  bool solve(const double m[3], double a[3]) const {
    const double c00 = J[1][1] * J[2][2] - J[1][2] * J[2][1];
    const double c01 = J[1][2] * J[2][0] - J[1][0] * J[2][2];
    const double c02 = J[1][0] * J[2][1] - J[1][1] * J[2][0];
    const double det = J[0][0] * c00 + J[0][1] * c01 + J[0][2] * c02;
    const double scale = J[0][0] + J[1][1] + J[2][2];
    a[0] = a[1] = a[2] = 0.0;
    if (!(std::fabs(det) > 1e-12 * scale * scale * scale)) return false;
    const double inv[3][3] = {
        {c00, J[0][2] * J[2][1] - J[0][1] * J[2][2], J[0][1] * J[1][2] - J[0][2] * J[1][1]},
        {c01, J[0][0] * J[2][2] - J[0][2] * J[2][0], J[0][2] * J[1][0] - J[0][0] * J[1][2]},
        {c02, J[0][1] * J[2][0] - J[0][0] * J[2][1], J[0][0] * J[1][1] - J[0][1] * J[1][0]}};
    for (int r = 0; r < 3; ++r)
      a[r] = (inv[r][0] * m[0] + inv[r][1] * m[1] + inv[r][2] * m[2]) / det;
    return true;
  }
  /// α = J⁻¹ (H × F); false (α = 0) for a degenerate (collinear) stencil.
  bool alpha(const double H[3], const double F[3], double a[3]) const {
    const double m[3] = {H[1] * F[2] - H[2] * F[1], H[2] * F[0] - H[0] * F[2],
                         H[0] * F[1] - H[1] * F[0]};
    return solve(m, a);
  }
  /// The stencil's rigid spin ω_s = J⁻¹ Σ w_I d_I × v_I (the weighted least-squares rigid
  /// rotation of its points x_I with velocities v_I; exact for a rigid motion). The moment-free
  /// correction's power is −(H × F)·ω_s, so the corotational rate of H must use this spin, not the
  /// stress point's frame: stencilHourglassRate. False (ω_s = 0) for a degenerate stencil.
  bool spin(const double* X, const double* V, const int* particles, int n, double w[3]) const {
    return spin(X, V, particles, n, nullptr, w);
  }
  /// spin with the points' weights given (weights[i] = weight(x_i); nullptr: weight()).
  bool spin(const double* X, const double* V, const int* particles, int n, const double* weights,
            double w[3]) const {
    double L[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
      const double* x = &X[3 * particles[i]];
      const double* v = &V[3 * particles[i]];
      const double d[3] = {x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
      const double wi = weights ? weights[i] : weight(x);
      L[0] += wi * (d[1] * v[2] - d[2] * v[1]);
      L[1] += wi * (d[2] * v[0] - d[0] * v[2]);
      L[2] += wi * (d[0] * v[1] - d[1] * v[0]);
    }
    return solve(L, w);
  }
  /// The correction force −w(x) α × (x − x̄) at a stencil point x (w = 1 unweighted).
  void force(const double a[3], const double x[3], double f[3]) const { force(a, x, weight(x), f); }
  /// force with the point's weight given (weight(x)).
  void force(const double a[3], const double x[3], double w, double f[3]) const {
    const double d[3] = {x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
    f[0] = -w * (a[1] * d[2] - a[2] * d[1]);
    f[1] = -w * (a[2] * d[0] - a[0] * d[2]);
    f[2] = -w * (a[0] * d[1] - a[1] * d[0]);
  }
};

/// Current-tangent scaling of the hourglass stiffness of one stress point (see the header
/// comment): accumulate each thickness point's ratio φ_g = E_t/E with add(), then scale().
struct HourglassTangent {
  double membraneWeight = 0.0, membraneSum = 0.0, bendingWeight = 0.0, bendingSum = 0.0;

  // φ_g of a thickness point after a step is the material's own (MaterialModel::update,
  // MaterialBatch::tangentRatio; shiprk/material_model.hpp): for j2 the ratio above.
  /// Thickness point at ζ ∈ [−1, 1] with Gauss weight w and ratio φ.
  void add(double zeta, double weight, double phi) {
    membraneWeight += weight;
    membraneSum += weight * phi;
    bendingWeight += weight * zeta * zeta;
    bendingSum += weight * zeta * zeta * phi;
  }
  /// Floor of φ_m, φ_b: a yielded cell keeps this fraction of the elastic hourglass stiffness.
  /// Without it (φ → 0 in a perfectly plastic or nearly so cell) nothing carries the hourglass
  /// modes of a cell far into plastic flow: the 9 × 9 plate at 10 × its collapse pressure
  /// (Extremes.PressureTenTimesCollapseSimplySupported, Ep = 250 MPa) folds a corner cell with
  /// floors 0, 0.01, 0.03 and 0.1, exceeds a plastic strain of 1 with 0.2, and runs cleanly with
  /// 0.3 (docs/solver.md). The smallest stable value of that test, not fitted to a reference.
  static constexpr double kFloor = 0.3;
  /// φ_m, φ_b, at least kFloor; 1 where nothing was added (the elastic stiffness).
  double membrane() const {
    return membraneWeight > 0.0 ? std::max(kFloor, membraneSum / membraneWeight) : 1.0;
  }
  double bending() const {
    return bendingWeight > 0.0 ? std::max(kFloor, bendingSum / bendingWeight) : 1.0;
  }
  /// Scales the stiffnesses of hourglassStiffness: membrane and transverse by φ_m, bending by φ_b.
  void scale(double k[3]) const {
    k[0] *= membrane();
    k[1] *= membrane();
    k[2] *= bending();
  }
};

}  // namespace shiprk
