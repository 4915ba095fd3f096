// Failure criterion `plastic_strain`: a thickness point fails when its equivalent plastic
// strain reaches the material's failure strain, r ≥ ε_f (docs/material.md §9.1). The scene's
// `failure_strain: 0.2` is this criterion too.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "shiprk/error.hpp"
#include "shiprk/material_model.hpp"

namespace shiprk {
namespace {

class PlasticStrainFailure final : public FailureCriterion {
 public:
  std::string type() const override { return "plastic_strain"; }
  std::string summary() const override {
    return "fails where the equivalent plastic strain reaches the failure strain";
  }
  std::vector<MaterialKey> keys() const override {
    MaterialKey k{"strain", MaterialKeyKind::kPositive, "",
                  "failure strain eps_f (equivalent plastic strain)", &Material::failureStrain};
    k.required = true;
    return {k};
  }
  std::vector<StateField> history() const override { return {}; }
  void validate(const Material& m) const override {
    if (!(m.failureStrain > 0.0) || !std::isfinite(m.failureStrain)) {
      std::ostringstream s;
      s << "material '" << m.name << "': failure strain " << m.failureStrain
        << " is invalid; expected a finite eps_f > 0";
      throw Error(s.str());
    }
  }
  bool failed(const Material& m, const FailurePoint& p, const double*) const override {
    return !(p.plasticStrain < m.failureStrain);
  }
  void markFailed(const Material& m, const FailurePoint&, double& r, double*) const override {
    r = std::max(r, m.failureStrain);
  }
  double threshold(const Material& m) const override { return m.failureStrain; }
};

}  // namespace

std::unique_ptr<FailureCriterion> makePlasticStrainFailure() {
  return std::make_unique<PlasticStrainFailure>();
}

}  // namespace shiprk
