// Implicit static analysis (analysis "static", docs/solver.md "Implicit static analysis").
//
// Equilibrium of a load increment from the last converged state B at the load factor λ:
//   r(Δ) − Gᵀμ = 0,   G Δ = 0,   r(Δ) = λ f_ext(x) − f_int(x),
// where the internal force of the trial increment Δ = (Δu, θ) is ONE update of the dynamic run's
// own force routine over the whole increment: x = x_B + Δu, the fibers turned by the rotation
// vector θ, the strain increment in the mid configuration, the material's return map from its
// converged state (the backward-Euler incremental problem of implicit FE codes), with the same
// stress points, stabilisation and integration correction as the explicit run. The update's
// fiber rate is the Cayley vector of θ, so a rigid rotation of any size below π strains nothing.
// G are the scene's constraint rows (the dynamic run's), imposed by Lagrange multipliers μ.
//
// The tangent K = −∂r/∂Δ is assembled by probing that same update: forward differences, one
// evaluation per colour of the distance-2 colouring and unknown direction. It is the consistent
// tangent of the discrete residual — the return map's algorithmic tangent, the geometric
// stiffness of the current stresses, the follower loads' stiffness — to the accuracy of the
// difference, and needs no second hand-written linearisation to keep in step with the force
// routine. Newton steps solve the saddle-point system with sparse LU; a backtracking line search
// on the residual norm guards them, and an increment that does not converge is cut.
#include "static_newton.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "arc_length.hpp"
#include "integrator.hpp"
#include "newton_system.hpp"
#include "shiprk/error.hpp"

namespace shiprk {

void cayleyVector(const double theta[3], double c[3]) {
  const double t = std::sqrt(theta[0] * theta[0] + theta[1] * theta[1] + theta[2] * theta[2]);
  // 2 tan(t/2)/t = 1 + t²/12 + t⁴/120 + …: the series below 1e-4 rad, exact to round-off there.
  const double s = t > 1e-4 ? 2.0 * std::tan(0.5 * t) / t : 1.0 + t * t / 12.0;
  for (int d = 0; d < 3; ++d) c[d] = s * theta[d];
}

namespace {
/// A particle on one component only (one fiber): its drilling rotation moves nothing.
bool oneComponent(const ParticleModel& m, std::size_t i) {
  return m.memberOffset[i + 1] - m.memberOffset[i] == 1;
}
}  // namespace

void minimalRotation(const double fiber[3], const double theta[3], double out[3]) {
  double y[3] = {fiber[0], fiber[1], fiber[2]};
  rotateFiber(theta, y);
  const double ax[3] = {fiber[1] * y[2] - fiber[2] * y[1], fiber[2] * y[0] - fiber[0] * y[2],
                        fiber[0] * y[1] - fiber[1] * y[0]};
  const double sn = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
  const double cs = fiber[0] * y[0] + fiber[1] * y[1] + fiber[2] * y[2];
  // angle · axis/|axis|; below 1e-150 the limit angle/sin → 1.
  const double f = sn > 1e-150 ? std::atan2(sn, cs) / sn : 1.0;
  for (int d = 0; d < 3; ++d) out[d] = f * ax[d];
}

void composeIncrement(const Eigen::VectorXd& delta, const Eigen::VectorXd& step, double alpha,
                      Eigen::VectorXd& out) {
  const Eigen::Index n = delta.size() / 6;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) out[6 * i + d] = delta[6 * i + d] + alpha * step[6 * i + d];
    // Quaternions of the correction and of the increment so far; their product back to a
    // rotation vector (angle in [0, π]).
    auto quat = [](const double* th, double a, double q[4]) {
      const double t = a * std::sqrt(th[0] * th[0] + th[1] * th[1] + th[2] * th[2]);
      const double s = t > 0.0 ? std::sin(0.5 * t) / t * a : 0.5 * a;
      q[0] = std::cos(0.5 * t);
      for (int d = 0; d < 3; ++d) q[1 + d] = s * th[d];
    };
    double p[4], q[4];
    quat(&step[6 * i + 3], alpha, p);
    quat(&delta[6 * i + 3], 1.0, q);
    double r[4] = {p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3],
                   p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2],
                   p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1],
                   p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0]};
    if (r[0] < 0.0)
      for (double& c : r) c = -c;
    const double v = std::sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
    const double t = 2.0 * std::atan2(v, r[0]);
    const double f = v > 0.0 ? t / v : 2.0;
    for (int d = 0; d < 3; ++d) out[6 * i + 3 + d] = f * r[1 + d];
  }
}

IncrementResidual::IncrementResidual(ShellModel& shell, double loadTime)
    : shell_(shell),
      loadTime_(loadTime),
      lengthScale_(shell.model.nominalSpacing > 0.0 ? shell.model.nominalSpacing : 1.0),
      colouring_(colourCoupledParticles(shell.coupling(), shell.model.numParticles())) {
  const std::size_t n = shell.model.numParticles();
  // Every one-component particle's update sees its rotation without the drilling part
  // (minimalRotation in evaluate), as the tangent (P K P) and the residual (projectDrilling) do.
  // The increment itself keeps the drilling parts: the constraint rows hold whole rotation
  // vectors, as in linear_static and the dynamic runs, and where a row on rotations reaches a
  // stencil the solve meets part of it with drilling rotations. Dropping them after each
  // Newton step (as this code did) undid that part at every iteration (the §4.4 hemisphere's
  // increments stalled); where the update saw them instead (the stencil particles kept their
  // whole rotation), the tangent did not, and §4.4's first increment stalled at a residual
  // 3–8 × the load at any load. Rows on the rotations without their drilling parts (G P, or
  // projected on the constrained particle's fiber) were tried: they lock curved shells at
  // symmetry planes (the obstacle course's hemisphere 0.04 of the reference, the pinched
  // cylinder 0.58).
  dropsDrilling_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) dropsDrilling_[i] = oneComponent(shell.model, i);
  f_.assign(3 * n, 0.0);
  m_.assign(3 * n, 0.0);
  fe_.assign(3 * n, 0.0);
  me_.assign(3 * n, 0.0);
  rProbe_.resize(6 * n);
  deltaProbe_.resize(6 * n);
  probeStep_.resize(6 * n);
}

double IncrementResidual::norm(const Eigen::VectorXd& r) const {
  double s = 0.0;
  const Eigen::Index n = r.size() / 6;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      const double f = r[6 * i + d], m = r[6 * i + 3 + d] / lengthScale_;
      s += f * f + m * m;
    }
  return std::sqrt(s);
}

bool IncrementResidual::evaluate(const ShellState& base, const Eigen::VectorXd& delta,
                                 double lambda, ShellState& trial, Eigen::VectorXd& r,
                                 Eigen::VectorXd* fUnit, ShellEnergyIncrement* energy) {
  const std::size_t n = shell_.model.numParticles();
  const std::vector<int>& memberParticle = shell_.forces->membershipParticle();
  for (std::size_t i = 0; i < n; ++i) {
    const double* th = &delta[6 * i + 3];
    if (!(th[0] * th[0] + th[1] * th[1] + th[2] * th[2] <= kMaxRotation * kMaxRotation))
      return false;
    // A particle on one component: the rotation that carries its fiber to the new one without
    // turning about it (the drilling part of θ moves nothing, so the update must not see it:
    // the bending hourglass rate takes the spin's in-plane components, and a drilling part
    // composed into θ tilts them). A junction particle's rotation is fully 3D.
    double eff[3] = {th[0], th[1], th[2]};
    const int k0 = shell_.model.memberOffset[i];
    if (dropsDrilling_[i]) minimalRotation(&base.fiber[3 * k0], th, eff);
    double c[3];
    cayleyVector(eff, c);
    for (int d = 0; d < 3; ++d) {
      trial.x[3 * i + d] = base.x[3 * i + d] + delta[6 * i + d];
      trial.v[3 * i + d] = 0.0;
      trial.omega[3 * i + d] = c[d];
    }
  }
  for (std::size_t k = 0; k < memberParticle.size(); ++k) {
    const double* th = &delta[6 * memberParticle[k] + 3];
    double y[3] = {base.fiber[3 * k], base.fiber[3 * k + 1], base.fiber[3 * k + 2]};
    rotateFiber(th, y);
    for (int d = 0; d < 3; ++d) {
      trial.fiberPrev[3 * k + d] = base.fiber[3 * k + d];
      trial.fiber[3 * k + d] = y[d];
    }
  }
  trial.material.data() = base.material.data();
  trial.hourglass = base.hourglass;
  trial.time = base.time;
  // The loads see the trial configuration at rest (a static analysis has no velocities).
  shell_.loads->evaluate(loadTime_, trial, fe_, me_);
  for (std::size_t i = 0; i < 3 * n; ++i) trial.v[i] = delta[6 * (i / 3) + i % 3];
  ShellEnergyIncrement de;
  try {
    de = shell_.forces->update(trial, 1.0, f_, m_);
  } catch (const RunError&) {
    return false;  // a material update that fails on a trial is a step too large
  }
  std::fill(trial.v.begin(), trial.v.end(), 0.0);
  std::fill(trial.omega.begin(), trial.omega.end(), 0.0);
  if (energy) *energy = de;
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      r[6 * i + d] = lambda * fe_[3 * i + d] - f_[3 * i + d];
      r[6 * i + 3 + d] = lambda * me_[3 * i + d] - m_[3 * i + d];
      if (fUnit) {
        (*fUnit)[6 * i + d] = fe_[3 * i + d];
        (*fUnit)[6 * i + 3 + d] = me_[3 * i + d];
      }
    }
  return r.allFinite();
}

bool IncrementResidual::tangent(const ShellState& base, const Eigen::VectorXd& delta, double lambda,
                                const Eigen::VectorXd& r0, Eigen::SparseMatrix<double>& K) {
  if (probe_.x.empty()) probe_ = base;
  // Forward-difference steps: 1e-8 of the spacing and 1e-8 rad. Round-off then costs about
  // 1e-8 of the force scale per unit step; the truncation error is the step over the length
  // of the nonlinearity (below 1e-3 of the bending stiffness of the thinnest shells tested).
  const double hu = 1e-8 * lengthScale_, ht = 1e-8;
  bool ok = true;
  K = assembleByProbing(
      colouring_, shell_.model.numParticles(),
      [&](const std::vector<double>& du, const std::vector<double>& dth, std::vector<double>& f,
          std::vector<double>& m) {
        const bool rotation =
            std::any_of(dth.begin(), dth.end(), [](double v) { return v != 0.0; });
        const double h = rotation ? ht : hu;
        const std::size_t n = du.size() / 3;
        for (std::size_t i = 0; i < n; ++i)
          for (int d = 0; d < 3; ++d) {
            probeStep_[6 * i + d] = du[3 * i + d];
            probeStep_[6 * i + 3 + d] = dth[3 * i + d];
          }
        composeIncrement(delta, probeStep_, h, deltaProbe_);
        if (!evaluate(base, deltaProbe_, lambda, probe_, rProbe_)) {
          ok = false;
          std::fill(f.begin(), f.end(), 0.0);
          std::fill(m.begin(), m.end(), 0.0);
          return;
        }
        for (std::size_t i = 0; i < n; ++i)
          for (int d = 0; d < 3; ++d) {
            f[3 * i + d] = (r0[6 * i + d] - rProbe_[6 * i + d]) / h;
            m[3 * i + d] = (r0[6 * i + 3 + d] - rProbe_[6 * i + 3 + d]) / h;
          }
      },
      true);
  return ok;
}

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// The outcome of the Newton iterations of one increment.
struct IncrementResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;     ///< relative, at the end
  double energyNorm = 0.0;   ///< |δ·r| of the last iteration over that of the first
  std::string why;           ///< why it did not converge
  bool keptTangent = false;  ///< some iteration used a tangent of an earlier point
  bool byEnergy = false;     ///< converged on the energy norm, the residual above its tolerance
};

}  // namespace

void runStaticNewton(ShellModel& shell, ShellState& state, double dt, RunOutput& output,
                     RunInfo& info) {
  const auto wall0 = Clock::now();
  const SolverControls& ctl = shell.scene.solver;
  const ParticleModel& model = shell.model;
  const std::size_t n = model.numParticles(), nd = 6 * n;
  const double tRef = std::max(0.0, ctl.endTime);
  const int loadSteps = std::max(1, ctl.loadSteps);
  const double tol = ctl.residualTolerance.value_or(1e-6);
  const int maxIterations = ctl.maxNewtonIterations;
  const bool alwaysFresh = ctl.tangentUpdate == "every_iteration";
  // line_search auto: start each increment with the mode that converged the last one (full
  // steps at first) and retry a failed increment with the other before cutting it.
  const bool autoSearch = ctl.lineSearch == "auto";
  bool energySearch = ctl.lineSearch == "energy";
  const double energyTol = ctl.energyTolerance;
  const bool trace = std::getenv("SHIPRK_NEWTON_TRACE") != nullptr;
  for (std::size_t i = 0; i < n; ++i)
    if (!shell.prescribedSpec.empty() && shell.prescribedSpec[i] >= 0)
      throw Error(shell.scene.path, 0, "boundary",
                  "a static analysis takes no prescribed velocities (particle " +
                      std::to_string(i) +
                      "); hold the particles with fix/clamped/symmetry and load them with loads, "
                      "or use analysis: quasi_static");
  if (shell.loads->dampingRate() > 0.0)
    throw Error(shell.scene.path, 0, "loads",
                "a static analysis takes no velocity-dependent load (the fluid radiation term of "
                "underwater_shock): use analysis: dynamic");
  constexpr std::size_t kMaxParticles = 50000;  // as linear_static: the sparse LU's fill-in
  if (n > kMaxParticles)
    throw Error(shell.scene.path, 0, "solver.analysis",
                "static solves with a direct sparse LU, at most " + std::to_string(kMaxParticles) +
                    " particles; the model has " + std::to_string(n) +
                    ": raise resolution.spacing or use analysis: quasi_static");
  if (ctl.continuation == "arc_length") {
    runArcLength(shell, state, dt, output, info);
    return;
  }

  std::vector<double> zero(3 * n, 0.0);
  Energies e;
  output.sample(0.0, state, zero, e, dt);
  output.frame(state, zero);

  IncrementResidual residual(shell, tRef);
  NewtonSystem system(shell, ctl.linearSolver);
  const std::size_t rows = system.rows();
  ShellState trial = state, best = state;
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(nd), deltaPrev = Eigen::VectorXd::Zero(nd);
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(rows), muConverged = Eigen::VectorXd::Zero(rows);
  Eigen::VectorXd deltaTry(nd), r(nd), rTry(nd), fUnit(nd), fUnitConverged(nd), rhs(nd + rows);
  Eigen::SparseMatrix<double> K;
  {
    Eigen::VectorXd tmp(nd);
    residual.evaluate(state, delta, 0.0, trial, tmp, &fUnitConverged);
  }
  const double loadNorm = residual.norm(fUnitConverged);
  if (!(loadNorm > 0.0))
    throw Error(shell.scene.path, 0, "loads",
                "a static analysis needs a load: the scene's loads are zero at t = end_time");

  // Newton iterations of one increment to the load factor lambda from `state`; delta and mu
  // come in as the predictor and leave as the solution (trial holds its state).
  long totalIterations = 0, tangents = 0;
  double tTangent = 0.0, tSolve = 0.0, tResidual = 0.0;
  auto relative = [&](const Eigen::VectorXd& rr, double lambda) {
    return residual.norm(rr) / (std::abs(lambda) * loadNorm);
  };
  // The factorised tangent is kept across the iterations of an increment while the residual falls
  // at least fourfold per iteration (tangent_update: when_slow); a slower fall, or every
  // iteration with `fresh` (every_iteration, or the retry of an increment that failed with a
  // kept tangent), assembles a new one.
  bool haveTangent = false, refresh = true;
  auto newton = [&](double lambda, bool fresh) {
    IncrementResult res;
    // Each increment starts from a new tangent: one kept from the last increment met the
    // predictor badly (the elastic §4.4 hemisphere: line searches of 0.05 and a cut, where a new
    // tangent converged in 6 iterations).
    refresh = true;
    auto t0 = Clock::now();
    if (!residual.evaluate(state, delta, lambda, trial, r)) {
      res.why = "the predictor is out of reach";
      return res;
    }
    tResidual += secondsSince(t0);
    Eigen::VectorXd rt = r - system.reaction(mu);
    system.projectDrilling(trial, rt);
    double rn = relative(rt, lambda), firstEnergy = 0.0;
    double history[5] = {rn, rn, rn, rn, rn};
    for (int it = 1; it <= maxIterations; ++it) {
      res.iterations = it;
      if (fresh || refresh || !haveTangent) {
        haveTangent = false;
        t0 = Clock::now();
        const bool ok = residual.tangent(state, delta, lambda, r, K);
        tTangent += secondsSince(t0);
        ++tangents;
        if (!ok) {
          res.why = "a probe of the tangent is out of reach";
          return res;
        }
        t0 = Clock::now();
        const Eigen::VectorXd unbalanced = r - system.reaction(mu);
        const bool factorised = system.factorise(K, trial, &unbalanced);
        tSolve += secondsSince(t0);
        if (!factorised) {
          res.why = "the tangent is singular (a mechanism, or past a limit point)";
          return res;
        }
        haveTangent = true;
        refresh = false;
      } else {
        res.keptTangent = true;
      }
      t0 = Clock::now();
      rhs.head(nd) = rt;
      rhs.tail(rows) = -system.constraintValues(delta);
      const Eigen::VectorXd step = system.solve(rhs);
      tSolve += secondsSince(t0);
      if (!step.allFinite()) {
        res.why = "the Newton step is not finite";
        return res;
      }
      const double energy = std::abs(step.head(nd).dot(rt));
      if (it == 1) firstEnergy = energy;
      res.energyNorm = firstEnergy > 0.0 ? energy / firstEnergy : 0.0;
      // A step out of reach (a rotation too large, a failing material) is shortened. With the
      // energy line search (line_search: energy, or auto where full steps failed), a search on s(α)
      // = δ·(r − Gᵀμ)(Δ + αδ) (Crisfield): the full step stands unless s changes sign beyond 0.8
      // s(0) in magnitude, then regula falsi on s between 0 and 1 (at most 4 more evaluations).
      // Neither mode works everywhere: on a thin shell the full step leaves a membrane residual
      // (fibers turned without the stretch-free shortening that goes with it) that the next tangent
      // removes at once, and the energy picks a short step that leaves a bending residual instead
      // (the thin twisted strip in one load step: 8 iterations with full steps; cut to a quarter
      // with the search); on the §4.4 hemisphere the full steps diverged where the search
      // converged (docs/solver.md).
      const Eigen::VectorXd dStep = step.head(nd), muStep = step.tail(rows);
      auto energyAt = [&](double a, double& sOut, double& nOut) {
        t0 = Clock::now();
        composeIncrement(delta, dStep, a, deltaTry);
        const bool okTry = residual.evaluate(state, deltaTry, lambda, best, rTry);
        tResidual += secondsSince(t0);
        if (!okTry) return false;
        Eigen::VectorXd rr = rTry - system.reaction(mu + a * muStep);
        system.projectDrilling(best, rr);
        sOut = dStep.dot(rr);
        nOut = relative(rr, lambda);
        return true;
      };
      const double s0 = dStep.dot(rt);
      double alpha = 1.0, s1 = 0.0, n1 = 0.0;
      bool reachable = energyAt(1.0, s1, n1);
      for (int cut = 0; !reachable && cut < 4; ++cut) {
        alpha *= 0.25;  // out of reach (a rotation too large, a failing material): shorten
        reachable = energyAt(alpha, s1, n1);
      }
      if (!reachable) {
        res.why = "every line-search point is out of reach";
        return res;
      }
      if (energySearch && s0 > 0.0 && std::abs(s1) > 0.8 * s0 && s1 < 0.0) {
        double aLo = 0.0, sLo = s0, aHi = alpha, sHi = s1;
        for (int ls = 0; ls < 4; ++ls) {
          const double a = std::clamp(aLo - sLo * (aHi - aLo) / (sHi - sLo), 0.05, 1.0);
          double sa = 0.0, na = 0.0;
          if (!energyAt(a, sa, na)) break;
          alpha = a;
          if (std::abs(sa) <= 0.8 * s0) break;
          if (sa > 0.0)
            aLo = a, sLo = sa;
          else
            aHi = a, sHi = sa;
        }
      }
      const double bestAlpha = alpha;
      composeIncrement(delta, dStep, bestAlpha, deltaTry);
      delta = deltaTry;
      mu += bestAlpha * muStep;
      t0 = Clock::now();
      residual.evaluate(state, delta, lambda, trial, r);
      tResidual += secondsSince(t0);
      rt = r - system.reaction(mu);
      system.projectDrilling(trial, rt);
      const double rnNew = relative(rt, lambda);
      res.residual = rnNew;
      if (trace)
        std::fprintf(stderr,
                     "newton λ %.6g it %d: α %.4g residual %.6g energy %.6g (tangents %.3g s, "
                     "solves %.3g s, residuals %.3g s) solve residual %.3g\n",
                     lambda, it, bestAlpha, rnNew, res.energyNorm, tTangent, tSolve, tResidual,
                     system.lastSolveResidual());
      if (trace) {
        Eigen::Index worst = 0;
        rt.cwiseAbs().maxCoeff(&worst);
        const std::size_t p = static_cast<std::size_t>(worst / 6);
        std::fprintf(stderr,
                     "  largest residual entry %.3g at particle %zu dof %d (%.4g %.4g %.4g), %d "
                     "memberships\n",
                     rt[worst], p, static_cast<int>(worst % 6), shell.model.x[p], shell.model.y[p],
                     shell.model.z[p],
                     shell.model.memberOffset[p + 1] - shell.model.memberOffset[p]);
      }
      if (rnNew <= tol) {
        res.converged = true;
        return res;
      }
      // The energy criterion (Bathe): a correction whose work is energyTol of the first one's
      // leaves a displacement error of about √energyTol of the increment. On a thin shell the
      // residual cannot get much below a round-off floor (positions of metres, membrane
      // stiffnesses (L/t)² above the bending ones: 3e-6 of the load on the thin twisted strip),
      // while the energy norm goes on falling to 1e-17.
      if (it > 1 && res.energyNorm <= energyTol) {
        res.converged = true;
        res.byEnergy = true;
        return res;
      }
      if (!std::isfinite(rnNew) || rnNew > 1e8) {
        res.why = "the iterations diverge (residual " + num(rnNew) + ")";
        return res;
      }
      if (rnNew > 0.25 * rn) refresh = true;
      // Stalled: no tenfold fall of the residual over the last 4 iterations, once past 5 (a
      // smaller increment is then cheaper than crawling on).
      history[it % 5] = rnNew;
      if (it >= 5 && rnNew > 0.1 * history[(it + 1) % 5]) {
        res.why = "the residual does not fall (" + num(history[(it + 1) % 5]) + " → " + num(rnNew) +
                  " over 4 iterations)";
        return res;
      }
      rn = rnNew;
    }
    res.why = "no convergence in " + std::to_string(maxIterations) + " iterations (residual " +
              num(res.residual) + ")";
    return res;
  };

  // Load control: the user's load_steps are the output points; an increment that does not
  // converge is cut (at most kMaxCuts times in a row), an easy one lets the next grow back.
  constexpr int kMaxCuts = 10;
  const double stepTarget = 1.0 / loadSteps;
  double lambda = 0.0, dLambda = stepTarget, dLambdaPrev = 0.0;
  int nextOutput = 1, cuts = 0, increments = 0;
  double wExt = 0.0;
  while (nextOutput <= loadSteps) {
    const double outputLambda = static_cast<double>(nextOutput) / loadSteps;
    // An increment that ends within round-off of the output point ends on it: left short by an
    // ulp, the next increment was a sliver of 1e-17, and the secant predictor scaled by the
    // following increment over that sliver turned the corner particles of the §4.3 plate by
    // hundreds of radians (out of reach at every cut: the run stopped at 0.1 of its load).
    const double target =
        lambda + dLambda >= outputLambda - 1e-9 * stepTarget ? outputLambda : lambda + dLambda;
    const double step = target - lambda;
    // Predictor: the last increment scaled to this one (a secant along the path), where the two
    // are alike (the control at most doubles an increment); else none.
    auto predict = [&]() {
      if (dLambdaPrev > 0.0 && step <= 4.0 * dLambdaPrev) {
        delta = deltaPrev * (step / dLambdaPrev);
        mu = muConverged * (target / lambda);
      } else {
        delta.setZero();
        mu.setZero();
      }
    };
    // One try of the increment: an increment that failed with a kept tangent is retried with a
    // new tangent at every iteration before it counts as failed.
    auto attempt = [&]() {
      predict();
      IncrementResult tried = newton(target, alwaysFresh);
      totalIterations += tried.iterations;
      if (!tried.converged && tried.keptTangent) {
        output.progress("static: increment to load factor " + num(target) + " (" + tried.why +
                        ") retried with a new tangent at every iteration");
        predict();
        tried = newton(target, true);
        totalIterations += tried.iterations;
      }
      return tried;
    };
    IncrementResult res = attempt();
    if (!res.converged && autoSearch) {
      energySearch = !energySearch;
      output.progress("static: increment to load factor " + num(target) + " (" + res.why +
                      ") retried " +
                      (energySearch ? "with the energy line search" : "with full steps"));
      res = attempt();
    }
    if (!res.converged) {
      if (++cuts > kMaxCuts)
        throw RunError("static: the load increment to factor " + num(target) +
                       " did not converge after " + std::to_string(kMaxCuts) + " cuts (increment " +
                       num(step) + "): " + res.why +
                       ". The load may be above the collapse load; raise solver.load_steps, or "
                       "use analysis: quasi_static");
      output.progress("static: increment to load factor " + num(target) + " cut (" + res.why +
                      "); retrying with " + num(0.25 * step));
      dLambda = 0.25 * step;
      continue;
    }
    // Converged: the trial becomes the state.
    ShellEnergyIncrement de;
    Eigen::VectorXd fUnitNew(nd);
    residual.evaluate(state, delta, target, trial, r, &fUnitNew, &de);
    for (std::size_t i = 0; i < nd; ++i)
      wExt += 0.5 * (lambda * fUnitConverged[i] + target * fUnitNew[i]) * delta[i];
    std::swap(state, trial);
    state.time = 0.0;
    fUnitConverged = fUnitNew;
    e.internal += de.internalWork;
    e.plastic += de.plasticWork;
    e.hourglass += de.hourglassWork;
    e.external = wExt;
    deltaPrev = delta;
    dLambdaPrev = step;
    muConverged = mu;
    lambda = target;
    ++increments;
    cuts = 0;
    if (res.iterations <= 5 && dLambda < stepTarget) dLambda = std::min(stepTarget, 2.0 * dLambda);
    const double wall = secondsSince(wall0);
    if (target >= outputLambda) {
      state.time = lambda;
      output.sample(lambda, state, zero, e, dt);
      output.frame(state, zero);
      state.time = 0.0;
      const double left = lambda > 0.0 ? wall * (1.0 - lambda) / lambda : 0.0;
      output.progress("load step " + std::to_string(nextOutput) + "/" + std::to_string(loadSteps) +
                      "  factor " + num(lambda) + "  " + std::to_string(res.iterations) +
                      " Newton iterations  residual " + num(res.residual) + "  energy norm " +
                      num(res.energyNorm) +
                      (res.byEnergy ? " (converged on the energy norm)" : "") + "  elapsed " +
                      num(wall) + " s, about " + num(left) + " s left");
      ++nextOutput;
    }
  }
  output.progress("static: " + std::to_string(increments) + " increments, " +
                  std::to_string(totalIterations) + " Newton iterations, " +
                  std::to_string(tangents) + " tangents (" + std::to_string(residual.numColours()) +
                  " probe colours, " + num(tTangent) + " s), sparse LU (" + system.solverName() +
                  ") " + num(tSolve) + " s, residual evaluations " + num(tResidual) + " s; " +
                  std::to_string(nd) + " unknowns, " + std::to_string(rows) + " constraint rows");
  info.steps = totalIterations;
  info.status = "complete";
  info.wallSeconds += secondsSince(wall0);
  output.close(info, e);
}

}  // namespace shiprk
