// The explicit time step and the loop that drives it (docs/solver.md, "The time loop").
//
// CentralDifference owns what one step needs besides the ShellState: the internal and external
// force vectors, the velocities of the previous half step, the constraint projection and the
// energy increments. The loop (runSteps) calls it once per step and then the hooks, in the
// order given, at one fixed point: after the step (positions at n, velocities at n + 1/2,
// energies at n). Output, checkpoints, progress and the energy watch are hooks (run_hooks.hpp);
// the model of this split is LAMMPS's Verlet::run (integrator, then fixes and output at fixed
// points of the step) and MFEM's ODESolver (Step(x, t, dt), monitors outside). Dynamic
// relaxation (dynamic_relaxation.cpp) uses the same configuration update and projection.
#pragma once

#include <cstddef>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include "analysis.hpp"

namespace shiprk {

/// The M-orthogonal projection of the generalised velocities onto the constraints after a
/// velocity update: the constrained physical velocities become the prescribed ones at time t
/// (the drive, exactly; no drift). Shared by the explicit step and dynamic relaxation.
class StepDistribution;

class VelocityProjection {
 public:
  /// `distribution`: a distributed step's (stepper below): the own particles are projected,
  /// the reactions' work summed across the ranks.
  explicit VelocityProjection(ShellModel& shell, StepDistribution* distribution = nullptr);
  bool active() const { return shell_.constraints->size() > 0; }
  /// v, ω ← P(v, ω) with the prescribed velocities at t (nothing without constraints).
  void project(ShellState& state, double t);
  /// The same, returning the reactions' work r·v̄ h with r = M (v − v_free)/h and v̄ the mean
  /// of the velocities before the update (vOld, wOld) and after the projection [J].
  double projectWithWork(ShellState& state, double t, const std::vector<double>& vOld,
                         const std::vector<double>& wOld);
  /// project(), keeping the free velocities for reactionWork (the explicit step sums that
  /// work with its other sums, in one pass).
  void projectKeepingFree(ShellState& state, double t);
  /// Particle i's term of projectWithWork's sum, after projectKeepingFree.
  double reactionWork(const ShellState& state, const std::vector<double>& vOld,
                      const std::vector<double>& wOld, std::size_t i) const;

 private:
  ShellModel& shell_;
  StepDistribution* dist_;
  std::size_t p0_ = 0, p1_ = 0;  ///< the particles projected here
  std::vector<double> prescribed_, vFree_, wFree_;
};

/// The stress update of a step threw: its message ("the stress update failed (...)"); the
/// loop hands it to the hooks' failed() (the energy watch reports the blow-up).
class StepFailed : public std::exception {
 public:
  explicit StepFailed(std::string what) : what_(std::move(what)) {}
  const char* what() const noexcept override { return what_.c_str(); }

 private:
  std::string what_;
};

/// Where a step's internal forces come from: by default ShellForces::update over every stress
/// point; a distributed run evaluates its own stress points and assembles the forces across the
/// ranks (parallel/distributed_forces.hpp). Ownership and exchange live behind this.
class InternalForces {
 public:
  virtual ~InternalForces() = default;
  /// As ShellForces::update: stresses from n to n+1, the internal force and moment at n+1 of
  /// every particle (3N each), the step's energy increments (all to the serial bits).
  virtual ShellEnergyIncrement update(ShellState& state, double dt, std::vector<double>& force,
                                      std::vector<double>& moment) = 0;
};

/// What a distributed step does differently (parallel/distributed_step.hpp): the particles a
/// rank advances (its own), the ghost exchange before the force evaluation, the loads, the
/// constraint projection and the sums over the particles across the ranks, all to the serial
/// bits. Without one the stepper advances every particle of the process.
class StepDistribution {
 public:
  virtual ~StepDistribution() = default;
  /// This rank's particles [particleBegin, particleEnd) and their memberships (fibers).
  virtual std::size_t particleBegin() const = 0;
  virtual std::size_t particleEnd() const = 0;
  virtual std::size_t memberBegin() const = 0;
  virtual std::size_t memberEnd() const = 0;
  /// The ghosts' positions, velocities and fibers from their owners. Collective.
  virtual void exchangeGhosts(ShellState& state) = 0;
  /// ExternalLoads::evaluate at t on the own particles' entries. Collective.
  virtual void evaluateLoads(double t, const ShellState& state, std::vector<double>& force,
                             std::vector<double>& moment) = 0;
  /// The W sums (1 or 4) of term(i, out) over all particles on the kinetic energy's chunk grid,
  /// term called for the own particles: sumOnEvenChunks's bits on every rank. Collective.
  virtual void sumParticles(int width, const std::function<void(std::size_t, double*)>& term,
                            double* out) = 0;
  /// VelocityProjection::project of the own particles' velocities at t. Collective.
  virtual void project(ShellState& state, double t) = 0;
  /// Every particle's state (x, v, ω, fibers) and every stress point's on every rank, and the
  /// stepper's previous velocities `vOld`, `wOld` (the output reads all). Collective.
  virtual void gatherState(ShellState& state, std::vector<double>& vOld,
                           std::vector<double>& wOld) = 0;
  /// A per-particle array (3 per particle) whose own entries are current here, whole on every
  /// rank (the external loads for a checkpoint). Collective.
  virtual void gatherParticles(std::vector<double>& a) = 0;
  /// Around each step (the per-rank timings count what happens between them).
  virtual void beginStep() = 0;
  virtual void endStep() = 0;
};

/// Central difference (Newmark β = 0, γ = ½; integrator.hpp) on a ShellModel with a constant
/// step: v, ω at half steps, x, fibers and stresses at full steps.
class CentralDifference {
 public:
  /// `forces`: where the internal forces come from (nullptr: shell.forces, all stress points);
  /// `distribution`: a distributed step's ownership and exchanges (nullptr: every particle
  /// here). Both must outlive the stepper.
  CentralDifference(ShellModel& shell, double dt, InternalForces* forces = nullptr,
                    StepDistribution* distribution = nullptr);
  double dt() const { return dt_; }

  /// A fresh start at t = 0: the scene's initial velocities (projected), the loads at 0 and the
  /// initial kinetic energy (e.initialKinetic, e.kinetic). Then the initial output, then
  /// halfStep().
  void start(ShellState& state, Energies& e);
  /// The first half step v^{1/2} = v^0 + Δt/2 M⁻¹ f^0 (projected at Δt/2).
  void halfStep(ShellState& state);
  /// One step n → n + 1: configuration and stresses (updateConfiguration), the loads at
  /// t^{n+1}, the external work of the loads over the step and of the reactions, the velocities
  /// to n + 3/2 with their projection, and the kinetic energy of the full-step velocities.
  /// Throws StepFailed if the stress update throws shiprk::Error.
  void step(ShellState& state, Energies& e);

  /// x ← x + Δt v, fibers turned by ω Δt, t ← t + Δt, then the stress update at the new
  /// configuration (internal forces and moments) and its energy increments. Dynamic relaxation
  /// calls this directly (it updates the velocities its own way).
  void updateConfiguration(ShellState& state, Energies& e);

  /// The full-step translational velocity (v^{n−1/2} + v^{n+1/2})/2 of the last step.
  const std::vector<double>& fullStepVelocity(const ShellState& state);

  /// Distributed steps: every particle's and stress point's state on every rank (before the
  /// output reads them; the previous velocities too, for fullStepVelocity). Collective; nothing
  /// without a distribution.
  void gatherState(ShellState& state);
  /// gatherState and the external force and moment (fext, mext): what a checkpoint holds, whole
  /// on every rank. Collective; nothing without a distribution.
  void gatherCheckpointState(ShellState& state);
  bool distributed() const { return dist_ != nullptr; }

  /// Frees the loop's work arrays (internal forces, old and full-step velocities, old loads)
  /// once the steps are done, before the results are written; fext, mext stay (a checkpoint).
  void releaseWorkArrays();

  VelocityProjection& projection() { return projection_; }
  const std::vector<double>& internalForce() const { return fint_; }
  const std::vector<double>& internalMoment() const { return mint_; }
  /// The external force and moment at the current full step (what a checkpoint holds).
  std::vector<double>& externalForce() { return fext_; }
  std::vector<double>& externalMoment() { return mext_; }

 private:
  /// v ← v + h M⁻¹(f_ext − f_int), ω likewise, then the projection at tNew; returns the
  /// reactions' work (0 without constraints). Keeps the old velocities in vOld_, wOld_.
  double stepVelocities(ShellState& state, double h, double tNew);
  /// The same without the reactions' work (step() sums it with the other energies).
  void kickAndProject(ShellState& state, double h, double tNew);
  /// The W sums over the particles on the kinetic energy's grid (across the ranks, if any).
  template <int W, class Term>
  void sumParticles(Term&& term, double* out);

  ShellModel& shell_;
  double dt_;
  InternalForces* forces_;
  StepDistribution* dist_;
  std::size_t p0_ = 0, p1_ = 0, k0_ = 0, k1_ = 0;  ///< the particles and memberships advanced here
  VelocityProjection projection_;
  std::vector<double> fint_, mint_, fext_, mext_, fextOld_, mextOld_;
  std::vector<double> vOld_, wOld_, vFull_;
  std::vector<double> loadWork_;  ///< per particle: the loads' work over the step
};

/// What a hook sees at its point of the loop.
struct StepView {
  long step = 0;    ///< the step just completed (0 before the first)
  long nsteps = 0;  ///< the run's last step
  double time = 0.0;
  double dt = 0.0;
  bool last = false;  ///< step == nsteps
  ShellState& state;
  Energies& energies;
  CentralDifference& stepper;
};

/// A hook at the fixed points of the explicit loop. endOfStep runs after every step, the hooks
/// in the order given to runSteps; returning false stops the loop after that step (the hooks
/// after it do not run). failed runs when a step's stress update threw.
class StepHook {
 public:
  virtual ~StepHook() = default;
  /// Once, at the initial state of a fresh run (step 0, before the first half step).
  virtual void setup(const StepView&) {}
  /// Once, when the loop begins (fresh or continued run), before its first step.
  virtual void begin(const StepView&) {}
  virtual bool endOfStep(const StepView& view) = 0;
  virtual void failed(const StepView&, const std::string&) {}
};

/// Steps first … nsteps, the hooks after each. Returns the last step done (nsteps, or the step
/// a hook stopped at). A StepFailed goes to every hook's failed(), then on as a RunError.
long runSteps(CentralDifference& stepper, ShellState& state, Energies& e, long first, long nsteps,
              const std::vector<StepHook*>& hooks);

}  // namespace shiprk
