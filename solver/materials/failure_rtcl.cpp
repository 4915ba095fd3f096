// Failure criterion `rtcl`: the Rice–Tracey–Cockcroft–Latham damage criterion of Törnqvist
// (2003), "Design of crashworthy ship structures", DTU (also Alsos, Amdahl & Hopperstad 2009):
//
//   D = (1/ε_cr) ∫ f(T) dr,   T = σ_m / σ_eq  (stress triaxiality, σ_m = (σ11 + σ22)/3),
//   f(T) = 0                                              T ≤ −1/3
//        = 2 (1 + T sqrt(12 − 27T²)) / (3T + sqrt(12 − 27T²))   −1/3 < T ≤ 1/3 (Cockcroft–Latham)
//        = exp(3T/2) / 1.65                               T > 1/3      (Rice–Tracey)
//
// normalised so that f(1/3) = 1: a uniaxial tension test fails at r = ε_cr. A thickness point
// fails when D ≥ 1. Integrated with the triaxiality at the end of each step,
// D += f(T) Δr / ε_cr. ε_cr is the critical strain for the mesh at hand (Törnqvist scales it with
// the element size; give the scaled value). With σ33 = 0, T ≤ 2/3, so f ≤ e/1.65 and a failed
// point has r ≥ 1.65 ε_cr / e (the threshold for the post stage). Docs: docs/material.md §9.3.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "shiprk/error.hpp"
#include "shiprk/material_model.hpp"

namespace shiprk {

/// f(T) of the RTCL criterion (for tests and docs).
double rtclFactor(double T) {
  if (!(T > -1.0 / 3.0)) return 0.0;
  if (T <= 1.0 / 3.0) {
    const double s = std::sqrt(12.0 - 27.0 * T * T);
    return 2.0 * (1.0 + T * s) / (3.0 * T + s);
  }
  return std::exp(1.5 * T) / 1.65;
}

/// Triaxiality σ_m/σ_eq of a shell stress (σ33 = 0), 0 for a zero stress.
double shellTriaxiality(const double s[5]) {
  const double eq = std::sqrt(s[0] * s[0] + s[1] * s[1] - s[0] * s[1] +
                              3.0 * (s[2] * s[2] + s[3] * s[3] + s[4] * s[4]));
  return eq > 0.0 ? (s[0] + s[1]) / (3.0 * eq) : 0.0;
}

namespace {

// f at the largest plane-stress triaxiality (equibiaxial tension, T = 2/3).
const double kFactorMax = std::exp(1.0) / 1.65;

class RtclFailure final : public FailureCriterion {
 public:
  std::string type() const override { return "rtcl"; }
  std::string summary() const override {
    return "Rice-Tracey-Cockcroft-Latham damage D = int f(T) dr / eps_cr (Toernqvist 2003)";
  }
  std::vector<MaterialKey> keys() const override {
    MaterialKey k{"critical_strain", MaterialKeyKind::kPositive, "",
                  "eps_cr: the failure strain in uniaxial tension (for this mesh)"};
    k.required = true;
    return {k};
  }
  std::vector<StateField> history() const override { return {{"rtcl_damage", "1"}}; }
  void validate(const Material& m) const override {
    const double e = m.failureParameter("critical_strain");
    if (!(e > 0.0) || !std::isfinite(e)) {
      std::ostringstream s;
      s << "material '" << m.name << "': rtcl failure: critical_strain = " << e
        << " is invalid; expected a finite eps_cr > 0";
      throw Error(s.str());
    }
  }
  // parameters[0]: critical_strain.
  void update(const Material&, const FailurePoint& p, double* h) const override {
    if (p.plasticStrainIncrement > 0.0)
      h[0] += rtclFactor(shellTriaxiality(p.stress)) * p.plasticStrainIncrement / p.parameters[0];
  }
  bool failed(const Material&, const FailurePoint&, const double* h) const override {
    return !(h[0] < 1.0);
  }
  void markFailed(const Material&, const FailurePoint& p, double& r, double* h) const override {
    h[0] = std::max(h[0], 1.0);
    r = std::max(r, p.parameters[0] / kFactorMax);
  }
  double threshold(const Material& m) const override {
    return m.failureParameter("critical_strain") / kFactorMax;
  }
};

}  // namespace

std::unique_ptr<FailureCriterion> makeRtclFailure() { return std::make_unique<RtclFailure>(); }

}  // namespace shiprk
