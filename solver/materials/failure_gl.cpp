// Failure criterion `gl`: the Germanischer Lloyd mesh-size-dependent failure strain used in
// ship-collision analysis (Scharrer, Zhang & Egge 2002; Zhang, Egge & Bruhns 2004),
//
//   ε_f(t, l_e) = ε_g + ε_e t / l_e,    ε_g = 0.056 (uniform strain), ε_e = 0.54 (necking),
//
// t the shell thickness, l_e the element length: here the stress point's local spacing
// (sqrt of its cell area). A thickness point fails when r ≥ ε_f (docs/material.md §9.2). The
// rule is stated for l_e/t ≥ 5; below it the strain grows without bound as l_e → 0.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "shiprk/error.hpp"
#include "shiprk/material_model.hpp"

namespace shiprk {
namespace {

constexpr double kUniform = 0.056, kNecking = 0.54;

class GlFailure final : public FailureCriterion {
 public:
  std::string type() const override { return "gl"; }
  std::string summary() const override {
    return "Germanischer Lloyd rule eps_f = eps_g + eps_e t/l_e (mesh-size dependent)";
  }
  std::vector<MaterialKey> keys() const override {
    MaterialKey g{"uniform_strain", MaterialKeyKind::kPositive, "", "eps_g (0.056)"};
    g.defaultValue = kUniform;
    MaterialKey e{"necking_strain", MaterialKeyKind::kNonNegative, "", "eps_e (0.54)"};
    e.defaultValue = kNecking;
    return {g, e};
  }
  std::vector<StateField> history() const override { return {}; }
  void validate(const Material& m) const override {
    const double g = m.failureParameter("uniform_strain", kUniform);
    const double e = m.failureParameter("necking_strain", kNecking);
    if (!(g > 0.0) || !std::isfinite(g) || !(e >= 0.0) || !std::isfinite(e)) {
      std::ostringstream s;
      s << "material '" << m.name << "': gl failure: uniform_strain = " << g
        << ", necking_strain = " << e << " are invalid; expected eps_g > 0, eps_e >= 0";
      throw Error(s.str());
    }
  }
  // parameters: uniform_strain, necking_strain (the order of keys()).
  static double strain(const FailurePoint& p) {
    const double g = p.parameters[0], e = p.parameters[1];
    return p.length > 0.0 ? g + e * p.thickness / p.length : g;
  }
  bool failed(const Material&, const FailurePoint& p, const double*) const override {
    return !(p.plasticStrain < strain(p));
  }
  void markFailed(const Material&, const FailurePoint& p, double& r, double*) const override {
    r = std::max(r, strain(p));
  }
  // ε_f ≥ ε_g for every t/l_e ≥ 0.
  double threshold(const Material& m) const override {
    return m.failureParameter("uniform_strain", kUniform);
  }
};

}  // namespace

std::unique_ptr<FailureCriterion> makeGlFailure() { return std::make_unique<GlFailure>(); }

/// ε_f of the GL rule (for tests and docs).
double glFailureStrain(double uniform, double necking, double thickness, double length) {
  return uniform + necking * thickness / length;
}

}  // namespace shiprk
