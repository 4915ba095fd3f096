// Ownership of stress points and particles by contiguous ranges of the model's (Hilbert) order,
// weighted by cost, and the ghosts of a rank out to one support radius (docs/parallel.md).
//
// The mesher orders particles and cells (= stress points) along one Hilbert curve
// (mesher/src/mesh_assembly.cpp), so a contiguous range of either is a compact piece of the
// structure. Stress points carry the cost of a step (the stress update at every thickness
// point, the gather and scatter over the stencil): they are cut into ranges of equal cost.
// Particles follow them: rank r owns as many particles as there are particles whose first cell
// lies in rank r's stress-point range, in index order, so the two cuts sit at one place of the
// curve. A rank's ghosts are the particles its stress points' stencils name (stress table) and
// its particles' stencils name (particle table) that it does not own: the shape functions are
// Lagrangian, so the halo is fixed for the run.
#pragma once

#include <cstddef>
#include <vector>

#include "shape_functions.hpp"
#include "shiprk/model.hpp"
#include "stress_points.hpp"

namespace shiprk::parallel {

/// Relative costs of a stress point: per thickness point of an elastic material, of a plastic
/// one (the return map), and per stencil slot (gather of the strain rate, scatter of the
/// forces). First estimates, to be calibrated by the per-rank timings.
constexpr double kElasticPointCost = 1.0;
constexpr double kPlasticPointCost = 2.0;
constexpr double kSlotCost = 0.25;

/// Cut n items with the given costs into `parts` contiguous ranges [start[r], start[r+1]):
/// start[r] is the first item whose cost prefix (the items before it) reaches r/parts of the
/// total. Every range holds at most total/parts + the largest cost; start has parts+1 entries.
std::vector<std::size_t> partitionByCost(const std::vector<double>& cost, int parts);

/// The cost of each stress point (the constants above).
std::vector<double> stressPointCosts(const ParticleModel& model, const StressPoints& points,
                                     const ShapeFunctionTable& stressTable, int thicknessPoints);

/// Who owns what: ranks r own stress points [pointStart[r], pointStart[r+1]) and particles
/// [particleStart[r], particleStart[r+1]).
struct Ownership {
  std::vector<std::size_t> pointStart, particleStart;
  int ranks() const { return static_cast<int>(pointStart.size()) - 1; }
  int pointOwner(std::size_t s) const;
  int particleOwner(std::size_t p) const;
};

/// Stress points by cost (stressPointCosts), particles after them (see the file comment).
Ownership partitionModel(const ParticleModel& model, const StressPoints& points,
                         const ShapeFunctionTable& stressTable, int thicknessPoints, int parts);

/// A rank's ghosts and what it exchanges with its peers (particle indices, global).
struct Halo {
  int rank = 0;
  std::vector<int> ghosts;  ///< not owned, named by an owned stencil; ascending
  std::vector<int> peers;   ///< ranks exchanged with (either way), ascending
  /// recvFrom[k]: the ghosts owned by peers[k] (ascending); sendTo[k]: this rank's particles
  /// that peers[k] holds as ghosts (ascending). Either may be empty for a peer.
  std::vector<std::vector<int>> recvFrom, sendTo;
};

/// The ghosts of one rank's stencils: stress table rows of its stress points, particle table
/// rows of its particles.
std::vector<int> ghostParticles(const Ownership& own, int rank,
                                const ShapeFunctionTable& stressTable,
                                const ShapeFunctionTable& particleTable);

/// The halo of `rank`: its ghosts by owner, and what each peer needs of it (from the peers'
/// ghosts, computed here from the same tables: every rank holds the tables in this version).
Halo buildHalo(const Ownership& own, int rank, const ShapeFunctionTable& stressTable,
               const ShapeFunctionTable& particleTable);

}  // namespace shiprk::parallel
