// Central difference on the shell model, the constraint projection and the loop with its hooks.
#include "stepper.hpp"

#include "integrator.hpp"
#include "shiprk/error.hpp"

namespace shiprk {

void VelocityProjection::project(ShellState& state, double t) {
  if (!active()) return;
  shell_.prescribedVelocities(t, prescribed_);
  shell_.constraints->project(state.v, state.omega, prescribed_);
}

double VelocityProjection::projectWithWork(ShellState& state, double t,
                                           const std::vector<double>& vOld,
                                           const std::vector<double>& wOld) {
  if (!active()) return 0.0;
  vFree_ = state.v;
  wFree_ = state.omega;
  project(state, t);
  const LumpedMass& mass = shell_.mass;
  const std::size_t n = mass.mass.size();
  double wr = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      const std::size_t k = 3 * i + d;
      wr += mass.mass[i] * (state.v[k] - vFree_[k]) * 0.5 * (state.v[k] + vOld[k]) +
            mass.inertia[i] * (state.omega[k] - wFree_[k]) * 0.5 * (state.omega[k] + wOld[k]);
    }
  return wr;
}

CentralDifference::CentralDifference(ShellModel& shell, double dt, InternalForces* forces)
    : shell_(shell), dt_(dt), forces_(forces), projection_(shell) {
  const std::size_t n3 = 3 * shell.model.numParticles();
  fint_.assign(n3, 0.0);
  mint_.assign(n3, 0.0);
  vOld_.resize(n3);
  wOld_.resize(n3);
  vFull_.resize(n3);
}

void CentralDifference::start(ShellState& state, Energies& e) {
  shell_.initialVelocities(state, 0.0);
  shell_.loads->evaluate(0.0, state, fext_, mext_);
  e.initialKinetic =
      kineticEnergy(shell_.mass, state.v, state.omega, state.v, state.omega, &e.rotationalKinetic);
  e.kinetic = e.initialKinetic;
}

void CentralDifference::halfStep(ShellState& state) { stepVelocities(state, 0.5 * dt_, 0.5 * dt_); }

double CentralDifference::stepVelocities(ShellState& state, double h, double tNew) {
  // Projecting the free update equals integrating the constrained accelerations (the
  // projection is linear), and also removes round-off drift.
  vOld_ = state.v;
  wOld_ = state.omega;
  kickVelocities(shell_.mass, fext_, mext_, fint_, mint_, h, state);
  return projection_.projectWithWork(state, tNew, vOld_, wOld_);
}

void CentralDifference::updateConfiguration(ShellState& state, Energies& e) {
  advanceConfiguration(state, dt_, shell_.forces->membershipParticle());
  e.add(forces_ ? forces_->update(state, dt_, fint_, mint_)
                : shell_.forces->update(state, dt_, fint_, mint_));
}

void CentralDifference::step(ShellState& state, Energies& e) {
  try {
    updateConfiguration(state, e);
  } catch (const Error& ex) {
    throw StepFailed(std::string("the stress update failed (") + ex.what() + ")");
  }
  const double t = state.time;
  fextOld_.swap(fext_);
  mextOld_.swap(mext_);
  shell_.loads->evaluate(t, state, fext_, mext_);
  // The loads' work over the step, trapezoidal in the force with the half-step velocity.
  const std::size_t n3 = state.v.size();
  double dw = 0.0;
  for (std::size_t i = 0; i < n3; ++i)
    dw += 0.5 * dt_ *
          ((fextOld_[i] + fext_[i]) * state.v[i] + (mextOld_[i] + mext_[i]) * state.omega[i]);
  e.external += dw;
  e.external += stepVelocities(state, dt_, t + 0.5 * dt_);
  e.kinetic = kineticEnergy(shell_.mass, vOld_, wOld_, state.v, state.omega, &e.rotationalKinetic);
}

const std::vector<double>& CentralDifference::fullStepVelocity(const ShellState& state) {
  const std::size_t n3 = state.v.size();
  for (std::size_t i = 0; i < n3; ++i) vFull_[i] = 0.5 * (vOld_[i] + state.v[i]);
  return vFull_;
}

void CentralDifference::releaseWorkArrays() {
  for (std::vector<double>* v : {&fint_, &mint_, &vOld_, &wOld_, &vFull_, &fextOld_, &mextOld_})
    std::vector<double>().swap(*v);
}

long runSteps(CentralDifference& stepper, ShellState& state, Energies& e, long first, long nsteps,
              const std::vector<StepHook*>& hooks) {
  {
    const StepView view{first - 1, nsteps, state.time, stepper.dt(), false, state, e, stepper};
    for (StepHook* h : hooks) h->begin(view);
  }
  for (long step = first; step <= nsteps; ++step) {
    StepView view{step, nsteps, state.time, stepper.dt(), step == nsteps, state, e, stepper};
    try {
      stepper.step(state, e);
    } catch (const StepFailed& f) {
      view.time = state.time;
      for (StepHook* h : hooks) h->failed(view, f.what());
      throw RunError(f.what());
    }
    view.time = state.time;
    for (StepHook* h : hooks)
      if (!h->endOfStep(view)) return step;
  }
  return nsteps;
}

}  // namespace shiprk
