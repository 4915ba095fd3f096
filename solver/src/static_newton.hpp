// Implicit static analysis: Newton–Raphson on the tangent of the shell's incremental update,
// load control with automatic step cutting (static_newton.cpp, docs/solver.md "Implicit static
// analysis").
#pragma once

#include <Eigen/Core>
#include <vector>

#include "analysis.hpp"
#include "linear_static.hpp"

namespace shiprk {

/// Cayley vector c of the rotation vector θ: for the rotation R(θ) and every y,
/// R y − y = c × (R y + y) / 2, c = 2 tan(|θ|/2) θ/|θ|. Used as the fiber rate of one update over
/// a whole increment, so that a rigid rotation of any size below π strains nothing.
void cayleyVector(const double theta[3], double c[3]);

/// The rotation vector, with no component along `fiber`, that turns `fiber` (unit) to
/// R(theta) fiber.
void minimalRotation(const double fiber[3], const double theta[3], double out[3]);

/// out ← delta corrected by alpha·step: translations added, rotations composed,
/// R(out) = R(alpha·step_θ) R(delta_θ) per particle (rotation vectors, 6 per particle). The
/// corrections are spatial rotations, so the one a fiber does not feel is the rotation about
/// the fiber itself, whatever the rotation so far: the tangent's null direction is the current
/// fiber, where the drilling stiffness of the Newton matrix sits.
void composeIncrement(const Eigen::VectorXd& delta, const Eigen::VectorXd& step, double alpha,
                      Eigen::VectorXd& out);

/// The equilibrium of one load increment from a converged state: the residual
/// r(Δ) = λ f_ext(x) − f_int(x) of the trial state reached by one update of the force routine
/// over the increment Δ = (Δu, θ) (6 per particle: translations, rotation vector), and its
/// tangent K = −∂r/∂Δ by probing. Allocation-free after construction (the sparse assembly
/// aside).
class IncrementResidual {
 public:
  IncrementResidual(ShellModel& shell, double loadTime);

  /// Rotation vectors of a trial are limited to this [rad] (the Cayley vector grows without bound
  /// at π); evaluate() refuses larger ones.
  static constexpr double kMaxRotation = 2.5;

  /// trial ← base advanced by delta (6N). r ← λ f_ext − f_int (6N), fUnit ← f_ext (6N, the unit
  /// load in the trial configuration). False where the trial is out of reach (a rotation above
  /// kMaxRotation, a material update that fails, a non-finite force): the caller cuts the step.
  bool evaluate(const ShellState& base, const Eigen::VectorXd& delta, double lambda,
                ShellState& trial, Eigen::VectorXd& r, Eigen::VectorXd* fUnit = nullptr,
                ShellEnergyIncrement* energy = nullptr);

  /// K = −∂r/∂Δ at delta (rotations: spatial corrections, composeIncrement) by forward differences
  /// of evaluate() (6 × colours evaluations), with every coupled entry kept (a fixed pattern). r0
  /// is evaluate()'s r at delta. False as above.
  bool tangent(const ShellState& base, const Eigen::VectorXd& delta, double lambda,
               const Eigen::VectorXd& r0, Eigen::SparseMatrix<double>& K);

  int numColours() const { return colouring_.numColours; }
  /// ‖r‖ with the moments divided by the nominal spacing (both are then forces) [N].
  double norm(const Eigen::VectorXd& r) const;

 private:
  ShellModel& shell_;
  double loadTime_;
  double lengthScale_;
  ParticleColouring colouring_;
  /// Per particle: does its rotation drop the drilling part (one component, no rotation row)?
  std::vector<char> dropsDrilling_;
  ShellState probe_;
  std::vector<double> f_, m_, fe_, me_;
  Eigen::VectorXd rProbe_, deltaProbe_, probeStep_;
};

/// analysis "static" (docs/solver.md).
void runStaticNewton(ShellModel& shell, ShellState& state, double dt, RunOutput& output,
                     RunInfo& info);

}  // namespace shiprk
