// Lumped row-sum mass (docs/solver.md): m_I = Σ_s N_I(s) ρ h w_s, J_I = Σ_s N_I(s) ρ h³/12 w_s.
#include "mass.hpp"

#include <cstdio>

#include "shiprk/error.hpp"

namespace shiprk {

LumpedMass lumpedMass(const ParticleModel& model, const StressPoints& points,
                      const ShapeFunctionTable& table) {
  const std::size_t n = model.numParticles();
  LumpedMass m;
  m.mass.assign(n, 0.0);
  m.inertia.assign(n, 0.0);
  // Serial on purpose: runs once, and the order of the sums is then fixed.
  for (std::size_t s = 0; s < points.size(); ++s) {
    const int c = points.component[s];
    const Material& mat = model.materials[model.components[c].material];
    for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
      const int I = table.particle[j];
      const int k = model.membership(I, c);
      const double h = k >= 0 ? model.memberThickness[k] : model.components[c].thickness;
      const double dm = table.N[j] * mat.density * h * points.weight[s];
      m.mass[I] += dm;
      m.inertia[I] += dm * h * h / 12.0;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!(m.mass[i] > 0.0)) {
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "solver: particle %zu at (%.6g, %.6g, %.6g) m has lumped mass %.6g kg "
                    "(row sum of the RK shape functions), expected > 0; it is outside every "
                    "support or its support is too lopsided: refine the mesh around it or "
                    "raise solver.support_factor",
                    i, model.x[i], model.y[i], model.z[i], m.mass[i]);
      throw Error(buf);
    }
    m.totalMass += m.mass[i];
  }
  return m;
}

void scaleRotationalInertia(LumpedMass& mass, double scale) {
  if (mass.inertiaScale != 1.0)
    for (auto& j : mass.inertia) j /= mass.inertiaScale;
  mass.inertiaScale = 1.0;
  if (scale == 1.0) return;
  mass.inertiaScale = scale;
  for (auto& j : mass.inertia) j *= scale;
}

}  // namespace shiprk
