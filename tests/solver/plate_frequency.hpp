// Fundamental frequency of a simply supported square plate, measured by free vibration: the
// plate starts with its first mode shape as velocity (w = sin πx/a sin πy/a), the constraint
// projection keeps the supports, and the period comes from the zero crossings of the physical
// centre deflection over about 2.6 periods of Kirchhoff's ω11 = 2π²/a² sqrt(D/(ρh)).
// Shared by the unit, integration-correction and validation tests.
#pragma once

#include <cmath>
#include <vector>

#include "analysis.hpp"
#include "integrator.hpp"
#include "time_step.hpp"

namespace shiprk::testing {

struct PlateFrequency {
  double measured = 0.0;   ///< ω11 from the zero crossings [rad/s]; 0 with fewer than 4
  double kirchhoff = 0.0;  ///< 2π²/a² sqrt(D/(ρh)) [rad/s]
  std::size_t crossings = 0;
};

/// The model is a square plate of side a with a "centre" particle set and one material; the
/// scene supplies its boundary conditions and solver controls.
inline PlateFrequency measurePlateFrequency(const Scene& scene, const ParticleModel& model,
                                            double a, double h) {
  const Material& mat = model.materials.at(0);
  ShellModel shell(scene, model);
  const StableStep st = estimateStableStep(*shell.forces, shell.mass, model, shell.points);
  shell.buildConstraints();
  const std::size_t n = model.numParticles();
  ShellState state;
  state.initialise(model, shell.points.size(), 3);
  for (std::size_t i = 0; i < n; ++i)
    state.v[3 * i + 2] = std::sin(M_PI * model.x[i] / a) * std::sin(M_PI * model.y[i] / a);
  shell.constraints->project(state.v, state.omega);
  const double nu = mat.poissonRatio;
  const double D = mat.youngsModulus * h * h * h / (12 * (1 - nu * nu));
  PlateFrequency out;
  out.kirchhoff = 2 * M_PI * M_PI / (a * a) * std::sqrt(D / (mat.density * h));
  const double dt = 0.9 * st.critical;
  const long steps = static_cast<long>(2.6 * 2 * M_PI / out.kirchhoff / dt);
  std::vector<double> fint(3 * n, 0.0), mint(3 * n, 0.0), zero(3 * n, 0.0), acc, alpha;
  const int c = model.particleSets.at("centre")[0];
  const auto& tab = shell.particleTable;
  std::vector<double> crossings;
  double wPrev = 0.0;
  for (long s = 0; s < steps; ++s) {
    accelerations(shell.mass, zero, zero, fint, mint, acc, alpha);
    advanceVelocities(state, s == 0 ? 0.5 * dt : dt, acc, alpha);
    shell.constraints->project(state.v, state.omega);
    advanceConfiguration(state, dt, shell.forces->membershipParticle());
    shell.forces->update(state, dt, fint, mint);
    double w = 0.0;
    for (int j = tab.offset[c]; j < tab.offset[c + 1]; ++j)
      w += tab.N[j] * (state.x[3 * tab.particle[j] + 2] - model.z[tab.particle[j]]);
    if (s > 0 && ((wPrev > 0.0) != (w > 0.0)))
      crossings.push_back(state.time - dt * w / (w - wPrev));
    wPrev = w;
  }
  out.crossings = crossings.size();
  if (crossings.size() >= 4)
    out.measured = M_PI * (crossings.size() - 1) / (crossings.back() - crossings.front());
  return out;
}

}  // namespace shiprk::testing
