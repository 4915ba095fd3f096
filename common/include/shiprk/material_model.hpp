// Material models and failure criteria as plug-ins (docs/material.md, docs/developer.md
// "Adding a material").
//
// A material model is one class derived from MaterialModel in its own file under
// solver/materials/, listed once in solver/materials/registry.cpp. The class says everything
// the rest of the code needs to know about it:
//   - its scene keys (keys(): name, kind, unit, where the value is stored), which the scene
//     parser reads and checks, the model file (HDF5) writes and reads, and the docs list;
//   - its per-thickness-point history (history(): names and units), which sets the size of the
//     solver's state, the checkpoints and the run estimate;
//   - its stress update for a batch of thickness points (update()), with the plastic work and
//     the tangent ratio φ = E_t/E of the step (the hourglass stabilisation and the dynamic
//     relaxation scale their stiffness by it);
//   - its parameter check (validate()).
// A failure criterion (FailureCriterion) works the same way: keys under the material's
// `failure:` block, its own per-thickness-point history, an update after each stress update and
// the test "has this thickness point failed?".
//
// The state of one thickness point is `stride` doubles (MaterialLayout), the same for all
// points of a run (the largest any material of the model needs):
//   [0, 5)          stress σ11, σ22, σ12, σ13, σ23 in the stress point's corotational frame [Pa]
//   [5]             equivalent plastic strain r [-] (output fields, erosion, post's damage)
//   [6, 6 + h)      the material model's history (h = MaterialModel::historySize())
//   [6 + h, … + f)  the failure criterion's history (f = FailureCriterion::historySize())
// Every history starts at zero.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "shiprk/model.hpp"

namespace shiprk {

/// Slots of a thickness point's state (see the header comment).
inline constexpr int kStressSlot = 0;
inline constexpr int kPlasticStrainSlot = 5;
inline constexpr int kHistorySlot = 6;

/// How a material (or failure) key is read from the scene.
enum class MaterialKeyKind {
  kPositive,       ///< a number > 0
  kNonNegative,    ///< a number ≥ 0
  kCowperSymonds,  ///< a map {C: 1/s, p: exponent} or `none` (Material::cowperSymondsC, P)
  kCurve,          ///< a list of [x, y] pairs, x strictly increasing (stored flat: x0 y0 x1 y1 …)
};

/// One scene key of a material model or failure criterion.
struct MaterialKey {
  std::string name;      ///< the scene key (e.g. "yield_stress")
  MaterialKeyKind kind;  ///< how it is read
  std::string unit;      ///< of the value ("Pa", "1/s", "" for none); a curve: "X-unit, Y-unit"
  std::string doc;       ///< one line for docs and error messages
  /// Where a number is stored; nullptr: Material::parameters[name] (failure keys:
  /// Material::failureParameters[name]). Curves always go to Material::parameters.
  double Material::*member = nullptr;
  bool required = false;
  double defaultValue = 0.0;  ///< a number key left out (not required) takes this value
};

/// One per-thickness-point history variable (checkpoint and docs).
struct StateField {
  std::string name;  ///< e.g. "back_stress_11"
  std::string unit;  ///< e.g. "Pa"
};

/// A batch of thickness points of one stress point, all of the same material.
struct MaterialBatch {
  int count = 0;                   ///< thickness points
  int stride = 0;                  ///< doubles per point in `state` (MaterialLayout::stride)
  double dt = 0.0;                 ///< time step [s] (≥ 0)
  const double* strain = nullptr;  ///< 5 × count strain increments [ε11, ε22, γ12, γ13, γ23]
  double* state = nullptr;         ///< stride × count, updated in place
  // Per point, filled by update():
  bool* plastic = nullptr;         ///< the step was plastic
  double* plasticWork = nullptr;   ///< plastic work density ½(σn + σn+1)·Δεᵖ [J/m³]
  double* tangentRatio = nullptr;  ///< φ = E_t/E of the step (1 elastic, ≥ 0)
  // On failure: the point and why (a fixed buffer: nothing is allocated in the time loop).
  int failedPoint = -1;
  char message[320];  // set by update() on failure only
};

/// A material model (one file in solver/materials/, one line in registry.cpp).
class MaterialModel {
 public:
  virtual ~MaterialModel() = default;
  /// The scene's `type:` value ("j2", "tabulated", ...).
  virtual std::string type() const = 0;
  /// One sentence for docs and messages.
  virtual std::string summary() const = 0;
  /// The model's own scene keys, beyond the common E, nu, density, shear_correction, failure.
  virtual std::vector<MaterialKey> keys() const = 0;
  /// Per-thickness-point history beyond stress and equivalent plastic strain.
  virtual std::vector<StateField> history() const = 0;
  int historySize() const { return static_cast<int>(history().size()); }
  /// Throws shiprk::Error naming the first invalid parameter.
  virtual void validate(const Material& m) const = 0;
  /// Advances batch.count thickness points (history at batch.state + kHistorySlot). Returns
  /// false (batch.failedPoint, batch.message set) for non-finite input or a failed return;
  /// never throws, never allocates. The material was validated before the first call.
  virtual bool update(const Material& m, MaterialBatch& batch) const = 0;
  /// Uniaxial flow stress [Pa] at equivalent plastic strain r and rate ṙ (for tests, docs and
  /// messages; infinite for an elastic material).
  virtual double flowStress(const Material& m, double r, double rate) const = 0;
};

/// What a failure criterion sees of one thickness point.
struct FailurePoint {
  const double* stress = nullptr;       ///< σ11, σ22, σ12, σ13, σ23 [Pa]
  double plasticStrain = 0.0;           ///< r after the step
  double plasticStrainIncrement = 0.0;  ///< Δr of the step
  double thickness = 0.0;               ///< shell thickness t at the stress point [m]
  double length = 0.0;  ///< element length l_e: the stress point's local spacing [m]
  /// The criterion's parameters in the order of its keys() (failureParameterValues), resolved
  /// once per material so that the time loop looks up no names.
  const double* parameters = nullptr;
};

/// A failure criterion, selected by the material's `failure: {type: ...}` block.
class FailureCriterion {
 public:
  virtual ~FailureCriterion() = default;
  virtual std::string type() const = 0;
  virtual std::string summary() const = 0;
  virtual std::vector<MaterialKey> keys() const = 0;
  virtual std::vector<StateField> history() const = 0;
  int historySize() const { return static_cast<int>(history().size()); }
  virtual void validate(const Material& m) const = 0;
  /// After each stress update of a point (history: the criterion's own slots). Default: none.
  virtual void update(const Material&, const FailurePoint&, double* /*history*/) const {}
  /// Has the point failed? (A stress point erodes when all its thickness points have.)
  virtual bool failed(const Material& m, const FailurePoint& p, const double* history) const = 0;
  /// Marks a point failed (a stress point distorted beyond repair, erosion.hpp): afterwards
  /// failed() holds and r ≥ threshold(m).
  virtual void markFailed(const Material& m, const FailurePoint& p, double& plasticStrain,
                          double* history) const = 0;
  /// An equivalent plastic strain every failed point has reached: the post stage's damage
  /// threshold (Material::failureStrain is set to it by the parser).
  virtual double threshold(const Material& m) const = 0;
};

/// The registry: built-in models and criteria (solver/materials/registry.cpp) plus any added
/// at run time (tests). Lookups return nullptr for an unknown type.
const MaterialModel* findMaterialModel(const std::string& type);
const FailureCriterion* findFailureCriterion(const std::string& type);
std::vector<const MaterialModel*> materialModels();
std::vector<const FailureCriterion*> failureCriteria();
/// Adds a model or criterion (a test's); replaces none: an existing type is an error.
void registerMaterialModel(std::unique_ptr<MaterialModel> model);
void registerFailureCriterion(std::unique_ptr<FailureCriterion> criterion);

/// The model and criterion of a material; throws shiprk::Error naming an unknown type.
const MaterialModel& materialModelOf(const Material& m);
/// nullptr when the material cannot fail.
const FailureCriterion* failureCriterionOf(const Material& m);

/// Per-thickness-point state layout of a set of materials.
struct MaterialLayout {
  int stride = kHistorySlot;  ///< doubles per thickness point
  /// Slot of material i's failure history (kHistorySlot + its model's history size).
  std::vector<int> failureSlot;
};
/// Throws shiprk::Error for an unknown type.
MaterialLayout materialLayout(const std::vector<Material>& materials);

/// The values of criterion c's keys() for material m, in that order (a member's value, else
/// Material::failureParameters[key], else the key's default).
std::vector<double> failureParameterValues(const Material& m, const FailureCriterion& c);

/// Validates a material through its model and criterion; throws shiprk::Error.
void validateMaterialModel(const Material& m);

}  // namespace shiprk
