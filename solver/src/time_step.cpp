// Stable step by Lanczos on M^{-1/2} K M^{-1/2} with the residual bound of its largest Ritz
// value (docs/solver.md).
#include "time_step.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "linear_static.hpp"
#include "parallel/chunked_sum.hpp"

namespace shiprk {

namespace {

enum class Block { kAll, kTranslation, kRotation };

/// Entries per partial sum of the reductions: fixed, so that the sums are the same bits for any
/// thread count (each chunk is summed in index order, the chunks in chunk order): the grid
/// ChunkGrid::fixedSize(n, kLanczosChunk) of the distributed sums (parallel/chunked_sum.hpp).
constexpr std::size_t kChunk = parallel::kLanczosChunk;

std::size_t chunks(std::size_t n) { return (n + kChunk - 1) / kChunk; }

double dot(const std::vector<double>& a, const std::vector<double>& b, std::vector<double>& part) {
  const std::size_t n = a.size(), nc = chunks(n);
  part.assign(nc, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t lo = c * kChunk, hi = std::min(n, lo + kChunk);
    double s = 0.0;
    for (std::size_t i = lo; i < hi; ++i) s += a[i] * b[i];
    part[c] = s;
  }
  double s = 0.0;
  for (const double p : part) s += p;
  return s;
}

/// z ← z − Σ_q (q·z) q over the stored basis (classical Gram–Schmidt, one pass). The basis is
/// kept in single precision: the coefficients are at the level of the rounding of the
/// three-term recurrence, so the stored vectors' rounding (1e-7) enters at the level of their
/// product, and the basis takes half the memory (docs/solver.md).
void orthogonalise(const std::vector<std::vector<float>>& basis, std::vector<double>& z,
                   std::vector<double>& part) {
  const std::size_t n = z.size(), nc = chunks(n), nq = basis.size();
  part.assign(nq * nc, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t lo = c * kChunk, hi = std::min(n, lo + kChunk);
    for (std::size_t q = 0; q < nq; ++q) {
      const float* v = basis[q].data();
      double s = 0.0;
      for (std::size_t i = lo; i < hi; ++i) s += static_cast<double>(v[i]) * z[i];
      part[q * nc + c] = s;
    }
  }
  std::vector<double> coef(nq, 0.0);
  for (std::size_t q = 0; q < nq; ++q)
    for (std::size_t c = 0; c < nc; ++c) coef[q] += part[q * nc + c];
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t lo = c * kChunk, hi = std::min(n, lo + kChunk);
    for (std::size_t q = 0; q < nq; ++q) {
      const float* v = basis[q].data();
      const double a = coef[q];
      for (std::size_t i = lo; i < hi; ++i) z[i] -= a * static_cast<double>(v[i]);
    }
  }
}

/// The extreme Ritz values of M⁻¹K restricted to a block, by Lanczos on the symmetric
/// B = M^{-1/2} K M^{-1/2} (the same spectrum), with full reorthogonalisation.
struct Extremes {
  double ritz = 0.0;      ///< largest Ritz value θ: a Rayleigh quotient, so θ ≤ λ_max [1/s²]
  double residual = 0.0;  ///< ‖B y − θ y‖ = β_k |s_k| of its unit Ritz vector y [1/s²]
  double bottom = 0.0;  ///< smallest Ritz value: ≥ λ_min; below 0 the stiffness is not positive
  long where = -1;      ///< particle with the largest share of the top Ritz vector
  long whereBottom = -1;       ///< the same for the bottom Ritz vector
  int steps = 0;               ///< Lanczos steps (products with K)
  std::vector<double> vector;  ///< top Ritz vector y (unit, in the scaled coordinates M^{1/2} x)
};

/// Lanczos on a block (see Extremes). Stops when the residual bound is below tolerance × θ and
/// θ + residual ≥ floor (a lower bound of λ_max known from elsewhere), or after maxSteps. The
/// start vector is a fixed pseudo-random one (unit), plus the unit vectors startT, startR on
/// the translations and rotations where given.
Extremes lanczos(ShellForces& forces, const LumpedMass& mass, Block block, int maxSteps,
                 double tolerance, double floor = 0.0, const std::vector<double>* startT = nullptr,
                 const std::vector<double>* startR = nullptr) {
  const std::size_t n = mass.mass.size();
  const bool useT = block != Block::kRotation, useR = block != Block::kTranslation;
  const std::size_t offR = useT ? 3 * n : 0, len = (useT ? 3 * n : 0) + (useR ? 3 * n : 0);
  Extremes out;
  if (len == 0 || maxSteps < 1) return out;
  // M^{-1/2} on the block's dofs.
  std::vector<double> w(len);
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      if (useT) w[3 * i + d] = 1.0 / std::sqrt(mass.mass[i]);
      if (useR) w[offR + 3 * i + d] = 1.0 / std::sqrt(mass.inertia[i]);
    }
  // Deterministic start vector with every dof excited (a fixed LCG, not std::rand).
  std::vector<double> q(len), part;
  {
    std::uint64_t seed = 0x9E3779B97F4A7C15ull;
    auto next = [&seed]() {
      seed = seed * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<double>(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0;
    };
    for (std::size_t i = 0; i < 3 * n; ++i) {
      const double a = next(), b = next();
      if (useT) q[i] = a;
      if (useR) q[offR + i] = b;
    }
    const double s = 1.0 / std::sqrt(dot(q, q, part));
    for (double& x : q) x *= s;
    if (startT && useT)
      for (std::size_t i = 0; i < 3 * n; ++i) q[i] += (*startT)[i];
    if (startR && useR)
      for (std::size_t i = 0; i < 3 * n; ++i) q[offR + i] += (*startR)[i];
    const double t = 1.0 / std::sqrt(dot(q, q, part));
    for (double& x : q) x *= t;
  }
  std::vector<double> u(3 * n, 0.0), t(3 * n, 0.0), f, m, z(len), prev;
  auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
    for (std::size_t i = 0; i < 3 * n; ++i) {
      u[i] = useT ? w[i] * x[i] : 0.0;
      t[i] = useR ? w[offR + i] * x[offR + i] : 0.0;
    }
    forces.applyStiffness(u, t, f, m);
    for (std::size_t i = 0; i < 3 * n; ++i) {
      if (useT) y[i] = w[i] * f[i];
      if (useR) y[offR + i] = w[offR + i] * m[i];
    }
  };
  // The basis (single precision) for the reorthogonalisation and the Ritz vectors; the current
  // and the previous vector of the recurrence in double.
  std::vector<std::vector<float>> basis;
  std::vector<double> alpha, beta;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> tri;
  for (int j = 0; j < maxSteps; ++j) {
    basis.emplace_back(q.begin(), q.end());
    apply(q, z);
    const double a = dot(q, z, part);
    alpha.push_back(a);
    const double bPrev = j > 0 ? beta[j - 1] : 0.0;
    for (std::size_t i = 0; i < len; ++i) z[i] -= a * q[i] + (j > 0 ? bPrev * prev[i] : 0.0);
    orthogonalise(basis, z, part);
    const double b = std::sqrt(dot(z, z, part));
    const Eigen::Index k = j + 1;
    const Eigen::VectorXd diag = Eigen::Map<const Eigen::VectorXd>(alpha.data(), k);
    const Eigen::VectorXd sub = Eigen::Map<const Eigen::VectorXd>(beta.data(), k - 1);
    tri.computeFromTridiagonal(diag, sub, Eigen::ComputeEigenvectors);
    out.ritz = tri.eigenvalues()(k - 1);
    out.bottom = tri.eigenvalues()(0);
    out.residual = b * std::abs(tri.eigenvectors()(k - 1, k - 1));
    out.steps = static_cast<int>(k);
    // An invariant subspace (β = 0 to rounding) makes the Ritz values eigenvalues.
    const double scale = std::max(std::abs(out.ritz), std::abs(out.bottom));
    if (!(b > 1e-13 * scale)) {
      out.residual = 0.0;
      break;
    }
    if ((out.residual <= tolerance * out.ritz && out.ritz + out.residual >= floor) || k == maxSteps)
      break;
    beta.push_back(b);
    prev.swap(q);
    q.resize(len);
    for (std::size_t i = 0; i < len; ++i) q[i] = z[i] / b;
  }
  // Ritz vectors of the top and the bottom value; a particle's share of the M-norm is the sum
  // of its squared (scaled) entries.
  const Eigen::Index k = out.steps;
  auto ritzVector = [&](Eigen::Index col, long& where) {
    std::vector<double> y(len, 0.0);
    for (Eigen::Index i = 0; i < k; ++i) {
      const double s = tri.eigenvectors()(i, col);
      const float* v = basis[static_cast<std::size_t>(i)].data();
      for (std::size_t p = 0; p < len; ++p) y[p] += s * static_cast<double>(v[p]);
    }
    double best = -1.0;
    for (std::size_t i = 0; i < n; ++i) {
      double e = 0.0;
      for (int d = 0; d < 3; ++d) {
        if (useT) e += y[3 * i + d] * y[3 * i + d];
        if (useR) e += y[offR + 3 * i + d] * y[offR + 3 * i + d];
      }
      if (e > best) best = e, where = static_cast<long>(i);
    }
    return y;
  };
  ritzVector(0, out.whereBottom);
  out.vector = ritzVector(k - 1, out.where);
  return out;
}

}  // namespace

StableStepPolicy stableStepPolicy(const SolverControls& ctl, bool quasiStatic) {
  StableStepPolicy p;
  p.scaleRotationalInertia = ctl.rotationalInertiaScaling || quasiStatic;
  p.rotationalMargin = ctl.rotationalInertiaScaling ? ctl.rotationalInertiaMargin : 1.0;
  // A forced step below safety × the translational limit needs less scaling: the rotational
  // modes are scaled only as far as that step needs. Measured on the midship block of the
  // warship (docs/ship-models.md): its own step is 4.6× the whole ship's, the inertia scaled
  // 17× more, and the plastic work at 1 ms doubled; forced to the ship's step with this
  // reference, it follows the ship.
  p.referenceOmega = !quasiStatic && ctl.timeStep && *ctl.timeStep > 0.0
                         ? 2.0 * ctl.safetyFactor / *ctl.timeStep
                         : 0.0;
  return p;
}

StableStep estimateStableStep(ShellForces& forces, const LumpedMass& unscaled,
                              const ParticleModel& model, const StressPoints& points,
                              const StableStepPolicy& policy) {
  const int iterations = policy.iterations;
  const double tolerance = policy.tolerance;
  StableStep r;
  // The estimates run on a copy: unscaled for the two blocks, then scaled for the full one.
  LumpedMass mass = unscaled;
  if (mass.inertiaScale != 1.0)
    for (auto& j : mass.inertia) j /= mass.inertiaScale;
  mass.inertiaScale = 1.0;
  // λ_max of each block (0 where the block is not positive).
  auto estimate = [&](const Extremes& e, const char* name) {
    r.products += e.steps;
    // A negative Ritz value is the Rayleigh quotient of a vector: the stiffness is not
    // positive. Rounding leaves the null space (rigid modes, drilling rotations) at O(ε) θ.
    const bool negative = e.bottom < -kIndefiniteFraction * std::abs(e.ritz);
    if (negative && e.whereBottom >= 0 && r.indefiniteParticle < 0) {
      r.indefiniteBlock = name;
      r.indefiniteEigenvalue = e.bottom;
      r.indefiniteParticle = e.whereBottom;
    }
    return negative ? 0.0 : std::max(e.ritz + e.residual, 0.0);
  };
  // The blocks to a looser bound: they do not set the step (the rotational one sets the inertia
  // scaling), and their products are most of the cost (docs/solver.md).
  const double blockTolerance = kBlockToleranceFactor * tolerance;
  const Extremes et = lanczos(forces, mass, Block::kTranslation, iterations, blockTolerance);
  const Extremes er = lanczos(forces, mass, Block::kRotation, iterations, blockTolerance);
  r.omegaTranslational = std::sqrt(estimate(et, "translational"));
  r.omegaRotational = std::sqrt(estimate(er, "rotational"));
  const double omegaRef = std::max(r.omegaTranslational, policy.referenceOmega);
  const double margin = policy.rotationalMargin;
  if (policy.scaleRotationalInertia && omegaRef > 0.0 && margin * r.omegaRotational > omegaRef) {
    const double ratio = margin * r.omegaRotational / omegaRef;
    scaleRotationalInertia(mass, ratio * ratio);
  }
  r.inertiaScale = mass.inertiaScale;
  // The full system starts from the blocks' top Ritz vectors (plus the pseudo-random vector):
  // its highest mode is mostly one of them. Each block's Ritz value is a Rayleigh quotient of
  // the full system too (the rotational one divided by the inertia scale), so the full bound
  // is not accepted below them.
  const double floor = std::max(et.ritz, er.ritz / mass.inertiaScale);
  const Extremes ea =
      lanczos(forces, mass, Block::kAll, iterations, tolerance, floor, &et.vector, &er.vector);
  const double full = estimate(ea, "full");
  // A block's vector of negative energy is one of the full system: no stable step at all. A
  // bound left below the blocks' lower bound after `iterations` steps (not seen) is raised to it.
  const bool positive = full > 0.0 && r.indefiniteParticle < 0;
  r.omegaMax = std::sqrt(positive ? std::max(full, floor) : 0.0);
  r.omegaMaxRitz = std::sqrt(std::max(ea.ritz, 0.0));
  r.limitingParticle = ea.where;
  r.iterations = ea.steps;
  r.critical = r.omegaMax > 0.0 ? 2.0 / r.omegaMax : 0.0;

  r.elementBound = 0.0;
  bool first = true;
  for (std::size_t s = 0; s < points.size(); ++s) {
    const Material& mat = model.materials[model.components[points.component[s]].material];
    const double c =
        std::sqrt(mat.youngsModulus / (mat.density * (1.0 - mat.poissonRatio * mat.poissonRatio)));
    const double b = points.spacing[s] / c;
    if (first || b < r.elementBound) r.elementBound = b;
    first = false;
  }
  return r;
}

GershgorinBound gershgorinStableStep(ShellForces& forces, const LumpedMass& mass,
                                     const ShapeFunctionTable& stressTable) {
  const std::size_t n = mass.mass.size();
  const ParticleColouring c = colourCoupledParticles(stressTable, n);
  std::vector<std::vector<int>> members(c.numColours);
  for (std::size_t i = 0; i < n; ++i) members[c.colour[i]].push_back(static_cast<int>(i));
  // 1/√m per dof: translations the mass, rotations the (scaled) inertia.
  std::vector<double> rootInv(6 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int r = 0; r < 6; ++r) {
      const double m = r < 3 ? mass.mass[i] : mass.inertia[i];
      rootInv[6 * i + r] = m > 0.0 ? 1.0 / std::sqrt(m) : 0.0;
    }
  std::vector<double> rowSum(6 * n, 0.0), du(3 * n, 0.0), dth(3 * n, 0.0), f, m;
  GershgorinBound g;
  for (int col = 0; col < c.numColours; ++col)
    for (int k = 0; k < 6; ++k) {
      std::fill(du.begin(), du.end(), 0.0);
      std::fill(dth.begin(), dth.end(), 0.0);
      for (const int i : members[col]) (k < 3 ? du : dth)[3 * i + k % 3] = 1.0;
      forces.applyStiffness(du, dth, f, m);
      ++g.products;
      // Row 6J + r gets |K(6J+r, 6I+k)| from the one particle I of this colour coupled to J.
#pragma omp parallel for schedule(static)
      for (std::size_t J = 0; J < n; ++J)
        for (int a = c.offset[J]; a < c.offset[J + 1]; ++a) {
          const int I = c.coupled[a];
          if (c.colour[I] != col) continue;
          const double column = rootInv[6 * I + k];
          for (int r = 0; r < 6; ++r) {
            const double v = r < 3 ? f[3 * J + r] : m[3 * J + r - 3];
            rowSum[6 * J + r] += std::fabs(v) * rootInv[6 * J + r] * column;
          }
          break;  // the colouring leaves J at most one coupled particle of this colour
        }
    }
  double lambda = 0.0;
  for (std::size_t q = 0; q < rowSum.size(); ++q)
    if (rowSum[q] > lambda) {
      lambda = rowSum[q];
      g.limitingParticle = static_cast<long>(q / 6);
    }
  g.omegaMax = std::sqrt(lambda);
  g.critical = g.omegaMax > 0.0 ? 2.0 / g.omegaMax : 0.0;
  return g;
}

}  // namespace shiprk
