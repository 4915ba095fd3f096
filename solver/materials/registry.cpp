// The registry of material models and failure criteria (shiprk/material_model.hpp).
//
// Adding a material model: its file in this folder defining
//   std::unique_ptr<MaterialModel> make<Name>Material();
// and one line X(<Name>) in SHIPRK_MATERIAL_MODELS below; a failure criterion likewise with
// make<Name>Failure() and SHIPRK_FAILURE_CRITERIA (docs/developer.md, "Adding a material").
#include <algorithm>
#include <mutex>

#include "shiprk/error.hpp"
#include "shiprk/material_model.hpp"

#define SHIPRK_MATERIAL_MODELS(X) \
  X(J2)                           \
  X(Tabulated)

#define SHIPRK_FAILURE_CRITERIA(X) \
  X(PlasticStrain)                 \
  X(Gl)                            \
  X(Rtcl)

namespace shiprk {

#define SHIPRK_DECLARE_MODEL(Name) std::unique_ptr<MaterialModel> make##Name##Material();
#define SHIPRK_DECLARE_FAILURE(Name) std::unique_ptr<FailureCriterion> make##Name##Failure();
SHIPRK_MATERIAL_MODELS(SHIPRK_DECLARE_MODEL)
SHIPRK_FAILURE_CRITERIA(SHIPRK_DECLARE_FAILURE)

namespace {

struct Registry {
  std::mutex mutex;
  std::vector<std::unique_ptr<MaterialModel>> models;
  std::vector<std::unique_ptr<FailureCriterion>> criteria;
  Registry() {
#define SHIPRK_ADD_MODEL(Name) models.push_back(make##Name##Material());
#define SHIPRK_ADD_FAILURE(Name) criteria.push_back(make##Name##Failure());
    SHIPRK_MATERIAL_MODELS(SHIPRK_ADD_MODEL)
    SHIPRK_FAILURE_CRITERIA(SHIPRK_ADD_FAILURE)
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

std::string typeList(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

// Entries are never removed, so the pointers handed out stay valid; the lock covers a
// registration racing a lookup (tests register before they parse).
const MaterialModel* findMaterialModel(const std::string& type) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& m : r.models)
    if (m->type() == type) return m.get();
  return nullptr;
}

const FailureCriterion* findFailureCriterion(const std::string& type) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& c : r.criteria)
    if (c->type() == type) return c.get();
  return nullptr;
}

std::vector<const MaterialModel*> materialModels() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<const MaterialModel*> v;
  for (const auto& m : r.models) v.push_back(m.get());
  return v;
}

std::vector<const FailureCriterion*> failureCriteria() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<const FailureCriterion*> v;
  for (const auto& c : r.criteria) v.push_back(c.get());
  return v;
}

void registerMaterialModel(std::unique_ptr<MaterialModel> model) {
  if (findMaterialModel(model->type()))
    throw Error("material model '" + model->type() + "' is already registered");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.models.push_back(std::move(model));
}

void registerFailureCriterion(std::unique_ptr<FailureCriterion> criterion) {
  if (findFailureCriterion(criterion->type()))
    throw Error("failure criterion '" + criterion->type() + "' is already registered");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.criteria.push_back(std::move(criterion));
}

const MaterialModel& materialModelOf(const Material& m) {
  if (const MaterialModel* model = findMaterialModel(m.type)) return *model;
  std::vector<std::string> names;
  for (const MaterialModel* model : materialModels()) names.push_back(model->type());
  throw Error("material '" + m.name + "': unknown material type '" + m.type +
              "', expected one of " + typeList(names));
}

const FailureCriterion* failureCriterionOf(const Material& m) {
  const std::string type = m.failureType();
  if (type.empty() || type == "none") return nullptr;
  if (const FailureCriterion* c = findFailureCriterion(type)) return c;
  std::vector<std::string> names;
  for (const FailureCriterion* c : failureCriteria()) names.push_back(c->type());
  throw Error("material '" + m.name + "': unknown failure type '" + type + "', expected one of " +
              typeList(names) + " (or none)");
}

MaterialLayout materialLayout(const std::vector<Material>& materials) {
  MaterialLayout l;
  for (const Material& m : materials) {
    const int h = kHistorySlot + materialModelOf(m).historySize();
    const FailureCriterion* c = failureCriterionOf(m);
    l.failureSlot.push_back(h);
    l.stride = std::max(l.stride, h + (c ? c->historySize() : 0));
  }
  return l;
}

std::vector<double> failureParameterValues(const Material& m, const FailureCriterion& c) {
  std::vector<double> v;
  for (const MaterialKey& k : c.keys())
    v.push_back(k.member ? m.*k.member : m.failureParameter(k.name, k.defaultValue));
  return v;
}

void validateMaterialModel(const Material& m) {
  materialModelOf(m).validate(m);
  if (const FailureCriterion* c = failureCriterionOf(m)) c->validate(m);
}

}  // namespace shiprk
