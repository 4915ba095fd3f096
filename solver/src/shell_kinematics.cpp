// Internal forces of the RKPM Hughes–Liu shell; see shell_kinematics.hpp and
// (seed Eqs. 3–5 for the corotational frame, Eqs. 15, 17 for the internal force and moment).
#include "shell_kinematics.hpp"

#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "erosion.hpp"
#include "hourglass.hpp"
#include "parallel/chunked_sum.hpp"
#include "shiprk/error.hpp"

namespace shiprk {

namespace {

std::atomic<ForceAssembly> gDefaultAssembly{ForceAssembly::kDirect};

/// Two doubles in one SSE2 register (GCC/Clang vector extension): element-wise arithmetic, so a
/// pair of running sums kept in one gives the bits of the two scalar sums.
typedef double Vec2 __attribute__((vector_size(16)));

/// Ints per block in ShellForces::tailNext_: one cache line, so that the blocks' counters do not
/// share one.
constexpr int kCounterStride = 16;

inline void cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}
inline double norm3(const double a[3]) {
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/// Corotational frame (docs/solver.md): rows of q are e1, e2, e3 in global components.
inline bool frame(const double t1[3], const double t2[3], double q[3][3]) {
  const double n1 = norm3(t1);
  if (!(n1 > 0.0)) return false;
  for (int d = 0; d < 3; ++d) q[0][d] = t1[d] / n1;
  cross(q[0], t2, q[2]);
  const double n3 = norm3(q[2]);
  if (!(n3 > 0.0)) return false;
  for (int d = 0; d < 3; ++d) q[2][d] /= n3;
  cross(q[2], q[0], q[1]);
  return true;
}

/// Inverse of the 3×3 matrix with columns c0, c1, c2; returns the determinant.
inline double inverseOfColumns(const double c0[3], const double c1[3], const double c2[3],
                               double inv[3][3]) {
  // Rows of the inverse are the cross products of the columns divided by the determinant.
  double r0[3], r1[3], r2[3];
  cross(c1, c2, r0);
  cross(c2, c0, r1);
  cross(c0, c1, r2);
  const double det = c0[0] * r0[0] + c0[1] * r0[1] + c0[2] * r0[2];
  const double s = 1.0 / det;
  for (int d = 0; d < 3; ++d) {
    inv[0][d] = r0[d] * s;
    inv[1][d] = r1[d] * s;
    inv[2][d] = r2[d] * s;
  }
  return det;
}

/// Plane-stress (σ33 = 0) elastic law with shear correction on the transverse shears.
inline void elasticStress(const Material& m, const double e[5], double s[5]) {
  const double E = m.youngsModulus, nu = m.poissonRatio;
  const double c = E / (1.0 - nu * nu), G = E / (2.0 * (1.0 + nu));
  s[0] = c * (e[0] + nu * e[1]);
  s[1] = c * (nu * e[0] + e[1]);
  s[2] = G * e[2];
  s[3] = m.shearCorrection * G * e[3];
  s[4] = m.shearCorrection * G * e[4];
}

/// Hourglass resultants from the hourglass rates g (membrane 1, 2, transverse, in-plane
/// rotations 1, 2), shared by both hourglass vectors: linear → r = K g (k, the elastic
/// stiffnesses: membrane, transverse, bending); update → stiffness form q += K g dt stored in hq,
/// its work (trapezoid) returned. An increment that loads a resultant (moves it away from zero,
/// q g ≥ 0) takes the current-tangent stiffness kLoad, one that unloads it the elastic k, as the
/// material's own stresses do: a resultant built up while its cell was elastic and released while
/// it yields would otherwise give back more work than it took (loaded at E, unloaded at E_t; the
/// full warship's hourglass work went negative so). With loading never stiffer than unloading,
/// the work over any closed cycle of a resultant is Σ q dq (1/k_load − 1/k) ≥ 0. fl, ml: force
/// and moment per unit γ in global axes (frame q). gWork: the rates conjugate to the forces for
/// the work (nullptr: g itself); they differ from g where g is the corotational rate
/// (corotationalHourglassRate).
inline double hourglassResultants(bool linear, const double k[3], const double kLoad[3],
                                  const double g[5], double dt, double* hq, const double q[3][3],
                                  double fl[3], double ml[3], const double* gWork = nullptr) {
  const double kk[5] = {k[0], k[0], k[1], k[2], k[2]};
  const double kl[5] = {kLoad[0], kLoad[0], kLoad[1], kLoad[2], kLoad[2]};
  double r[5];
  double work = 0.0;
  for (int c = 0; c < 5; ++c) {
    if (linear) {
      r[c] = kk[c] * g[c];
    } else {
      const double old = hq[c];
      hq[c] += (old * g[c] >= 0.0 ? kl[c] : kk[c]) * g[c] * dt;
      work += 0.5 * (old + hq[c]) * (gWork ? gWork[c] : g[c]) * dt;
      r[c] = hq[c];
    }
  }
  for (int d = 0; d < 3; ++d) {
    fl[d] = r[0] * q[0][d] + r[1] * q[1][d] + r[2] * q[2][d];
    ml[d] = r[3] * q[0][d] + r[4] * q[1][d];
  }
  return work;
}

/// Work over the step of the moment-free correction (HourglassMomentFree) of the hourglass
/// forces: −α_mid · Σ d_I × v_I Δt = −(H_mid × F_mid) · ω_s Δt (J symmetric, ω_s the stencil's
/// spin), F_mid the mean of the old and new resultants (end frame): the trapezoid rule the
/// resultants' own work uses. With g from stencilHourglassRate the two works add up to
/// F_mid · g Δt, the stored energy's change.
inline double momentFreeWork(const double Hmid[3], const double hqOld[3], const double q[3][3],
                             const double fl[3], const double spin[3], double dt) {
  double F[3];
  for (int d = 0; d < 3; ++d)
    F[d] = 0.5 * (fl[d] + hqOld[0] * q[0][d] + hqOld[1] * q[1][d] + hqOld[2] * q[2][d]);
  const double m[3] = {Hmid[1] * F[2] - Hmid[2] * F[1], Hmid[2] * F[0] - Hmid[0] * F[2],
                       Hmid[0] * F[1] - Hmid[1] * F[0]};
  return -(m[0] * spin[0] + m[1] * spin[1] + m[2] * spin[2]) * dt;
}

/// The update both hourglass vectors share, from a stencil's H = Σ γ_I x_I, Ḣ = Σ γ_I v_I and
/// Σ γ_I ω_I (particles[0 … count) the stencil, X, V their positions and velocities): the rates
/// in the end frame q (the frame the forces are applied in, so that the work is their power),
/// the translational ones in the objective form of the stencil's own spin (hourglass.hpp,
/// stencilHourglassRate) — `noSpin(g)` may replace them where the stencil has none (collinear:
/// no moment-free correction either) —, the resultants (hourglassResultants; hq nullptr in the
/// linear mode) and the moment-free correction (HourglassMomentFree, update only: the linear
/// operator of the stable step acts about the reference, where H is 0 or nearly so); with
/// `weighted` the correction is weighted towards the stencil's middle (reproducing stencils,
/// two spacings across; HourglassMomentFree::setWeights). Leaves the force and moment per unit
/// γ in fl, ml and the correction in mf, alpha; returns the work. With `weighted` and not
/// `linear`, weights[0, count) receives each stencil point's weight (HourglassMomentFree::
/// weight) for the caller's mf.force.
template <class NoSpin>
double hourglassUpdate(bool linear, double dt, const double q[3][3], const double H[3],
                       const double Hv[3], const double Hw[3], const double* X, const double* V,
                       const int* particles, int count, bool weighted, double* weights,
                       const double k[3], const double kLoad[3], double* hq, double fl[3],
                       double ml[3], HourglassMomentFree& mf, double alpha[3], NoSpin&& noSpin) {
  double g[5];
  for (int c = 0; c < 3; ++c) g[c] = q[c][0] * Hv[0] + q[c][1] * Hv[1] + q[c][2] * Hv[2];
  for (int c = 0; c < 2; ++c) g[3 + c] = q[c][0] * Hw[0] + q[c][1] * Hw[1] + q[c][2] * Hw[2];
  const double gPower[5] = {g[0], g[1], g[2], g[3], g[4]};
  double spin[3] = {0, 0, 0}, Hmid[3];
  for (int d = 0; d < 3; ++d) Hmid[d] = H[d] - 0.5 * dt * Hv[d];
  bool stencilSpin = false;
  if (!linear) {
    if (weighted) {
      mf.setWeights(X, particles, count, weights);
      for (int i = 0; i < count; ++i) mf.addPoint(&X[3 * particles[i]], weights[i]);
      stencilSpin = mf.finish() && mf.spin(X, V, particles, count, weights, spin);
    } else {
      for (int i = 0; i < count; ++i) mf.addPoint(&X[3 * particles[i]]);
      stencilSpin = mf.finish() && mf.spin(X, V, particles, count, spin);
    }
  }
  if (stencilSpin)
    stencilHourglassRate(q, Hv, Hmid, spin, g);
  else if (!linear)
    noSpin(g);
  double hqOld[3] = {0, 0, 0};
  if (hq)
    for (int c = 0; c < 3; ++c) hqOld[c] = hq[c];
  double work = hourglassResultants(linear, k, kLoad, g, dt, hq, q, fl, ml, gPower);
  alpha[0] = alpha[1] = alpha[2] = 0.0;
  if (stencilSpin && mf.alpha(H, fl, alpha)) work += momentFreeWork(Hmid, hqOld, q, fl, spin, dt);
  return work;
}

}  // namespace

void setDefaultForceAssembly(ForceAssembly assembly) { gDefaultAssembly = assembly; }
ForceAssembly defaultForceAssembly() { return gDefaultAssembly; }

ThicknessRule gaussThicknessRule(int n) {
  ThicknessRule r;
  r.n = n;
  if (n == 2) {
    const double a = 1.0 / std::sqrt(3.0);
    r.zeta[0] = -a, r.zeta[1] = a;
    r.weight[0] = r.weight[1] = 1.0;
  } else if (n == 3) {
    const double a = std::sqrt(0.6);
    r.zeta[0] = -a, r.zeta[1] = 0.0, r.zeta[2] = a;
    r.weight[0] = r.weight[2] = 5.0 / 9.0;
    r.weight[1] = 8.0 / 9.0;
  } else if (n == 5) {
    const double a = std::sqrt(5.0 - 2.0 * std::sqrt(10.0 / 7.0)) / 3.0;
    const double b = std::sqrt(5.0 + 2.0 * std::sqrt(10.0 / 7.0)) / 3.0;
    const double wa = (322.0 + 13.0 * std::sqrt(70.0)) / 900.0;
    const double wb = (322.0 - 13.0 * std::sqrt(70.0)) / 900.0;
    r.zeta[0] = -b, r.zeta[1] = -a, r.zeta[2] = 0.0, r.zeta[3] = a, r.zeta[4] = b;
    r.weight[0] = r.weight[4] = wb;
    r.weight[1] = r.weight[3] = wa;
    r.weight[2] = 128.0 / 225.0;
  } else {
    throw Error("solver.thickness_points: " + std::to_string(n) +
                " thickness points requested, expected 2, 3 or 5");
  }
  return r;
}

ShellForces::ShellForces(const ParticleModel& model, const StressPoints& points,
                         const ShapeFunctionTable& table, int thicknessPoints,
                         double hourglassCoefficient, HourglassVector hourglassVector,
                         bool hourglassTangent, HourglassOptions hourglassOptions)
    : model_(model),
      points_(points),
      table_(table),
      rule_(gaussThicknessRule(thicknessPoints)),
      hourglassQ_(hourglassCoefficient),
      hourglassVector_(hourglassVector),
      hourglassTangent_(hourglassTangent),
      hgQuadratic_(hourglassOptions.quadraticBasis),
      hgCurvatureScale_(hourglassOptions.membraneCurvatureScale),
      hourglassQm_(hourglassOptions.membraneCoefficient >= 0.0
                       ? hourglassOptions.membraneCoefficient
                       : hourglassCoefficient) {
  const std::size_t n = model.numParticles(), ns = points.size();
  if (table.numPoints() != ns || table.dNdXi.size() != table.N.size() ||
      table.dNdEta.size() != table.N.size())
    throw Error("solver: stress-point shape function table does not match the stress points");
  const std::size_t nslots = table.particle.size();
  slotMember_.particle = &table.particle;
  slotMember_.memberOffset = &model.memberOffset;
  slotMember_.rank.resize(nslots);
  pointMaterial_.resize(ns);
  pointThickness_.resize(ns);
  // The materials' models and failure criteria (registry), validated once here: the time loop
  // calls them without checks.
  const MaterialLayout layout = materialLayout(model.materials);
  runtime_.resize(model.materials.size());
  for (std::size_t i = 0; i < model.materials.size(); ++i) {
    const Material& m = model.materials[i];
    validateMaterialModel(m);
    MaterialRuntime& r = runtime_[i];
    r.model = &materialModelOf(m);
    r.criterion = failureCriterionOf(m);
    if (r.criterion) r.failureParameters = failureParameterValues(m, *r.criterion);
    r.failureSlot = layout.failureSlot[i];
    r.failureUpdates = r.criterion && r.criterion->historySize() > 0;
  }
  for (std::size_t s = 0; s < ns; ++s) {
    const int c = points.component[s];
    pointMaterial_[s] = model.components[c].material;
    if (pointMaterial_[s] < 0 || pointMaterial_[s] >= static_cast<int>(model.materials.size()))
      throw Error("solver: component '" + model.components[c].name + "' has no material");
    pointThickness_[s] = model.components[c].thickness;
    for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
      const int k = model.membership(table.particle[j], c);
      if (k < 0)
        throw Error("solver: stress point " + std::to_string(s) + " of component '" +
                    model.components[c].name + "' has neighbour particle " +
                    std::to_string(table.particle[j]) + " that is not a member of it");
      const int rank = k - model.memberOffset[table.particle[j]];
      if (rank > 255)
        throw Error("solver: particle " + std::to_string(table.particle[j]) +
                    " has more than 256 memberships");
      slotMember_.rank[j] = static_cast<std::uint8_t>(rank);
    }
  }
  memberParticle_.resize(model.numMemberships());
  for (std::size_t i = 0; i < n; ++i)
    for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k) memberParticle_[k] = i;
  for (std::size_t s = 0; s < ns; ++s)
    maxSlots_ = std::max(maxSlots_, table.offset[s + 1] - table.offset[s]);

  if (!(hourglassQ_ >= 0.0))
    throw Error("solver.hourglass_coefficient: expected a number >= 0, got " +
                std::to_string(hourglassQ_));
  // Each quad cell's corners must be neighbours of its own stress point (true for ĉ > 1/√2):
  // their hourglass forces then go into the stress point's own slots, so the gather stays
  // race-free and in a fixed order.
  if (hourglassQ_ > 0.0 && hourglassVector_ == HourglassVector::kCellCorners)
    cornerSlot_.assign(4 * ns, -1);
  if (!(hourglassQm_ >= 0.0 && hourglassQm_ <= 1.0))
    throw Error("solver.membrane_hourglass_coefficient: expected a number in [0, 1], got " +
                std::to_string(hourglassQm_));
  if ((hourglassQ_ > 0.0 || hourglassQm_ > 0.0) &&
      hourglassVector_ == HourglassVector::kReproducing) {
    // Reference-configuration (Lagrangian) hourglass vector per stress point: the checkerboard
    // of the neighbours, sampled as c_I = sin(πξ_I/Δ1) sin(πη_I/Δ2) with Δ1, Δ2 the cell's
    // extents along e1, e2 (on a regular grid: exactly ±(−1)^{i+j}), minus its area-weighted
    // least-squares fit: g = W (c − P (PᵀWP)⁻¹ PᵀW c). Then Σ g_I v_I = 0 for every
    // bilinear v (the fields RK reproduces, rigid motions included), and on a symmetric
    // stencil g keeps c's odd–odd parity, so ξ², η², ξ²η, ξη² are free too. On a curved
    // stencil the fit also holds ζ, the particles' offset along the normal e3: g is then
    // orthogonal to every linear function of the 3-D position, so H = Σ g_I X_I = 0 in the
    // reference configuration and the hourglass forces carry no moment until the stencil
    // deforms (with ξ, η, ξη only, H = e3 Σ g_I ζ_I ≠ 0 on an unsymmetric curved stencil:
    // docs/validation.md §4.4). On a flat stencil ζ ≡ 0 and the column is left out.
    hgGamma_.assign(nslots, 0.0);
    hgStiffness_.assign(3 * ns, 0.0);
    std::vector<std::array<double, 3>> stencil;  // ξ, η, ζ of one point's neighbours
    for (std::size_t s = 0; s < ns; ++s) {
      const double* e1 = &points.e1[3 * s];
      const double* e2 = &points.e2[3 * s];
      const double* e3 = &points.e3[3 * s];
      const double Xs[3] = {points.x[s], points.y[s], points.z[s]};
      auto offsets = [&](int p, double& xi, double& eta, double& zeta) {
        const double d[3] = {model.x[p] - Xs[0], model.y[p] - Xs[1], model.z[p] - Xs[2]};
        xi = d[0] * e1[0] + d[1] * e1[1] + d[2] * e1[2];
        eta = d[0] * e2[0] + d[1] * e2[1] + d[2] * e2[2];
        zeta = d[0] * e3[0] + d[1] * e3[1] + d[2] * e3[2];
      };
      double d1 = 0.0, d2 = 0.0;
      const int cs = points.cellOf(s);
      const int k0 = model.cellOffset[cs], k1 = model.cellOffset[cs + 1];
      for (int k = k0; k < k1; ++k) {
        double xi, eta, zeta;
        offsets(model.cellNodes[k], xi, eta, zeta);
        d1 += 2.0 * std::fabs(xi) / (k1 - k0);
        d2 += 2.0 * std::fabs(eta) / (k1 - k0);
      }
      if (!(d1 > 0.0 && d2 > 0.0)) continue;
      const int b = table.offset[s], e = table.offset[s + 1];
      // The neighbours' offsets in the point's frame, once; is the stencil curved (normal
      // offsets against the cell size)?
      stencil.resize(e - b);
      double zMax = 0.0;
      for (int j = b; j < e; ++j) {
        auto& o = stencil[j - b];
        offsets(table.particle[j], o[0], o[1], o[2]);
        zMax = std::max(zMax, std::fabs(o[2]));
      }
      const bool curved = zMax > 1e-9 * std::max(d1, d2);
      const double dz = curved ? zMax : 1.0;
      // The fit's columns: [1, ξ, η, ξη, ζ] (the fields RK reproduces and the position), and
      // with hgQuadratic_ also ξ², η²: then every quadratic field is free on any stencil, not
      // only on symmetric ones (a smooth bending field of a curved shell seen in the point's
      // tangent coordinates is quadratic to leading order).
      // The share of the checkerboard (its weighted residual c·W(c − fit)) the quadratic fit
      // must leave, relative to the bilinear fit's, to be used at a point.
      constexpr double kMinQuadraticShare = 0.5;
      auto basis = [&](const std::array<double, 3>& o) {
        Eigen::Matrix<double, 7, 1> p;
        const double x = o[0] / d1, y = o[1] / d2;
        p << 1.0, x, y, x * y, curved ? o[2] / dz : 0.0, x * x, y * y;
        return p;
      };
      auto checkerboard = [&](const std::array<double, 3>& o) {
        return std::sin(M_PI * o[0] / d1) * std::sin(M_PI * o[1] / d2);
      };
      // Weighted least squares by a rank-revealing factorisation of √W P: on a sphere ζ is
      // itself nearly quadratic in ξ, η, and the normal equations would be near-singular.
      Eigen::MatrixXd P(e - b, 7);
      Eigen::VectorXd cw(e - b);
      for (int j = b; j < e; ++j) {
        const double sw = std::sqrt(model.area[table.particle[j]]);
        const auto p = basis(stencil[j - b]);
        for (int c = 0; c < 7; ++c) P(j - b, c) = sw * p[c];
        cw[j - b] = sw * checkerboard(stencil[j - b]);
      }
      auto fitResidual = [&](int columns) {
        Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
        cod.setThreshold(1e-10);
        cod.compute(P.leftCols(columns));
        return Eigen::VectorXd(cw - P.leftCols(columns) * cod.solve(cw));
      };
      Eigen::VectorXd resid = fitResidual(5);
      if (hgQuadratic_) {
        // Where the quadratic fit takes most of the checkerboard itself (a stencil with few
        // neighbours: an edge, a junction, a narrow web), the rest, scaled to g·c = 4, would
        // be a large vector and a stiff, step-limiting control (measured: the full warship's
        // stable step fell 5×). Such points keep the bilinear fit.
        const Eigen::VectorXd quadratic = fitResidual(7);
        if (quadratic.dot(cw) >= kMinQuadraticShare * resid.dot(cw))
          resid = quadratic;
        else
          ++hgBilinearFallbacks_;
      }
      double gc = 0.0, cc = 0.0;
      for (int j = b; j < e; ++j) {
        const double sw = std::sqrt(model.area[table.particle[j]]);
        const double c = checkerboard(stencil[j - b]);
        hgGamma_[j] = sw * resid[j - b];
        gc += hgGamma_[j] * c;
        cc += model.area[table.particle[j]];
      }
      // gc = cᵀW c − (fit): zero when the pattern is bilinear on the stencil (nothing to control).
      if (!(gc > 1e-12 * cc)) {
        for (int j = b; j < e; ++j) hgGamma_[j] = 0.0;
        continue;
      }
      for (int j = b; j < e; ++j) hgGamma_[j] *= 4.0 / gc;
      // The stiffnesses are Lagrangian too (reference area, mean thickness, b·b = 1/Δ1² + 1/Δ2²):
      // once here, not every step.
      double t = 0.0;
      for (int j = b; j < e; ++j) t += model.memberThickness[slotMember_[j]];
      t /= (e - b);
      const Material& mat = model.materials[pointMaterial_[s]];
      double* k = &hgStiffness_[3 * s];
      hourglassStiffness(1.0, mat.youngsModulus, mat.poissonRatio, mat.shearCorrection, t,
                         points.weight[s], 1.0 / (d1 * d1) + 1.0 / (d2 * d2), k);
      // On a curved stencil the membrane control also resists inextensional bending (the
      // normal motion of a curved stencil is not a quadratic field in its tangent plane): its
      // stiffness against the bending one grows as (Δ² κ / t)², and that is what locks thin
      // curved shells (docs/solver.md). The coefficient is lowered by 1 / (1 + (β Δ² κ / t)²),
      // κ the larger principal curvature of the stencil (a quadratic fit of ζ), Δ² the cell's
      // area; flat stencils keep it.
      double membraneQ = hourglassQm_;
      if (curved && hgCurvatureScale_ > 0.0) {
        // ζ against [1, ξ, η, ξ², ξη, η²]: the columns of the hourglass fit above.
        Eigen::MatrixXd F(e - b, 6);
        F << P.col(0), P.col(1), P.col(2), P.col(5), P.col(3), P.col(6);
        const Eigen::VectorXd z = dz * P.col(4);
        const Eigen::VectorXd c = F.completeOrthogonalDecomposition().solve(z);
        Eigen::Matrix2d kappa;
        kappa << 2.0 * c[3] / (d1 * d1), c[4] / (d1 * d2), c[4] / (d1 * d2), 2.0 * c[5] / (d2 * d2);
        const Eigen::Vector2d ev =
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(kappa).eigenvalues();
        const double kmax = std::max(std::abs(ev[0]), std::abs(ev[1]));
        const double r = hgCurvatureScale_ * points.weight[s] * kmax / t;
        membraneQ /= 1.0 + r * r;
      }
      k[0] *= membraneQ;
      k[1] *= hourglassQ_;
      k[2] *= hourglassQ_;
    }
  }
  for (std::size_t s = 0;
       s < ns && hourglassQ_ > 0.0 && hourglassVector_ == HourglassVector::kCellCorners; ++s) {
    const int cs = points.cellOf(s);
    if (model.cellOffset[cs + 1] - model.cellOffset[cs] != 4) continue;
    for (int a = 0; a < 4; ++a) {
      const int node = model.cellNodes[model.cellOffset[cs] + a];
      for (int j = table.offset[s]; j < table.offset[s + 1]; ++j)
        if (table.particle[j] == node) cornerSlot_[4 * s + a] = j;
      if (cornerSlot_[4 * s + a] < 0)
        throw Error("solver: corner particle " + std::to_string(node) + " of cell " +
                    std::to_string(cs) +
                    " is outside its stress point's support; hourglass control needs "
                    "solver.support_factor above 0.71");
    }
  }
  setAssembly(defaultForceAssembly());
  pointEnd_ = ns;
  pointWork_.assign(ns, 0.0);
  pointPlastic_.assign(ns, 0.0);
  pointHourglass_.assign(ns, 0.0);
  // The linear mode's reference configuration: the positions (interleaved); its fibers are the
  // model's, its velocities applyStiffness's arguments (no copies).
  linearState_.x.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    linearState_.x[3 * i] = model.x[i];
    linearState_.x[3 * i + 1] = model.y[i];
    linearState_.x[3 * i + 2] = model.z[i];
  }
}

void ShellForces::setAssembly(ForceAssembly assembly) {
  assembly_ = assembly;
  const std::size_t n = model_.numParticles(), nslots = table_.particle.size();
  if (assembly != ForceAssembly::kSlotBuffer) {
    std::vector<int>().swap(gatherOffset_);
    std::vector<int>().swap(gatherSlot_);
    std::vector<double>().swap(buffer_);
    return;
  }
  std::vector<int>().swap(firstBlock_), std::vector<int>().swap(tailBase_);
  std::vector<int>().swap(tailParticle_), std::vector<int>().swap(tailOffset_);
  std::vector<int>().swap(tailPos_), std::vector<int>().swap(tailNext_);
  std::vector<double>().swap(tail_), std::vector<double>().swap(scratch_);
  blocks_ = 0;
  // Transpose CSR: slots are visited in ascending order, so each particle's list is in
  // (stress point, neighbour) order — the fixed summation order of the gather.
  gatherOffset_.assign(n + 1, 0);
  for (std::size_t j = 0; j < nslots; ++j) ++gatherOffset_[table_.particle[j] + 1];
  for (std::size_t i = 0; i < n; ++i) gatherOffset_[i + 1] += gatherOffset_[i];
  gatherSlot_.resize(nslots);
  std::vector<int> fill(gatherOffset_.begin(), gatherOffset_.end() - 1);
  for (std::size_t j = 0; j < nslots; ++j) gatherSlot_[fill[table_.particle[j]]++] = j;
  buffer_.assign(6 * nslots, 0.0);
}

void ShellForces::prepareDirect(int blocks) {
  const std::size_t n = model_.numParticles(), ns = points_.size();
  blocks_ = std::max(blocks, 1);
  blockSize_ = std::max<std::size_t>(1, (ns + blocks_ - 1) / blocks_);
  // Each particle's first block: that of its lowest stress point (slots in ascending order).
  firstBlock_.assign(n, -1);
  for (std::size_t s = 0; s < ns; ++s)
    for (int j = table_.offset[s]; j < table_.offset[s + 1]; ++j) {
      int& f = firstBlock_[table_.particle[j]];
      if (f < 0) f = static_cast<int>(s / blockSize_);
    }
  // Tail entries: the slots outside their particle's first block, numbered in slot order (so
  // in block order, and within a block in the order its stress points write them).
  tailBase_.assign(blocks_ + 1, 0);
  std::vector<int> count(n, 0);
  for (std::size_t s = 0; s < ns; ++s) {
    const int blk = static_cast<int>(s / blockSize_);
    for (int j = table_.offset[s]; j < table_.offset[s + 1]; ++j)
      if (firstBlock_[table_.particle[j]] != blk) {
        ++tailBase_[blk + 1];
        ++count[table_.particle[j]];
      }
  }
  for (int b = 0; b < blocks_; ++b) tailBase_[b + 1] += tailBase_[b];
  tailParticle_.clear();
  tailOffset_.assign(1, 0);
  std::vector<int> fill(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    if (count[i] > 0) {
      fill[i] = tailOffset_.back();
      tailParticle_.push_back(static_cast<int>(i));
      tailOffset_.push_back(tailOffset_.back() + count[i]);
    }
  tailPos_.assign(tailOffset_.back(), 0);
  int next = 0;
  for (std::size_t s = 0; s < ns; ++s) {
    const int blk = static_cast<int>(s / blockSize_);
    for (int j = table_.offset[s]; j < table_.offset[s + 1]; ++j)
      if (firstBlock_[table_.particle[j]] != blk) tailPos_[fill[table_.particle[j]]++] = next++;
  }
  tail_.assign(6 * static_cast<std::size_t>(tailBase_[blocks_]), 0.0);
  tailNext_.assign(kCounterStride * blocks_, 0);
  // One stress point's slots per block, each block's rows padded to a cache line.
  const std::size_t rows = (6 * static_cast<std::size_t>(maxSlots_) + 7) / 8 * 8;
  scratch_.assign(rows * blocks_, 0.0);
}

std::size_t ShellForces::assemblyBytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return b(firstBlock_) + b(tailBase_) + b(tailParticle_) + b(tailOffset_) + b(tailPos_) +
         b(tailNext_) + b(tail_) + b(scratch_) + b(gatherOffset_) + b(gatherSlot_) + b(buffer_);
}

void ShellForces::tangents(const std::vector<double>& x, std::size_t s, double xxi[3],
                           double xeta[3]) const {
  for (int d = 0; d < 3; ++d) xxi[d] = xeta[d] = 0.0;
  for (int j = table_.offset[s]; j < table_.offset[s + 1]; ++j) {
    const double* xi = &x[3 * table_.particle[j]];
    for (int d = 0; d < 3; ++d) {
      xxi[d] += table_.dNdXi[j] * xi[d];
      xeta[d] += table_.dNdEta[j] * xi[d];
    }
  }
}

void ShellForces::enableStrainGradient(StrainGradientTable table, bool tangent) {
  if (table.Nxx.size() != table_.particle.size() || table.Nxy.size() != table.Nxx.size() ||
      table.Nyy.size() != table.Nxx.size() || table.moment.size() != 3 * points_.size())
    throw Error("solver: strain-gradient table does not match the stress points");
  sgNxx_ = std::move(table.Nxx);
  sgNxy_ = std::move(table.Nxy);
  sgNyy_ = std::move(table.Nyy);
  sgMoment_ = std::move(table.moment);
  sgSingular_ = table.singular;
  sgTangent_ = tangent;
  sgDirectional_ = table.terms == StrainGradientTerms::kDirectional;
}

void ShellForces::enableMembraneProjection(MembranePatches patches) {
  const std::size_t ns = points_.size();
  if (patches.size() != ns) throw Error("solver: membrane patches do not match the stress points");
  if (!sgMoment_.empty())
    throw Error(
        "solver: the projected membrane strain does not combine with the strain-gradient "
        "stabilisation");
  mpPatches_ = std::move(patches);
  mpRate_.assign(6 * ns, 0.0);
  mpRateBar_.assign(6 * ns, 0.0);
  mpRes_.assign(6 * ns, 0.0);
  mpResBar_.assign(6 * ns, 0.0);
  mpNorm_.assign(ns, 0.0);
  mpPhi_.assign(static_cast<std::size_t>(rule_.n) * ns, 1.0);
  mpLive_.assign(ns, 0);
}

double ShellForces::hourglassStoredEnergy(const ShellState& state,
                                          std::vector<double>* perPoint) const {
  if (perPoint) perPoint->assign(points_.size(), 0.0);
  double e = 0.0;
  const int nz = rule_.n;
  if (!sgMoment_.empty() &&
      state.strainGradient.size() == kStrainGradientResultants * nz * points_.size()) {
    // ½ Σ_ij (M⁻¹)_ij R_i · C⁻¹ R_j dv per thickness point, dv at the reference (the stiffness
    // form's: exact for elastic increments about the reference).
    for (std::size_t s = 0; s < points_.size(); ++s) {
      const double* M = &sgMoment_[3 * s];
      const double det = M[0] * M[2] - M[1] * M[1];
      if (!(det > 0.0)) continue;
      const double mi[3] = {M[2] / det, -M[1] / det, M[0] / det};
      const Material& mat = material(s);
      const double E = mat.youngsModulus, nu = mat.poissonRatio, G = E / (2.0 * (1.0 + nu));
      const double kG = mat.shearCorrection * G;
      auto compliance = [&](const double* r, double* c) {
        c[0] = (r[0] - nu * r[1]) / E;
        c[1] = (r[1] - nu * r[0]) / E;
        c[2] = r[2] / G;
        c[3] = r[3] / kG;
        c[4] = r[4] / kG;
      };
      double a1[3] = {0, 0, 0}, a2[3] = {0, 0, 0}, b1[3] = {0, 0, 0}, b2[3] = {0, 0, 0},
             c0[3] = {0, 0, 0};
      for (int j = table_.offset[s]; j < table_.offset[s + 1]; ++j) {
        const int I = table_.particle[j], k = slotMember_[j];
        const double hh = 0.5 * model_.memberThickness[k];
        const double X[3] = {model_.x[I], model_.y[I], model_.z[I]};
        for (int d = 0; d < 3; ++d) {
          a1[d] += table_.dNdXi[j] * X[d];
          a2[d] += table_.dNdEta[j] * X[d];
          b1[d] += table_.dNdXi[j] * hh * model_.fiber[3 * k + d];
          b2[d] += table_.dNdEta[j] * hh * model_.fiber[3 * k + d];
          c0[d] += table_.N[j] * hh * model_.fiber[3 * k + d];
        }
      }
      double es = 0.0;
      for (int g = 0; g < nz; ++g) {
        const double z = rule_.zeta[g];
        double j0[3], j1[3], inv[3][3];
        for (int d = 0; d < 3; ++d) {
          j0[d] = a1[d] + z * b1[d];
          j1[d] = a2[d] + z * b2[d];
        }
        const double dv = inverseOfColumns(j0, j1, c0, inv) * rule_.weight[g];
        const double* R = &state.strainGradient[(s * nz + g) * kStrainGradientResultants];
        double c[10];
        compliance(R, c);
        compliance(R + 5, c + 5);
        double w = 0.0;
        for (int k = 0; k < 5; ++k)
          w += mi[0] * R[k] * c[k] + mi[1] * (R[k] * c[5 + k] + R[5 + k] * c[k]) +
               mi[2] * R[5 + k] * c[5 + k];
        es += 0.5 * w * dv;
      }
      if (perPoint) (*perPoint)[s] += es;
      e += es;
    }
  }
  if (hgStiffness_.empty() || state.hourglass.size() != kHourglassResultants * points_.size())
    return e;
  for (std::size_t s = 0; s < points_.size(); ++s) {
    const double* k = &hgStiffness_[3 * s];
    const double kk[kHourglassResultants] = {k[0], k[0], k[1], k[2], k[2]};
    double es = 0.0;
    for (int c = 0; c < kHourglassResultants; ++c) {
      const double r = state.hourglass[kHourglassResultants * s + c];
      if (kk[c] > 0.0) es += 0.5 * r * r / kk[c];
    }
    if (perPoint) (*perPoint)[s] += es;
    e += es;
  }
  return e;
}

ShellEnergyIncrement ShellForces::update(ShellState& state, double dt, std::vector<double>& force,
                                         std::vector<double>& moment) {
  if (state.hourglass.size() != kHourglassResultants * points_.size())
    state.hourglass.assign(kHourglassResultants * points_.size(), 0.0);  // first call only
  const std::size_t nsg = sgMoment_.empty() ? 0
                                            : static_cast<std::size_t>(kStrainGradientResultants) *
                                                  rule_.n * points_.size();
  if (state.strainGradient.size() != nsg) state.strainGradient.assign(nsg, 0.0);  // first call
  evaluate(Mode::kUpdate, state, dt, force, moment);
  ShellEnergyIncrement e;
  const std::size_t ns = points_.size();
  // A point range (a rank's own points): the distributed caller sums the works across ranks.
  if (pointBegin_ > 0 || pointEnd_ < ns) return e;
  // On the chunk grid of the works (fixed chunks of stress points, each summed in order, the
  // partials in chunk order), as parallel::ChunkedSum sums them across ranks: the same bits for
  // any thread and rank count.
  const std::size_t chunk = parallel::kPointWorkChunk;
  for (std::size_t b = 0; b < ns; b += chunk) {
    double w = 0.0, p = 0.0, h = 0.0;
    for (std::size_t s = b; s < std::min(ns, b + chunk); ++s) {
      w += pointWork_[s];
      p += pointPlastic_[s];
      h += pointHourglass_[s];
    }
    e.internalWork += w;
    e.plasticWork += p;
    e.hourglassWork += h;
  }
  e.internalWork += e.hourglassWork;
  return e;
}

void ShellForces::applyStiffness(const std::vector<double>& du, const std::vector<double>& dtheta,
                                 std::vector<double>& force, std::vector<double>& moment) {
  const std::size_t n3 = 3 * model_.numParticles();
  if (du.size() != n3 || dtheta.size() != n3)
    throw Error("solver: applyStiffness needs 3 values per particle");
  linearV_ = du.data();
  linearW_ = dtheta.data();
  evaluate(Mode::kLinear, linearState_, 1.0, force, moment);
}

void ShellForces::evaluate(Mode mode, ShellState& state, double dt, std::vector<double>& force,
                           std::vector<double>& moment) {
  const std::size_t ns = points_.size(), n = model_.numParticles();
  const int nz = rule_.n;
  const bool linear = mode == Mode::kLinear;
  const double* X = state.x.data();
  const double* Vel = linear ? linearV_ : state.v.data();
  const double* W = linear ? linearW_ : state.omega.data();
  const double* Y = linear ? model_.fiber.data() : state.fiber.data();
  const double* Yp = linear ? model_.fiber.data() : state.fiberPrev.data();
  long failedPoint = -1;
  std::string failure;
  // Assembly (header comment): kDirect adds into the force arrays from one block of stress
  // points per thread; the blocks are the chunks of the static schedule, so that each runs on
  // one thread in ascending order.
  const bool reference = assembly_ == ForceAssembly::kSlotBuffer;
  const int threads = std::max(1, omp_get_max_threads());
  if (!reference && blocks_ != threads) prepareDirect(threads);
  const std::size_t chunk =
      reference ? std::max<std::size_t>(1, (ns + threads - 1) / threads) : blockSize_;
  const std::size_t scratchRows = reference ? 0 : scratch_.size() / blocks_;
  // Per-thread work rows (one per chunk of the schedule), each padded to cache lines.
  const std::size_t workRows = (static_cast<std::size_t>(maxSlots_) + 7) / 8 * 8 + 8;
  if (work_.size() < workRows * threads) work_.assign(workRows * threads, 0.0);
  force.resize(3 * n);
  moment.resize(3 * n);
  double* const F = force.data();
  double* const M = moment.data();
  if (!reference) {
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < 3 * n; ++i) F[i] = M[i] = 0.0;
    for (int blk = 0; blk < blocks_; ++blk) tailNext_[kCounterStride * blk] = tailBase_[blk];
  }

  // A stress-point range (setPointRange: a rank's own points) needs the slot buffer: the
  // distributed gather reads the per-slot contributions; the direct blocks cover all points.
  const bool allPoints = pointBegin_ == 0 && pointEnd_ >= ns;
  if (!reference && !allPoints)
    throw Error("solver: a stress-point range needs ForceAssembly::kSlotBuffer");
  const std::size_t sBegin = std::min(pointBegin_, ns), sEnd = std::min(pointEnd_, ns);
  // Projected membrane strain (membrane_projection.hpp): pass 0 the membrane rates, pass 1 the
  // stresses from the projected rates, pass 2 the forces; without it, pass 2 does everything.
  const bool mp = !mpPatches_.offset.empty();
  if (mp && !allPoints) throw Error("solver: the projected membrane strain needs all points");
  for (int pass = mp ? 0 : 2; pass <= 2 && failedPoint < 0; ++pass) {
    if (mp && pass == 1) {
      const MembranePatches& P = mpPatches_;
#pragma omp parallel for schedule(static)
      for (std::size_t s = 0; s < ns; ++s) {
        // The linear fit while the whole patch is live; the weighted mean of the live points
        // otherwise (mpNorm_ < 0 marks the fit for the transpose).
        double wsum = 0.0, Mb[6] = {0, 0, 0, 0, 0, 0};
        bool all = !P.alpha.empty();
        if (mpLive_[s])
          for (int j = P.offset[s]; j < P.offset[s + 1]; ++j) {
            const int t = P.point[j];
            if (!mpLive_[t]) {
              all = false;
              continue;
            }
            wsum += P.weight[j];
          }
        if (mpLive_[s] && all) {
          mpNorm_[s] = -1.0;
          for (int j = P.offset[s]; j < P.offset[s + 1]; ++j)
            for (int c = 0; c < 6; ++c) Mb[c] += P.alpha[j] * mpRate_[6 * P.point[j] + c];
        } else {
          mpNorm_[s] = wsum > 0.0 ? 1.0 / wsum : 0.0;
          if (mpLive_[s])
            for (int j = P.offset[s]; j < P.offset[s + 1]; ++j) {
              const int t = P.point[j];
              if (!mpLive_[t]) continue;
              for (int c = 0; c < 6; ++c) Mb[c] += P.weight[j] * mpNorm_[s] * mpRate_[6 * t + c];
            }
        }
        for (int c = 0; c < 6; ++c) mpRateBar_[6 * s + c] = Mb[c];
      }
    }
    if (mp && pass == 2) {
      const MembranePatches& P = mpPatches_;
#pragma omp parallel for schedule(static)
      for (std::size_t t = 0; t < ns; ++t) {
        double Nb[6] = {0, 0, 0, 0, 0, 0};
        if (mpLive_[t])
          for (int k = P.tOffset[t]; k < P.tOffset[t + 1]; ++k) {
            const int s = P.tPoint[k];
            if (!mpLive_[s]) continue;
            const double a =
                mpNorm_[s] < 0.0 ? P.alpha[P.tSlot[k]] : P.weight[P.tSlot[k]] * mpNorm_[s];
            for (int c = 0; c < 6; ++c) Nb[c] += a * mpRes_[6 * s + c];
          }
        for (int c = 0; c < 6; ++c) mpResBar_[6 * t + c] = Nb[c];
      }
    }
#pragma omp parallel for schedule(static, chunk)
    for (std::size_t s = sBegin; s < sEnd; ++s) {
      const int b = table_.offset[s], e = table_.offset[s + 1];
      // This point's 6 force and moment contributions per neighbour slot.
      double* const slots =
          reference ? buffer_.data() + 6 * b : scratch_.data() + scratchRows * (s / chunk);
      // Lamina sums (current, mid and velocity), each a 3-vector: the ξ and η sums of a quantity
      // as the two lanes of one vector ({Σ N,ξ x_I, Σ N,η x_I}, ...), so that each line below is
      // one vector multiply-add, lane by lane the same arithmetic as the scalar sums.
      Vec2 A[3] = {}, B[3] = {}, Bm[3] = {}, Va[3] = {}, Vb[3] = {};
      double c0[3] = {0, 0, 0}, cm[3] = {0, 0, 0}, vc[3] = {0, 0, 0};  // Σ N (h/2 y), ...
      if (reference) {
        // The scalar sums of before (the reference kernel: shiprk_bench --ab), the same bits.
        double a1[3] = {0, 0, 0}, a2[3] = {0, 0, 0}, b1[3] = {0, 0, 0}, b2[3] = {0, 0, 0};
        double bm1[3] = {0, 0, 0}, bm2[3] = {0, 0, 0}, va1[3] = {0, 0, 0}, va2[3] = {0, 0, 0};
        double vb1[3] = {0, 0, 0}, vb2[3] = {0, 0, 0};
        for (int j = b; j < e; ++j) {
          const int I = table_.particle[j], k = slotMember_[j];
          const double N = table_.N[j], Nx = table_.dNdXi[j], Ny = table_.dNdEta[j];
          const double hh = 0.5 * model_.memberThickness[k];
          double ym[3], w[3];
          for (int d = 0; d < 3; ++d) ym[d] = 0.5 * (Y[3 * k + d] + Yp[3 * k + d]);
          cross(&W[3 * I], ym, w);
          for (int d = 0; d < 3; ++d) {
            const double xi = X[3 * I + d], yi = hh * Y[3 * k + d], ymi = hh * ym[d];
            const double vi = Vel[3 * I + d], wi = hh * w[d];
            a1[d] += Nx * xi, a2[d] += Ny * xi;
            b1[d] += Nx * yi, b2[d] += Ny * yi, c0[d] += N * yi;
            bm1[d] += Nx * ymi, bm2[d] += Ny * ymi, cm[d] += N * ymi;
            va1[d] += Nx * vi, va2[d] += Ny * vi;
            vb1[d] += Nx * wi, vb2[d] += Ny * wi, vc[d] += N * wi;
          }
        }
        for (int d = 0; d < 3; ++d) {
          A[d] = Vec2{a1[d], a2[d]}, B[d] = Vec2{b1[d], b2[d]}, Bm[d] = Vec2{bm1[d], bm2[d]};
          Va[d] = Vec2{va1[d], va2[d]}, Vb[d] = Vec2{vb1[d], vb2[d]};
        }
      }
      // The reproducing hourglass vector's sums H = Σ γ_I x_I, Σ γ_I v_I, Σ γ_I ω_I in the same
      // pass (the reference kernel takes a pass of their own below; the same sums, same bits).
      const bool hgSums = !reference && !hgGamma_.empty();
      double H[3] = {0, 0, 0}, Hv[3] = {0, 0, 0}, Hw[3] = {0, 0, 0};
      for (int j = reference ? e : b; j < e; ++j) {
        const int I = table_.particle[j], k = slotMember_[j];
        const double N = table_.N[j];
        const Vec2 Nd = {table_.dNdXi[j], table_.dNdEta[j]};
        if (hgSums)
          for (int d = 0; d < 3; ++d) {
            H[d] += hgGamma_[j] * X[3 * I + d];
            Hv[d] += hgGamma_[j] * Vel[3 * I + d];
            Hw[d] += hgGamma_[j] * W[3 * I + d];
          }
        const double hh = 0.5 * model_.memberThickness[k];
        double ym[3], w[3];
        for (int d = 0; d < 3; ++d) ym[d] = 0.5 * (Y[3 * k + d] + Yp[3 * k + d]);
        cross(&W[3 * I], ym, w);
        for (int d = 0; d < 3; ++d) {
          const double xi = X[3 * I + d], yi = hh * Y[3 * k + d], ymi = hh * ym[d];
          const double vi = Vel[3 * I + d], wi = hh * w[d];
          A[d] += Nd * xi;
          B[d] += Nd * yi, c0[d] += N * yi;
          Bm[d] += Nd * ymi, cm[d] += N * ymi;
          Va[d] += Nd * vi;
          Vb[d] += Nd * wi, vc[d] += N * wi;
        }
      }
      double a1[3], a2[3], b1[3], b2[3], bm1[3], bm2[3], va1[3], va2[3], vb1[3], vb2[3];
      for (int d = 0; d < 3; ++d) {
        a1[d] = A[d][0], a2[d] = A[d][1];
        b1[d] = B[d][0], b2[d] = B[d][1];
        bm1[d] = Bm[d][0], bm2[d] = Bm[d][1];
        va1[d] = Va[d][0], va2[d] = Va[d][1];
        vb1[d] = Vb[d][0], vb2[d] = Vb[d][1];
      }
      double am1[3], am2[3];
      const double half = linear ? 0.0 : 0.5 * dt;
      for (int d = 0; d < 3; ++d) {
        am1[d] = a1[d] - half * va1[d];
        am2[d] = a2[d] - half * va2[d];
      }
      // Strain-gradient stabilisation (strain_gradient.hpp): the same lamina sums with the
      // implicit second derivatives, index k = ξξ, ξη, ηη; gAm the mid configuration's.
      const bool sg = !sgMoment_.empty() && (sgMoment_[3 * s] > 0.0 || sgMoment_[3 * s + 2] > 0.0);
      double gA[3][3] = {}, gAm[3][3] = {}, gB[3][3] = {}, gBm[3][3] = {}, gVA[3][3] = {},
             gVB[3][3] = {};
      if (sg) {
        for (int j = b; j < e; ++j) {
          const int I = table_.particle[j], k = slotMember_[j];
          const double psi[3] = {sgNxx_[j], sgNxy_[j], sgNyy_[j]};
          const double hh = 0.5 * model_.memberThickness[k];
          double ym[3], w[3];
          for (int d = 0; d < 3; ++d) ym[d] = 0.5 * (Y[3 * k + d] + Yp[3 * k + d]);
          cross(&W[3 * I], ym, w);
          for (int c = 0; c < 3; ++c)
            for (int d = 0; d < 3; ++d) {
              gA[c][d] += psi[c] * X[3 * I + d];
              gB[c][d] += psi[c] * hh * Y[3 * k + d];
              gBm[c][d] += psi[c] * hh * ym[d];
              gVA[c][d] += psi[c] * Vel[3 * I + d];
              gVB[c][d] += psi[c] * hh * w[d];
            }
        }
        for (int c = 0; c < 3; ++c)
          for (int d = 0; d < 3; ++d) gAm[c][d] = gA[c][d] - half * gVA[c][d];
      }
      double q[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      double qm[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      const Material& mat = model_.materials[pointMaterial_[s]];
      // An eroded (torn) point carries nothing, like a degenerate one (erosion.hpp). The linear
      // mode (stable step, at the start) has no material states.
      const PointFailure pf = pointFailure(s);
      // Passes 1 and 2 of the projected membrane strain take the live set of pass 0 (a point the
      // material update tears carries its stress to the end of this evaluation, as without).
      const bool later = mp && pass > 0;
      bool ok =
          (later ? mpLive_[s] != 0 : !(!linear && shiprk::isEroded(pf, state.material, s, nz))) &&
          frame(a1, a2, q) && frame(am1, am2, qm);
      if (ok && !later && !linear && pf.criterion && distortedBeyondRepair(a1, a2, c0)) {
        // Collapsed, inverted or torn apart before the criterion says so (erosion.hpp): marked
        // as failed (FailureCriterion::markFailed), so that the predicate holds from now on.
        for (int g = 0; g < nz; ++g) {
          double* p = state.material.point(s * nz + g);
          pf.criterion->markFailed(mat, pf.point(p), p[kPlasticStrainSlot], p + pf.historySlot);
        }
        ok = false;
      }
      const double ws = points_.weight[s];
      double Pa[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
      double Pb[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
      // Strain gradient: the frames' derivatives along ξ, η (mid dqm, end dq), the gradient strain
      // increments per thickness point (ξ then η, 5 each), the forces conjugate to V,ξ and V,η.
      double dqm[2][3][3], dq[2][3][3];
      double deg[2 * 5 * kMaxThicknessPoints], detMid[kMaxThicknessPoints];
      double P2a[2][3][3] = {}, P2b[2][3][3] = {};
      double sgWork = 0.0;
      if (sg && ok)
        for (int i = 0; i < 2; ++i) {
          frameDerivative(am1, am2, gAm[i], gAm[i + 1], dqm[i]);
          frameDerivative(a1, a2, gA[i], gA[i + 1], dq[i]);
        }
      double work = 0.0, plastic = 0.0;
      HourglassTangent hgTangent;  // current-tangent scaling of the hourglass stiffness
      // Strain increments of all thickness points in the mid configuration, one material update
      // for the batch (shiprk/material_model.hpp), then the forces in the end configuration.
      double de[5 * kMaxThicknessPoints], dvm[kMaxThicknessPoints];
      double old[5 * kMaxThicknessPoints], rOld[kMaxThicknessPoints];
      bool plasticStep[kMaxThicknessPoints];
      double plasticWork[kMaxThicknessPoints], phi[kMaxThicknessPoints];
      for (int g = 0; g < nz && ok; ++g) {
        const double z = rule_.zeta[g], wg = rule_.weight[g] * ws;
        double inv[3][3], D[3][3];
        // Strain rate in the mid configuration: L = V Jm⁻¹.
        double mj0[3], mj1[3];
        for (int d = 0; d < 3; ++d) {
          mj0[d] = am1[d] + z * bm1[d];
          mj1[d] = am2[d] + z * bm2[d];
        }
        const double detm = inverseOfColumns(mj0, mj1, cm, inv);
        double Vc0[3], Vc1[3];
        for (int d = 0; d < 3; ++d) {
          Vc0[d] = va1[d] + z * vb1[d];
          Vc1[d] = va2[d] + z * vb2[d];
        }
        double L[3][3];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            L[r][c] = Vc0[r] * inv[0][c] + Vc1[r] * inv[1][c] + vc[r] * inv[2][c];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) D[r][c] = 0.5 * (L[r][c] + L[c][r]);
        // Local rate q D qᵀ.
        double qD[3][3], Dl[3][3];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            qD[r][c] = qm[r][0] * D[0][c] + qm[r][1] * D[1][c] + qm[r][2] * D[2][c];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            Dl[r][c] = qD[r][0] * qm[c][0] + qD[r][1] * qm[c][1] + qD[r][2] * qm[c][2];
        double* eps = &de[5 * g];
        eps[0] = dt * Dl[0][0];
        eps[1] = dt * Dl[1][1];
        eps[2] = 2.0 * dt * Dl[0][1];
        eps[3] = 2.0 * dt * Dl[0][2];
        eps[4] = 2.0 * dt * Dl[1][2];
        dvm[g] = detm * wg;
        detMid[g] = detm;
        if (sg) {
          // J,i and V,i (columns): i = ξ: (x,ξξ, x,ξη, x,ζξ); i = η: (x,ξη, x,ηη, x,ζη).
          double dJ[3][3], dV[3][3], rate[5];
          for (int i = 0; i < 2; ++i) {
            for (int d = 0; d < 3; ++d) {
              dJ[0][d] = gAm[i][d] + z * gBm[i][d];
              dJ[1][d] = gAm[i + 1][d] + z * gBm[i + 1][d];
              dJ[2][d] = i == 0 ? bm1[d] : bm2[d];
              dV[0][d] = gVA[i][d] + z * gVB[i][d];
              dV[1][d] = gVA[i + 1][d] + z * gVB[i + 1][d];
              dV[2][d] = i == 0 ? vb1[d] : vb2[d];
            }
            strainRateGradient(L, inv, dJ, dV, D, qm, dqm[i], rate);
            for (int c = 0; c < 5; ++c)
              deg[10 * g + 5 * i + c] =
                  sgDirectional_ && !kDirectionalTerms[5 * i + c] ? 0.0 : dt * rate[c];
          }
        }
      }
      if (mp) {
        if (pass == 0) mpLive_[s] = ok;
        if (!ok && pass < 2) {
          if (pass == 1) pointWork_[s] = pointPlastic_[s] = 0.0;
          continue;
        }
        if (ok) {
          // The membrane part of the rate (the thickness average of the in-plane components) and
          // its projection over the patch, in place of it.
          double m[3] = {0, 0, 0}, wz = 0.0;
          for (int g = 0; g < nz; ++g) {
            wz += rule_.weight[g];
            for (int c = 0; c < 3; ++c) m[c] += rule_.weight[g] * de[5 * g + c];
          }
          for (int c = 0; c < 3; ++c) m[c] /= wz;
          if (pass == 0) {
            membraneRateToGlobal(qm, m, &mpRate_[6 * s]);
            continue;
          }
          double mb[3];
          membraneRateFromGlobal(qm, &mpRateBar_[6 * s], mb);
          for (int g = 0; g < nz; ++g)
            for (int c = 0; c < 3; ++c) de[5 * g + c] += mb[c] - m[c];
        }
      }
      // The transposed projection's share of the stresses of pass 2 (header comment of
      // membrane_projection.hpp): (Ñ − N) / (Σ_g w_g · w_s), divided by det J_g below.
      double mpShare[3] = {0, 0, 0};
      if (mp && pass == 2 && ok) {
        double nb[3], n0[3], wz = 0.0;
        for (int g = 0; g < nz; ++g) wz += rule_.weight[g];
        membraneResultantFromGlobal(q, &mpResBar_[6 * s], nb);
        membraneResultantFromGlobal(q, &mpRes_[6 * s], n0);
        for (int c = 0; c < 3; ++c) mpShare[c] = (nb[c] - n0[c]) / (wz * ws);
      }
      if (mp && pass == 2 && ok && !linear)
        for (int g = 0; g < nz; ++g) phi[g] = mpPhi_[s * nz + g];
      if (ok && !linear && (!mp || pass == 1)) {
        const MaterialRuntime& rt = runtime_[pointMaterial_[s]];
        double* first = state.material.point(s * nz);
        const int stride = state.material.stride();
        for (int g = 0; g < nz; ++g) {
          const double* p = first + static_cast<std::size_t>(g) * stride;
          for (int c = 0; c < 5; ++c) old[5 * g + c] = p[kStressSlot + c];
          rOld[g] = p[kPlasticStrainSlot];
        }
        MaterialBatch batch;
        batch.count = nz;
        batch.stride = stride;
        batch.dt = dt;
        batch.strain = de;
        batch.state = first;
        batch.plastic = plasticStep;
        batch.plasticWork = plasticWork;
        batch.tangentRatio = phi;
        if (!rt.model->update(mat, batch)) {
          // No exception may leave an OpenMP region: keep the lowest failing point.
#pragma omp critical(shiprk_shell_failure)
          if (failedPoint < 0 || static_cast<long>(s) < failedPoint) {
            failedPoint = static_cast<long>(s);
            failure = batch.message;
          }
          ok = false;
        } else if (rt.criterion && rt.failureUpdates) {
          for (int g = 0; g < nz; ++g) {
            double* p = first + static_cast<std::size_t>(g) * stride;
            rt.criterion->update(mat, pf.point(p, p[kPlasticStrainSlot] - rOld[g]),
                                 p + rt.failureSlot);
          }
        }
      }
      double mpN[3] = {0, 0, 0};  // pass 1: Σ_g σ_g dv_g, in-plane
      for (int g = 0; g < nz && ok; ++g) {
        const double z = rule_.zeta[g], wg = rule_.weight[g] * ws;
        double j0[3], j1[3], inv[3][3];
        double sl[5];
        if (linear) {
          elasticStress(mat, &de[5 * g], sl);
        } else {
          const double* ms = state.material.point(s * nz + g) + kStressSlot;
          for (int c = 0; c < 5; ++c) sl[c] = ms[c];
          if (!mp || pass == 1) {
            for (int c = 0; c < 5; ++c)
              work += 0.5 * (old[5 * g + c] + sl[c]) * de[5 * g + c] * dvm[g];
            plastic += plasticWork[g] * dvm[g];
          }
          if (hourglassTangent_) hgTangent.add(z, rule_.weight[g], phi[g]);
        }
        // Force at n+1: σ_g = qᵀ σ_l q, P = σ_g J⁻ᵀ dv.
        for (int d = 0; d < 3; ++d) {
          j0[d] = a1[d] + z * b1[d];
          j1[d] = a2[d] + z * b2[d];
        }
        const double det = inverseOfColumns(j0, j1, c0, inv);
        if (mp && pass == 1) {
          for (int c = 0; c < 3; ++c) mpN[c] += sl[c] * det * wg;
          continue;
        }
        if (mp) {
          for (int c = 0; c < 3; ++c) sl[c] += mpShare[c] / det;
        }
        const double S[3][3] = {{sl[0], sl[2], sl[3]}, {sl[2], sl[1], sl[4]}, {sl[3], sl[4], 0.0}};
        double Sq[3][3], sgl[3][3];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            Sq[r][c] = S[r][0] * q[0][c] + S[r][1] * q[1][c] + S[r][2] * q[2][c];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            sgl[r][c] = q[0][r] * Sq[0][c] + q[1][r] * Sq[1][c] + q[2][r] * Sq[2][c];
        const double dv = det * wg;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            const double P =
                (sgl[r][0] * inv[c][0] + sgl[r][1] * inv[c][1] + sgl[r][2] * inv[c][2]) * dv;
            Pa[r][c] += P;
            Pb[r][c] += z * P;
          }
        if (sg) {
          // Stress-gradient resultants: R = C (M Δε,) in stiffness form (linear: R = C M ε,),
          // the material's C; a loading increment (R·Δε ≥ 0) scaled by the tangent ratio.
          const double* Mc = &sgMoment_[3 * s];  // the cell's second moments (M: the moments)
          const double* dg = &deg[10 * g];
          double m0[5], m1[5], r[10], Rlin[10];
          for (int c = 0; c < 5; ++c) {
            m0[c] = Mc[0] * dg[c] + Mc[1] * dg[5 + c];
            m1[c] = Mc[1] * dg[c] + Mc[2] * dg[5 + c];
          }
          elasticStress(mat, m0, r);
          elasticStress(mat, m1, r + 5);
          if (sgDirectional_)  // the energy of the selected components only: R projected too
            for (int c = 0; c < 10; ++c)
              if (!kDirectionalTerms[c]) r[c] = 0.0;
          double* R = Rlin;
          if (linear) {
            for (int c = 0; c < 10; ++c) Rlin[c] = r[c];
          } else {
            R = &state.strainGradient[(s * nz + g) * kStrainGradientResultants];
            double power = 0.0;
            for (int c = 0; c < 10; ++c) power += R[c] * dg[c];
            const double f = sgTangent_ && power >= 0.0 ? phi[g] : 1.0;
            const double dvw = detMid[g] * rule_.weight[g];
            for (int c = 0; c < 10; ++c) {
              const double o = R[c];
              R[c] += f * r[c];
              sgWork += 0.5 * (o + R[c]) * dg[c] * dvw;
            }
          }
          double dJ[3][3];
          for (int i = 0; i < 2; ++i) {
            for (int d = 0; d < 3; ++d) {
              dJ[0][d] = gA[i][d] + z * gB[i][d];
              dJ[1][d] = gA[i + 1][d] + z * gB[i + 1][d];
              dJ[2][d] = i == 0 ? b1[d] : b2[d];
            }
            strainGradientForce(R + 5 * i, q, dq[i], inv, dJ, det * rule_.weight[g], z, Pa, Pb,
                                P2a[i], P2b[i]);
          }
        }
      }
      if (mp && pass == 1) {
        membraneResultantToGlobal(q, mpN, &mpRes_[6 * s]);
        pointWork_[s] = work;
        pointPlastic_[s] = plastic;
        if (!linear)
          for (int g = 0; g < nz; ++g) mpPhi_[s * nz + g] = phi[g];
        continue;
      }
      if (!mp) {
        pointWork_[s] = work;
        pointPlastic_[s] = plastic;
      }
      pointHourglass_[s] = 0.0;
      const double* hgK = hgStiffness_.empty() ? nullptr : &hgStiffness_[3 * s];
      const bool hgReproducing = ok && hgK && (hgK[0] > 0.0 || hgK[1] > 0.0 || hgK[2] > 0.0);
      // The reproducing control's resultants before the slots, so that one pass over them adds
      // both parts of each slot's force (the same sum as before: the stress part, then the
      // hourglass part) and gives it to its particle.
      HourglassMomentFree mf;
      double fl[3] = {0, 0, 0}, ml[3] = {0, 0, 0}, alpha[3] = {0, 0, 0};
      // The thread's own row: s / chunk is the thread only where the loop starts at stress
      // point 0 (a distributed rank's range starts anywhere, and two threads then shared a row).
      double* const weights =
          work_.data() + workRows * static_cast<std::size_t>(omp_get_thread_num());
      if (hgReproducing) {
        // Hourglass control with the reproducing hourglass vector over all neighbours.
        for (int j = hgSums ? e : b; j < e; ++j) {
          const int I = table_.particle[j];
          for (int d = 0; d < 3; ++d) {
            H[d] += hgGamma_[j] * X[3 * I + d];
            Hv[d] += hgGamma_[j] * Vel[3 * I + d];
            Hw[d] += hgGamma_[j] * W[3 * I + d];
          }
        }
        double kLoad[3] = {hgK[0], hgK[1], hgK[2]};
        if (hourglassTangent_) hgTangent.scale(kLoad);  // 1 in the linear mode (nothing added)
        // Where the stencil has no spin of its own: the frame's (corotationalHourglassRate).
        auto frameRate = [&](double g[5]) {
          if (!(dt > 0.0)) return;
          double q0[3][3], s1[3], s2[3];
          for (int d = 0; d < 3; ++d) {
            s1[d] = a1[d] - dt * va1[d];
            s2[d] = a2[d] - dt * va2[d];
          }
          if (frame(s1, s2, q0)) corotationalHourglassRate(q, q0, H, Hv, dt, g);
        };
        const double hw =
            hourglassUpdate(linear, dt, q, H, Hv, Hw, X, Vel, &table_.particle[b], e - b,
                            /*weighted*/ true, weights, hgK, kLoad,
                            linear ? nullptr : &state.hourglass[kHourglassResultants * s], fl, ml,
                            mf, alpha, frameRate);
        if (!linear) pointHourglass_[s] = hw;
      }
      // A degenerate frame (collapsed stress point) leaves Pa = Pb = 0; the blow-up watch of the
      // time loop then reports the run instead of a NaN spreading from here.
      // Cell-corner control (rare): its forces go into the slots after this loop, and the slots
      // to the particles after them.
      const bool corners = !hgReproducing && ok && !cornerSlot_.empty() && cornerSlot_[4 * s] >= 0;
      const bool direct = !reference && !corners;
      const int blk = static_cast<int>(s / chunk);
      int* const next = reference ? nullptr : &tailNext_[kCounterStride * blk];
      // A slot's 6 numbers into its particle if this is the particle's first block, else to the
      // tail (in slot order, summed after the loop).
      auto assemble = [&](int I, const double* in) {
        if (firstBlock_[I] == blk) {
          for (int r = 0; r < 3; ++r) {
            F[3 * I + r] += in[r];
            M[3 * I + r] += in[3 + r];
          }
        } else {
          double* tl = &tail_[6 * static_cast<std::size_t>((*next)++)];
          for (int r = 0; r < 6; ++r) tl[r] = in[r];
        }
      };
      for (int j = b; j < e; ++j) {
        const int k = slotMember_[j];
        const double N = table_.N[j], Nx = table_.dNdXi[j], Ny = table_.dNdEta[j];
        const double hh = 0.5 * model_.memberThickness[k];
        double t[3];
        double out[6];
        for (int r = 0; r < 3; ++r) {
          out[r] = Pa[r][0] * Nx + Pa[r][1] * Ny;
          t[r] = Pb[r][0] * Nx + Pb[r][1] * Ny + Pa[r][2] * N;
        }
        if (sg) {
          // The parts conjugate to V,ξ = [Σ Ψξξ ṽ, Σ Ψξη ṽ, Σ N,ξ w̃] and V,η.
          const double pxx = sgNxx_[j], pxy = sgNxy_[j], pyy = sgNyy_[j];
          for (int r = 0; r < 3; ++r) {
            out[r] +=
                P2a[0][r][0] * pxx + P2a[0][r][1] * pxy + P2a[1][r][0] * pxy + P2a[1][r][1] * pyy;
            t[r] += P2b[0][r][0] * pxx + P2b[0][r][1] * pxy + P2b[1][r][0] * pxy +
                    P2b[1][r][1] * pyy + P2a[0][r][2] * Nx + P2a[1][r][2] * Ny;
          }
        }
        double m[3];
        cross(&Y[3 * k], t, m);
        for (int r = 0; r < 3; ++r) out[3 + r] = hh * m[r];
        if (hgReproducing) {
          double fc[3];
          if (linear)
            mf.force(alpha, &X[3 * table_.particle[j]], fc);
          else
            mf.force(alpha, &X[3 * table_.particle[j]], weights[j - b], fc);
          for (int d = 0; d < 3; ++d) {
            out[d] += hgGamma_[j] * fl[d] + fc[d];
            out[3 + d] += hgGamma_[j] * ml[d];
          }
        }
        if (direct) {
          assemble(table_.particle[j], out);
        } else {
          double* o = slots + 6 * (j - b);
          for (int r = 0; r < 6; ++r) o[r] = out[r];
        }
      }
      if (corners) {
        // Hourglass control (hourglass.hpp): corners in the mid-configuration corotational frame.
        const int* cs = &cornerSlot_[4 * s];
        double p[4][3], mean[3] = {0, 0, 0}, t = 0.0;
        for (int a = 0; a < 4; ++a) {
          const int I = table_.particle[cs[a]];
          for (int d = 0; d < 3; ++d) {
            p[a][d] = X[3 * I + d] - half * Vel[3 * I + d];
            mean[d] += 0.25 * p[a][d];
          }
          t += 0.25 * model_.memberThickness[slotMember_[cs[a]]];
        }
        double lx[4], ly[4], gamma[4], area, bb;
        for (int a = 0; a < 4; ++a) {
          lx[a] = ly[a] = 0.0;
          for (int d = 0; d < 3; ++d) {
            lx[a] += qm[0][d] * (p[a][d] - mean[d]);
            ly[a] += qm[1][d] * (p[a][d] - mean[d]);
          }
        }
        if (hourglassShape(lx, ly, gamma, area, bb)) {
          double k[3];
          hourglassStiffness(hourglassQ_, mat.youngsModulus, mat.poissonRatio, mat.shearCorrection,
                             t, area, bb, k);
          double kLoad[3] = {k[0], k[1], k[2]};
          if (hourglassTangent_) hgTangent.scale(kLoad);
          // Hourglass rates γ·v (local membrane 1, 2, transverse) and γ·ω (local in-plane 1, 2),
          // in the end frame q, the frame the forces are applied in (the work is their power).
          for (int d = 0; d < 3; ++d) H[d] = Hv[d] = Hw[d] = 0.0;  // the corners' own sums
          int corner[4];
          for (int a = 0; a < 4; ++a) {
            const int I = table_.particle[cs[a]];
            corner[a] = I;
            for (int d = 0; d < 3; ++d) {
              H[d] += gamma[a] * X[3 * I + d];
              Hv[d] += gamma[a] * Vel[3 * I + d];
              Hw[d] += gamma[a] * W[3 * I + d];
            }
          }
          // The corners' γ is orthogonal to their in-plane coordinates, so H is the warp of the
          // cell, and its moment with the membrane resultant (hourglass.hpp); without a spin of
          // their own (collinear corners) the rates stay the plain projection.
          // (mf, fl, ml, alpha: those declared above, unused by the reproducing control here.)
          const double hw = hourglassUpdate(
              linear, dt, q, H, Hv, Hw, X, Vel, corner, 4, /*weighted*/ false, nullptr, k, kLoad,
              linear ? nullptr : &state.hourglass[kHourglassResultants * s], fl, ml, mf, alpha,
              [](double*) {});
          if (!linear) pointHourglass_[s] = hw;
          for (int a = 0; a < 4; ++a) {
            double* out = slots + 6 * (cs[a] - b);
            double fc[3];
            mf.force(alpha, &X[3 * table_.particle[cs[a]]], fc);
            for (int d = 0; d < 3; ++d) {
              out[d] += gamma[a] * fl[d] + fc[d];
              out[3 + d] += gamma[a] * ml[d];
            }
          }
        }
      }
      if (!linear) pointHourglass_[s] += sgWork;  // the stabilisation's work is hourglass work
      if (!reference && corners) {
        // Into the particles whose first block this is; the others' slots to the tail.
        for (int j = b; j < e; ++j) assemble(table_.particle[j], slots + 6 * (j - b));
      }
    }
  }  // pass

  if (failedPoint >= 0) {
    const std::size_t s = static_cast<std::size_t>(failedPoint);
    char where[160];
    std::snprintf(where, sizeof where, "stress point %zu at (%.6g, %.6g, %.6g) m: ", s,
                  points_.x[s], points_.y[s], points_.z[s]);
    throw Error(where + failure);
  }
  if (!reference) {
    // The particles with tail entries continue their first block's sum in slot order.
    const std::size_t nt = tailParticle_.size();
#pragma omp parallel for schedule(static)
    for (std::size_t t = 0; t < nt; ++t) {
      const std::size_t I = tailParticle_[t];
      double f[6] = {F[3 * I], F[3 * I + 1], F[3 * I + 2], M[3 * I], M[3 * I + 1], M[3 * I + 2]};
      for (int p = tailOffset_[t]; p < tailOffset_[t + 1]; ++p) {
        const double* in = &tail_[6 * static_cast<std::size_t>(tailPos_[p])];
        for (int r = 0; r < 6; ++r) f[r] += in[r];
      }
      for (int r = 0; r < 3; ++r) {
        F[3 * I + r] = f[r];
        M[3 * I + r] = f[3 + r];
      }
    }
    return;
  }
  // A point range (a rank's own points): the distributed caller gathers its own particles from
  // the slot buffer and the slots received (DistributedForces), not every particle here.
  if (!allPoints) return;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double f[6] = {0, 0, 0, 0, 0, 0};
    for (int p = gatherOffset_[i]; p < gatherOffset_[i + 1]; ++p) {
      const double* in = &buffer_[6 * gatherSlot_[p]];
      for (int r = 0; r < 6; ++r) f[r] += in[r];
    }
    for (int r = 0; r < 3; ++r) {
      F[3 * i + r] = f[r];
      M[3 * i + r] = f[3 + r];
    }
  }
}

}  // namespace shiprk
