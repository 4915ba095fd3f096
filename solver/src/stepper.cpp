// Central difference on the shell model, the constraint projection and the loop with its hooks.
#include "stepper.hpp"

#include <algorithm>

#include "integrator.hpp"
#include "parallel/chunked_sum.hpp"
#include "shiprk/error.hpp"

namespace shiprk {

VelocityProjection::VelocityProjection(ShellModel& shell, StepDistribution* distribution)
    : shell_(shell), dist_(distribution) {
  p0_ = dist_ ? dist_->particleBegin() : 0;
  p1_ = dist_ ? dist_->particleEnd() : shell.model.numParticles();
}

void VelocityProjection::project(ShellState& state, double t) {
  if (!active()) return;
  if (dist_) return dist_->project(state, t);
  shell_.prescribedVelocities(t, prescribed_);
  shell_.constraints->project(state.v, state.omega, prescribed_);
}

double VelocityProjection::reactionWork(const ShellState& state, const std::vector<double>& vOld,
                                        const std::vector<double>& wOld, std::size_t i) const {
  if (!active()) return 0.0;
  const LumpedMass& mass = shell_.mass;
  double wr = 0.0;
  for (int d = 0; d < 3; ++d) {
    const std::size_t k = 3 * i + d;
    wr += mass.mass[i] * (state.v[k] - vFree_[k]) * 0.5 * (state.v[k] + vOld[k]) +
          mass.inertia[i] * (state.omega[k] - wFree_[k]) * 0.5 * (state.omega[k] + wOld[k]);
  }
  return wr;
}

double VelocityProjection::projectWithWork(ShellState& state, double t,
                                           const std::vector<double>& vOld,
                                           const std::vector<double>& wOld) {
  if (!active()) return 0.0;
  projectKeepingFree(state, t);
  double wr = 0.0;
  auto term = [&](std::size_t i, double* out) { out[0] = reactionWork(state, vOld, wOld, i); };
  if (dist_)
    dist_->sumParticles(1, term, &wr);
  else
    parallel::sumOnEvenChunks<1>(shell_.mass.mass.size(), term, &wr);
  return wr;
}

void VelocityProjection::projectKeepingFree(ShellState& state, double t) {
  if (!active()) return;
  // The free velocities of the particles projected here (vFree_ is 3N, its other entries unused).
  vFree_.resize(state.v.size());
  wFree_.resize(state.omega.size());
  std::copy(state.v.begin() + static_cast<std::ptrdiff_t>(3 * p0_),
            state.v.begin() + static_cast<std::ptrdiff_t>(3 * p1_),
            vFree_.begin() + static_cast<std::ptrdiff_t>(3 * p0_));
  std::copy(state.omega.begin() + static_cast<std::ptrdiff_t>(3 * p0_),
            state.omega.begin() + static_cast<std::ptrdiff_t>(3 * p1_),
            wFree_.begin() + static_cast<std::ptrdiff_t>(3 * p0_));
  project(state, t);
}

CentralDifference::CentralDifference(ShellModel& shell, double dt, InternalForces* forces,
                                     StepDistribution* distribution)
    : shell_(shell),
      dt_(dt),
      forces_(forces),
      dist_(distribution),
      projection_(shell, distribution) {
  const std::size_t n = shell.model.numParticles(), n3 = 3 * n;
  p0_ = dist_ ? dist_->particleBegin() : 0;
  p1_ = dist_ ? dist_->particleEnd() : n;
  k0_ = dist_ ? dist_->memberBegin() : 0;
  k1_ = dist_ ? dist_->memberEnd() : shell.forces->membershipParticle().size();
  fint_.assign(n3, 0.0);
  mint_.assign(n3, 0.0);
  vOld_.resize(n3);
  wOld_.resize(n3);
  vFull_.resize(n3);
  loadWork_.resize(n);
}

template <int W, class Term>
void CentralDifference::sumParticles(Term&& term, double* out) {
  if (dist_)
    dist_->sumParticles(W, term, out);
  else
    parallel::sumOnEvenChunks<W>(shell_.mass.mass.size(), term, out);
}

void CentralDifference::start(ShellState& state, Energies& e) {
  // Every rank holds the whole initial state: the start is the serial one, on all particles.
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
  const auto b = static_cast<std::ptrdiff_t>(3 * p0_), e = static_cast<std::ptrdiff_t>(3 * p1_);
  std::copy(state.v.begin() + b, state.v.begin() + e, vOld_.begin() + b);
  std::copy(state.omega.begin() + b, state.omega.begin() + e, wOld_.begin() + b);
  kickVelocities(shell_.mass, fext_, mext_, fint_, mint_, h, state, p0_, p1_);
  return projection_.projectWithWork(state, tNew, vOld_, wOld_);
}

void CentralDifference::kickAndProject(ShellState& state, double h, double tNew) {
  const auto b = static_cast<std::ptrdiff_t>(3 * p0_), e = static_cast<std::ptrdiff_t>(3 * p1_);
  std::copy(state.v.begin() + b, state.v.begin() + e, vOld_.begin() + b);
  std::copy(state.omega.begin() + b, state.omega.begin() + e, wOld_.begin() + b);
  kickVelocities(shell_.mass, fext_, mext_, fint_, mint_, h, state, p0_, p1_);
  projection_.projectKeepingFree(state, tNew);
}

void CentralDifference::updateConfiguration(ShellState& state, Energies& e) {
  advanceConfiguration(state, dt_, shell_.forces->membershipParticle(), p0_, p1_, k0_, k1_);
  if (dist_) dist_->exchangeGhosts(state);
  e.add(forces_ ? forces_->update(state, dt_, fint_, mint_)
                : shell_.forces->update(state, dt_, fint_, mint_));
}

void CentralDifference::step(ShellState& state, Energies& e) {
  if (dist_) dist_->beginStep();
  try {
    updateConfiguration(state, e);
  } catch (const Error& ex) {
    throw StepFailed(std::string("the stress update failed (") + ex.what() + ")");
  }
  const double t = state.time;
  fextOld_.swap(fext_);
  mextOld_.swap(mext_);
  if (dist_)
    dist_->evaluateLoads(t, state, fext_, mext_);
  else
    shell_.loads->evaluate(t, state, fext_, mext_);
    // The loads' work over the step, trapezoidal in the force with the half-step velocity, per
    // particle (before the velocities move on).
#pragma omp parallel for schedule(static)
  for (std::size_t i = p0_; i < p1_; ++i) {
    double w = 0.0;
    for (std::size_t k = 3 * i; k < 3 * i + 3; ++k)
      w += 0.5 * dt_ *
           ((fextOld_[k] + fext_[k]) * state.v[k] + (mextOld_[k] + mext_[k]) * state.omega[k]);
    loadWork_[i] = w;
  }
  kickAndProject(state, dt_, t + 0.5 * dt_);
  // The step's sums in one pass on the particles' chunk grid (one exchange across the ranks):
  // the loads' work, the reactions' work, the kinetic energy and its rotational part.
  double sums[4];
  sumParticles<4>(
      [&](std::size_t i, double* out) {
        out[0] = loadWork_[i];
        out[1] = projection_.reactionWork(state, vOld_, wOld_, i);
        kineticEnergyTerms(shell_.mass, vOld_, wOld_, state.v, state.omega, i, out + 2);
      },
      sums);
  e.external += sums[0];
  e.external += sums[1];
  e.kinetic = sums[2];
  e.rotationalKinetic = sums[3];
  if (dist_) dist_->endStep();
}

void CentralDifference::gatherState(ShellState& state) {
  if (dist_) dist_->gatherState(state, vOld_, wOld_);
}

void CentralDifference::gatherCheckpointState(ShellState& state) {
  if (!dist_) return;
  dist_->gatherState(state, vOld_, wOld_);
  dist_->gatherParticles(fext_);
  dist_->gatherParticles(mext_);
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
