// Lumped (row-sum) mass and rotational inertia of the RKPM shell (docs/solver.md).
#pragma once

#include <string>
#include <vector>

#include "shape_functions.hpp"
#include "shiprk/model.hpp"
#include "stress_points.hpp"

namespace shiprk {

struct LumpedMass {
  std::vector<double> mass;  ///< m_I = Σ_s N_I(s) ρ h w_s [kg], per particle
  /// J_I = inertiaScale × Σ_s N_I(s) ρ h³/12 w_s [kg m²] (= m_I h²/12 unscaled), per particle
  std::vector<double> inertia;
  double inertiaScale = 1.0;  ///< factor already applied to inertia (rotational inertia scaling)
  double totalMass = 0.0;     ///< Σ m_I [kg]
};

/// Row-sum mass from the stress-point shape functions; ρ and h are those of each stress
/// point's component (the particle's membership thickness). Throws shiprk::Error naming the
/// particle if a row sum is not positive (an RK function can be negative; a negative or zero
/// lumped mass would make the explicit update meaningless).
LumpedMass lumpedMass(const ParticleModel& model, const StressPoints& points,
                      const ShapeFunctionTable& table);

/// Sets the rotational inertia scaling of `mass` to `scale` (J = scale × the row sum): the
/// inertia is first unscaled if it was scaled before. The one place the scaling is applied
/// (the stable-step estimate only finds the factor: time_step.hpp).
void scaleRotationalInertia(LumpedMass& mass, double scale);

}  // namespace shiprk
