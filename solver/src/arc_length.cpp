// Arc-length continuation (analysis "static", continuation "arc_length"; docs/solver.md,
// "Arc-length continuation").
//
// Load control prescribes λ and cannot pass a limit point: past the peak no equilibrium exists
// at a larger λ, and at the peak the tangent is singular. Here λ is an unknown of each step
// with one more equation, Crisfield's cylindrical arc length ‖Δu‖ = Δl on the step's
// translations. A correction solves the bordered system by two back-substitutions with one
// factorisation, A δa = g and A δb = q (q = ∂g/∂λ, the load in the trial configuration), the
// step δx = δa + δλ δb, and δλ is the root of the constraint's quadratic whose step turns least
// from the step so far (Crisfield 1981); complex roots (a correction far off the arc) take the
// point of the line nearest to the arc. The matrix A is the load-control Newton matrix
// (NewtonSystem: the probed tangent, the constraint rows), so the bordering adds no assembly.
#include "arc_length.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "newton_system.hpp"
#include "shiprk/error.hpp"
#include "static_newton.hpp"

namespace shiprk {

ArcLengthOutcome traceArcLength(ContinuationProblem& p, Eigen::VectorXd& x, double lambda0,
                                const ArcLengthControls& c,
                                const std::function<bool(const ArcLengthStepInfo&)>& onStep,
                                const std::function<void(const std::string&)>& progress) {
  const Eigen::Index n = p.size();
  ArcLengthOutcome out;
  out.lambda = out.peakLambda = lambda0;
  Eigen::VectorXd g(n), q(n), x0(n), dx(n), dxPrev = Eigen::VectorXd::Zero(n), a(n), b(n), xTry(n),
                                            step(n);
  double lambda = lambda0, dLambdaPrev = 0.0, dlPrev = 0.0, dl0 = 0.0, dl = 0.0;
  bool haveDirection = false;
  int cuts = 0, stepNo = 1;
  while (stepNo <= c.maxSteps) {
    x0 = x;
    // Predictor.
    double lam = lambda;
    std::string why;
    bool reachable = true;
    if (!haveDirection) {
      // The tangent at the start, loading (Δλ > 0): the first arc length is the user's first
      // load increment measured along it.
      reachable = p.evaluate(x0, lambda, g, q) && p.factorise(x0, lambda, g);
      ++out.tangents;
      if (reachable) {
        b = p.solve(q);
        const double nb = std::sqrt(p.arcDot(b, b));
        if (!(nb > 0.0) || !std::isfinite(nb))
          throw RunError("arc length: the load moves none of the unknowns the arc measures");
        if (dl0 == 0.0) dl0 = dl = c.firstLoadIncrement * nb;
        const double dLambda = dl / nb;
        p.advance(x0, b, dLambda, x);
        lam = lambda + dLambda;
      } else {
        why = "the tangent at the start is out of reach or singular";
      }
    } else {
      // The last step scaled to this arc length: the previous direction, which carries the
      // path over a limit point where the tangent's own direction turns.
      const double s = dl / dlPrev;
      p.advance(x0, dxPrev, s, x);
      lam = lambda + s * dLambdaPrev;
    }
    // Corrections.
    bool converged = false;
    int it = 0;
    double rn = 0.0;
    if (reachable && !p.evaluate(x, lam, g, q)) {
      reachable = false;
      why = "the predictor is out of reach";
    }
    if (reachable) {
      rn = p.relativeResidual(g, lam);
      double history[5] = {rn, rn, rn, rn, rn};
      bool haveTangent = false, refresh = true;
      for (it = 1; it <= c.maxIterations; ++it) {
        if (c.freshTangent || refresh || !haveTangent) {
          ++out.tangents;
          if (!p.factorise(x, lam, g)) {
            why = "the tangent is out of reach or singular";
            break;
          }
          haveTangent = true;
          refresh = false;
        }
        a = p.solve(g);
        b = p.solve(q);
        dx = x - x0;
        // ‖dx + a + δλ b‖² = Δl²: a1 δλ² + a2 δλ + a3 = 0.
        const Eigen::VectorXd da = dx + a;
        const double a1 = p.arcDot(b, b), a2 = 2.0 * p.arcDot(b, da),
                     a3 = p.arcDot(da, da) - dl * dl;
        if (!(a1 > 0.0) || !std::isfinite(a1 + a2 + a3)) {
          why = "the correction is not finite";
          break;
        }
        const double disc = a2 * a2 - 4.0 * a1 * a3;
        double dLambda;
        if (disc < 0.0) {
          dLambda = -a2 / (2.0 * a1);
        } else {
          const double qq = -0.5 * (a2 + std::copysign(std::sqrt(disc), a2));
          const double r1 = qq / a1, r2 = qq != 0.0 ? a3 / qq : -r1;
          // The root whose step turns least from the step so far.
          const double c1 = p.arcDot(dx, da + r1 * b), c2 = p.arcDot(dx, da + r2 * b);
          dLambda = c1 >= c2 ? r1 : r2;
        }
        step = a + dLambda * b;
        p.advance(x, step, 1.0, xTry);
        x = xTry;
        lam += dLambda;
        if (!p.evaluate(x, lam, g, q)) {
          why = "a correction is out of reach";
          break;
        }
        const double rnNew = p.relativeResidual(g, lam);
        if (c.trace)
          std::fprintf(stderr,
                       "arc length step %d it %d: λ %.8g δλ %.3g residual %.4g%s (Δl %.4g)\n",
                       stepNo, it, lam, dLambda, rnNew, disc < 0.0 ? " (complex roots)" : "", dl);
        if (rnNew <= c.tolerance) {
          converged = true;
          break;
        }
        if (!std::isfinite(rnNew) || rnNew > 1e8) {
          why = "the iterations diverge (residual " + num(rnNew) + ")";
          break;
        }
        if (rnNew > 0.25 * rn) refresh = true;
        history[it % 5] = rnNew;
        if (it >= 5 && rnNew > 0.1 * history[(it + 1) % 5]) {
          why = "the residual does not fall (" + num(history[(it + 1) % 5]) + " → " + num(rnNew) +
                " over 4 iterations)";
          break;
        }
        rn = rnNew;
      }
      if (!converged && why.empty())
        why = "no convergence in " + std::to_string(c.maxIterations) + " iterations";
      out.iterations += std::min(it, c.maxIterations);
    }
    if (!converged) {
      x = x0;
      if (++cuts > c.maxCuts) {
        out.failed = true;
        out.stop = "arc-length step " + std::to_string(stepNo) + " did not converge after " +
                   std::to_string(c.maxCuts) + " cuts (arc length " + num(dl) + "): " + why;
        return out;
      }
      progress("arc length: step " + std::to_string(stepNo) + " cut (" + why +
               "); retrying with arc length " + num(0.25 * dl));
      dl *= 0.25;
      continue;
    }
    dxPrev = x - x0;
    dLambdaPrev = lam - lambda;
    dlPrev = dl;
    lambda = lam;
    haveDirection = true;
    p.accept(x, lambda);
    ArcLengthStepInfo info;
    info.step = stepNo;
    info.lambda = lambda;
    info.arcLength = dl;
    info.iterations = it;
    info.residual = p.relativeResidual(g, lambda);
    info.cuts = cuts;
    out.steps = stepNo;
    out.lambda = lambda;
    out.peakLambda = std::max(out.peakLambda, lambda);
    cuts = 0;
    if (!onStep(info)) {
      out.stop = "stopped by the caller";
      return out;
    }
    if (lambda >= c.stopLoadFactor) {
      out.stop =
          "load factor " + num(lambda) + " reached stop_load_factor " + num(c.stopLoadFactor);
      return out;
    }
    if (c.stopDisplacement > 0.0 && p.largestDisplacement() >= c.stopDisplacement) {
      out.stop = "a displacement of " + num(p.largestDisplacement()) +
                 " m reached stop_displacement " + num(c.stopDisplacement) + " m";
      return out;
    }
    if (it <= 5) dl = std::min(dl0, 2.0 * dl);
    ++stepNo;
  }
  out.stop = std::to_string(c.maxSteps) + " arc-length steps (arc_length_steps) done";
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// The shell's step equations: x = (Δ, μ), the increment from the converged state (6 per
/// particle) and the total constraint multipliers; g = (r − Gᵀμ, −GΔ) with the drilling
/// moments projected out as in load control, q = (f_ext(x), 0).
class ShellContinuation final : public ContinuationProblem {
 public:
  ShellContinuation(ShellModel& shell, ShellState& state, double loadTime)
      : shell_(shell),
        state_(state),
        residual_(shell, loadTime),
        system_(shell, shell.scene.solver.linearSolver),
        nd_(static_cast<Eigen::Index>(6 * shell.model.numParticles())),
        rows_(static_cast<Eigen::Index>(system_.rows())),
        trial_(state),
        r_(nd_),
        fUnit_(nd_),
        fUnitConverged_(nd_) {
    Eigen::VectorXd zero = Eigen::VectorXd::Zero(nd_);
    residual_.evaluate(state_, zero, 0.0, trial_, r_, &fUnitConverged_);
    loadNorm_ = residual_.norm(fUnitConverged_);
  }

  double loadNorm() const { return loadNorm_; }
  const char* solverName() const { return system_.solverName(); }
  Eigen::Index size() const override { return nd_ + rows_; }

  bool evaluate(const Eigen::VectorXd& x, double lambda, Eigen::VectorXd& g,
                Eigen::VectorXd& q) override {
    const auto t0 = Clock::now();
    const Eigen::VectorXd delta = x.head(nd_);
    const bool ok = residual_.evaluate(state_, delta, lambda, trial_, r_, &fUnit_);
    tResidual += secondsSince(t0);
    if (!ok) return false;
    Eigen::VectorXd rt = r_ - system_.reaction(x.tail(rows_));
    system_.projectDrilling(trial_, rt);
    Eigen::VectorXd fu = fUnit_;
    system_.projectDrilling(trial_, fu);
    g.head(nd_) = rt;
    g.tail(rows_) = -system_.constraintValues(delta);
    q.head(nd_) = fu;
    q.tail(rows_).setZero();
    return g.allFinite() && q.allFinite();
  }

  bool factorise(const Eigen::VectorXd& x, double lambda, const Eigen::VectorXd&) override {
    auto t0 = Clock::now();
    const bool ok = residual_.tangent(state_, x.head(nd_), lambda, r_, K_);
    tTangent += secondsSince(t0);
    if (!ok) return false;
    t0 = Clock::now();
    const Eigen::VectorXd unbalanced = r_ - system_.reaction(x.tail(rows_));
    const bool f = system_.factorise(K_, trial_, &unbalanced);
    tSolve += secondsSince(t0);
    return f;
  }

  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) override {
    const auto t0 = Clock::now();
    Eigen::VectorXd s = system_.solve(rhs);
    tSolve += secondsSince(t0);
    return s;
  }

  void advance(const Eigen::VectorXd& x, const Eigen::VectorXd& s, double alpha,
               Eigen::VectorXd& out) const override {
    Eigen::VectorXd delta(nd_);
    composeIncrement(x.head(nd_), s.head(nd_), alpha, delta);
    out.resize(x.size());
    out.head(nd_) = delta;
    out.tail(rows_) = x.tail(rows_) + alpha * s.tail(rows_);
  }

  double arcDot(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const override {
    double s = 0.0;
    for (Eigen::Index i = 0; i < nd_; i += 6)
      s += a[i] * b[i] + a[i + 1] * b[i + 1] + a[i + 2] * b[i + 2];
    return s;
  }

  double relativeResidual(const Eigen::VectorXd& g, double lambda) const override {
    // Relative to the load at |λ|, but not to a vanishing one (a path through λ = 0).
    return residual_.norm(g.head(nd_)) / (std::max(std::abs(lambda), 1e-3) * loadNorm_);
  }

  void accept(Eigen::VectorXd& x, double lambda) override {
    ShellEnergyIncrement de;
    const Eigen::VectorXd delta = x.head(nd_);
    residual_.evaluate(state_, delta, lambda, trial_, r_, &fUnit_, &de);
    for (Eigen::Index i = 0; i < nd_; ++i)
      wExt_ += 0.5 * (lambdaConverged_ * fUnitConverged_[i] + lambda * fUnit_[i]) * delta[i];
    std::swap(state_, trial_);
    state_.time = 0.0;
    fUnitConverged_ = fUnit_;
    lambdaConverged_ = lambda;
    energies.internal += de.internalWork;
    energies.plastic += de.plasticWork;
    energies.hourglass += de.hourglassWork;
    energies.external = wExt_;
    x.head(nd_).setZero();
  }

  double largestDisplacement() const override {
    const ParticleModel& m = shell_.model;
    double best = 0.0;
    for (std::size_t i = 0; i < m.numParticles(); ++i) {
      const double u[3] = {state_.x[3 * i] - m.x[i], state_.x[3 * i + 1] - m.y[i],
                           state_.x[3 * i + 2] - m.z[i]};
      best = std::max(best, u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    }
    return std::sqrt(best);
  }

  int numColours() const { return residual_.numColours(); }
  std::size_t rows() const { return system_.rows(); }

  Energies energies;
  double tTangent = 0.0, tSolve = 0.0, tResidual = 0.0;

 private:
  ShellModel& shell_;
  ShellState& state_;
  IncrementResidual residual_;
  NewtonSystem system_;
  Eigen::Index nd_, rows_;
  ShellState trial_;
  Eigen::VectorXd r_, fUnit_, fUnitConverged_;
  Eigen::SparseMatrix<double> K_;
  double loadNorm_ = 0.0, wExt_ = 0.0, lambdaConverged_ = 0.0;
};

}  // namespace

void runArcLength(ShellModel& shell, ShellState& state, double dt, RunOutput& output,
                  RunInfo& info) {
  const auto wall0 = Clock::now();
  const SolverControls& ctl = shell.scene.solver;
  const std::size_t n = shell.model.numParticles();
  std::vector<double> zero(3 * n, 0.0);
  ShellContinuation problem(shell, state, std::max(0.0, ctl.endTime));
  if (!(problem.loadNorm() > 0.0))
    throw Error(shell.scene.path, 0, "loads",
                "a static analysis needs a load: the scene's loads are zero at t = end_time");
  // The history's time column is the step number (λ goes down past a limit point and the
  // column must increase); the load factor is its own column.
  auto record = [&](double step, double lambda) {
    state.time = step;
    output.sample(step, state, zero, problem.energies, dt);
    output.history.loadFactor.push_back(lambda);
    output.frame(state, zero);
    state.time = 0.0;
  };
  record(0.0, 0.0);

  ArcLengthControls c;
  c.firstLoadIncrement = 1.0 / std::max(1, ctl.loadSteps);
  c.maxSteps = ctl.arcLengthSteps;
  c.stopLoadFactor = ctl.stopLoadFactor;
  c.stopDisplacement = ctl.stopDisplacement.value_or(0.0);
  c.tolerance = ctl.residualTolerance.value_or(1e-6);
  c.maxIterations = ctl.maxNewtonIterations;
  c.freshTangent = ctl.tangentUpdate == "every_iteration";
  c.trace = std::getenv("SHIPRK_NEWTON_TRACE") != nullptr;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(problem.size());
  const ArcLengthOutcome res = traceArcLength(
      problem, x, 0.0, c,
      [&](const ArcLengthStepInfo& s) {
        record(s.step, s.lambda);
        output.progress("arc-length step " + std::to_string(s.step) + "  factor " + num(s.lambda) +
                        "  arc length " + num(s.arcLength) + " m  " + std::to_string(s.iterations) +
                        " Newton iterations  residual " + num(s.residual) +
                        "  largest displacement " + num(problem.largestDisplacement()) +
                        " m  elapsed " + num(secondsSince(wall0)) + " s");
        return true;
      },
      [&](const std::string& line) { output.progress(line); });
  output.progress("static (arc length): " + std::to_string(res.steps) + " steps, " +
                  std::to_string(res.iterations) + " Newton iterations, " +
                  std::to_string(res.tangents) + " tangents (" +
                  std::to_string(problem.numColours()) + " probe colours, " +
                  num(problem.tTangent) + " s), sparse LU (" + problem.solverName() + ") " +
                  num(problem.tSolve) + " s, residual evaluations " + num(problem.tResidual) +
                  " s; largest load factor " + num(res.peakLambda) + ", last " + num(res.lambda) +
                  "; " + res.stop);
  info.steps = res.iterations;
  info.status = res.failed ? "stopped: " + res.stop : "complete";
  info.wallSeconds += secondsSince(wall0);
  output.close(info, problem.energies);
}

}  // namespace shiprk
