// Quasi-static analysis by dynamic relaxation with kinetic damping (, seed §4.3–4.4).
//
// The load is ramped in solver.load_steps equal increments, λ = k / load_steps, of the loads
// evaluated at t_ref = end_time (0 if none is given; follower pressures follow the current
// surface at every iteration). Each increment is relaxed with the central-difference update of
// the dynamic run and kinetic damping (Cundall): whenever the kinetic energy passes a maximum
// all velocities are set to zero. An increment has converged when the residual force
// ‖f_ext − f_int − Gᵀλ‖ (moments divided by the nominal spacing, so both are forces) is below
// solver.residual_tolerance × ‖f_ext‖. One frame and one history sample per increment, with the
// load factor λ as their time.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "analysis.hpp"
#include "integrator.hpp"
#include "shiprk/error.hpp"
#include "stepper.hpp"

namespace shiprk {

void runDynamicRelaxation(ShellModel& shell, ShellState& state, double dt, RunOutput& output,
                          RunInfo& info) {
  const auto wall0 = std::chrono::steady_clock::now();
  const SolverControls& ctl = shell.scene.solver;
  const ParticleModel& model = shell.model;
  const std::size_t n = model.numParticles();
  const int loadSteps = std::max(1, ctl.loadSteps);
  const double tRef = std::max(0.0, ctl.endTime);
  const double tol = ctl.residualTolerance.value_or(1e-3);
  const double lref = model.nominalSpacing > 0.0 ? model.nominalSpacing : 1.0;
  // Generous: kinetic damping needs of the order of (ω_max/ω_1) steps per reset.
  const long maxIterations = 2000000;

  // The explicit stepper's configuration update (positions, fibers, stresses, energy
  // increments) and constraint projection; the velocities are updated here, from rest.
  CentralDifference stepper(shell, dt);
  const std::vector<double>& fint = stepper.internalForce();
  const std::vector<double>& mint = stepper.internalMoment();
  std::vector<double> fext, mext, net(3 * n), netm(3 * n);
  std::vector<double> acc(3 * n), alpha(3 * n), zero(3 * n, 0.0);
  EssentialConstraints& bc = *shell.constraints;
  Energies e;
  output.sample(0.0, state, zero, e, dt);
  output.frame(state, zero);

  // Residual accelerations of the current state and the relative residual.
  auto residual = [&](double lambda) {
    shell.loads->evaluate(tRef, state, fext, mext);
    double fn = 0.0, rn = 0.0;
    for (std::size_t i = 0; i < 3 * n; ++i) {
      fext[i] *= lambda;
      mext[i] *= lambda;
      net[i] = fext[i] - fint[i];
      netm[i] = mext[i] - mint[i];
      fn += fext[i] * fext[i] + mext[i] * mext[i] / (lref * lref);
    }
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) {
        acc[3 * i + d] = net[3 * i + d] / shell.mass.mass[i];
        alpha[3 * i + d] = netm[3 * i + d] / shell.mass.inertia[i];
      }
    // The M-orthogonal projection onto G a = 0 removes the reactions (docs/solver.md).
    if (bc.size() > 0) bc.project(acc, alpha);
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) {
        const double rf = shell.mass.mass[i] * acc[3 * i + d];
        const double rm = shell.mass.inertia[i] * alpha[3 * i + d] / lref;
        rn += rf * rf + rm * rm;
      }
    return fn > 0.0 ? std::sqrt(rn / fn) : std::sqrt(rn);
  };

  long iterations = 0;
  double wExt = 0.0;
  for (int k = 1; k <= loadSteps; ++k) {
    const double lambda = static_cast<double>(k) / loadSteps;
    double res = residual(lambda);
    double kePrev = 0.0;
    long it = 0, resets = 0;
    bool fromRest = true;
    while (res > tol) {
      if (++it > maxIterations)
        throw RunError("quasi-static: load step " + std::to_string(k) + " of " +
                       std::to_string(loadSteps) + " (load factor " + num(lambda) +
                       ") did not converge in " + std::to_string(maxIterations) +
                       " iterations; relative residual " + num(res) + " (tolerance " + num(tol) +
                       "): raise solver.load_steps or solver.residual_tolerance, or the load may "
                       "exceed the collapse load");
      // Central-difference update with the residual accelerations; v at half steps.
      // From rest the central difference starts with a half step; a full step from rest
      // amplifies a mode of ωΔt > √2 by |1 − (ωΔt)²| > 1 at every reset.
      advanceVelocities(state, fromRest ? 0.5 * dt : dt, acc, alpha);
      fromRest = false;
      stepper.projection().project(state, tRef);
      double ke = 0.0;
      for (std::size_t i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d) {
          const double v = state.v[3 * i + d], w = state.omega[3 * i + d];
          ke += 0.5 * (shell.mass.mass[i] * v * v + shell.mass.inertia[i] * w * w);
        }
      if (!std::isfinite(ke))
        throw RunError("quasi-static: the relaxation diverged (NaN/Inf) at load factor " +
                       num(lambda) + ", iteration " + std::to_string(it) +
                       "; lower solver.safety_factor");
      if (ke < kePrev) {
        // Kinetic energy peak passed: the configuration is near a minimum of the potential
        // along the current motion. Stop the motion and restart from rest.
        std::fill(state.v.begin(), state.v.end(), 0.0);
        std::fill(state.omega.begin(), state.omega.end(), 0.0);
        ke = 0.0;
        fromRest = true;
        ++resets;
      }
      kePrev = ke;
      for (std::size_t i = 0; i < 3 * n; ++i)
        wExt += dt * (fext[i] * state.v[i] + mext[i] * state.omega[i]);
      stepper.updateConfiguration(state, e);
      res = residual(lambda);
    }
    // Converged: start the next increment from rest.
    std::fill(state.v.begin(), state.v.end(), 0.0);
    std::fill(state.omega.begin(), state.omega.end(), 0.0);
    iterations += it;
    e.external = wExt;
    e.kinetic = 0.0;
    const double tSave = state.time;
    state.time = lambda;
    output.sample(lambda, state, zero, e, dt);
    output.frame(state, zero);
    state.time = tSave;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    output.progress("load step " + std::to_string(k) + "/" + std::to_string(loadSteps) +
                    "  factor " + num(lambda) + "  " + std::to_string(it) + " iterations (" +
                    std::to_string(resets) + " kinetic-damping resets)  residual " + num(res) +
                    "  elapsed " + num(wall) + " s");
  }
  info.steps = iterations;
  info.status = "complete";
  info.wallSeconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  output.close(info, e);
}

}  // namespace shiprk
