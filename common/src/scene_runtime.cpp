// The parts of a scene used while meshing and running: time curves, regions, built-in
// materials and the scene hash. The parser is in scene.cpp.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "shiprk/error.hpp"
#include "shiprk/scene.hpp"

namespace shiprk {

double ParamSet::number(const std::string& k) const {
  auto it = numbers.find(k);
  if (it != numbers.end()) return it->second;
  std::string what =
      type.empty() ? "missing required number" : "missing required number for a " + type + " entry";
  if (strings.count(k)) what = "expected a number, got the text '" + strings.at(k) + "'";
  if (vectors.count(k)) what = "expected a single number, got a list";
  throw Error(file, lineOf(k), k, what);
}

double TimeCurve::operator()(double t) const {
  if (kind == "constant") return 1.0;
  if (kind == "step") return t < t0 ? 0.0 : 1.0;
  if (kind == "ramp") {
    if (t < t0) return 0.0;
    if (!(rise > 0.0) || t >= t0 + rise) return 1.0;
    return (t - t0) / rise;
  }
  if (kind == "exponential") return t < t0 ? 0.0 : std::exp(-(t - t0) / tau);
  if (kind == "table") {
    if (times.empty()) return 0.0;
    // Held constant outside the table: a load that "ends" must say so with a final zero.
    if (t <= times.front()) return values.front();
    if (t >= times.back()) return values.back();
    const auto hi = std::upper_bound(times.begin(), times.end(), t) - times.begin();
    const auto lo = hi - 1;
    const double s = (t - times[lo]) / (times[hi] - times[lo]);
    return values[lo] + s * (values[hi] - values[lo]);
  }
  throw Error("time curve: unknown kind '" + kind + "'");
}

bool componentNameMatches(const std::string& pattern, const std::string& name) {
  if (!pattern.empty() && pattern.back() == '*')
    return name.compare(0, pattern.size() - 1, pattern, 0, pattern.size() - 1) == 0;
  if (name == pattern) return true;
  return name.size() > pattern.size() && name.compare(0, pattern.size(), pattern) == 0 &&
         name[pattern.size()] == '.';
}

namespace {

const std::vector<int>& findSet(const ParticleModel& model, const std::string& set) {
  auto it = model.particleSets.find(set);
  if (it == model.particleSets.end()) {
    std::string have;
    for (const auto& [name, ids] : model.particleSets) have += (have.empty() ? "" : ", ") + name;
    throw Error("", 0, "set",
                "the model has no particle set '" + set +
                    "', expected one of: " + (have.empty() ? std::string("(none)") : have));
  }
  return it->second;
}

bool inBox(const std::array<double, 6>& b, double x, double y, double z) {
  return x >= b[0] && x <= b[3] && y >= b[1] && y <= b[4] && z >= b[2] && z <= b[5];
}

// Component matches, once per component rather than once per particle.
std::vector<char> componentFlags(const Region& r, const ParticleModel& model) {
  std::vector<char> ok(model.components.size(), r.components.empty() ? 1 : 0);
  for (std::size_t c = 0; c < model.components.size(); ++c)
    for (const auto& p : r.components)
      if (componentNameMatches(p, model.components[c].name)) ok[c] = 1;
  return ok;
}

}  // namespace

bool Region::contains(const ParticleModel& model, std::size_t particle) const {
  if (!components.empty()) {
    bool any = false;
    for (int k = model.memberOffset[particle]; k < model.memberOffset[particle + 1] && !any; ++k)
      for (const auto& p : components)
        if (componentNameMatches(p, model.components[model.memberComponent[k]].name)) any = true;
    if (!any) return false;
  }
  if (!set.empty()) {
    const auto& ids = findSet(model, set);
    if (std::find(ids.begin(), ids.end(), static_cast<int>(particle)) == ids.end()) return false;
  }
  if (box && !inBox(*box, model.x[particle], model.y[particle], model.z[particle])) return false;
  return true;
}

bool Region::containsCell(const ParticleModel& model, std::size_t cell) const {
  if (!components.empty()) {
    const std::string& name = model.components[model.cellComponent[cell]].name;
    if (std::none_of(components.begin(), components.end(),
                     [&](const std::string& p) { return componentNameMatches(p, name); }))
      return false;
  }
  if (!set.empty()) {
    const auto& ids = findSet(model, set);
    for (int q = model.cellOffset[cell]; q < model.cellOffset[cell + 1]; ++q)
      if (std::find(ids.begin(), ids.end(), model.cellNodes[q]) == ids.end()) return false;
  }
  if (box) {
    Vec3 c;
    double a;
    Vec3 n;
    model.cellGeometry(cell, c, a, n);
    if (!inBox(*box, c[0], c[1], c[2])) return false;
  }
  return true;
}

std::vector<char> Region::particleMask(const ParticleModel& model) const {
  const std::size_t n = model.numParticles();
  std::vector<char> mask(n, 1);
  if (!components.empty()) {
    const auto ok = componentFlags(*this, model);
    for (std::size_t i = 0; i < n; ++i) {
      bool any = false;
      for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k)
        any = any || ok[model.memberComponent[k]];
      mask[i] = any;
    }
  }
  if (!set.empty()) {
    std::vector<char> inSet(n, 0);
    for (int i : findSet(model, set)) inSet[i] = 1;
    for (std::size_t i = 0; i < n; ++i) mask[i] = mask[i] && inSet[i];
  }
  if (box)
    for (std::size_t i = 0; i < n; ++i)
      mask[i] = mask[i] && inBox(*box, model.x[i], model.y[i], model.z[i]);
  if (nearest) {
    // Ties (a point midway between particles) go to the lower index: deterministic.
    std::size_t best = n;
    double bestD2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!mask[i]) continue;
      const double dx = model.x[i] - (*nearest)[0], dy = model.y[i] - (*nearest)[1],
                   dz = model.z[i] - (*nearest)[2];
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (best == n || d2 < bestD2) best = i, bestD2 = d2;
    }
    std::fill(mask.begin(), mask.end(), 0);
    if (best < n) mask[best] = 1;
  }
  return mask;
}

std::vector<char> Region::cellMask(const ParticleModel& model) const {
  const std::size_t m = model.numCells();
  std::vector<char> mask(m, 1);
  if (!components.empty()) {
    const auto ok = componentFlags(*this, model);
    for (std::size_t c = 0; c < m; ++c) mask[c] = ok[model.cellComponent[c]];
  }
  if (!set.empty()) {
    std::vector<char> inSet(model.numParticles(), 0);
    for (int i : findSet(model, set)) inSet[i] = 1;
    for (std::size_t c = 0; c < m; ++c)
      for (int q = model.cellOffset[c]; q < model.cellOffset[c + 1]; ++q)
        mask[c] = mask[c] && inSet[model.cellNodes[q]];
  }
  if (box)
    for (std::size_t c = 0; c < m; ++c) {
      if (!mask[c]) continue;
      Vec3 ctr, n;
      double a;
      model.cellGeometry(c, ctr, a, n);
      mask[c] = inBox(*box, ctr[0], ctr[1], ctr[2]);
    }
  return mask;
}

std::optional<Material> builtinMaterial(const std::string& name) {
  Material m;
  m.name = name;
  if (name == "normal_steel" || name == "low_alloy_steel") {
    // Seed Table 1 (Peng et al. 2019, after Zhu et al. 2004).
    m.youngsModulus = 210e9;
    m.poissonRatio = 0.3;
    m.density = 7800.0;
    m.cowperSymondsP = 5.0;
    if (name == "normal_steel") {
      m.yieldStress = 235e6;
      m.isotropicHardening = 250e6;
      m.cowperSymondsC = 40.4;
    } else {
      m.yieldStress = 390e6;
      m.isotropicHardening = 1305e6;
      // The seed's table is garbled for this steel ("6×10⁴", "50.8"); C = 3200 /s, p = 5 is
      // the high-tensile steel value of Jones, Structural Impact.
      m.cowperSymondsC = 3200.0;
    }
    return m;
  }
  if (name == "aluminium_6061_t6") {
    // Morino, Leech & Witmer (1971) panel, perfectly plastic, rate independent.
    m.youngsModulus = 72.39e9;
    m.poissonRatio = 0.33;
    m.density = 2672.0;
    m.yieldStress = 303.4e6;
    return m;
  }
  return std::nullopt;
}

std::string hashHex(const std::string& data) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : data) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace shiprk
