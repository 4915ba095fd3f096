// The `tabulated` material model: piecewise-linear elasto-plastic steel in the manner of
// LS-DYNA's *MAT_PIECEWISE_LINEAR_PLASTICITY (MAT_024) with the plastic-strain-rate option
// (docs/material.md §8).
//
//   flow stress   κ(r, ṙ) = β(ṙ) σ_y(r),   β = 1 + (ṙ/C)^{1/p} (Cowper–Symonds; 1 without),
//   σ_y(r)        the `flow_curve` table of true stress against equivalent plastic strain,
//                 linear between its points, extrapolated beyond the last with the last slope
//                 (one point: perfectly plastic),
// with the J2 yield surface, associative flow and σ33 = 0 of the `j2` model (isotropic
// hardening only). On each segment [r_k, r_{k+1}] the curve is linear, σ_y = a_k + E_k r, so
// the return is the J2 return (j2.cpp) with κ0 = a_k, Ep = E_k. The scalar function of that
// return decreases strictly in Δγ for any non-decreasing curve, so its root lies on exactly
// one segment: starting from the segment holding r_n, the return with segment k's linear
// extension either ends on segment k (then it is the return) or beyond its end r_{k+1} (then
// the scalar function is still positive at r_{k+1}, where both curves agree, and the root lies
// on a later segment): docs/material.md §8.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "j2.hpp"
#include "shiprk/error.hpp"
#include "shiprk/material_model.hpp"

namespace shiprk {
namespace {

constexpr int kRate = kHistorySlot;  // history: the equivalent plastic strain rate [1/s]

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// The curve as stored: x0 y0 x1 y1 …
struct Curve {
  const double* p = nullptr;
  int n = 0;  // points
  double x(int i) const { return p[2 * i]; }
  double y(int i) const { return p[2 * i + 1]; }
  /// The segment holding r: i with x(i) ≤ r < x(i+1); the last segment (n − 2, or 0 for one
  /// point) beyond the end.
  int segment(double r) const {
    int k = 0;
    while (k + 1 < n - 1 && !(r < x(k + 1))) ++k;
    return k;
  }
  /// Slope E_k of segment k (the last one extended; 0 for a single point).
  double slope(int k) const { return n < 2 ? 0.0 : (y(k + 1) - y(k)) / (x(k + 1) - x(k)); }
  double value(double r) const {
    const int k = segment(r);
    return y(k) + slope(k) * (r - x(k));
  }
};

Curve curveOf(const Material& m) {
  Curve c;
  const auto it = m.parameters.find("flow_curve");
  if (it != m.parameters.end()) {
    c.p = it->second.data();
    c.n = static_cast<int>(it->second.size() / 2);
  }
  return c;
}

class TabulatedMaterial final : public MaterialModel {
 public:
  std::string type() const override { return "tabulated"; }
  std::string summary() const override {
    return "piecewise-linear elasto-plastic steel (LS-DYNA MAT_024): true stress against "
           "equivalent plastic strain, linear interpolation, last slope beyond the table, "
           "Cowper-Symonds rate scaling of the whole curve";
  }
  std::vector<MaterialKey> keys() const override {
    MaterialKey curve{"flow_curve", MaterialKeyKind::kCurve, "1, Pa",
                      "[[r, sigma_y], ...]: true stress against equivalent plastic strain, from "
                      "r = 0, r increasing, sigma_y non-decreasing"};
    curve.required = true;
    return {curve,
            {"cowper_symonds", MaterialKeyKind::kCowperSymonds, "1/s",
             "rate scaling {C, p} of the whole curve: sigma_y x (1 + (rdot/C)^(1/p)); none = "
             "rate independent"}};
  }
  std::vector<StateField> history() const override { return {{"plastic_strain_rate", "1/s"}}; }

  void validate(const Material& m) const override {
    const std::string who = "material '" + m.name + "' (tabulated): ";
    if (!(m.youngsModulus > 0.0) || !std::isfinite(m.youngsModulus))
      throw Error(who + "youngsModulus = " + num(m.youngsModulus) +
                  " Pa is invalid; expected a finite E > 0");
    if (!(m.poissonRatio > -1.0 && m.poissonRatio < 0.5))
      throw Error(who + "poissonRatio = " + num(m.poissonRatio) +
                  " is invalid; expected -1 < nu < 0.5");
    if (!(m.shearCorrection > 0.0) || !std::isfinite(m.shearCorrection))
      throw Error(who + "shearCorrection = " + num(m.shearCorrection) +
                  " is invalid; expected a finite k_s > 0");
    const auto it = m.parameters.find("flow_curve");
    if (it == m.parameters.end() || it->second.size() < 2 || it->second.size() % 2)
      throw Error(who + "flow_curve is missing; expected [[0, sigma_y0], [r1, sigma_1], ...]");
    const Curve c = curveOf(m);
    if (c.x(0) != 0.0)
      throw Error(who + "flow_curve starts at r = " + num(c.x(0)) +
                  "; expected the first point at r = 0 (the initial yield stress)");
    for (int i = 0; i < c.n; ++i) {
      if (!std::isfinite(c.x(i)) || !std::isfinite(c.y(i)) || !(c.y(i) > 0.0))
        throw Error(who + "flow_curve point " + std::to_string(i + 1) + " (" + num(c.x(i)) + ", " +
                    num(c.y(i)) + ") is invalid; expected finite r and sigma_y > 0 Pa");
      if (i > 0 && !(c.x(i) > c.x(i - 1)))
        throw Error(who + "flow_curve point " + std::to_string(i + 1) + ": r = " + num(c.x(i)) +
                    " does not increase; expected strictly increasing plastic strains");
      if (i > 0 && c.y(i) < c.y(i - 1))
        throw Error(who + "flow_curve point " + std::to_string(i + 1) +
                    ": sigma_y = " + num(c.y(i)) + " Pa is below the previous " + num(c.y(i - 1)) +
                    " Pa; expected a non-decreasing curve (softening is not supported)");
    }
    if (!(c.y(0) < m.youngsModulus))
      throw Error(who + "initial yield stress " + num(c.y(0)) +
                  " Pa exceeds E = " + num(m.youngsModulus) + " Pa; expected both in Pa");
    if (!(m.cowperSymondsC >= 0.0) || !std::isfinite(m.cowperSymondsC))
      throw Error(who + "cowperSymondsC = " + num(m.cowperSymondsC) +
                  " 1/s is invalid; expected C >= 0 (0 = rate independent)");
    if (m.cowperSymondsC > 0.0 && (!(m.cowperSymondsP > 0.0) || !std::isfinite(m.cowperSymondsP)))
      throw Error(who + "cowperSymondsP = " + num(m.cowperSymondsP) +
                  " is invalid with C > 0; expected a finite p > 0");
  }

  double flowStress(const Material& m, double r, double rate) const override {
    const double s = curveOf(m).value(r);
    if (m.cowperSymondsC > 0.0 && rate > 0.0)
      return (1.0 + std::pow(rate / m.cowperSymondsC, 1.0 / m.cowperSymondsP)) * s;
    return s;
  }

  bool update(const Material& m, MaterialBatch& b) const override {
    const Curve c = curveOf(m);
    // The segment's linear J2 material: κ0 = a_k (σ_y extended to r = 0), Ep = E_k. Numbers
    // only: a default Material holds empty strings and maps, so nothing is allocated here.
    Material seg;
    seg.youngsModulus = m.youngsModulus;
    seg.poissonRatio = m.poissonRatio;
    seg.shearCorrection = m.shearCorrection;
    seg.cowperSymondsC = m.cowperSymondsC;
    seg.cowperSymondsP = m.cowperSymondsP;
    for (int g = 0; g < b.count; ++g) {
      double* p = b.state + static_cast<std::size_t>(g) * b.stride;
      MaterialState start;
      for (int i = 0; i < 5; ++i) start.stress[i] = p[kStressSlot + i];
      start.plasticStrain = p[kPlasticStrainSlot];
      start.plasticStrainRate = p[kRate];
      MaterialState ms;
      ReturnMapInfo info;
      double slope = 0.0;
      for (int k = c.segment(start.plasticStrain);; ++k) {
        slope = c.slope(k);
        seg.isotropicHardening = slope;
        seg.yieldStress = c.y(k) - slope * c.x(k);
        ms = start;
        if (!returnMapNoThrow(seg, &b.strain[5 * g], b.dt, ms, info, b.message, sizeof b.message)) {
          b.failedPoint = g;
          return false;
        }
        // The root is on segment k unless it lies beyond the segment's end (and a next one
        // exists): then on a later one.
        if (!info.plastic || k + 2 >= c.n || !(ms.plasticStrain > c.x(k + 1))) break;
      }
      for (int i = 0; i < 5; ++i) p[kStressSlot + i] = ms.stress[i];
      p[kPlasticStrainSlot] = ms.plasticStrain;
      p[kRate] = ms.plasticStrainRate;
      b.plastic[g] = info.plastic;
      b.plasticWork[g] = info.plasticWork;
      b.tangentRatio[g] = info.plastic ? slope / (m.youngsModulus + slope) : 1.0;
    }
    return true;
  }
};

}  // namespace

std::unique_ptr<MaterialModel> makeTabulatedMaterial() {
  return std::make_unique<TabulatedMaterial>();
}

}  // namespace shiprk
