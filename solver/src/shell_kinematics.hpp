// Internal forces of the RKPM degenerated-continuum (Hughes–Liu) shell,.
//
//   x(ξ,η,ζ) = Σ_I N_I (x_I + ζ h_I/2 y_I),   v = Σ_I N_I (v_I + ζ h_I/2 ω_I × y_I),   ζ ∈ [−1, 1]
//
// ξ, η are the reference lamina coordinates of the stress point (lengths along its reference
// e1, e2 [m]); the RK derivatives N_I,ξ, N_I,η are taken in the reference configuration once
// (Lagrangian kernel). Per stress point s and thickness point ζ_g:
//   J = [x,ξ x,η x,ζ], V = [v,ξ v,η v,ζ], L = V J⁻¹, D = sym L.
// Rate form: the strain increment Δε = q D qᵀ Δt is evaluated in the mid configuration
// x^{n+1/2} = x^{n+1} − Δt/2 v^{n+1/2}, y^{n+1/2} = (y^n + y^{n+1})/2, which makes D vanish to
// round-off for any rigid motion whose velocities are rigid about the mid configuration; q is
// the corotational frame from the mid-surface tangents (e1 = x,ξ/|x,ξ|, e3 ∝ e1 × x,η,
// e2 = e3 × e1). The local stress (σ33 = 0) is stored in that frame, so a rigid rotation carries
// the stress with it. Virtual power then gives, with dv = det J w_s w_g and σ = qᵀ σ_l q at n+1:
//   f_I = Σ σ J⁻ᵀ [N_I,ξ, N_I,η, 0]ᵀ dv,   m_I = (h_I/2) y_I × Σ σ J⁻ᵀ [ζN_I,ξ, ζN_I,η, N_I]ᵀ dv,
// the internal force and moment (the equation of motion is M a = f_ext − f_int).
//
// Assembly (ForceAssembly::kDirect): the stress points are cut into one contiguous block per
// thread; a block's stress points, in ascending order, add their per-neighbour contributions
// straight into the force and moment arrays for every particle whose lowest stress point lies in
// the block, and into a small tail buffer (one entry per such slot, in slot order) for the slots
// of particles whose stencils reach back into an earlier block; after the loop those particles
// add their tail entries in slot order. Every particle's sum is therefore 0 + its slots in
// ascending (stress point, neighbour) order, whatever the block count: the result does not depend
// on the thread count and is bit for bit that of the per-slot buffer it replaced
// (ForceAssembly::kSlotBuffer, kept as the reference: docs/performance.md).
#pragma once

#include <cstdint>
#include <vector>

#include "erosion.hpp"
#include "membrane_projection.hpp"
#include "shape_functions.hpp"
#include "shell_state.hpp"
#include "shiprk/model.hpp"
#include "strain_gradient.hpp"
#include "stress_points.hpp"

namespace shiprk {

/// Gauss–Legendre points through the thickness, ζ ∈ [−1, 1] (weights sum to 2).
inline constexpr int kMaxThicknessPoints = 5;
struct ThicknessRule {
  int n = 0;
  double zeta[5] = {0, 0, 0, 0, 0};
  double weight[5] = {0, 0, 0, 0, 0};
};
/// n = 2, 3 or 5; throws shiprk::Error otherwise.
ThicknessRule gaussThicknessRule(int n);

/// Energy increments of one force evaluation [J].
struct ShellEnergyIncrement {
  double internalWork = 0.0;  ///< Σ ½(σ^n + σ^{n+1}) : Δε dv (mid configuration)
  double plasticWork = 0.0;   ///< Σ returnMap plasticWork × dv
  /// Work of the hourglass resultants, Σ ½(q^n + q^{n+1})·γ·v Δt; already part of
  /// internalWork (the recoverable hourglass energy is internal energy), kept for reporting.
  double hourglassWork = 0.0;
};

/// Which hourglass vector the hourglass control uses (docs/solver.md, "Hourglass modes").
enum class HourglassVector {
  /// Over each stress point's RK neighbours: the checkerboard c_I = sin(πξ_I/Δ1) sin(πη_I/Δ2)
  /// made orthogonal to the bilinear basis [1, ξ, η, ξη] that RK reproduces (area-weighted),
  /// scaled to g·c = 4. Leaves every field RK reproduces free. The default.
  kReproducing,
  /// Belytschko–Tsay/Flanagan–Belytschko γ on the cell's 4 corners (orthogonal to linear fields
  /// only: it resists the bilinear twist ξη, which RK represents exactly). Quads only.
  kCellCorners,
};

/// Choices of the reproducing hourglass control beyond its coefficient (docs/solver.md,
/// "Hourglass modes"). The defaults keep the control as it was before these options existed.
struct HourglassOptions {
  /// Q of the membrane hourglass stiffness alone; < 0: the same as the hourglass coefficient.
  double membraneCoefficient = -1.0;
  /// Fit the checkerboard by [1, ξ, η, ξη, ζ, ξ², η²] instead of [1, ξ, η, ξη, ζ], so that
  /// every quadratic field on any stencil is free of hourglass forces.
  bool quadraticBasis = false;
  /// β of the membrane coefficient's curvature scaling 1 / (1 + (β Δ² κ / t)²); 0 = none.
  double membraneCurvatureScale = 0.0;
};

/// How ShellForces sums the stress points' contributions into the particles (header comment).
/// Both give the same bits; kSlotBuffer is the reference implementation of before (6 doubles per
/// CSR slot, ≈ 760 B per particle on the warship) kept for shiprk_bench --ab and the tests.
enum class ForceAssembly { kDirect, kSlotBuffer };
/// The assembly new ShellForces objects start with (process-wide; kDirect unless set).
void setDefaultForceAssembly(ForceAssembly assembly);
ForceAssembly defaultForceAssembly();

class ShellForces {
 public:
  /// The model, points and table must outlive this object. table must hold derivatives.
  /// hourglassCoefficient: Q of the per-cell hourglass stiffness (hourglass.hpp), 0 = none;
  /// only quad cells get one (a triangle's corners carry no checkerboard).
  ShellForces(const ParticleModel& model, const StressPoints& points,
              const ShapeFunctionTable& table, int thicknessPoints,
              double hourglassCoefficient = 0.0,
              HourglassVector hourglassVector = HourglassVector::kReproducing,
              bool hourglassTangent = false, HourglassOptions hourglassOptions = {});

  /// Advances the stresses from the strain rate of v^{n+1/2}, ω^{n+1/2} over dt (state holds
  /// x^{n+1}, y^{n+1}, y^n) and returns the internal force and moment at n+1 (3N each,
  /// overwritten). dt > 0.
  ShellEnergyIncrement update(ShellState& state, double dt, std::vector<double>& force,
                              std::vector<double>& moment);

  /// Linear elastic operator at the reference configuration with zero initial stress:
  /// (force, moment) = K (du, dθ), all 3N. Used by the stable-step power iteration.
  void applyStiffness(const std::vector<double>& du, const std::vector<double>& dtheta,
                      std::vector<double>& force, std::vector<double>& moment);

  /// Energy stored in the hourglass resultants of state, Σ_s Σ_c q_c² / (2 k_c) with the elastic
  /// stiffnesses k (hourglass.hpp) [J]; kReproducing only (its k is fixed at the reference; the
  /// cell-corner k follows the current cell), 0 otherwise. The hourglass work of the steps less
  /// this is what the tangent-scaled loading dissipated; it is never negative for a control that
  /// makes no energy (test Hourglass.ElasticShearLoopOfACrumpledPlateClosesTheHourglassBalance).
  /// With the strain-gradient stabilisation its stored energy is included,
  /// ½ Σ (M⁻¹)_ij R_i · C⁻¹ R_j dv per thickness point (dv at the reference).
  /// With perPoint, also each stress point's share (resized to the number of points).
  double hourglassStoredEnergy(const ShellState& state,
                               std::vector<double>* perPoint = nullptr) const;

  /// Mid-surface tangents x,ξ and x,η at stress point s for the positions x (3N).
  void tangents(const std::vector<double>& x, std::size_t s, double xxi[3], double xeta[3]) const;

  /// Selects the assembly (ForceAssembly); the slot buffer is allocated only while selected.
  void setAssembly(ForceAssembly assembly);
  ForceAssembly assembly() const { return assembly_; }
  /// Bytes the assembly keeps between evaluations (buffers, tables; not the force arrays).
  std::size_t assemblyBytes() const;

  /// Switches the strain-gradient stabilisation on (strain_gradient.hpp; the table must match
  /// the stress points and their CSR table). With tangent, a loading increment of the
  /// resultants takes the step's tangent ratio φ of its thickness point (no floor), an unloading
  /// one the elastic stiffness. Its work is reported as hourglass work.
  void enableStrainGradient(StrainGradientTable table, bool tangent);
  bool hasStrainGradient() const { return !sgMoment_.empty(); }
  /// Stress points left without the strain-gradient stabilisation (singular quadratic moments).
  std::size_t strainGradientSingular() const { return sgSingular_; }

  /// Switches the projected membrane strain on (membrane_projection.hpp; the patches must be
  /// those of the stress points). Not with the strain-gradient stabilisation. Each evaluation
  /// then takes three passes over the stress points: the membrane rates, the stresses with the
  /// projected rates, the forces with the transposed projection.
  void enableMembraneProjection(MembranePatches patches);
  bool hasMembraneProjection() const { return !mpPatches_.offset.empty(); }
  const MembranePatches& membranePatches() const { return mpPatches_; }

  const ThicknessRule& rule() const { return rule_; }
  double hourglassCoefficient() const { return hourglassQ_; }
  /// Stress points that keep the bilinear fit under hourglass_basis: quadratic (their stencil
  /// cannot tell the checkerboard from a quadratic field).
  std::size_t hourglassBilinearFallbacks() const { return hgBilinearFallbacks_; }
  int thicknessPoints() const { return rule_.n; }
  /// Membership index (into the model's fiber arrays) of CSR slot j of the table.
  int slotMembership(std::size_t j) const { return slotMember_[j]; }
  /// Material of stress point s.
  const Material& material(std::size_t s) const { return model_.materials[pointMaterial_[s]]; }
  /// Membership → particle.
  const std::vector<int>& membershipParticle() const { return memberParticle_; }

  // --- distributed runs (parallel/distributed_forces.hpp) ---
  /// Evaluate only the stress points [begin, end) (a rank's own) in update and applyStiffness;
  /// the other points' slot contributions and works stay as they were (zero if never
  /// evaluated); the force arrays are then left alone and update() returns no works (the
  /// distributed caller gathers its own particles from slotContributions and sums the works
  /// across the ranks, parallel/distributed_forces.hpp). Default: all points. A range other
  /// than all points needs ForceAssembly::kSlotBuffer (evaluate throws otherwise).
  void setPointRange(std::size_t begin, std::size_t end) {
    pointBegin_ = begin;
    pointEnd_ = end;
  }
  /// The last evaluation's contribution of every CSR slot: 6 per slot (force, moment); only
  /// under ForceAssembly::kSlotBuffer (empty under kDirect).
  const std::vector<double>& slotContributions() const { return buffer_; }
  /// The last update's internal, plastic and hourglass work per stress point [J].
  const std::vector<double>& pointInternalWork() const { return pointWork_; }
  const std::vector<double>& pointPlasticWork() const { return pointPlastic_; }
  const std::vector<double>& pointHourglassWork() const { return pointHourglass_; }
  /// The failure test of stress point s (its material's criterion, thickness and spacing).
  PointFailure pointFailure(std::size_t s) const {
    const MaterialRuntime& r = runtime_[pointMaterial_[s]];
    PointFailure f;
    f.material = &model_.materials[pointMaterial_[s]];
    f.criterion = r.criterion;
    f.parameters = r.failureParameters.data();
    f.historySlot = r.failureSlot;
    f.thickness = pointThickness_[s];
    f.length = points_.spacing.empty() ? 0.0 : points_.spacing[s];
    return f;
  }
  /// Has stress point s of state eroded (erosion.hpp)?
  bool isEroded(const ShellState& state, std::size_t s) const {
    return shiprk::isEroded(pointFailure(s), state.material, s, rule_.n);
  }
  /// Can any material of the model fail?
  bool canFail() const {
    for (const auto& r : runtime_)
      if (r.criterion) return true;
    return false;
  }

 private:
  enum class Mode { kUpdate, kLinear };
  void evaluate(Mode mode, ShellState& state, double dt, std::vector<double>& force,
                std::vector<double>& moment);

  const ParticleModel& model_;
  const StressPoints& points_;
  const ShapeFunctionTable& table_;
  ThicknessRule rule_;
  /// CSR slot → membership (into the model's fiber arrays): the slot's particle's first
  /// membership plus a one-byte rank per slot (a per-slot int was 63 B per particle on the
  /// warship).
  struct SlotMemberships {
    const std::vector<int>* particle = nullptr;      ///< the table's slot → particle
    const std::vector<int>* memberOffset = nullptr;  ///< the model's particle → memberships
    std::vector<std::uint8_t> rank;                  ///< per slot
    int operator[](std::size_t j) const { return (*memberOffset)[(*particle)[j]] + rank[j]; }
  };
  SlotMemberships slotMember_;
  std::vector<int> pointMaterial_;  ///< per stress point
  /// Per material of the model: its model and failure criterion from the registry.
  struct MaterialRuntime {
    const MaterialModel* model = nullptr;
    const FailureCriterion* criterion = nullptr;
    std::vector<double> failureParameters;  ///< failureParameterValues
    int failureSlot = kHistorySlot;         ///< the criterion's history within a point
    bool failureUpdates = false;            ///< the criterion has a history to update
  };
  std::vector<MaterialRuntime> runtime_;
  std::vector<double> pointThickness_;  ///< per stress point: its component's thickness [m]
  std::vector<int> memberParticle_;     ///< per membership
  ForceAssembly assembly_ = ForceAssembly::kDirect;
  int maxSlots_ = 0;  ///< most neighbours of one stress point
  // kDirect (prepareDirect): blocks of blockSize_ stress points, one per thread.
  void prepareDirect(int blocks);
  int blocks_ = 0;                 ///< block count the tables below are for (0: none yet)
  std::size_t blockSize_ = 0;      ///< stress points per block
  std::vector<int> firstBlock_;    ///< per particle: block of its lowest stress point, −1 none
  std::vector<int> tailBase_;      ///< per block: its first tail entry
  std::vector<int> tailParticle_;  ///< particles with tail entries
  std::vector<int> tailOffset_;    ///< tailParticle_ → its entries in tailPos_, size +1
  std::vector<int> tailPos_;       ///< tail entries of each tail particle, ascending (slot order)
  std::vector<int> tailNext_;      ///< per block (padded): next free tail entry while evaluating
  std::vector<double> tail_;       ///< 6 per tail entry: force, moment contribution
  std::vector<double> scratch_;    ///< per block: 6 × maxSlots_, one stress point's slots
  /// Per thread (chunk of the schedule), both assemblies: one stress point's per-slot work
  /// (the hourglass correction's weights); sized by evaluate when the thread count grows.
  std::vector<double> work_;
  // kSlotBuffer (the reference).
  std::vector<int> gatherOffset_;  ///< particle → its slots, size N+1
  std::vector<int> gatherSlot_;    ///< slots in ascending (stress point, neighbour) order
  std::vector<double> buffer_;     ///< 6 per slot: force, moment contribution
  std::vector<double> pointWork_, pointPlastic_;  ///< per stress point, last evaluation
  std::vector<double> pointHourglass_;            ///< per stress point, last evaluation
  std::size_t pointBegin_ = 0, pointEnd_ = 0;     ///< setPointRange; the constructor: all
  double hourglassQ_ = 0.0;
  HourglassVector hourglassVector_ = HourglassVector::kReproducing;
  bool hourglassTangent_ = false;  ///< scale the hourglass stiffness by the current tangent
  bool hgQuadratic_ = false;       ///< kReproducing: γ orthogonal to quadratic fields too
  double hgCurvatureScale_ = 0.0;  ///< β of the membrane coefficient's curvature scaling
  double hourglassQm_ = 0.0;       ///< Q of the membrane hourglass stiffness
  std::size_t hgBilinearFallbacks_ = 0;
  std::vector<int> cornerSlot_;  ///< kCellCorners: 4 per stress point, CSR slot of each corner
  std::vector<double> hgGamma_;  ///< kReproducing: hourglass vector per CSR slot
  /// kReproducing: elastic hourglass stiffnesses per stress point (membrane, transverse,
  /// bending: hourglassStiffness), 0 where the point has no control
  std::vector<double> hgStiffness_;
  /// Strain-gradient stabilisation (strain_gradient.hpp): implicit second derivatives per CSR
  /// slot and cell second moments per stress point; empty when off.
  std::vector<double> sgNxx_, sgNxy_, sgNyy_, sgMoment_;
  bool sgTangent_ = false;
  bool sgDirectional_ = false;  ///< StrainGradientTerms::kDirectional
  std::size_t sgSingular_ = 0;
  /// Projected membrane strain (membrane_projection.hpp); empty when off. Per stress point: the
  /// membrane rate M_s and its projection M̄_s, the membrane resultant N_s and its transposed
  /// projection Ñ_s (6 each, global embedded tensors), 1 / Σ of the live patch weights, whether
  /// the point is live this evaluation, and the tangent ratio of each thickness point.
  MembranePatches mpPatches_;
  std::vector<double> mpRate_, mpRateBar_, mpRes_, mpResBar_, mpNorm_, mpPhi_;
  std::vector<char> mpLive_;
  /// applyStiffness: the reference positions (x only; the fibers are the model's).
  ShellState linearState_;
  const double* linearV_ = nullptr;  ///< applyStiffness: du, dθ of the current call
  const double* linearW_ = nullptr;
};

}  // namespace shiprk
