// Linear static analysis (analysis "linear_static", docs/solver.md "Linear static analysis").
//
// K is the force routine's own linear operator at the reference configuration
// (ShellForces::applyStiffness: the same stress points, shape functions, integration correction
// and stabilisation as the dynamic run), assembled by probing: particles whose couplings cannot
// overlap (distance > 2 in the graph of particles that share a stress point) get one colour, and
// one evaluation per colour and unknown direction yields all their columns at once. The
// constraints of the scene are the physical values G u = 0 of the dynamic run's rows, imposed
// by Lagrange multipliers; the saddle-point system
//   [K Gᵀ] [u]   [f]
//   [G 0 ] [λ] = [0]
// is solved by sparse LU. The stresses then come from one update of the force routine from the
// reference to u (so every output field is filled, and the residual of the nonlinear force
// routine at u measures how far the load is from linear).
#include "linear_static.hpp"

#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "analysis.hpp"
#include "integrator.hpp"
#include "j2.hpp"
#include "shiprk/error.hpp"
#include "sparse_direct.hpp"

namespace shiprk {

ParticleColouring colourCoupledParticles(const ShapeFunctionTable& stressTable,
                                         std::size_t numParticles) {
  const std::size_t n = numParticles, ns = stressTable.numPoints();
  // Particle → stress points (transpose of the table).
  std::vector<int> pOff(n + 1, 0), pPts;
  for (std::size_t j = 0; j < stressTable.particle.size(); ++j) ++pOff[stressTable.particle[j] + 1];
  for (std::size_t i = 0; i < n; ++i) pOff[i + 1] += pOff[i];
  pPts.resize(pOff[n]);
  {
    std::vector<int> fill(pOff.begin(), pOff.end() - 1);
    for (std::size_t s = 0; s < ns; ++s)
      for (int j = stressTable.offset[s]; j < stressTable.offset[s + 1]; ++j)
        pPts[fill[stressTable.particle[j]]++] = static_cast<int>(s);
  }
  ParticleColouring c;
  c.offset.assign(n + 1, 0);
  std::vector<int> mark(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = pOff[i]; k < pOff[i + 1]; ++k) {
      const int s = pPts[k];
      for (int j = stressTable.offset[s]; j < stressTable.offset[s + 1]; ++j) {
        const int J = stressTable.particle[j];
        if (mark[J] != static_cast<int>(i)) {
          mark[J] = static_cast<int>(i);
          c.coupled.push_back(J);
        }
      }
    }
    std::sort(c.coupled.begin() + c.offset[i], c.coupled.end());
    c.offset[i + 1] = static_cast<int>(c.coupled.size());
  }
  // Greedy distance-2 colouring in particle order (deterministic).
  c.colour.assign(n, -1);
  std::vector<int> forbidden;
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = c.offset[i]; a < c.offset[i + 1]; ++a) {
      const int J = c.coupled[a];
      for (int b = c.offset[J]; b < c.offset[J + 1]; ++b) {
        const int K = c.coupled[b];
        if (c.colour[K] >= 0) {
          if (c.colour[K] >= static_cast<int>(forbidden.size())) forbidden.resize(c.colour[K] + 1);
          forbidden[c.colour[K]] = static_cast<int>(i) + 1;
        }
      }
    }
    int col = 0;
    while (col < static_cast<int>(forbidden.size()) && forbidden[col] == static_cast<int>(i) + 1)
      ++col;
    c.colour[i] = col;
    c.numColours = std::max(c.numColours, col + 1);
  }
  return c;
}

Eigen::SparseMatrix<double> assembleByProbing(const ParticleColouring& c, std::size_t numParticles,
                                              const ProbeOperator& apply, bool keepZeros) {
  const std::size_t n = numParticles;
  std::vector<std::vector<int>> members(c.numColours);
  for (std::size_t i = 0; i < n; ++i) members[c.colour[i]].push_back(static_cast<int>(i));
  std::vector<double> du(3 * n, 0.0), dth(3 * n, 0.0), f(3 * n), m(3 * n);
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(36 * c.coupled.size());
  for (int col = 0; col < c.numColours; ++col)
    for (int k = 0; k < 6; ++k) {
      std::fill(du.begin(), du.end(), 0.0);
      std::fill(dth.begin(), dth.end(), 0.0);
      for (const int i : members[col]) (k < 3 ? du : dth)[3 * i + k % 3] = 1.0;
      apply(du, dth, f, m);
      for (std::size_t J = 0; J < n; ++J)
        for (int a = c.offset[J]; a < c.offset[J + 1]; ++a) {
          const int I = c.coupled[a];
          if (c.colour[I] != col) continue;
          for (int r = 0; r < 6; ++r) {
            const double v = r < 3 ? f[3 * J + r] : m[3 * J + r - 3];
            if (keepZeros || v != 0.0) trip.emplace_back(6 * static_cast<int>(J) + r, 6 * I + k, v);
          }
          break;  // the colouring leaves J at most one coupled particle of this colour
        }
    }
  Eigen::SparseMatrix<double> K(6 * n, 6 * n);
  K.setFromTriplets(trip.begin(), trip.end());
  return K;
}

Eigen::SparseMatrix<double> assembleLinearStiffness(ShellForces& forces,
                                                    const ShapeFunctionTable& stressTable,
                                                    std::size_t numParticles, int* numColours) {
  const ParticleColouring c = colourCoupledParticles(stressTable, numParticles);
  if (numColours) *numColours = c.numColours;
  return assembleByProbing(
      c, numParticles,
      [&forces](const std::vector<double>& du, const std::vector<double>& dth,
                std::vector<double>& f,
                std::vector<double>& m) { forces.applyStiffness(du, dth, f, m); },
      false);
}

void appendConstraintRows(const EssentialConstraints& bc, const ShapeFunctionTable& particleTable,
                          std::size_t firstRow, std::vector<Eigen::Triplet<double>>& trip) {
  const ShapeFunctionTable& pt = particleTable;
  for (std::size_t r = 0; r < bc.size(); ++r) {
    const EssentialConstraint& c = bc.rows()[r];
    const int off = c.rotation ? 3 : 0;
    for (int k = pt.offset[c.particle]; k < pt.offset[c.particle + 1]; ++k)
      for (int d = 0; d < 3; ++d) {
        const double g = pt.N[k] * c.direction[d];
        if (g == 0.0) continue;
        const int col = 6 * pt.particle[k] + off + d, row = static_cast<int>(firstRow + r);
        trip.emplace_back(row, col, g);
        trip.emplace_back(col, row, g);
      }
  }
}

void appendDrillingStiffness(const ParticleModel& model, const std::vector<double>& fiber,
                             double stiffness, std::vector<Eigen::Triplet<double>>& trip) {
  for (std::size_t i = 0; i < model.numParticles(); ++i) {
    const double* y = &fiber[3 * model.memberOffset[i]];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        trip.emplace_back(6 * i + 3 + a, 6 * i + 3 + b, stiffness * y[a] * y[b]);
  }
}

void runLinearStatic(ShellModel& shell, ShellState& state, double dt, RunOutput& output,
                     RunInfo& info) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  auto seconds = [](Clock::time_point a) {
    return std::chrono::duration<double>(Clock::now() - a).count();
  };
  const SolverControls& ctl = shell.scene.solver;
  const ParticleModel& model = shell.model;
  const std::size_t n = model.numParticles(), nd = 6 * n;
  const double tRef = std::max(0.0, ctl.endTime);
  for (std::size_t i = 0; i < n; ++i)
    if (!shell.prescribedSpec.empty() && shell.prescribedSpec[i] >= 0)
      throw Error(shell.scene.path, 0, "boundary",
                  "a linear static analysis takes no prescribed velocities (particle " +
                      std::to_string(i) +
                      "); hold the particles with fix/clamped/symmetry and load them with loads, "
                      "or use analysis: quasi_static");

  // Sparse LU of a shell stiffness fills in far beyond its entries: beyond this the factor
  // alone needs gigabytes (measured 20 000 particles: see docs/solver.md).
  constexpr std::size_t kMaxParticles = 50000;
  if (n > kMaxParticles)
    throw Error(shell.scene.path, 0, "solver.analysis",
                "linear_static solves with a direct sparse LU, at most " +
                    std::to_string(kMaxParticles) + " particles; the model has " +
                    std::to_string(n) + ": raise resolution.spacing or use analysis: quasi_static");
  std::vector<double> zero(3 * n, 0.0), fext, mext;
  Energies e;
  output.sample(0.0, state, zero, e, dt);
  output.frame(state, zero);

  int colours = 0;
  Eigen::SparseMatrix<double> K =
      assembleLinearStiffness(*shell.forces, shell.coupling(), n, &colours);
  const double tAssembly = seconds(wall0);

  // The rotation about a particle's own fiber does no work on a smooth component (the fiber
  // does not turn): a small stiffness on it, relative to the particle's bending diagonal, makes
  // K regular without changing any other unknown.
  double rotDiag = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 3; d < 6; ++d)
      rotDiag = std::max(rotDiag, std::abs(K.coeff(6 * i + d, 6 * i + d)));
  const double drill = 1e-6 * (rotDiag > 0.0 ? rotDiag : 1.0);

  const EssentialConstraints& bc = *shell.constraints;
  const std::size_t rows = bc.size();
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(K.nonZeros() + 9 * n + 6 * rows * 16);
  for (int k = 0; k < K.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, k); it; ++it)
      trip.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
  appendDrillingStiffness(model, model.fiber, drill, trip);
  appendConstraintRows(bc, shell.particleTable, nd, trip);
  Eigen::SparseMatrix<double> A(nd + rows, nd + rows);
  A.setFromTriplets(trip.begin(), trip.end());
  A.makeCompressed();

  shell.loads->evaluate(tRef, state, fext, mext);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nd + rows);
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      rhs[6 * i + d] = fext[3 * i + d];
      rhs[6 * i + 3 + d] = mext[3 * i + d];
    }
  const auto t1 = Clock::now();
  SparseDirectSolver lu(ctl.linearSolver);
  if (!lu.factorise(A))
    throw RunError(
        "linear static: the stiffness matrix with its constraints is singular (" + lu.lastError() +
        "): the model can move without straining. Hold it against every rigid-body motion "
        "(fix, clamped or symmetry conditions in boundary_conditions), or use analysis: dynamic");
  // Two steps of iterative refinement: thin curved shells are ill-conditioned (membrane against
  // bending stiffness, (R/h)²), and one LU solve leaves a residual of 1e-6 at R/h = 2500.
  Eigen::VectorXd sol = lu.solve(rhs);
  for (int it = 0; it < 2; ++it) sol += lu.solve(rhs - A * sol);
  const double tSolve = seconds(t1);
  const double solveResidual = (A * sol - rhs).norm() / std::max(rhs.norm(), 1e-300);
  if (!sol.allFinite() || solveResidual > 1e-6)
    throw RunError(
        "linear static: the solve is inaccurate (relative residual " + num(solveResidual) +
        "): the model is free or nearly free to move (a mechanism). Hold it against every "
        "rigid-body motion (fix, clamped or symmetry conditions in "
        "boundary_conditions), or use analysis: dynamic");

  // Output: the configuration X + u (fibers turned by θ), with the stresses of the linear
  // strains. Those come from the force routine itself, taken from the reference along a tiny
  // multiple εu of the solution (its rate form is exact to first order) and scaled back by 1/ε:
  // a unit step to u would add the second-order strains of u, which on a thin shell under the
  // obstacle course's loads are as large as the linear ones.
  const double lref = model.nominalSpacing > 0.0 ? model.nominalSpacing : 1.0;
  double amplitude = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d)
      amplitude =
          std::max({amplitude, std::abs(sol[6 * i + d]) / lref, std::abs(sol[6 * i + 3 + d])});
  const double eps = amplitude > 0.0 ? 1e-7 / amplitude : 1.0;
  std::vector<double> fint(3 * n), mint(3 * n);
  // The reactions Gᵀλ of the supports.
  Eigen::VectorXd reaction = Eigen::VectorXd::Zero(nd);
  for (int k = 0; k < A.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it)
      if (it.row() < static_cast<Eigen::Index>(nd) && it.col() >= static_cast<Eigen::Index>(nd))
        reaction[it.row()] += it.value() * sol[it.col()];
  // ‖f − f_int/scale − Gᵀλ‖ / ‖f‖, moments divided by the nominal spacing (as in the relaxation).
  auto relativeResidual = [&](double scale) {
    double rn = 0.0, fn = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) {
        const double rf = fext[3 * i + d] - fint[3 * i + d] / scale - reaction[6 * i + d];
        const double rm =
            (mext[3 * i + d] - mint[3 * i + d] / scale - reaction[6 * i + 3 + d]) / lref;
        rn += rf * rf + rm * rm;
        fn += fext[3 * i + d] * fext[3 * i + d] + mext[3 * i + d] * mext[3 * i + d] / (lref * lref);
      }
    return fn > 0.0 ? std::sqrt(rn / fn) : std::sqrt(rn);
  };
  auto stepTo = [&](ShellState& s, double scale) {
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) {
        s.v[3 * i + d] = scale * sol[6 * i + d];
        s.omega[3 * i + d] = scale * sol[6 * i + 3 + d];
      }
    advanceConfiguration(s, 1.0, shell.forces->membershipParticle());
    return shell.forces->update(s, 1.0, fint, mint);
  };
  ShellState linear = state;
  const ShellEnergyIncrement de = stepTo(linear, eps);
  const double linearResidual = relativeResidual(eps);
  // The same force routine along the whole of u: how far the load is from the linear range.
  const ShellEnergyIncrement full = stepTo(state, 1.0);
  const double nonlinearResidual = relativeResidual(1.0);
  // The linear stresses, scaled; every other slot of the state (plastic strain, the materials'
  // histories) back to its initial zero.
  for (std::size_t k = 0; k < state.material.size(); ++k) {
    double* p = state.material.point(k);
    std::fill(p, p + state.material.stride(), 0.0);
    for (int c = 0; c < 5; ++c) p[kStressSlot + c] = linear.material[k].stress[c] / eps;
  }
  for (std::size_t k = 0; k < state.hourglass.size(); ++k)
    state.hourglass[k] = linear.hourglass[k] / eps;
  state.strainGradient = linear.strainGradient;
  for (double& r : state.strainGradient) r /= eps;
  // Where the linear stresses pass the first yield stress (the answer is then not valid there).
  std::size_t yielded = 0;
  const int nz = ctl.thicknessPoints;
  for (std::size_t sp = 0; sp < shell.points.size(); ++sp) {
    const Material& mat = shell.forces->material(sp);
    const double firstYield = materialModelOf(mat).flowStress(mat, 0.0, 0.0);  // ∞: elastic
    if (!(firstYield < std::numeric_limits<double>::infinity())) continue;
    for (int g = 0; g < nz; ++g)
      if (misesStress(state.material[sp * nz + g].stress) > firstYield) {
        ++yielded;
        break;
      }
  }
  double wext = 0.0;  // work of the load ramped from 0: ½ fᵀu
  for (std::size_t i = 0; i < 3 * n; ++i)
    wext += 0.5 * (fext[i] * state.v[i] + mext[i] * state.omega[i]);

  std::fill(state.v.begin(), state.v.end(), 0.0);
  std::fill(state.omega.begin(), state.omega.end(), 0.0);
  e.internal = de.internalWork / (eps * eps);
  e.hourglass = de.hourglassWork / (eps * eps);
  e.external = wext;
  state.time = 1.0;
  output.sample(1.0, state, zero, e, dt);
  output.frame(state, zero);
  output.progress("linear static: " + std::to_string(nd) + " unknowns, " + std::to_string(rows) +
                  " constraint rows, " + std::to_string(K.nonZeros()) + " stiffness entries (" +
                  std::to_string(colours) + " probe colours, assembly " + num(tAssembly) +
                  " s), sparse LU (" + lu.name() + ") " + num(tSolve) +
                  " s; residual of the solve " + num(solveResidual) +
                  ", of the force routine linearised at the solution " + num(linearResidual));
  output.progress("linear static: strain energy " + num(e.internal) + " J (½ f·u " + num(wext) +
                  " J), of which stabilisation " + num(e.hourglass) + " J");
  output.progress(
      std::string(nonlinearResidual > 0.05 ? "NOTE: " : "") +
      "linear static: the nonlinear force routine at u leaves " + num(nonlinearResidual) +
      " of the load unbalanced (strain energy " + num(full.internalWork) + " J)" +
      (nonlinearResidual > 0.05
           ? ": at this load the shell is beyond the linear range (its turning strains it); "
             "for the physical response use analysis: quasi_static"
           : ""));
  if (yielded > 0)
    output.progress("WARNING: linear static: the linear stresses pass the yield stress at " +
                    std::to_string(yielded) + " of " + std::to_string(shell.points.size()) +
                    " stress points: the linear answer is not valid there; use analysis: "
                    "quasi_static");
  info.steps = 1;
  info.status = "complete";
  info.wallSeconds += seconds(wall0);
  output.close(info, e);
}

}  // namespace shiprk
