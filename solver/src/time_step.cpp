// Stable step by power iteration on M⁻¹K (docs/solver.md).
#include "time_step.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace shiprk {

namespace {

enum class Block { kAll, kTranslation, kRotation };

/// Largest eigenvalue of M⁻¹K restricted to a block, by power iteration in the M inner product
/// (the Rayleigh quotient of the last iterate, a lower bound that converges to λ_max).
/// `where` is the particle that dominates the last iterate; a negative eigenvalue is written to
/// `negative` (and 0 returned).
double largestEigenvalue(ShellForces& forces, const LumpedMass& mass, Block block, int iterations,
                         double& negative, long& where) {
  const std::size_t n = mass.mass.size();
  std::vector<double> u(3 * n, 0.0), t(3 * n, 0.0), f, m;
  // Deterministic start vector with every dof excited (a fixed LCG, not std::rand).
  std::uint64_t seed = 0x9E3779B97F4A7C15ull;
  auto next = [&seed]() {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0;
  };
  const bool useT = block != Block::kRotation, useR = block != Block::kTranslation;
  for (std::size_t i = 0; i < 3 * n; ++i) {
    const double a = next(), b = next();
    u[i] = useT ? a : 0.0;
    t[i] = useR ? b : 0.0;
  }
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    // Normalise in the M inner product.
    double mn = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d)
        mn += mass.mass[i] * u[3 * i + d] * u[3 * i + d] +
              mass.inertia[i] * t[3 * i + d] * t[3 * i + d];
    if (!(mn > 0.0)) return 0.0;
    const double s = 1.0 / std::sqrt(mn);
    for (std::size_t i = 0; i < 3 * n; ++i) u[i] *= s, t[i] *= s;
    forces.applyStiffness(u, t, f, m);
    double rq = 0.0;
    for (std::size_t i = 0; i < 3 * n; ++i) {
      if (useT) rq += u[i] * f[i];
      if (useR) rq += t[i] * m[i];
    }
    lambda = rq;
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) {
        u[3 * i + d] = useT ? f[3 * i + d] / mass.mass[i] : 0.0;
        t[3 * i + d] = useR ? m[3 * i + d] / mass.inertia[i] : 0.0;
      }
  }
  {
    // u, t hold M⁻¹K of the last normalised iterate; its M-norm share per particle says where
    // the mode lives: the particle that limits the step, or that carries a non-positive mode.
    if (lambda < 0.0) negative = lambda;
    double best = -1.0;
    for (std::size_t i = 0; i < n; ++i) {
      double e = 0.0;
      for (int d = 0; d < 3; ++d)
        e += mass.mass[i] * u[3 * i + d] * u[3 * i + d] +
             mass.inertia[i] * t[3 * i + d] * t[3 * i + d];
      if (e > best) best = e, where = static_cast<long>(i);
    }
  }
  return std::max(lambda, 0.0);
}

}  // namespace

StableStep estimateStableStep(ShellForces& forces, LumpedMass& mass, const ParticleModel& model,
                              const StressPoints& points, bool scaleRotationalInertia,
                              int iterations, double rotationalMargin, double referenceOmega) {
  StableStep r;
  r.iterations = iterations;
  if (mass.inertiaScale != 1.0)
    for (auto& j : mass.inertia) j /= mass.inertiaScale;
  mass.inertiaScale = 1.0;
  auto estimate = [&](Block b, const char* name) {
    double negative = 0.0;
    long where = -1;
    const double l = largestEigenvalue(forces, mass, b, iterations, negative, where);
    if (b == Block::kAll) r.limitingParticle = where;
    if (negative < 0.0 && where >= 0 && r.indefiniteParticle < 0) {
      r.indefiniteBlock = name;
      r.indefiniteEigenvalue = negative;
      r.indefiniteParticle = where;
    }
    return std::sqrt(l);
  };
  r.omegaTranslational = estimate(Block::kTranslation, "translational");
  r.omegaRotational = estimate(Block::kRotation, "rotational");
  const double omegaRef = std::max(r.omegaTranslational, referenceOmega);
  if (scaleRotationalInertia && omegaRef > 0.0 && rotationalMargin * r.omegaRotational > omegaRef) {
    const double ratio = rotationalMargin * r.omegaRotational / omegaRef;
    mass.inertiaScale = ratio * ratio;
    for (auto& j : mass.inertia) j *= mass.inertiaScale;
  }
  r.inertiaScale = mass.inertiaScale;
  r.omegaMax = estimate(Block::kAll, "full");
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

}  // namespace shiprk
