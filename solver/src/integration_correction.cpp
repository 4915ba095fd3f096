#include "integration_correction.hpp"

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <tuple>

#include "neighbours.hpp"
#include "shiprk/error.hpp"

namespace shiprk {
namespace {

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// Modified Gram–Schmidt, twice per column (re-orthogonalisation), on `cols` columns of length m
/// stored one after the other in q: the orthonormal basis of a block's null space.
void orthonormaliseColumns(double* q, std::size_t m, int cols) {
  for (int a = 0; a < cols; ++a) {
    double* qa = q + a * m;
    for (int pass = 0; pass < 2; ++pass)
      for (int a2 = 0; a2 < a; ++a2) {
        const double* qb = q + a2 * m;
        double dp = 0.0;
        for (std::size_t i = 0; i < m; ++i) dp += qa[i] * qb[i];
        for (std::size_t i = 0; i < m; ++i) qa[i] -= dp * qb[i];
      }
    double nn = 0.0;
    for (std::size_t i = 0; i < m; ++i) nn += qa[i] * qa[i];
    nn = std::sqrt(nn);
    for (std::size_t i = 0; i < m; ++i) qa[i] /= nn;
  }
}

/// A cell edge of one component; (lo, hi) is the node pair sorted, (a, b) the cell's winding.
struct Edge {
  int component, lo, hi, cell, a, b;
};

/// The edges that belong to exactly one cell of their component: free edges and the lines
/// where the component ends (junctions). Sorted by (component, lo, hi): deterministic.
std::vector<Edge> componentBoundaryEdges(const ParticleModel& model) {
  std::vector<Edge> all;
  all.reserve(model.cellNodes.size());
  for (std::size_t m = 0; m < model.numCells(); ++m) {
    const int b = model.cellOffset[m], e = model.cellOffset[m + 1];
    for (int k = b; k < e; ++k) {
      const int na = model.cellNodes[k], nb = model.cellNodes[k + 1 < e ? k + 1 : b];
      all.push_back({model.cellComponent[m], std::min(na, nb), std::max(na, nb),
                     static_cast<int>(m), na, nb});
    }
  }
  auto key = [](const Edge& x) { return std::make_tuple(x.component, x.lo, x.hi); };
  std::sort(all.begin(), all.end(), [&](const Edge& x, const Edge& y) {
    return key(x) < key(y) || (key(x) == key(y) && x.cell < y.cell);
  });
  std::vector<Edge> boundary;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i + 1;
    while (j < all.size() && key(all[j]) == key(all[i])) ++j;
    if (j - i == 1) boundary.push_back(all[i]);
    i = j;
  }
  return boundary;
}

/// Membership index of every table slot (particle of the slot in the stress point's component).
std::vector<int> slotMemberships(const ParticleModel& model, const StressPoints& points,
                                 const ShapeFunctionTable& table) {
  std::vector<int> member(table.particle.size());
  for (std::size_t s = 0; s < table.numPoints(); ++s)
    for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
      const int k = model.membership(table.particle[j], points.component[s]);
      if (k < 0)
        throw Error("integration correction: stress point " + std::to_string(s) +
                    " has neighbour particle " + std::to_string(table.particle[j]) +
                    " that is not a member of its component; the table does not belong to "
                    "this model");
      member[j] = k;
    }
  return member;
}

/// Two unit tangents of a unit normal n.
void tangentBasis(const double* n, double* t1, double* t2) {
  const double a[3] = {std::fabs(n[0]) < 0.9 ? 1.0 : 0.0, std::fabs(n[0]) < 0.9 ? 0.0 : 1.0, 0.0};
  double c[3] = {a[1] * n[2] - a[2] * n[1], a[2] * n[0] - a[0] * n[2], a[0] * n[1] - a[1] * n[0]};
  const double nc = std::sqrt(dot3(c, c));
  for (int d = 0; d < 3; ++d) t1[d] = c[d] / nc;
  t2[0] = n[1] * t1[2] - n[2] * t1[1];
  t2[1] = n[2] * t1[0] - n[0] * t1[2];
  t2[2] = n[0] * t1[1] - n[1] * t1[0];
}

/// The per-stress-point projection onto the corrections that keep the derivative reproducing
/// conditions Σ_j δ_j p_j = 0, p_j = (1, ξ_j/Δ, η_j/Δ) (Euclidean in the slots: the L2 metric
/// Σ w_s |δ|² has one weight per stress point). Precomputed once.
struct LocalProjection {
  std::vector<double> p1, p2;  ///< per slot: ξ/Δ, η/Δ
  std::vector<double> ginv;    ///< per stress point: (Σ p pᵀ)⁻¹, 9 numbers

  LocalProjection(const ParticleModel& model, const StressPoints& points,
                  const ShapeFunctionTable& table) {
    const std::size_t ns = table.numPoints();
    p1.resize(table.particle.size());
    p2.resize(table.particle.size());
    ginv.resize(9 * ns);
    for (std::size_t s = 0; s < ns; ++s) {
      const double* e1 = &points.e1[3 * s];
      const double* e2 = &points.e2[3 * s];
      const double ih = 1.0 / points.spacing[s];
      Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
      for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
        const int I = table.particle[j];
        const double dx[3] = {model.x[I] - points.x[s], model.y[I] - points.y[s],
                              model.z[I] - points.z[s]};
        p1[j] = dot3(dx, e1) * ih;
        p2[j] = dot3(dx, e2) * ih;
        const Eigen::Vector3d p(1.0, p1[j], p2[j]);
        G += p * p.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(G);
      const Eigen::Vector3d lam = eig.eigenvalues();
      if (!(lam(0) > 1e-12 * lam(2))) {
        std::ostringstream msg;
        msg << "integration correction: stress point " << s << " at (" << points.x[s] << ", "
            << points.y[s] << ", " << points.z[s]
            << ") m has collinear neighbours; the linear reproducing conditions cannot be kept";
        throw Error(msg.str());
      }
      const Eigen::Matrix3d Gi =
          eig.eigenvectors() * lam.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) ginv[9 * s + 3 * r + c] = Gi(r, c);
    }
  }

  /// δ ← δ − p (Σ p pᵀ)⁻¹ Σ p δ for one stress point, both lamina components (stride 2).
  void apply(const ShapeFunctionTable& table, std::size_t s, double* delta) const {
    const double* G = &ginv[9 * s];
    for (int d = 0; d < 2; ++d) {
      double b0 = 0.0, b1 = 0.0, b2 = 0.0;
      for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
        const double v = delta[2 * j + d];
        b0 += v;
        b1 += p1[j] * v;
        b2 += p2[j] * v;
      }
      const double c0 = G[0] * b0 + G[1] * b1 + G[2] * b2;
      const double c1 = G[3] * b0 + G[4] * b1 + G[5] * b2;
      const double c2 = G[6] * b0 + G[7] * b1 + G[8] * b2;
      for (int j = table.offset[s]; j < table.offset[s + 1]; ++j)
        delta[2 * j + d] -= c0 + c1 * p1[j] + c2 * p2[j];
    }
  }
};

using SparseK = Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t>;

/// Sparse Cholesky of K that says how large its factor will be before it is computed
/// (analyzePattern sizes the factor without touching its memory).
class CholeskyFactor : public Eigen::SimplicialLLT<SparseK, Eigen::Lower> {
 public:
  std::size_t predictedNonZeros() const {
    std::size_t nz = static_cast<std::size_t>(m_nonZerosPerCol.size());  // the diagonal
    for (Eigen::Index i = 0; i < m_nonZerosPerCol.size(); ++i)
      nz += static_cast<std::size_t>(m_nonZerosPerCol[i]);
    return nz;
  }
};

/// The lower triangle of K = Aᵀ W P A + diag(ε) (2 unknowns per membership: the multipliers
/// along its tangents t1, t2) in compressed columns. Per stress point s with slots j, j' the
/// block of (member[j'], member[j]) is w_s (δ_jj' − p_j'ᵀ G_s⁻¹ p_j) R_j'ᵀ R_j, the same
/// operator that the matrix-free product applies. Assembled serially in stress point order:
/// deterministic.
SparseK assembleK(std::size_t nk, const ShapeFunctionTable& table, const std::vector<int>& member,
                  const std::vector<int>& gatherOffset, const std::vector<int>& gatherSlot,
                  const std::vector<double>& R, const LocalProjection& proj,
                  const std::vector<double>& weight, const std::vector<double>& eps) {
  const std::size_t ns = table.numPoints(), nslot = table.particle.size();
  std::vector<int> slotPoint(nslot);
  for (std::size_t s = 0; s < ns; ++s)
    for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) slotPoint[j] = static_cast<int>(s);
  // Block pattern: per membership k, itself and the memberships k2 > k that share a stress
  // point with it, ascending.
  std::vector<std::int64_t> adjOffset(nk + 1, 0);
  std::vector<int> adj, mark(nk, -1);
  for (std::size_t k = 0; k < nk; ++k) {
    adjOffset[k] = static_cast<std::int64_t>(adj.size());
    adj.push_back(static_cast<int>(k));
    mark[k] = static_cast<int>(k);
    for (int q = gatherOffset[k]; q < gatherOffset[k + 1]; ++q) {
      const int s = slotPoint[gatherSlot[q]];
      for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
        const int k2 = member[j];
        if (k2 > static_cast<int>(k) && mark[k2] != static_cast<int>(k)) {
          mark[k2] = static_cast<int>(k);
          adj.push_back(k2);
        }
      }
    }
    std::sort(adj.begin() + adjOffset[k] + 1, adj.end());
  }
  adjOffset[nk] = static_cast<std::int64_t>(adj.size());
  // Columns 2k: rows 2k, 2k+1, then 2k2, 2k2+1 per k2; columns 2k+1: row 2k+1, then the same.
  const std::int64_t n = static_cast<std::int64_t>(2 * nk);
  std::vector<std::int64_t> colStart(n + 1, 0);
  for (std::size_t k = 0; k < nk; ++k) {
    const std::int64_t na = adjOffset[k + 1] - adjOffset[k];
    colStart[2 * k + 1] = colStart[2 * k] + 2 * na;
    colStart[2 * k + 2] = colStart[2 * k + 1] + 2 * na - 1;
  }
  SparseK K(n, n);
  K.resizeNonZeros(colStart[n]);
  std::int64_t* outer = K.outerIndexPtr();
  std::int64_t* inner = K.innerIndexPtr();
  double* val = K.valuePtr();
  std::copy(colStart.begin(), colStart.end(), outer);
  std::fill(val, val + colStart[n], 0.0);
  for (std::size_t k = 0; k < nk; ++k) {
    std::int64_t c0 = colStart[2 * k], c1 = colStart[2 * k + 1];
    inner[c0++] = 2 * k;
    inner[c0++] = 2 * k + 1;
    inner[c1++] = 2 * k + 1;
    for (std::int64_t a = adjOffset[k] + 1; a < adjOffset[k + 1]; ++a) {
      inner[c0++] = 2 * adj[a];
      inner[c0++] = 2 * adj[a] + 1;
      inner[c1++] = 2 * adj[a];
      inner[c1++] = 2 * adj[a] + 1;
    }
  }
  for (std::size_t s = 0; s < ns; ++s) {
    const int b = table.offset[s], e = table.offset[s + 1];
    const double* G = &proj.ginv[9 * s];
    const double w = weight[s];
    for (int j = b; j < e; ++j) {
      const int k = member[j];
      const double q0 = G[0] + G[1] * proj.p1[j] + G[2] * proj.p2[j];
      const double q1 = G[3] + G[4] * proj.p1[j] + G[5] * proj.p2[j];
      const double q2 = G[6] + G[7] * proj.p1[j] + G[8] * proj.p2[j];
      const double* Rj = &R[4 * j];
      for (int j2 = b; j2 < e; ++j2) {
        const int k2 = member[j2];
        if (k2 < k) continue;
        const double c = w * ((j2 == j ? 1.0 : 0.0) - (q0 + q1 * proj.p1[j2] + q2 * proj.p2[j2]));
        const double* Rr = &R[4 * j2];
        // B(r, c) = c Σ_a R_j2[a][r] R_j[a][c], R[a][b] at 4j + 2a + b.
        const double B00 = c * (Rr[0] * Rj[0] + Rr[2] * Rj[2]);
        const double B01 = c * (Rr[0] * Rj[1] + Rr[2] * Rj[3]);
        const double B10 = c * (Rr[1] * Rj[0] + Rr[3] * Rj[2]);
        const double B11 = c * (Rr[1] * Rj[1] + Rr[3] * Rj[3]);
        if (k2 == k) {
          val[colStart[2 * k]] += B00;
          val[colStart[2 * k] + 1] += B10;
          val[colStart[2 * k + 1]] += B11;
        } else {
          const std::int64_t a =
              std::lower_bound(adj.begin() + adjOffset[k] + 1, adj.begin() + adjOffset[k + 1], k2) -
              (adj.begin() + adjOffset[k]);
          const std::int64_t p0 = colStart[2 * k] + 2 * a, p1 = colStart[2 * k + 1] + 2 * a - 1;
          val[p0] += B00;
          val[p0 + 1] += B10;
          val[p1] += B01;
          val[p1 + 1] += B11;
        }
      }
    }
  }
  for (std::size_t k = 0; k < nk; ++k) {
    val[colStart[2 * k]] += eps[k];
    val[colStart[2 * k + 1]] += eps[k];
  }
  return K;
}

/// The coarse space of the two-level preconditioner: per component (its memberships with stress
/// points, in the tangent coordinates (ξ, η) of its first membership) the tensor-product cubic
/// B-splines on a uniform grid of spacing H = ratio · sqrt(area / memberships), nodes one
/// spacing beyond the bounding box so that the splines reproduce cubics on it. Z maps coarse
/// coefficients (2 per node, the two tangent multipliers) to the fine unknowns. Serial,
/// deterministic numbering.
struct CoarseSpace {
  SparseK Z;
  /// Per component without the Tikhonov term: its coarse nodes [first, first + count) and an
  /// orthonormal basis (3 × count, modified Gram–Schmidt) of the linear fields on them, Kc's
  /// null space there (cubic B-splines reproduce linear fields with the nodal values).
  struct NullBlock {
    std::int64_t first = 0, count = 0;
    std::vector<double> q;
  };
  std::vector<NullBlock> null;

  /// Removes the linear fields from coarse coefficients (both tangent components).
  void deflate(Eigen::VectorXd& v) const {
    for (const NullBlock& b : null)
      for (int d = 0; d < 2; ++d)
        for (int a = 0; a < 3; ++a) {
          const double* q = &b.q[a * b.count];
          double dp = 0.0;
          for (std::int64_t i = 0; i < b.count; ++i) dp += q[i] * v[2 * (b.first + i) + d];
          for (std::int64_t i = 0; i < b.count; ++i) v[2 * (b.first + i) + d] -= dp * q[i];
        }
  }
};

double cubicBSpline(double u) {
  const double a = std::fabs(u);
  if (a >= 2.0) return 0.0;
  if (a >= 1.0) return (2.0 - a) * (2.0 - a) * (2.0 - a) / 6.0;
  return (4.0 - 6.0 * a * a + 3.0 * a * a * a) / 6.0;
}

CoarseSpace bsplineCoarseSpace(const ParticleModel& model, const StressPoints& points,
                               const std::vector<double>& W, const std::vector<double>& eps,
                               const std::vector<double>& T, double ratio) {
  const std::size_t nk = model.numMemberships();
  std::vector<int> particleOf(nk);
  for (std::size_t i = 0; i < model.numParticles(); ++i)
    for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k)
      particleOf[k] = static_cast<int>(i);
  const std::size_t nc = model.components.size();
  std::vector<std::vector<int>> byComponent(nc);
  std::vector<char> regularised(nc, 0);
  for (std::size_t k = 0; k < nk; ++k) {
    if (W[k] == 0.0) continue;
    byComponent[model.memberComponent[k]].push_back(static_cast<int>(k));
    if (eps[k] > 0.0) regularised[model.memberComponent[k]] = 1;
  }
  std::vector<double> area(nc, 0.0);
  for (std::size_t s = 0; s < points.size(); ++s) area[points.component[s]] += points.weight[s];
  using Triplet = Eigen::Triplet<double, std::int64_t>;
  std::vector<Triplet> trip;
  std::int64_t nodes = 0;
  std::vector<CoarseSpace::NullBlock> null;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::vector<int>& ks = byComponent[c];
    if (ks.empty()) continue;
    const double* t1 = &T[6 * ks[0]];
    const double* t2 = t1 + 3;
    const Vec3 x0 = model.position(particleOf[ks[0]]);
    std::vector<double> xi(ks.size()), eta(ks.size());
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (std::size_t i = 0; i < ks.size(); ++i) {
      const Vec3 x = model.position(particleOf[ks[i]]);
      const double d[3] = {x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]};
      xi[i] = dot3(d, t1);
      eta[i] = dot3(d, t2);
      lo[0] = std::min(lo[0], xi[i]);
      hi[0] = std::max(hi[0], xi[i]);
      lo[1] = std::min(lo[1], eta[i]);
      hi[1] = std::max(hi[1], eta[i]);
    }
    const double H = ratio * std::sqrt(area[c] / static_cast<double>(ks.size()));
    const int mx = static_cast<int>(std::ceil((hi[0] - lo[0]) / H)) + 3;
    const int my = static_cast<int>(std::ceil((hi[1] - lo[1]) / H)) + 3;
    std::vector<std::int64_t> id(static_cast<std::size_t>(mx) * my, -1);
    std::vector<double> nodeA, nodeB;
    for (std::size_t i = 0; i < ks.size(); ++i) {
      const double u = (xi[i] - lo[0]) / H + 1.0, v = (eta[i] - lo[1]) / H + 1.0;
      const int iu = static_cast<int>(std::floor(u)), iv = static_cast<int>(std::floor(v));
      for (int a = iu - 1; a <= iu + 2; ++a) {
        if (a < 0 || a >= mx) continue;
        const double bx = cubicBSpline(u - a);
        if (bx == 0.0) continue;
        for (int b = iv - 1; b <= iv + 2; ++b) {
          if (b < 0 || b >= my) continue;
          const double w = bx * cubicBSpline(v - b);
          if (w == 0.0) continue;
          std::int64_t& node = id[static_cast<std::size_t>(a) * my + b];
          if (node < 0) {
            node = nodes++;
            nodeA.push_back(a);
            nodeB.push_back(b);
          }
          for (int d = 0; d < 2; ++d) trip.emplace_back(2 * ks[i] + d, 2 * node + d, w);
        }
      }
    }
    if (regularised[c] || nodeA.size() < 3) continue;
    CoarseSpace::NullBlock blk;
    blk.count = static_cast<std::int64_t>(nodeA.size());
    blk.first = nodes - blk.count;
    const std::size_t m = nodeA.size();
    blk.q.resize(3 * m);
    for (std::size_t i = 0; i < m; ++i) {
      blk.q[i] = 1.0;
      blk.q[m + i] = nodeA[i];
      blk.q[2 * m + i] = nodeB[i];
    }
    orthonormaliseColumns(blk.q.data(), m, 3);
    null.push_back(std::move(blk));
  }
  CoarseSpace cs;
  cs.null = std::move(null);
  cs.Z.resize(static_cast<std::int64_t>(2 * nk), 2 * nodes);
  cs.Z.setFromTriplets(trip.begin(), trip.end());
  return cs;
}

/// K's null space on the components without the Tikhonov term: the linear fields
/// m_d(x) = α + β ξ + γ η per tangent component d over the memberships with stress points, an
/// orthonormal basis (modified Gram–Schmidt, twice) per component. b is orthogonal to it in
/// exact arithmetic; its round-off part cannot be reduced by any CG, and a strong
/// preconditioner amplifies it (the coarse solve maps it onto the smoothest coarse modes):
/// the two-level CG then stalls at 1e-11 and diverges. Projecting it out of b and of the
/// preconditioner's input and output removes that.
struct FineNullSpace {
  struct Block {
    std::vector<int> k;     ///< memberships
    std::vector<double> q;  ///< 3 × k.size()
  };
  std::vector<Block> blocks;

  FineNullSpace(const ParticleModel& model, const std::vector<double>& W,
                const std::vector<double>& eps, const std::vector<double>& T) {
    const std::size_t nk = model.numMemberships();
    std::vector<int> particleOf(nk);
    for (std::size_t i = 0; i < model.numParticles(); ++i)
      for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k)
        particleOf[k] = static_cast<int>(i);
    std::vector<Block> byComponent(model.components.size());
    std::vector<char> regularised(model.components.size(), 0);
    for (std::size_t k = 0; k < nk; ++k) {
      if (W[k] == 0.0) continue;
      byComponent[model.memberComponent[k]].k.push_back(static_cast<int>(k));
      if (eps[k] > 0.0) regularised[model.memberComponent[k]] = 1;
    }
    for (std::size_t c = 0; c < byComponent.size(); ++c) {
      Block& blk = byComponent[c];
      const std::size_t m = blk.k.size();
      if (m < 3 || regularised[c]) continue;
      const double* t1 = &T[6 * blk.k[0]];
      const double* t2 = t1 + 3;
      const Vec3 x0 = model.position(particleOf[blk.k[0]]);
      blk.q.resize(3 * m);
      for (std::size_t i = 0; i < m; ++i) {
        const Vec3 x = model.position(particleOf[blk.k[i]]);
        const double d[3] = {x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]};
        blk.q[i] = 1.0;
        blk.q[m + i] = dot3(d, t1);
        blk.q[2 * m + i] = dot3(d, t2);
      }
      orthonormaliseColumns(blk.q.data(), m, 3);
      blocks.push_back(std::move(blk));
    }
  }

  /// v ← v − Q Qᵀ v per block and tangent component (2 unknowns per membership).
  void project(double* v) const {
    for (const Block& blk : blocks) {
      const std::size_t m = blk.k.size();
      for (int d = 0; d < 2; ++d)
        for (int a = 0; a < 3; ++a) {
          const double* q = &blk.q[a * m];
          double dp = 0.0;
          for (std::size_t i = 0; i < m; ++i) dp += q[i] * v[2 * blk.k[i] + d];
          for (std::size_t i = 0; i < m; ++i) v[2 * blk.k[i] + d] -= dp * q[i];
        }
    }
  }
};

}  // namespace

std::vector<double> vciBoundaryIntegral(const ParticleModel& model, const StressPoints& points,
                                        double supportFactor, std::size_t* edgeCount) {
  const std::vector<Edge> edges = componentBoundaryEdges(model);
  if (edgeCount) *edgeCount = edges.size();
  const std::vector<double> spacing = stressPointSupportSpacing(model, points);

  // Two Gauss points per edge, at mid ± (L/2)/√3, weight L/2 each.
  const std::size_t ng = 2 * edges.size();
  std::vector<double> gx(ng), gy(ng), gz(ng), radius(ng), gw(ng), nu(3 * ng);
  std::vector<int> comp(ng);
  std::vector<std::size_t> edgePoint(edges.size());
  const double g = 1.0 / std::sqrt(3.0);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const Edge& E = edges[e];
    const Vec3 pa = model.position(E.a), pb = model.position(E.b);
    const double t[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
    const double len = std::sqrt(dot3(t, t));
    // Outward in-plane normal: t × e3 of the edge's cell, turned away from the cell centroid
    // (the winding convention then does not matter).
    // The frame of the edge's cell's stress point nearest to the edge's middle (its centroid
    // with one point per cell).
    std::size_t sc = static_cast<std::size_t>(points.firstPoint(E.cell));
    double best = std::numeric_limits<double>::infinity();
    for (int q = points.firstPoint(E.cell); q < points.firstPoint(E.cell + 1); ++q) {
      const double dq[3] = {0.5 * (pa[0] + pb[0]) - points.x[q],
                            0.5 * (pa[1] + pb[1]) - points.y[q],
                            0.5 * (pa[2] + pb[2]) - points.z[q]};
      if (dot3(dq, dq) < best) best = dot3(dq, dq), sc = static_cast<std::size_t>(q);
    }
    edgePoint[e] = sc;
    const double* e3 = &points.e3[3 * sc];
    double n[3] = {t[1] * e3[2] - t[2] * e3[1], t[2] * e3[0] - t[0] * e3[2],
                   t[0] * e3[1] - t[1] * e3[0]};
    const double nn = std::sqrt(dot3(n, n));
    const double out[3] = {0.5 * (pa[0] + pb[0]) - points.x[sc],
                           0.5 * (pa[1] + pb[1]) - points.y[sc],
                           0.5 * (pa[2] + pb[2]) - points.z[sc]};
    const double sign = dot3(n, out) < 0.0 ? -1.0 : 1.0;
    for (int q = 0; q < 2; ++q) {
      const std::size_t i = 2 * e + q;
      const double f = 0.5 + (q == 0 ? -0.5 : 0.5) * g;
      gx[i] = pa[0] + f * t[0];
      gy[i] = pa[1] + f * t[1];
      gz[i] = pa[2] + f * t[2];
      radius[i] = supportFactor * spacing[sc];
      gw[i] = 0.5 * len;
      comp[i] = E.component;
      for (int d = 0; d < 3; ++d) nu[3 * i + d] = sign * n[d] / nn;
    }
  }

  const ParticleSearch search(model);
  const NeighbourLists nb = search.query(gx, gy, gz, radius, comp);
  std::vector<double> B(3 * model.numMemberships(), 0.0);
  std::vector<double> N;
  for (std::size_t i = 0; i < ng; ++i) {
    const int b = nb.offset[i], cnt = nb.offset[i + 1] - b;
    N.assign(cnt, 0.0);
    const std::size_t cell = edgePoint[i / 2];
    const Vec3 e1{points.e1[3 * cell], points.e1[3 * cell + 1], points.e1[3 * cell + 2]};
    const Vec3 e2{points.e2[3 * cell], points.e2[3 * cell + 1], points.e2[3 * cell + 2]};
    const std::span<const int> nbrs(nb.particle.data() + b, cnt);
    const double rc =
        evaluateShapeFunctions(model, {gx[i], gy[i], gz[i]}, e1, e2, radius[i], nbrs, N, {}, {});
    if (!(rc >= kMinMomentRcond)) {
      const Edge& E = edges[i / 2];
      std::ostringstream msg;
      msg << "integration correction: boundary edge " << E.a << "-" << E.b << " of cell " << E.cell
          << " (component " << E.component << ") has a singular moment matrix at its "
          << "Gauss point (" << gx[i] << ", " << gy[i] << ", " << gz[i] << ") m: " << cnt
          << " neighbour particle(s) within a = " << radius[i]
          << " m; raise solver support_factor or refine the particle spacing there";
      throw Error(msg.str());
    }
    for (int j = 0; j < cnt; ++j) {
      const int k = model.membership(nbrs[j], comp[i]);
      for (int d = 0; d < 3; ++d) B[3 * k + d] += N[j] * nu[3 * i + d] * gw[i];
    }
  }
  return B;
}

std::vector<double> vciDomainIntegral(const ParticleModel& model, const StressPoints& points,
                                      const ShapeFunctionTable& table) {
  const std::vector<int> member = slotMemberships(model, points, table);
  std::vector<double> D(3 * model.numMemberships(), 0.0);
  for (std::size_t s = 0; s < table.numPoints(); ++s) {
    const double* e1 = &points.e1[3 * s];
    const double* e2 = &points.e2[3 * s];
    const double* e3 = &points.e3[3 * s];
    const double w = points.weight[s];
    // κ_s = div_s y = Σ_J (N_J,ξ y_J·e1 + N_J,η y_J·e2): zero on flat components.
    double kappa = 0.0;
    for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
      const double* y = &model.fiber[3 * member[j]];
      kappa += table.dNdXi[j] * dot3(y, e1) + table.dNdEta[j] * dot3(y, e2);
    }
    for (int j = table.offset[s]; j < table.offset[s + 1]; ++j)
      for (int d = 0; d < 3; ++d)
        D[3 * member[j] + d] +=
            w * (table.dNdXi[j] * e1[d] + table.dNdEta[j] * e2[d] - table.N[j] * kappa * e3[d]);
  }
  return D;
}

VciReport applyVariationalConsistency(const ParticleModel& model, const StressPoints& points,
                                      ShapeFunctionTable& table, double supportFactor,
                                      const VciOptions& options) {
  if (table.numPoints() != points.size() || table.dNdXi.size() != table.particle.size() ||
      table.dNdEta.size() != table.particle.size())
    throw Error("integration correction: the shape-function table has " +
                std::to_string(table.numPoints()) + " points and " +
                std::to_string(table.dNdXi.size()) + " derivative slots; expected the " +
                std::to_string(points.size()) + " stress points with derivatives");
  VciReport rep;
  const std::size_t nk = model.numMemberships();
  const std::size_t nslot = table.particle.size();
  const std::vector<int> member = slotMemberships(model, points, table);
  const std::vector<double> B =
      vciBoundaryIntegral(model, points, supportFactor, &rep.boundaryEdges);
  const std::vector<double> D = vciDomainIntegral(model, points, table);

  // Target: the tangential part of the mismatch (the normal part is the curvature term).
  std::vector<double> r(3 * nk), W(nk, 0.0);
  for (std::size_t s = 0; s < table.numPoints(); ++s)
    for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) W[member[j]] += points.weight[s];
  for (std::size_t k = 0; k < nk; ++k) {
    const double* y = &model.fiber[3 * k];
    double rk[3];
    for (int d = 0; d < 3; ++d) rk[d] = B[3 * k + d] - D[3 * k + d];
    const double rn = dot3(rk, y);
    rep.normalMismatchDropped = std::max(rep.normalMismatchDropped, std::fabs(rn));
    for (int d = 0; d < 3; ++d) r[3 * k + d] = rk[d] - rn * y[d];
    rep.mismatchBefore = std::max(rep.mismatchBefore, std::sqrt(dot3(&r[3 * k], &r[3 * k])));
    if (W[k] == 0.0 && dot3(&r[3 * k], &r[3 * k]) > 0.0) ++rep.uncorrectable;
  }

  // Slot corrections δ (2 per slot: along e1_s, e2_s).
  std::vector<double> delta(2 * nslot, 0.0);
  // Lifts per-membership 3-D vectors u_k to the slots: δ_j = (e1_s·u_k, e2_s·u_k).
  auto lift = [&](const std::vector<double>& u) {
    for (std::size_t s = 0; s < table.numPoints(); ++s) {
      const double* e1 = &points.e1[3 * s];
      const double* e2 = &points.e2[3 * s];
      for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
        const double* uk = &u[3 * member[j]];
        delta[2 * j] = dot3(e1, uk);
        delta[2 * j + 1] = dot3(e2, uk);
      }
    }
  };

  if (options.mode == VciMode::kConstant) {
    std::vector<double> c(3 * nk, 0.0);
    for (std::size_t k = 0; k < nk; ++k)
      if (W[k] > 0.0)
        for (int d = 0; d < 3; ++d) c[3 * k + d] = r[3 * k + d] / W[k];
    lift(c);
  } else {
    // Minimise Σ_s w_s Σ_I |δ_I(s)|² subject to Σ_s w_s δ_I(s) = r_I (per membership, in its
    // tangent plane) and Σ_I δ_I(s) p_I = 0 (per stress point). Lagrange: δ = P_s(lift μ),
    // μ_k = T_k m_k with T_k the membership's tangent basis, and A P Aᵀ m = Tᵀ r, symmetric
    // positive semi-definite (null space: linear fields m, to which r is orthogonal by the
    // reproducing property of N and ∇N). Preconditioned CG with 1/W_k.
    const LocalProjection proj(model, points, table);
    // Curved components: Tikhonov term ε W_k on their memberships (see VciOptions).
    std::vector<char> curved(model.components.size(), 0);
    for (std::size_t s = 0; s < points.size(); ++s) {
      const int c = points.component[s];
      const double* e3 = &points.e3[3 * s];
      for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
        const double* y = &model.fiber[3 * member[j]];
        if (dot3(y, e3) < 1.0 - 1e-12) curved[c] = 1;
      }
    }
    std::vector<double> eps(nk, 0.0);
    for (std::size_t k = 0; k < nk; ++k)
      if (curved[model.memberComponent[k]]) eps[k] = options.curvedRegularisation * W[k];
    std::vector<double> T(6 * nk);
    for (std::size_t k = 0; k < nk; ++k)
      tangentBasis(&model.fiber[3 * k], &T[6 * k], &T[6 * k + 3]);
    // Per slot j (stress point s, membership k) the 2×2 block R_j[a][b] = e_a(s)·t_b(k) that
    // lifts the membership's tangent multipliers m_k to the slot's lamina components, and the
    // slots of each membership in ascending order (a gather, so that the products below are
    // summed in a fixed order for any thread count, and run in parallel).
    const std::size_t ns = table.numPoints();
    std::vector<double> R(4 * nslot);
#pragma omp parallel for schedule(static)
    for (std::size_t s = 0; s < ns; ++s) {
      const double* e1 = &points.e1[3 * s];
      const double* e2 = &points.e2[3 * s];
      for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
        const double* t1 = &T[6 * member[j]];
        const double* t2 = t1 + 3;
        R[4 * j] = dot3(e1, t1);
        R[4 * j + 1] = dot3(e1, t2);
        R[4 * j + 2] = dot3(e2, t1);
        R[4 * j + 3] = dot3(e2, t2);
      }
    }
    std::vector<int> gatherOffset(nk + 1, 0), gatherSlot(nslot);
    for (std::size_t j = 0; j < nslot; ++j) ++gatherOffset[member[j] + 1];
    for (std::size_t k = 0; k < nk; ++k) gatherOffset[k + 1] += gatherOffset[k];
    {
      std::vector<int> fill(gatherOffset.begin(), gatherOffset.end() - 1);
      for (std::size_t j = 0; j < nslot; ++j) gatherSlot[fill[member[j]]++] = static_cast<int>(j);
    }
    // K m: lift to the slots, project per stress point, weight, gather per membership.
    std::vector<double> g(2 * nslot);
    auto applyK = [&](const std::vector<double>& m, std::vector<double>& out) {
#pragma omp parallel for schedule(static)
      for (std::size_t s = 0; s < ns; ++s) {
        const int b = table.offset[s], e = table.offset[s + 1];
        for (int j = b; j < e; ++j) {
          const double* mk = &m[2 * member[j]];
          const double* Rj = &R[4 * j];
          delta[2 * j] = Rj[0] * mk[0] + Rj[1] * mk[1];
          delta[2 * j + 1] = Rj[2] * mk[0] + Rj[3] * mk[1];
        }
        proj.apply(table, s, delta.data());
        const double w = points.weight[s];
        for (int j = b; j < e; ++j) {
          const double* Rj = &R[4 * j];
          const double d0 = w * delta[2 * j], d1 = w * delta[2 * j + 1];
          g[2 * j] = Rj[0] * d0 + Rj[2] * d1;
          g[2 * j + 1] = Rj[1] * d0 + Rj[3] * d1;
        }
      }
#pragma omp parallel for schedule(static)
      for (std::size_t k = 0; k < nk; ++k) {
        double o0 = eps[k] * m[2 * k], o1 = eps[k] * m[2 * k + 1];
        for (int q = gatherOffset[k]; q < gatherOffset[k + 1]; ++q) {
          const int j = gatherSlot[q];
          o0 += g[2 * j];
          o1 += g[2 * j + 1];
        }
        out[2 * k] = o0;
        out[2 * k + 1] = o1;
      }
    };
    const std::size_t n = 2 * nk;
    std::vector<double> b(n), x(n, 0.0), res(n), z(n), p(n), Kp(n);
    for (std::size_t k = 0; k < nk; ++k) {
      b[2 * k] = dot3(&T[6 * k], &r[3 * k]);
      b[2 * k + 1] = dot3(&T[6 * k + 3], &r[3 * k]);
    }
    // Preconditioner 1/W_k (W_k = Σ_s w_s over the membership's stress points). Tried and
    // dropped (docs/performance.md): the exact 2×2 diagonal blocks of K (887 iterations instead
    // of 865 on the 10 000-particle plate) and deflation of the polynomial fields of degree
    // 2..10 per flat component (492 iterations, but 3× the CPU time).
    auto jacobi = [&](const std::vector<double>& v, std::vector<double>& out) {
#pragma omp parallel for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        const double wk = W[i / 2];
        out[i] = wk > 0.0 ? v[i] / wk : 0.0;
      }
    };
    // Dot products as fixed chunks summed in order: the same bits for any thread count.
    constexpr std::size_t kChunk = 2048;
    const std::size_t nchunks = (n + kChunk - 1) / kChunk;
    std::vector<double> partial(nchunks);
    auto dotn = [&](const std::vector<double>& u, const std::vector<double>& v) {
#pragma omp parallel for schedule(static)
      for (std::size_t c = 0; c < nchunks; ++c) {
        double acc = 0.0;
        const std::size_t e = std::min(n, (c + 1) * kChunk);
        for (std::size_t i = c * kChunk; i < e; ++i) acc += u[i] * v[i];
        partial[c] = acc;
      }
      double acc = 0.0;
      for (std::size_t c = 0; c < nchunks; ++c) acc += partial[c];
      return acc;
    };
    const double bnorm = std::sqrt(dotn(b, b));
    const int maxIt = options.maxIterations > 0
                          ? options.maxIterations
                          : static_cast<int>(std::max<std::size_t>(1000, 20 * n));
    // Preconditioned CG from x = 0; the stop is the true residual of K (matrix-free) for
    // either preconditioner.
    auto cg = [&](const auto& prec, int cap) {
      std::fill(x.begin(), x.end(), 0.0);
      rep.iterations = 0;
      if (!(bnorm > 0.0)) return true;
      res = b;
      prec(res, z);
      p = z;
      double rz = dotn(res, z);
      for (int it = 0; it < cap; ++it) {
        applyK(p, Kp);
        const double pKp = dotn(p, Kp);
        if (!(pKp > 0.0)) break;  // only the null space is left: as far as it goes
        const double alpha = rz / pKp;
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
          x[i] += alpha * p[i];
          res[i] -= alpha * Kp[i];
        }
        rep.iterations = it + 1;
        if (std::sqrt(dotn(res, res)) <= options.tolerance * bnorm) return true;
        prec(res, z);
        const double rzNew = dotn(res, z);
        const double beta = rzNew / rz;
        rz = rzNew;
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) p[i] = z[i] + beta * p[i];
      }
      return false;
    };
    rep.converged = false;
    const std::vector<double> b0 = b;
    if (options.solver == VciSolver::kTwoLevel && bnorm > 0.0 && n <= options.twoLevelMaxUnknowns) {
      // A two-grid cycle: damped Jacobi sweeps around a coarse correction in a cubic B-spline
      // space (spacing H = coarseRatio × the particle spacing, per component), Kc = Zᵀ K Z
      // factored. The smooth part of the spectrum, where the Jacobi CG spends its iterations,
      // is solved on the coarse grid; the iterations no longer grow with the particle count.
      // Kc has the linear fields as null space on flat components (the splines reproduce
      // them): its diagonal is raised by the relative shift kCoarseShift, and the linear
      // fields are projected out of the coarse right-hand side and solution, so that the
      // coarse correction is Kc's pseudo-inverse (bounded: the round-off part of the residual
      // along the null space is not amplified). Pinning three coarse nodes instead leaves
      // holes in the coarse space (231 iterations instead of 65 on the 10 000-particle plate, both
      // measured before the projection of b below).
      // The stop is the true residual of K, so the preconditioner changes the iterations
      // only, not the answer.
      constexpr double kCoarseShift = 1e-10;
      const FineNullSpace fineNull(model, W, eps, T);
      fineNull.project(b.data());  // restored below if the Jacobi CG runs instead
      const SparseK Kmat =
          assembleK(nk, table, member, gatherOffset, gatherSlot, R, proj, points.weight, eps);
      rep.matrixNonZeros = static_cast<std::size_t>(Kmat.nonZeros());
      const CoarseSpace cs = bsplineCoarseSpace(model, points, W, eps, T, options.coarseRatio);
      SparseK Kc;
      {
        const SparseK Kfull = Kmat.selfadjointView<Eigen::Lower>();
        const SparseK KZ = Kfull * cs.Z;
        Kc = SparseK(cs.Z.transpose()) * KZ;
      }
      for (Eigen::Index col = 0; col < Kc.outerSize(); ++col)
        for (SparseK::InnerIterator it(Kc, col); it; ++it)
          if (it.row() == col) it.valueRef() *= 1.0 + kCoarseShift;
      rep.coarseUnknowns = static_cast<std::size_t>(Kc.rows());
      CholeskyFactor factor;
      factor.analyzePattern(Kc);
      rep.factorNonZeros = factor.predictedNonZeros();
      if (factor.info() == Eigen::Success && rep.factorNonZeros <= options.maxFactorNonZeros) {
        factor.factorize(Kc);
        if (factor.info() == Eigen::Success) {
          const SparseK Zt = cs.Z.transpose();
          Eigen::VectorXd rc(Kc.rows());
          auto coarse = [&](const std::vector<double>& in, std::vector<double>& out) {
            const Eigen::Map<const Eigen::VectorXd> rin(in.data(), static_cast<Eigen::Index>(n));
            rc = Zt * rin;
            cs.deflate(rc);
            rc = factor.solve(rc);
            cs.deflate(rc);
            Eigen::Map<Eigen::VectorXd>(out.data(), static_cast<Eigen::Index>(n)) += cs.Z * rc;
          };
          const int nu = options.smoothingSweeps;
          // Damping of the Jacobi sweeps: 1 / (1.1 ρ(D⁻¹K)), ρ from 20 power iterations from a
          // fixed start vector.
          double omega = 1.0;
          std::vector<double> t1(n), t2(n), rr(n);
          if (nu > 0) {
            for (std::size_t i = 0; i < n; ++i)
              t1[i] = std::sin(0.37 * static_cast<double>(i) + 1.0);
            double rho = 0.0;
            for (int it = 0; it < 20; ++it) {
              const double nn = std::sqrt(dotn(t1, t1));
#pragma omp parallel for schedule(static)
              for (std::size_t i = 0; i < n; ++i) t1[i] /= nn;
              applyK(t1, t2);
              jacobi(t2, t1);
              rho = std::sqrt(dotn(t1, t1));
            }
            omega = 1.0 / (1.1 * rho);
          }
          auto smooth = [&](const std::vector<double>& in, std::vector<double>& out) {
            applyK(out, t2);
#pragma omp parallel for schedule(static)
            for (std::size_t i = 0; i < n; ++i) rr[i] = in[i] - t2[i];
            jacobi(rr, t1);
#pragma omp parallel for schedule(static)
            for (std::size_t i = 0; i < n; ++i) out[i] += omega * t1[i];
          };
          std::vector<double> pin(n);
          auto twoLevel = [&](const std::vector<double>& rawIn, std::vector<double>& out) {
            std::copy(rawIn.begin(), rawIn.end(), pin.begin());
            fineNull.project(pin.data());
            const std::vector<double>& in = pin;
            if (nu == 0) {  // additive: D⁻¹ + Z Kc⁻¹ Zᵀ
              jacobi(in, out);
              coarse(in, out);
              fineNull.project(out.data());
              return;
            }
            // Symmetric: ν sweeps, the coarse correction of the residual, ν sweeps.
            std::fill(out.begin(), out.end(), 0.0);
            for (int k = 0; k < nu; ++k) smooth(in, out);
            applyK(out, t2);
#pragma omp parallel for schedule(static)
            for (std::size_t i = 0; i < n; ++i) rr[i] = in[i] - t2[i];
            coarse(rr, out);
            for (int k = 0; k < nu; ++k) smooth(in, out);
            fineNull.project(out.data());
          };
          rep.twoLevel = true;
          // 34-35 iterations measured from 10 000 to 40 000 particles: far more means the
          // cycle does not work for the model (the 160 000 plate: no progress at all, see
          // docs/performance.md), and the Jacobi CG takes over.
          rep.converged = cg(twoLevel, std::min(maxIt, 200));
          if (!rep.converged) rep.twoLevel = false;
        }
      }
    }
    if (!rep.twoLevel) {
      b = b0;
      rep.converged = cg(jacobi, maxIt);
    }
    std::vector<double> mu3(3 * nk);
    for (std::size_t k = 0; k < nk; ++k)
      for (int d = 0; d < 3; ++d)
        mu3[3 * k + d] = T[6 * k + d] * x[2 * k] + T[6 * k + 3 + d] * x[2 * k + 1];
    lift(mu3);
    for (std::size_t s = 0; s < table.numPoints(); ++s) proj.apply(table, s, delta.data());
  }

  for (std::size_t s = 0; s < table.numPoints(); ++s)
    for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
      table.dNdXi[j] += delta[2 * j];
      table.dNdEta[j] += delta[2 * j + 1];
      const double dm = std::hypot(delta[2 * j], delta[2 * j + 1]);
      rep.maxCorrection = std::max(rep.maxCorrection, dm);
      rep.maxCorrectionRelative = std::max(rep.maxCorrectionRelative, dm * points.spacing[s]);
    }

  const std::vector<double> Dn = vciDomainIntegral(model, points, table);
  for (std::size_t k = 0; k < nk; ++k) {
    const double* y = &model.fiber[3 * k];
    double rk[3];
    for (int d = 0; d < 3; ++d) rk[d] = B[3 * k + d] - Dn[3 * k + d];
    const double rn = dot3(rk, y);
    for (int d = 0; d < 3; ++d) rk[d] -= rn * y[d];
    rep.mismatchAfter = std::max(rep.mismatchAfter, std::sqrt(dot3(rk, rk)));
  }
  return rep;
}

void applyVariationalConsistency(const ParticleModel& model, const StressPoints& points,
                                 ShapeFunctionTable& stressPointTable, double supportFactor) {
  (void)applyVariationalConsistency(model, points, stressPointTable, supportFactor, VciOptions{});
}

}  // namespace shiprk
