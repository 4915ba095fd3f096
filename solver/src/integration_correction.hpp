// Variationally consistent integration (VCI, after Chen, Hillman & Rüter 2013, IJNME 95:387)
// for the one-stress-point-per-cell integration: the stress-point derivatives of the RK shape
// functions are corrected so that the discrete divergence identity (the linear integration
// constraint)
//
//     Σ_s w_s ∇̃N_I(s) = Σ_b N_I(x_b) ν_b w_b      (boundary of I's component)
//
// holds to round-off for every particle membership. Without it a uniform stress leaves a net
// internal force on interior particles of a jittered cloud (docs/solver.md, "Variationally
// consistent integration").
#pragma once

#include "shape_functions.hpp"
#include "shiprk/model.hpp"
#include "stress_points.hpp"

namespace shiprk {

/// How the correction δ_I(s) = ∇̃N_I(s) − ∇N_I(s) is chosen.
enum class VciMode {
  /// The smallest correction (Σ_s w_s |δ_I(s)|²) that satisfies the integration constraint
  /// and keeps the derivative reproducing conditions at every stress point,
  /// Σ_I δ_I(s) = 0 and Σ_I δ_I(s) ⊗ (ξ_I, η_I) = 0. Those keep rigid translations strain-free
  /// (the rate form takes the strain from Σ ∇̃N_I v_I) and linear fields exact. The default.
  kReproducing,
  /// The constant correction of the paper: δ_I(s) = c_I for every stress point in I's support,
  /// c_I = (boundary integral − Σ_s w_s ∇N_I(s)) / Σ_s w_s. Breaks Σ_I ∇̃N_I = 0 (a rigid
  /// translation then strains the body); kept for comparison.
  kConstant,
};

/// How the kReproducing system K m = b is solved (docs/performance.md, "VCI set-up").
enum class VciSolver {
  /// CG preconditioned by a two-grid cycle: damped Jacobi sweeps around a coarse correction
  /// on tensor-product cubic B-splines per component (spacing VciOptions::coarseRatio × the
  /// particle spacing), the coarse matrix Zᵀ K Z factored once (Eigen SimplicialLLT). 34-35
  /// iterations on the 10 000 and 40 000 bench plates; no progress on the 160 000 one (open,
  /// docs/performance.md). The default; falls back to kJacobiCG when the coarse factor exceeds
  /// VciOptions::maxFactorNonZeros or the CG has not converged in 200 iterations.
  kTwoLevel,
  /// CG preconditioned by 1/W_k: iterations grow in proportion to the particle count.
  kJacobiCG,
};

struct VciOptions {
  VciMode mode = VciMode::kReproducing;
  VciSolver solver = VciSolver::kTwoLevel;
  double coarseRatio = 4.0;  ///< kTwoLevel: coarse spacing / particle spacing
  int smoothingSweeps = 1;   ///< kTwoLevel: damped Jacobi sweeps before and after (0: additive)
  /// kTwoLevel: the largest coarse Cholesky factor (nonzeros, 16 bytes each) before falling
  /// back to kJacobiCG.
  std::size_t maxFactorNonZeros = 100'000'000;
  /// kTwoLevel only up to this many unknowns (2 per membership), kJacobiCG above: the
  /// two-level CG converges in 34–35 iterations on the 10 000 and 40 000
  /// particle plates (2e4, 8e4 unknowns) and makes no progress on the 160 000 one (3.2e5), where
  /// its 200 iterations before the fallback cost minutes (docs/performance.md).
  std::size_t twoLevelMaxUnknowns = 100'000;
  double tolerance = 1e-13;  ///< CG stop: residual norm relative to the initial mismatch
  int maxIterations = 0;     ///< CG cap; 0 = 20 × the number of unknowns, at least 1000
  /// kReproducing on curved components: the constraint is relaxed to a penalty (Tikhonov term
  /// ε Σ_s w_s on the multipliers), because there the tangent planes in a support differ and the
  /// exact problem is ill-posed (corrections of 280/Δ on a jittered cylinder). 0 = exact.
  /// Dimensionless (relative to Σ_s w_s of the membership); 1e-4 is the measured sweet spot.
  double curvedRegularisation = 1e-4;
};

/// What the correction did (for tests and the log).
struct VciReport {
  std::size_t boundaryEdges = 0;       ///< component boundary edges integrated
  double mismatchBefore = 0.0;         ///< max_I |Σ w ∇N_I − boundary integral| [m]
  double mismatchAfter = 0.0;          ///< the same with the corrected derivatives [m]
  double normalMismatchDropped = 0.0;  ///< max normal (curvature) part left alone [m]
  double maxCorrection = 0.0;          ///< max |δ_I(s)| [1/m]
  double maxCorrectionRelative = 0.0;  ///< max |δ_I(s)| · Δ_s (dimensionless)
  int iterations = 0;                  ///< CG iterations (kReproducing)
  bool twoLevel = false;               ///< the two-level preconditioner was used
  std::size_t matrixNonZeros = 0;      ///< kTwoLevel: nonzeros of K's lower triangle
  std::size_t coarseUnknowns = 0;      ///< kTwoLevel: unknowns of the coarse system
  std::size_t factorNonZeros = 0;      ///< kTwoLevel: nonzeros of the coarse Cholesky factor
  bool converged = true;               ///< CG reached the tolerance
  std::size_t uncorrectable = 0;       ///< memberships with a boundary term but no stress point
};

/// Corrects stressPointTable.dNdXi and .dNdEta in place (N is unchanged). The table must be
/// the one stressPointShapeFunctions(model, points, supportFactor) returned. Work is done per
/// component: a membership (I, c) is corrected over the stress points of c that have I as a
/// neighbour, and its boundary integral runs over the edges that belong to one cell of c only
/// (the free edges and the junction lines where c ends), two Gauss points per edge, with the
/// shape functions evaluated at the edge points with the support of the edge's cell.
///
/// Bookkeeping is in 3-D tangent vectors g = N,ξ e1 + N,η e2 in global coordinates; the
/// correction of a stress point lies in its tangent plane (it is written back as components
/// along e1, e2). On a curved surface the divergence theorem reads
/// ∫ (∇_s N − N κ n) dA = ∮ N ν dl with κ = div_s n; the domain sum includes the curvature
/// term with κ_s = Σ_J ∇N_J · y_J from the fibers, and only the part of the mismatch in the
/// particle's tangent plane is corrected (the normal part cannot be reached by tangential
/// corrections). Exact for flat components (to the CG tolerance); on curved ones the constraint
/// is met only approximately, to first order in the turn of the tangent planes across a
/// support, and with the penalty VciOptions::curvedRegularisation (VciReport::mismatchAfter
/// says how well). Throws shiprk::Error when an edge Gauss point has a singular moment matrix
/// (it names the edge).
VciReport applyVariationalConsistency(const ParticleModel& model, const StressPoints& points,
                                      ShapeFunctionTable& stressPointTable, double supportFactor,
                                      const VciOptions& options);

/// The same with the default options (VciMode::kReproducing).
void applyVariationalConsistency(const ParticleModel& model, const StressPoints& points,
                                 ShapeFunctionTable& stressPointTable, double supportFactor);

/// Per membership k (index into model.memberComponent) the 3-D boundary integral
/// Σ_b N_I(x_b) ν_b w_b [m] over the component's boundary edges (3 per membership).
std::vector<double> vciBoundaryIntegral(const ParticleModel& model, const StressPoints& points,
                                        double supportFactor, std::size_t* edgeCount = nullptr);

/// Per membership k the 3-D domain sum Σ_s w_s (N,ξ e1 + N,η e2 − N κ_s e3) [m] of a table
/// (3 per membership); κ_s = Σ_J (N_J,ξ y_J·e1 + N_J,η y_J·e2) is zero on flat components.
std::vector<double> vciDomainIntegral(const ParticleModel& model, const StressPoints& points,
                                      const ShapeFunctionTable& table);

}  // namespace shiprk
