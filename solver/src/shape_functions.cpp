#include "shape_functions.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "neighbours.hpp"
#include "shiprk/error.hpp"

namespace shiprk {
namespace {

/// w'(r)/r of the cubic B-spline; finite at r = 0 (−8), which keeps ∂φ/∂x regular at a
/// particle that coincides with the evaluation point.
double windowSlopeOverR(double r) {
  if (r <= 0.5) return -8.0 + 12.0 * r;
  if (r < 1.0) return -4.0 * (1.0 - r) * (1.0 - r) / r;
  return 0.0;
}

void checkSupportFactor(double c) {
  if (!(c > 0.0) || !std::isfinite(c))
    throw Error("shape functions: support_factor = " + std::to_string(c) +
                " is invalid; expected a positive number (about 2)");
}

std::string fmtPoint(double x, double y, double z) {
  std::ostringstream s;
  s << "(" << x << ", " << y << ", " << z << ") m";
  return s.str();
}

std::string componentName(const ParticleModel& model, int c) {
  if (c >= 0 && c < static_cast<int>(model.components.size()))
    return "'" + model.components[c].name + "'";
  return std::to_string(c);
}

/// Δ of one cell about a given centre: √2 · the largest centre–node distance.
double cellSpacing(const ParticleModel& model, std::size_t m, const Vec3& c) {
  double dmax2 = 0.0;
  for (int k = model.cellOffset[m]; k < model.cellOffset[m + 1]; ++k) {
    const int n = model.cellNodes[k];
    const double dx = model.x[n] - c[0], dy = model.y[n] - c[1], dz = model.z[n] - c[2];
    dmax2 = std::max(dmax2, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(2.0 * dmax2);
}

/// Fills the table's N (and derivatives if sized) for every point of `nb`; points whose moment
/// matrix is rejected are reported through `failed` (the smallest such index, or −1).
template <class FrameFn>
void fillTable(const ParticleModel& model, const NeighbourLists& nb, std::span<const double> px,
               std::span<const double> py, std::span<const double> pz,
               std::span<const double> support, FrameFn frame, ShapeFunctionTable& table,
               bool derivatives, long& failed, bool quadratic = false) {
  const long np = static_cast<long>(nb.numQueries());
  table.offset = nb.offset;
  table.particle = nb.particle;
  table.N.assign(nb.particle.size(), 0.0);
  table.dNdXi.assign(derivatives ? nb.particle.size() : 0, 0.0);
  table.dNdEta.assign(derivatives ? nb.particle.size() : 0, 0.0);
  failed = -1;
  long firstFailed = std::numeric_limits<long>::max();
#pragma omp parallel for schedule(dynamic, 256) reduction(min : firstFailed)
  for (long p = 0; p < np; ++p) {
    const int b = nb.offset[p], n = nb.offset[p + 1] - b;
    Vec3 e1, e2;
    frame(p, e1, e2);
    const std::span<const int> nbrs(nb.particle.data() + b, n);
    const std::span<double> N(table.N.data() + b, n);
    const std::span<double> dx =
        derivatives ? std::span<double>(table.dNdXi.data() + b, n) : std::span<double>();
    const std::span<double> dy =
        derivatives ? std::span<double>(table.dNdEta.data() + b, n) : std::span<double>();
    const double rc = evaluateShapeFunctions(model, {px[p], py[p], pz[p]}, e1, e2, support[p], nbrs,
                                             N, dx, dy, quadratic);
    if (!(rc >= kMinMomentRcond)) firstFailed = std::min(firstFailed, p);
  }
  if (firstFailed != std::numeric_limits<long>::max()) failed = firstFailed;
}

}  // namespace

double cubicSplineWindow(double r) {
  r = std::abs(r);
  if (r <= 0.5) return 2.0 / 3.0 - 4.0 * r * r + 4.0 * r * r * r;
  if (r < 1.0) {
    const double s = 1.0 - r;
    return 4.0 / 3.0 * s * s * s;  // = 4/3 − 4r + 4r² − (4/3)r³
  }
  return 0.0;
}

namespace {

/// evaluateShapeFunctions with K = 4 (bilinear [1, ξ, η, ξη]) or K = 6 (complete quadratic
/// [1, ξ, η, ξ², ξη, η²]) basis terms.
template <int K>
double evaluateBasis(const ParticleModel& model, const Vec3& x, const Vec3& e1, const Vec3& e2,
                     double support, std::span<const int> neighbours, std::span<double> N,
                     std::span<double> dNdXi, std::span<double> dNdEta) {
  using VecK = Eigen::Matrix<double, K, 1>;
  using MatK = Eigen::Matrix<double, K, K>;
  const std::size_t n = neighbours.size();
  const bool deriv = !dNdXi.empty() && !dNdEta.empty();
  const double a = support, ia = 1.0 / a, ia2 = ia * ia;

  // The basis is scaled by the support (s = ξ/a, t = η/a), so M's entries are O(1) whatever the
  // units; N is unchanged because p(0) = [1 0 0 0] is invariant under that scaling. Derivatives
  // are with respect to the evaluation point x: ξ_I = (X_I − x)·e1 gives ∂ξ_I/∂x1 = −1.
  struct Terms {
    VecK p, px, py;
    double phi, phix, phiy;
  };
  auto terms = [&](int I) {
    Terms t;
    const double dx = model.x[I] - x[0], dy = model.y[I] - x[1], dz = model.z[I] - x[2];
    const double xi = dx * e1[0] + dy * e1[1] + dz * e1[2];
    const double eta = dx * e2[0] + dy * e2[1] + dz * e2[2];
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz) * ia;
    const double A = model.area[I];
    const double s = xi * ia, q = eta * ia;
    t.phi = cubicSplineWindow(r) * A;
    // ∂r/∂x1 = −ξ/(r a²), so ∂φ/∂x1 = −A (w'(r)/r) ξ / a².
    const double wr = windowSlopeOverR(r) * A * ia2;
    t.phix = -wr * xi;
    t.phiy = -wr * eta;
    if constexpr (K == 4) {
      t.p << 1.0, s, q, s * q;
      t.px << 0.0, -ia, 0.0, -q * ia;
      t.py << 0.0, 0.0, -ia, -s * ia;
    } else {
      t.p << 1.0, s, q, s * s, s * q, q * q;
      t.px << 0.0, -ia, 0.0, -2.0 * s * ia, -q * ia, 0.0;
      t.py << 0.0, 0.0, -ia, 0.0, -s * ia, -2.0 * q * ia;
    }
    return t;
  };

  MatK M = MatK::Zero(), Mx = MatK::Zero(), My = MatK::Zero();
  int active = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Terms t = terms(neighbours[k]);
    if (t.phi <= 0.0) continue;
    ++active;
    M.noalias() += t.phi * t.p * t.p.transpose();
    if (deriv) {
      const MatK sym = t.px * t.p.transpose();
      Mx.noalias() += t.phi * (sym + sym.transpose()) + t.phix * t.p * t.p.transpose();
      const MatK symy = t.py * t.p.transpose();
      My.noalias() += t.phi * (symy + symy.transpose()) + t.phiy * t.p * t.p.transpose();
    }
  }
  if (active < K) return 0.0;

  const Eigen::SelfAdjointEigenSolver<MatK> eig(M);
  if (eig.info() != Eigen::Success) return 0.0;
  const VecK lam = eig.eigenvalues();  // ascending
  if (!(lam(K - 1) > 0.0)) return 0.0;
  const double rcond = lam(0) / lam(K - 1);
  if (!(rcond >= kMinMomentRcond)) return std::max(rcond, 0.0);
  const MatK Minv =
      eig.eigenvectors() * lam.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();

  // N_I = bᵀ p_I φ_I with b = M⁻¹ p(0); ∂M⁻¹ = −M⁻¹ ∂M M⁻¹ gives
  // ∂N_I = −(M⁻¹ ∂M b)ᵀ p_I φ_I + bᵀ ∂p_I φ_I + bᵀ p_I ∂φ_I.
  const VecK b = Minv.col(0);
  const VecK cx = Minv * (Mx * b), cy = Minv * (My * b);
  for (std::size_t k = 0; k < n; ++k) {
    const Terms t = terms(neighbours[k]);
    if (t.phi <= 0.0) {
      N[k] = 0.0;
      if (deriv) dNdXi[k] = dNdEta[k] = 0.0;
      continue;
    }
    const double bp = b.dot(t.p);
    N[k] = bp * t.phi;
    if (deriv) {
      dNdXi[k] = (b.dot(t.px) - cx.dot(t.p)) * t.phi + bp * t.phix;
      dNdEta[k] = (b.dot(t.py) - cy.dot(t.p)) * t.phi + bp * t.phiy;
    }
  }
  return rcond;
}

}  // namespace

double evaluateShapeFunctions(const ParticleModel& model, const Vec3& x, const Vec3& e1,
                              const Vec3& e2, double support, std::span<const int> neighbours,
                              std::span<double> N, std::span<double> dNdXi,
                              std::span<double> dNdEta, bool quadratic) {
  return quadratic ? evaluateBasis<6>(model, x, e1, e2, support, neighbours, N, dNdXi, dNdEta)
                   : evaluateBasis<4>(model, x, e1, e2, support, neighbours, N, dNdXi, dNdEta);
}

std::vector<double> stressPointSupportSpacing(const ParticleModel& model,
                                              const StressPoints& points) {
  std::vector<double> d(points.size());
  if (!points.multiplePerCell()) {
    for (std::size_t s = 0; s < points.size(); ++s)
      d[s] = cellSpacing(model, s, {points.x[s], points.y[s], points.z[s]});
    return d;
  }
  // Several points per cell (the Gauss rule): each takes its cell's support, measured about
  // the cell's centroid as for the one-point rule, so the supports are the same in both.
  for (std::size_t m = 0; m + 1 < points.cellPoint.size(); ++m) {
    Vec3 c, normal;
    double area = 0.0;
    model.cellGeometry(m, c, area, normal);
    const double dm = cellSpacing(model, m, c);
    for (int s = points.cellPoint[m]; s < points.cellPoint[m + 1]; ++s) d[s] = dm;
  }
  return d;
}

std::vector<double> particleSupportSpacing(const ParticleModel& model) {
  const std::size_t np = model.numParticles();
  std::vector<double> d(np, 0.0);
  for (std::size_t m = 0; m < model.numCells(); ++m) {
    Vec3 c, normal;
    double area = 0.0;
    model.cellGeometry(m, c, area, normal);
    const double dm = cellSpacing(model, m, c);
    for (int k = model.cellOffset[m]; k < model.cellOffset[m + 1]; ++k) {
      const int I = model.cellNodes[k];
      if (model.memberOffset[I + 1] > model.memberOffset[I] &&
          model.memberComponent[model.memberOffset[I]] == model.cellComponent[m])
        d[I] = std::max(d[I], dm);
    }
  }
  for (std::size_t I = 0; I < np; ++I) {
    if (d[I] > 0.0) continue;
    if (!(model.nominalSpacing > 0.0))
      throw Error("shape functions: particle " + std::to_string(I) + " at " +
                  fmtPoint(model.x[I], model.y[I], model.z[I]) +
                  " lies on no cell of its first component and the model has no nominal "
                  "spacing; every particle must be a node of a cell of its component");
    d[I] = model.nominalSpacing;
  }
  return d;
}

ShapeFunctionTable stressPointShapeFunctions(const ParticleModel& model, const StressPoints& points,
                                             double supportFactor, bool quadratic) {
  checkSupportFactor(supportFactor);
  std::vector<double> support = stressPointSupportSpacing(model, points);
  for (double& s : support) s *= supportFactor;

  const ParticleSearch search(model);
  const NeighbourLists nb = search.query(points.x, points.y, points.z, support, points.component);

  ShapeFunctionTable table;
  long failed = -1;
  auto frame = [&points](long s, Vec3& e1, Vec3& e2) {
    for (int d = 0; d < 3; ++d) {
      e1[d] = points.e1[3 * s + d];
      e2[d] = points.e2[3 * s + d];
    }
  };
  fillTable(model, nb, points.x, points.y, points.z, support, frame, table, true, failed,
            quadratic);
  if (failed >= 0) {
    const std::size_t s = static_cast<std::size_t>(failed);
    const int count = nb.offset[s + 1] - nb.offset[s];
    std::vector<double> scratch(count);
    const double rc = evaluateShapeFunctions(
        model, {points.x[s], points.y[s], points.z[s]},
        {points.e1[3 * s], points.e1[3 * s + 1], points.e1[3 * s + 2]},
        {points.e2[3 * s], points.e2[3 * s + 1], points.e2[3 * s + 2]}, support[s],
        std::span<const int>(nb.particle.data() + nb.offset[s], count), scratch, {}, {}, quadratic);
    std::ostringstream msg;
    msg << "shape functions: stress point " << s << " (cell " << points.cellOf(s)
        << " of component " << componentName(model, points.component[s]) << ") at "
        << fmtPoint(points.x[s], points.y[s], points.z[s])
        << " has a singular moment matrix: " << count
        << " neighbour particle(s) within the support a = " << support[s]
        << " m (reciprocal condition " << rc << ", need >= " << kMinMomentRcond
        << " and at least 4 non-collinear particles); raise solver support_factor (now "
        << supportFactor << ") or refine the particle spacing there";
    throw Error(msg.str());
  }
  return table;
}

ShapeFunctionTable particleShapeFunctions(const ParticleModel& model, double supportFactor) {
  checkSupportFactor(supportFactor);
  const std::size_t np = model.numParticles();
  std::vector<double> support = particleSupportSpacing(model);
  for (double& s : support) s *= supportFactor;
  std::vector<int> comp(np);
  for (std::size_t I = 0; I < np; ++I) {
    if (model.memberOffset[I + 1] == model.memberOffset[I])
      throw Error("shape functions: particle " + std::to_string(I) +
                  " belongs to no component; every particle needs at least one membership");
    comp[I] = model.memberComponent[model.memberOffset[I]];
  }

  const ParticleSearch search(model);
  const NeighbourLists nb = search.query(model.x, model.y, model.z, support, comp);

  // The lamina of a particle: normal = its first fiber, e1 = the global axis least aligned
  // with it, projected (any tangent frame reproduces the same values).
  auto frame = [&model](long I, Vec3& e1, Vec3& e2) {
    const double* f = &model.fiber[3 * model.memberOffset[I]];
    int axis = 0;
    for (int d = 1; d < 3; ++d)
      if (std::abs(f[d]) < std::abs(f[axis])) axis = d;
    Vec3 t{0, 0, 0};
    t[axis] = 1.0;
    const double tn = t[0] * f[0] + t[1] * f[1] + t[2] * f[2];
    for (int d = 0; d < 3; ++d) t[d] -= tn * f[d];
    const double nt = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (int d = 0; d < 3; ++d) e1[d] = t[d] / nt;
    e2 = {f[1] * e1[2] - f[2] * e1[1], f[2] * e1[0] - f[0] * e1[2], f[0] * e1[1] - f[1] * e1[0]};
  };
  ShapeFunctionTable table;
  long failed = -1;
  fillTable(model, nb, model.x, model.y, model.z, support, frame, table, false, failed);
  if (failed >= 0) {
    const std::size_t I = static_cast<std::size_t>(failed);
    const int count = nb.offset[I + 1] - nb.offset[I];
    std::ostringstream msg;
    msg << "shape functions: particle " << I << " (component " << componentName(model, comp[I])
        << ") at " << fmtPoint(model.x[I], model.y[I], model.z[I])
        << " has a singular moment matrix: " << count
        << " neighbour particle(s) within the support a = " << support[I]
        << " m (need at least 4 non-collinear particles); raise solver support_factor (now "
        << supportFactor << ") or refine the particle spacing there";
    throw Error(msg.str());
  }
  return table;
}

}  // namespace shiprk
