// Stable time step of the explicit shell (docs/solver.md): power iteration on M⁻¹K, the linearised
// internal-force operator at the reference state (translations and rotations), and the
// element-like bound Δ_min / c for the report.
#pragma once

#include <string>

#include "mass.hpp"
#include "shell_kinematics.hpp"

namespace shiprk {

struct StableStep {
  double omegaMax = 0.0;            ///< largest circular frequency of the full system [rad/s]
  double critical = 0.0;            ///< 2 / ω_max [s]: central difference is unstable above it
  double omegaTranslational = 0.0;  ///< largest frequency with rotations held [rad/s]
  double omegaRotational = 0.0;  ///< largest frequency with translations held (unscaled J) [rad/s]
  double elementBound = 0.0;  ///< min over stress points of Δ_s / c, c = sqrt(E/(ρ(1−ν²))) [s]
  double inertiaScale = 1.0;  ///< factor applied to the rotational inertia
  int iterations = 0;
  /// Where a block's power iteration converged to a negative eigenvalue (a stiffness that is
  /// not positive, so no stable step exists): that block ("translational", "rotational" or
  /// "full"), the Rayleigh quotient [1/s²] and the particle holding the largest share of the
  /// mode's kinetic norm. Empty / −1 when every block is positive.
  std::string indefiniteBlock;
  double indefiniteEigenvalue = 0.0;
  long indefiniteParticle = -1;
  /// Particle with the largest share (kinetic-energy norm) of the highest mode: where the step
  /// is limited. -1 when unknown.
  long limitingParticle = -1;
};

/// Estimates the stable step. If scaleRotationalInertia, sets mass.inertiaScale so that the
/// rotational frequency is 1/rotationalMargin of the reference frequency (never below 1) before
/// the final estimate. The reference is the translational ω_max, or referenceOmega where that
/// is higher: a run forced to a smaller step than the translational one needs (solver.time_step)
/// passes the frequency that step is stable for, so the inertia is scaled no more than that
/// step needs (the scaling is not free: docs/solver.md). Power iteration converges to ω_max
/// from below; `iterations` per estimate.
StableStep estimateStableStep(ShellForces& forces, LumpedMass& mass, const ParticleModel& model,
                              const StressPoints& points, bool scaleRotationalInertia,
                              int iterations = 40, double rotationalMargin = 1.0,
                              double referenceOmega = 0.0);

}  // namespace shiprk
