// Structure-of-arrays state of the RKPM degenerated-continuum shell (docs/solver.md).
//
// Translational and rotational velocities are shared by all memberships of a particle (a
// junction particle moves as one point); fibers are per membership (one per component the
// particle belongs to). Velocities live at half steps (central difference,).
// Everything is in the global frame, SI units.
#pragma once

#include <vector>

#include "material_state.hpp"
#include "shiprk/model.hpp"

namespace shiprk {

struct ShellState {
  double time = 0.0;  ///< t^n [s]

  // --- per particle, 3 per particle ----------------------------------------------------------
  std::vector<double> x;  ///< generalised (not physical) position x_I at t^n [m]
  std::vector<double> v;  ///< generalised velocity v_I at t^{n-1/2} (t^{n+1/2} after a step) [m/s]
  std::vector<double> omega;  ///< angular velocity ω_I at the same half step [rad/s]

  // --- per membership, 3 per membership --------------------------------------------------------
  std::vector<double> fiber;      ///< current unit fiber y_I^c at t^n
  std::vector<double> fiberPrev;  ///< fiber at t^{n-1}: the strain rate uses the mid configuration

  // --- per (stress point, thickness point): index s * nz + g -----------------------------------
  /// Stress in the corotational frame of the stress point, equivalent plastic strain and the
  /// materials' histories (material_state.hpp).
  MaterialStates material;

  // --- per stress point: kHourglassResultants (hourglass.hpp) --------------------------------
  /// Hourglass resultants q_m,1, q_m,2 [N], q_w [N], q_b,1, q_b,2 [N·m] in the corotational frame.
  std::vector<double> hourglass;

  // --- per (stress point, thickness point): kStrainGradientResultants (strain_gradient.hpp) ---
  /// Stress-gradient resultants R_ξ, R_η [Pa·m³] in the corotational frame, only with the
  /// strain-gradient stabilisation (solver.stabilisation: strain_gradient); empty otherwise.
  std::vector<double> strainGradient;

  /// Sets the reference configuration: x = X, fibers = Y, zero velocities and stresses.
  void initialise(const ParticleModel& model, std::size_t numStressPoints, int thicknessPoints) {
    const std::size_t n = model.numParticles();
    x.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      x[3 * i] = model.x[i];
      x[3 * i + 1] = model.y[i];
      x[3 * i + 2] = model.z[i];
    }
    v.assign(3 * n, 0.0);
    omega.assign(3 * n, 0.0);
    fiber = model.fiber;
    fiberPrev = model.fiber;
    material.assign(numStressPoints * static_cast<std::size_t>(thicknessPoints),
                    materialLayout(model.materials).stride);
    hourglass.assign(5 * numStressPoints, 0.0);
    strainGradient.clear();  // sized by the first ShellForces::update that uses it
    time = 0.0;
  }
};

}  // namespace shiprk
