// Stable time step of the explicit shell (docs/solver.md): Lanczos on M⁻¹K, the linearised
// internal-force operator at the reference state (translations and rotations), with the residual
// bound of its largest Ritz value, and the element-like bound Δ_min / c for the report.
#pragma once

#include <string>

#include "mass.hpp"
#include "shell_kinematics.hpp"
#include "shiprk/scene.hpp"

namespace shiprk {

/// Lanczos stops when the residual bound of its largest Ritz value θ is below this fraction of
/// θ: the estimate of λ_max = ω_max² is then within 1% above the Rayleigh quotient θ ≤ λ_max.
constexpr double kStableStepTolerance = 0.01;
/// The translational and rotational estimates stop at this multiple of the tolerance: 2 % in
/// ω², 1 % in ω. They do not set the step; the rotational one sets the inertia scaling.
constexpr double kBlockToleranceFactor = 2.0;
/// A smallest Ritz value below −kIndefiniteFraction × the largest marks a block as not positive
/// (rounding leaves the null space, rigid modes and drilling rotations, near 1e-13 of it).
constexpr double kIndefiniteFraction = 1e-6;

struct StableStep {
  /// Largest circular frequency of the full system [rad/s]: the square root of the Lanczos
  /// bound θ + ‖B y − θ y‖, an upper bound of it (docs/solver.md for the argument).
  double omegaMax = 0.0;
  double critical = 0.0;  ///< 2 / ω_max [s]: central difference is unstable above it
  /// Largest frequency with rotations held [rad/s]: an upper bound within kBlockToleranceFactor
  /// × the tolerance (in ω²). A looser bound than ω_max's, so it may print above ω_max although
  /// the block's frequency never exceeds the full system's.
  double omegaTranslational = 0.0;
  /// Largest frequency with translations held (unscaled J) [rad/s]: a bound as ω_t.
  double omegaRotational = 0.0;
  double elementBound = 0.0;  ///< min over stress points of Δ_s / c, c = sqrt(E/(ρ(1−ν²))) [s]
  double inertiaScale = 1.0;  ///< factor applied to the rotational inertia
  double omegaMaxRitz = 0.0;  ///< sqrt of the largest Ritz value: a lower bound of ω_max [rad/s]
  int iterations = 0;         ///< Lanczos steps of the full estimate
  int products = 0;           ///< products with K over the three estimates
  /// Where a block's Lanczos found a negative Ritz value (a stiffness that is not positive, so
  /// no stable step exists: that block's ω and ω_max are then 0): that block ("translational",
  /// "rotational" or "full"), the Ritz value [1/s²] and the particle holding the largest share
  /// of its Ritz vector's kinetic norm. Empty / −1 when every block is positive.
  std::string indefiniteBlock;
  double indefiniteEigenvalue = 0.0;
  long indefiniteParticle = -1;
  /// Particle with the largest share (kinetic-energy norm) of the highest mode: where the step
  /// is limited. -1 when unknown.
  long limitingParticle = -1;
};

/// How the stable step is estimated: the rotational inertia scaling asked for, and the Lanczos
/// limits. Plain data: the estimate reads it and changes nothing else.
struct StableStepPolicy {
  /// Find the factor for the rotational inertia so that the rotational frequency is
  /// 1/rotationalMargin of the reference frequency (never below 1). The reference is the
  /// translational ω_max, or referenceOmega where that is higher: a run forced to a smaller
  /// step than the translational one needs (solver.time_step) passes the frequency that step is
  /// stable for, so the inertia is scaled no more than that step needs (the scaling is not
  /// free: docs/solver.md).
  bool scaleRotationalInertia = false;
  double rotationalMargin = 1.0;
  double referenceOmega = 0.0;  ///< [rad/s]
  /// Each of the three estimates (translational, rotational, full) runs Lanczos until its
  /// residual bound is within `tolerance` of its Ritz value (the two blocks within
  /// kBlockToleranceFactor × tolerance), at most `iterations` steps (each a product with K and a
  /// stored basis vector of 4 bytes per dof of the block).
  int iterations = 40;
  double tolerance = kStableStepTolerance;
};

/// The policy of a run's controls: scaling as solver.rotational_inertia_scaling asks (always for
/// quasi-static runs, whose fictitious dynamics it does not change), its margin, and the
/// reference frequency 2 × safety_factor / time_step of a forced step (dynamic runs).
StableStepPolicy stableStepPolicy(const SolverControls& controls, bool quasiStatic);

/// Estimates the stable step of the mass as the policy scales it, without changing the mass:
/// StableStep::inertiaScale is the factor found (1 without scaling), which the caller applies
/// with scaleRotationalInertia (mass.hpp) before it uses the mass. The mass may already be
/// scaled (mass.inertiaScale ≠ 1): the estimate starts from its unscaled inertia.
StableStep estimateStableStep(ShellForces& forces, const LumpedMass& mass,
                              const ParticleModel& model, const StressPoints& points,
                              const StableStepPolicy& policy = {});

/// A guaranteed upper bound of ω_max² = λ_max(M⁻¹K) without Lanczos' start-vector assumption:
/// Gershgorin's theorem on B = M^{-1/2} K M^{-1/2}, λ_max ≤ max_i Σ_j |K_ij| / √(m_i m_j) (m the
/// lumped mass or the current, scaled, rotational inertia of each dof). The rows of K come from
/// products with the linear operator on probe vectors, one per colour of the distance-2
/// colouring of the particles (colourCoupledParticles) and unknown direction: 6 × colours
/// products, against the ~20 of the Lanczos estimate, and a bound that is typically well above
/// λ_max (the row sums add the couplings' magnitudes). A check of the Lanczos estimate
/// (ω_max ≤ omegaMax), or a conservative fallback: critical = 2 / omegaMax ≤ the true limit.
/// The sums run row by row in a fixed order: 1 and 2 threads give the same bits.
struct GershgorinBound {
  double omegaMax = 0.0;       ///< √(largest row sum) [rad/s], ≥ the true ω_max
  double critical = 0.0;       ///< 2 / omegaMax [s]
  int products = 0;            ///< products with K (6 × colours)
  long limitingParticle = -1;  ///< the particle of the largest row
};
GershgorinBound gershgorinStableStep(ShellForces& forces, const LumpedMass& mass,
                                     const ShapeFunctionTable& stressTable);

}  // namespace shiprk
