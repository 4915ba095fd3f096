// The J2 material (type `j2`): shell J2 return mapping with σ33 = 0 in the yield function
// (seed §3.3, Algorithm 1), isotropic and kinematic hardening and Cowper–Symonds rate scaling.
// Derivations of every factor used here are in docs/material.md §1–§6.
#include "j2.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>

#include "shiprk/error.hpp"
#include "shiprk/material_model.hpp"

namespace shiprk {

namespace {

constexpr double kSqrtHalf = 0.70710678118654752440;
// Eigenvalues of P in the modal basis: (σ11+σ22)/√2, (σ11−σ22)/√2, σ12, σ13, σ23.
constexpr double kModeP[5] = {0.5, 1.5, 3.0, 3.0, 3.0};
// |f|/κ² at which the scalar equation counts as solved: two orders below the 1e-10 the tests
// demand, and still ~1000 ulp above what the bracket can resolve.
constexpr double kTolerance = 1e-13;
constexpr int kMaxIterations = 200;

std::string describe(const Material& m) {
  return m.name.empty() ? std::string("material") : "material '" + m.name + "'";
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Q5 = [[1,1],[1,−1]]/√2 ⊕ I3 is symmetric and orthogonal, so the same map goes both ways.
inline void modal(const double v[5], double out[5]) {
  out[0] = kSqrtHalf * (v[0] + v[1]);
  out[1] = kSqrtHalf * (v[0] - v[1]);
  out[2] = v[2];
  out[3] = v[3];
  out[4] = v[4];
}

// Modal elastic moduli: C = Q5 diag(c) Q5 (c acts on engineering shears).
inline void modalModuli(const Material& m, double c[5]) {
  const double e = m.youngsModulus, nu = m.poissonRatio;
  const double g = e / (2.0 * (1.0 + nu));
  c[0] = e / (1.0 - nu);
  c[1] = e / (1.0 + nu);
  c[2] = g;
  c[3] = m.shearCorrection * g;
  c[4] = m.shearCorrection * g;
}

inline void elasticStress(const Material& m, const double de[5], double ds[5]) {
  const double e = m.youngsModulus, nu = m.poissonRatio;
  const double cn = e / (1.0 - nu * nu);
  const double g = e / (2.0 * (1.0 + nu));
  ds[0] = cn * (de[0] + nu * de[1]);
  ds[1] = cn * (nu * de[0] + de[1]);
  ds[2] = g * de[2];
  ds[3] = m.shearCorrection * g * de[3];
  ds[4] = m.shearCorrection * g * de[4];
}

inline double pNorm2(const double x[5]) {
  return x[0] * x[0] + x[1] * x[1] - x[0] * x[1] + 3.0 * (x[2] * x[2] + x[3] * x[3] + x[4] * x[4]);
}

bool finite5(const double v[5]) {
  for (int i = 0; i < 5; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// Why a return failed, with the numbers its message names; formatted only on failure.
struct ReturnFailure {
  enum Code { kNone, kBadDt, kBadStrain, kBadState, kRateNeedsDt, kNoConvergence } code = kNone;
  double value = 0.0, relF = 0.0, dgam = 0.0;
  int iterations = 0;
};

// snprintf into a fixed buffer: the batch update reports through it without allocating.
void formatFailure(const Material& m, const ReturnFailure& f, char* out, std::size_t n) {
  char who[160];
  if (m.name.empty())
    std::snprintf(who, sizeof who, "material");
  else
    std::snprintf(who, sizeof who, "material '%s'", m.name.c_str());
  switch (f.code) {
    case ReturnFailure::kBadDt:
      std::snprintf(out, n,
                    "returnMap: %s: time step dt = %g s is invalid; expected a finite dt >= 0", who,
                    f.value);
      break;
    case ReturnFailure::kBadStrain:
      std::snprintf(out, n,
                    "returnMap: %s: strain increment has a non-finite component (NaN or Inf); "
                    "expected finite [de11, de22, dg12, dg13, dg23]",
                    who);
      break;
    case ReturnFailure::kBadState:
      std::snprintf(out, n,
                    "returnMap: %s: material state has a non-finite value (NaN or Inf in stress, "
                    "back stress, plastic strain or its rate); expected a finite state from a "
                    "previous step",
                    who);
      break;
    case ReturnFailure::kRateNeedsDt:
      std::snprintf(out, n,
                    "returnMap: %s: a plastic step of a rate-dependent material (Cowper-Symonds "
                    "C = %g 1/s) needs dt > 0; got dt = %g s",
                    who, m.cowperSymondsC, f.value);
      break;
    case ReturnFailure::kNoConvergence:
      std::snprintf(out, n,
                    "returnMap: %s: return mapping did not converge (|f|/k^2 = %g after %d "
                    "iterations, dgamma = %g); please report this strain increment",
                    who, f.relF, f.iterations, f.dgam);
      break;
    case ReturnFailure::kNone:
      if (n > 0) out[0] = 0;
      break;
  }
}

[[noreturn]] void throwFailure(const Material& m, const ReturnFailure& f) {
  char b[512];
  formatFailure(m, f, b, sizeof b);
  throw Error(b);
}

bool checkInputs(const double dStrain[5], double dt, const MaterialState& state,
                 ReturnFailure& fail) {
  if (!std::isfinite(dt) || dt < 0.0) {
    fail.code = ReturnFailure::kBadDt;
    fail.value = dt;
    return false;
  }
  if (!finite5(dStrain)) {
    fail.code = ReturnFailure::kBadStrain;
    return false;
  }
  if (!finite5(state.stress) || !finite5(state.backStress) || !std::isfinite(state.plasticStrain) ||
      !std::isfinite(state.plasticStrainRate)) {
    fail.code = ReturnFailure::kBadState;
    return false;
  }
  return true;
}

// Everything the tangent needs from a converged return, in the modal basis.
struct ReturnDetail {
  ReturnMapInfo info;
  double c[5];      // modal elastic moduli
  double d[5];      // c_i p_i + H′: ξ̂_i = ξ̂_i^trial / (1 + Δγ d_i)
  double xiHat[5];  // converged relative stress, modal
  double kappa = 0.0;
  double kappaPrime = 0.0;  // dκ/dΔr at the converged point
};

// The scalar problem g(Δγ) = q(Δγ) − κ(Δr(Δγ)), q = sqrt(ξᵀPξ), Δr = Δγ q.
struct ScalarProblem {
  double m2p[5];  // p_i (ξ̂_i^trial)²
  double d[5];
  double r0, kappa0, ep;
  bool rate;
  double rateScale, invP, p;  // Δr/(C dt), 1/p, p
  double power;               // Δγ = w^power: the variable Newton works in

  struct Value {
    double dgam, q, dr, kappaStatic, rateFactor, kappa, g, dgdw;
  };

  Value eval(double w) const {
    Value v{};
    v.dgam = power == 1.0 ? w : std::pow(w, power);
    double sum = 0.0, sumd = 0.0;
    for (int i = 0; i < 5; ++i) {
      const double s = 1.0 / (1.0 + v.dgam * d[i]);
      const double t = m2p[i] * s * s;
      sum += t;
      sumd += t * d[i] * s;
    }
    v.q = std::sqrt(sum);
    const double dq = -sumd / v.q;  // dq/dΔγ
    v.dr = v.dgam * v.q;
    const double ddr = v.q + v.dgam * dq;  // dΔr/dΔγ > 0
    v.kappaStatic = kappa0 + ep * (r0 + v.dr);
    const double dwFactor = power == 1.0 ? 1.0 : power * v.dgam / w;  // dΔγ/dw
    if (rate && v.dgam > 0.0) {
      // With Δγ = w^p, R = (Δr/(C dt))^{1/p} = w (q/(C dt))^{1/p}: computed from w it stays
      // exact where Δγ itself underflows (p ≈ 50 and overstress below ~1e-6).
      double dRateDw;
      if (power == 1.0) {
        v.rateFactor = std::pow(v.dr * rateScale, invP);
        dRateDw = v.rateFactor * invP * ddr / v.dr;
      } else {
        const double base = std::pow(v.q * rateScale, invP);
        v.rateFactor = w * base;
        dRateDw = base * (1.0 + v.dgam * dq / v.q);
      }
      v.kappa = (1.0 + v.rateFactor) * v.kappaStatic;
      v.g = v.q - v.kappa;
      v.dgdw = (dq - (1.0 + v.rateFactor) * ep * ddr) * dwFactor - dRateDw * v.kappaStatic;
    } else if (rate && power != 1.0 && w > 0.0) {
      // Δγ = w^p underflowed to 0 while w > 0: only the rate term still moves.
      const double base = std::pow(v.q * rateScale, invP);
      v.rateFactor = w * base;
      v.kappa = (1.0 + v.rateFactor) * v.kappaStatic;
      v.g = v.q - v.kappa;
      v.dgdw = -base * v.kappaStatic;
    } else {
      v.rateFactor = 0.0;
      v.kappa = v.kappaStatic;
      v.g = v.q - v.kappa;
      v.dgdw = (dq - ep * ddr) * dwFactor;
    }
    return v;
  }
};

// Never throws: a failure leaves state as it was and says why in fail (false).
bool solveReturn(const Material& material, const double dStrain[5], double dt, MaterialState& state,
                 ReturnDetail& out, ReturnFailure& fail) {
  if (!checkInputs(dStrain, dt, state, fail)) return false;
  // The elastic exits below fill only info and kappa: most calls of a run end there, and the
  // modal moduli (three divisions) and the rest of the detail are for plastic steps and the
  // tangent (consistentTangent fills c itself after an elastic step).
  out.info = ReturnMapInfo{};
  out.kappa = 0.0;
  out.kappaPrime = 0.0;

  double stressN[5], trial[5], ds[5];
  elasticStress(material, dStrain, ds);
  for (int i = 0; i < 5; ++i) {
    stressN[i] = state.stress[i];
    trial[i] = state.stress[i] + ds[i];
  }
  if (material.isElastic()) {
    for (int i = 0; i < 5; ++i) state.stress[i] = trial[i];
    state.plasticStrainRate = 0.0;
    return true;
  }

  double xiTrial[5], mt[5];
  for (int i = 0; i < 5; ++i) xiTrial[i] = trial[i] - state.backStress[i];
  const double qTrial2 = pNorm2(xiTrial);
  // Trial check at Δr = 0: the rate factor vanishes, the surface is the static one.
  const double kappaN = material.yieldStress + material.isotropicHardening * state.plasticStrain;
  if (!(qTrial2 > kappaN * kappaN)) {
    for (int i = 0; i < 5; ++i) state.stress[i] = trial[i];
    state.plasticStrainRate = 0.0;
    out.kappa = kappaN;
    return true;
  }

  modal(xiTrial, mt);
  modalModuli(material, out.c);
  const double hk = material.kinematicHardening;
  ScalarProblem sp{};
  double dMin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 5; ++i) {
    out.d[i] = out.c[i] * kModeP[i] + hk;
    sp.d[i] = out.d[i];
    sp.m2p[i] = kModeP[i] * mt[i] * mt[i];
    if (mt[i] != 0.0 && out.d[i] < dMin) dMin = out.d[i];
  }
  sp.r0 = state.plasticStrain;
  sp.kappa0 = material.yieldStress;
  sp.ep = material.isotropicHardening;
  sp.rate = material.cowperSymondsC > 0.0;
  if (sp.rate) {
    if (!(dt > 0.0)) {
      fail.code = ReturnFailure::kRateNeedsDt;
      fail.value = dt;
      return false;
    }
    sp.rateScale = 1.0 / (material.cowperSymondsC * dt);
    sp.p = material.cowperSymondsP;
    sp.invP = 1.0 / sp.p;
  }
  // (Δr)^{1/p} has an infinite slope at Δr = 0; in w = Δγ^{1/p} it is linear near 0.
  sp.power = (sp.rate && sp.p > 1.0) ? sp.p : 1.0;

  // Bracket: g(0) = q_trial − κn > 0; every modal component shrinks at least like
  // 1/(1 + Δγ d_min) and κ ≥ κn, so g(Δγmax) ≤ 0 for Δγmax = (q_trial/κn − 1)/d_min.
  const double qTrial = std::sqrt(qTrial2);
  const double dgamMax = (qTrial / kappaN - 1.0) / dMin;
  const auto toW = [&](double dgam) {
    return sp.power == 1.0 ? dgam : std::pow(dgam, 1.0 / sp.power);
  };
  double lo = 0.0, hi = toW(dgamMax);
  // Start from the radial-return estimate of the rate-independent problem (exact when all d_i
  // are equal); it lies above the rate-dependent root, and Newton/bisection take it from there.
  const double guess = (qTrial - kappaN) / (qTrial * sp.ep + kappaN * out.d[1]);
  double w = toW(guess);
  if (!(w > lo && w < hi)) w = 0.5 * (lo + hi);

  ScalarProblem::Value v{};
  double relF = 0.0, gPrev = std::numeric_limits<double>::infinity();
  bool converged = false;
  int it = 0;
  for (it = 1; it <= kMaxIterations; ++it) {
    v = sp.eval(w);
    relF = v.g * (v.q + v.kappa) / (v.kappa * v.kappa);
    if (std::fabs(relF) < kTolerance) {
      converged = true;
      break;
    }
    if (v.g > 0.0)
      lo = w;
    else
      hi = w;
    if (hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * hi) break;
    double wNext = w - v.g / v.dgdw;
    // Bisect when Newton leaves the bracket or fails to halve |g| (stiff rate term, kinks).
    if (!(wNext > lo && wNext < hi) || std::fabs(v.g) > 0.5 * gPrev) wNext = 0.5 * (lo + hi);
    gPrev = std::fabs(v.g);
    w = wNext;
  }
  // A collapsed bracket means the root is resolved to the last bit of w; accept it if f is
  // still small enough for the tests' 1e-10, else this is a bug worth stopping the run for.
  if (!converged && !(std::fabs(relF) < 1e-10)) {
    fail.code = ReturnFailure::kNoConvergence;
    fail.relF = relF;
    fail.iterations = it;
    fail.dgam = v.dgam;
    return false;
  }

  // Converged: assemble the update from the modal relative stress.
  const double dgam = v.dgam;
  double xi[5];
  for (int i = 0; i < 5; ++i) out.xiHat[i] = mt[i] / (1.0 + dgam * out.d[i]);
  modal(out.xiHat, xi);
  const double q = std::sqrt(pNorm2(xi));
  const double dr = dgam * q;
  const double depsP[5] = {dgam * (xi[0] - 0.5 * xi[1]), dgam * (xi[1] - 0.5 * xi[0]),
                           3.0 * dgam * xi[2], 3.0 * dgam * xi[3], 3.0 * dgam * xi[4]};
  double work = 0.0;
  for (int i = 0; i < 5; ++i) {
    state.backStress[i] += hk * dgam * xi[i];
    // σ = β + ξ rather than σ_trial − CΔεᵖ: the yield function is evaluated on σ − β, and this
    // keeps it free of the cancellation in σ_trial − CΔεᵖ for large increments.
    state.stress[i] = state.backStress[i] + xi[i];
    work += 0.5 * (stressN[i] + state.stress[i]) * depsP[i];
  }
  state.plasticStrain += dr;
  state.plasticStrainRate = dt > 0.0 ? dr / dt : 0.0;

  out.info.plastic = true;
  out.info.iterations = it;
  out.info.deltaGamma = dgam;
  out.info.plasticWork = work;
  const double kappaStatic =
      material.yieldStress + material.isotropicHardening * state.plasticStrain;
  const double rateFactor = sp.rate ? v.rateFactor : 0.0;
  out.kappaPrime = material.isotropicHardening;
  if (sp.rate) {
    // dκ/dΔr is unbounded as Δr → 0; an underflowed Δr (see ScalarProblem::eval) gives an
    // infinite slope, which the tangent reads as "elastic".
    out.kappaPrime = dr > 0.0 ? (1.0 + rateFactor) * material.isotropicHardening +
                                    rateFactor * sp.invP * kappaStatic / dr
                              : std::numeric_limits<double>::infinity();
  }
  out.kappa = (1.0 + rateFactor) * kappaStatic;
  return true;
}

}  // namespace

void validateMaterial(const Material& m) {
  // Called on every return map: the message is built only on failure (no allocation in the
  // time loop).
  struct Who {
    const Material& m;
    std::string operator+(const std::string& rest) const {
      return "material: " + describe(m) + rest;
    }
  } who{m};
  if (!(m.youngsModulus > 0.0) || !std::isfinite(m.youngsModulus))
    throw Error(who + ": youngsModulus = " + num(m.youngsModulus) +
                " Pa is invalid; expected a finite E > 0");
  if (!(m.poissonRatio > -1.0 && m.poissonRatio < 0.5))
    throw Error(who + ": poissonRatio = " + num(m.poissonRatio) +
                " is invalid; expected -1 < nu < 0.5");
  if (!(m.shearCorrection > 0.0) || !std::isfinite(m.shearCorrection))
    throw Error(who + ": shearCorrection = " + num(m.shearCorrection) +
                " is invalid; expected a finite k_s > 0 (5/6 for a homogeneous shell)");
  if (m.isElastic()) return;
  if (!(m.yieldStress > 0.0))
    throw Error(who + ": yieldStress = " + num(m.yieldStress) +
                " Pa is invalid; expected kappa0 > 0 (or infinite for an elastic material)");
  if (!(m.isotropicHardening >= 0.0) || !std::isfinite(m.isotropicHardening))
    throw Error(who + ": isotropicHardening = " + num(m.isotropicHardening) +
                " Pa is invalid; expected a finite Ep >= 0 (softening is not supported)");
  if (!(m.kinematicHardening >= 0.0) || !std::isfinite(m.kinematicHardening))
    throw Error(who + ": kinematicHardening = " + num(m.kinematicHardening) +
                " Pa is invalid; expected a finite H' >= 0");
  if (!(m.cowperSymondsC >= 0.0) || !std::isfinite(m.cowperSymondsC))
    throw Error(who + ": cowperSymondsC = " + num(m.cowperSymondsC) +
                " 1/s is invalid; expected C >= 0 (0 = rate independent)");
  if (m.cowperSymondsC > 0.0 && (!(m.cowperSymondsP > 0.0) || !std::isfinite(m.cowperSymondsP)))
    throw Error(who + ": cowperSymondsP = " + num(m.cowperSymondsP) +
                " is invalid with C > 0; expected a finite p > 0 (typically 5 for steel)");
}

ReturnMapInfo returnMap(const Material& material, const double dStrain[5], double dt,
                        MaterialState& state) {
  validateMaterial(material);
  ReturnDetail detail;
  ReturnFailure fail;
  if (!solveReturn(material, dStrain, dt, state, detail, fail)) throwFailure(material, fail);
  return detail.info;
}

bool returnMapNoThrow(const Material& material, const double dStrain[5], double dt,
                      MaterialState& state, ReturnMapInfo& info, char* message, std::size_t size) {
  ReturnDetail detail;
  ReturnFailure fail;
  if (!solveReturn(material, dStrain, dt, state, detail, fail)) {
    formatFailure(material, fail, message, size);
    return false;
  }
  info = detail.info;
  return true;
}

double misesStress(const double s[5]) { return std::sqrt(pNorm2(s)); }

double flowStress(const Material& m, double r, double rdot) {
  if (m.isElastic()) return std::numeric_limits<double>::infinity();
  const double kappaStatic = m.yieldStress + m.isotropicHardening * r;
  if (m.cowperSymondsC > 0.0 && rdot > 0.0)
    return (1.0 + std::pow(rdot / m.cowperSymondsC, 1.0 / m.cowperSymondsP)) * kappaStatic;
  return kappaStatic;
}

double yieldFunction(const Material& m, const MaterialState& s) {
  double xi[5];
  for (int i = 0; i < 5; ++i) xi[i] = s.stress[i] - s.backStress[i];
  const double k = flowStress(m, s.plasticStrain, s.plasticStrainRate);
  return pNorm2(xi) - k * k;
}

void consistentTangent(const Material& material, const double dStrain[5], double dt,
                       const MaterialState& stateBefore, double tangent[25]) {
  MaterialState state = stateBefore;
  ReturnDetail r{};
  ReturnFailure fail;
  validateMaterial(material);
  if (!solveReturn(material, dStrain, dt, state, r, fail)) throwFailure(material, fail);
  if (!r.info.plastic) modalModuli(material, r.c);  // an elastic step leaves c to the caller

  // Modal tangent T̂ = diag((1 + H′Δγ) c_i s_i) − (θ/D) v vᵀ (docs/material.md §4).
  double diag[5] = {r.c[0], r.c[1], r.c[2], r.c[3], r.c[4]};
  double v[5] = {0, 0, 0, 0, 0};
  double coupling = 0.0;
  if (r.info.plastic && std::isfinite(r.kappaPrime)) {
    const double dgam = r.info.deltaGamma;
    const double hk = material.kinematicHardening;
    const double theta = 1.0 - r.kappaPrime * dgam;
    double nam = 0.0;  // nᵀ A⁻¹ M ξ
    for (int i = 0; i < 5; ++i) {
      const double s = 1.0 / (1.0 + dgam * r.d[i]);
      diag[i] = (1.0 + hk * dgam) * r.c[i] * s;
      v[i] = r.c[i] * kModeP[i] * r.xiHat[i] * s;
      nam += kModeP[i] * r.xiHat[i] * r.xiHat[i] * r.d[i] * s;
    }
    coupling = theta / (r.kappa * r.kappa * r.kappaPrime + theta * nam);
  }
  double t[25];
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) t[5 * i + j] = (i == j ? diag[i] : 0.0) - coupling * v[i] * v[j];
  // T = Q5 T̂ Q5: rotate rows, then columns.
  for (int j = 0; j < 5; ++j) {
    const double a = t[j], b = t[5 + j];
    t[j] = kSqrtHalf * (a + b);
    t[5 + j] = kSqrtHalf * (a - b);
  }
  for (int i = 0; i < 5; ++i) {
    const double a = t[5 * i], b = t[5 * i + 1];
    t[5 * i] = kSqrtHalf * (a + b);
    t[5 * i + 1] = kSqrtHalf * (a - b);
  }
  for (int k = 0; k < 25; ++k) tangent[k] = t[k];
}

// --- the registry's `j2` model ---------------------------------------------------------------

namespace {

// History slots after kHistorySlot: back stress (5), plastic strain rate.
constexpr int kBack = kHistorySlot, kRate = kHistorySlot + 5;

class J2Material final : public MaterialModel {
 public:
  std::string type() const override { return "j2"; }
  std::string summary() const override {
    return "shell J2 plasticity with sigma33 = 0, linear isotropic and kinematic hardening and "
           "Cowper-Symonds rate scaling (Peng et al. 2019)";
  }
  std::vector<MaterialKey> keys() const override {
    return {
        {"yield_stress", MaterialKeyKind::kPositive, "Pa",
         "initial yield stress kappa0; left out: linear elastic", &Material::yieldStress},
        {"hardening", MaterialKeyKind::kNonNegative, "Pa",
         "linear isotropic hardening modulus Ep (kappa = kappa0 + Ep r)",
         &Material::isotropicHardening},
        {"kinematic_hardening", MaterialKeyKind::kNonNegative, "Pa",
         "back-stress modulus H' (Prager)", &Material::kinematicHardening},
        {"cowper_symonds", MaterialKeyKind::kCowperSymonds, "1/s",
         "rate scaling {C, p}: kappa x (1 + (rdot/C)^(1/p)); none = rate independent"},
    };
  }
  std::vector<StateField> history() const override {
    return {{"back_stress_11", "Pa"}, {"back_stress_22", "Pa"}, {"back_stress_12", "Pa"},
            {"back_stress_13", "Pa"}, {"back_stress_23", "Pa"}, {"plastic_strain_rate", "1/s"}};
  }
  void validate(const Material& m) const override { validateMaterial(m); }
  double flowStress(const Material& m, double r, double rate) const override {
    return shiprk::flowStress(m, r, rate);
  }

  bool update(const Material& m, MaterialBatch& b) const override {
    // φ = E_t/E of a plastic step: H/(E + H), H = Ep + H′ (the uniaxial tangent E H/(E + H));
    // rate effects not included (hourglass.hpp, HourglassTangent).
    const double H = m.isotropicHardening + m.kinematicHardening;
    const double plasticRatio = H / (m.youngsModulus + H);
    // The elastic trial state in place, with the moduli of elasticStress computed once for the
    // batch (the same expressions, so the same bits as solveReturn's elastic exits): most points
    // of a run end there. Anything else (a non-finite input, a trial state beyond the yield
    // surface) takes solveReturn below, which starts again from the state as it was.
    const double e = m.youngsModulus, nu = m.poissonRatio;
    const double cn = e / (1.0 - nu * nu);
    const double gm = e / (2.0 * (1.0 + nu));
    const double gs = m.shearCorrection * gm;
    const bool elasticMaterial = m.isElastic();
    const bool dtOk = std::isfinite(b.dt) && b.dt >= 0.0;
    for (int g = 0; g < b.count; ++g) {
      double* p = b.state + static_cast<std::size_t>(g) * b.stride;
      if (dtOk) {
        const double* de = &b.strain[5 * g];
        const double ds[5] = {cn * (de[0] + nu * de[1]), cn * (nu * de[0] + de[1]), gm * de[2],
                              gs * de[3], gs * de[4]};
        double trial[5], xi[5], check = p[kPlasticStrainSlot] + p[kRate];
        for (int c = 0; c < 5; ++c) {
          trial[c] = p[kStressSlot + c] + ds[c];
          xi[c] = trial[c] - p[kBack + c];
          check += de[c] + p[kStressSlot + c] + p[kBack + c];
        }
        // A finite sum means every input is finite (a NaN or infinity would propagate).
        if (std::isfinite(check)) {
          bool elastic = elasticMaterial;
          if (!elastic) {
            const double kappaN = m.yieldStress + m.isotropicHardening * p[kPlasticStrainSlot];
            elastic = !(pNorm2(xi) > kappaN * kappaN);
          }
          if (elastic) {
            for (int c = 0; c < 5; ++c) p[kStressSlot + c] = trial[c];
            p[kRate] = 0.0;
            b.plastic[g] = false;
            b.plasticWork[g] = 0.0;
            b.tangentRatio[g] = 1.0;
            continue;
          }
        }
      }
      MaterialState ms;
      for (int c = 0; c < 5; ++c) {
        ms.stress[c] = p[kStressSlot + c];
        ms.backStress[c] = p[kBack + c];
      }
      ms.plasticStrain = p[kPlasticStrainSlot];
      ms.plasticStrainRate = p[kRate];
      ReturnDetail detail;
      ReturnFailure fail;
      if (!solveReturn(m, &b.strain[5 * g], b.dt, ms, detail, fail)) {
        b.failedPoint = g;
        formatFailure(m, fail, b.message, sizeof b.message);
        return false;
      }
      for (int c = 0; c < 5; ++c) {
        p[kStressSlot + c] = ms.stress[c];
        p[kBack + c] = ms.backStress[c];
      }
      p[kPlasticStrainSlot] = ms.plasticStrain;
      p[kRate] = ms.plasticStrainRate;
      b.plastic[g] = detail.info.plastic;
      b.plasticWork[g] = detail.info.plasticWork;
      b.tangentRatio[g] = detail.info.plastic ? plasticRatio : 1.0;
    }
    return true;
  }
};

}  // namespace

std::unique_ptr<MaterialModel> makeJ2Material() { return std::make_unique<J2Material>(); }

}  // namespace shiprk
