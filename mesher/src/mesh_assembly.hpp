// From gmsh's mesh (read into MeshData) to the ParticleModel: seam healing, consistent cell
// orientation, area shares, component memberships with fibers, and mesh checks.
#pragma once

#include <chrono>
#include <cstddef>
#include <vector>

#include "generators.hpp"
#include "shiprk/mesher.hpp"
#include "shiprk/model.hpp"

namespace shiprk::mesher {

/// The raw surface mesh: particles are gmsh nodes used by 2-D cells (one per node tag, so
/// nodes on curves shared after fragmenting are already one particle).
struct MeshData {
  std::vector<double> x, y, z;     ///< [m]
  std::vector<int> cellOffset{0};  ///< CSR over cells
  std::vector<int> cellNodes;      ///< particle indices
  std::vector<int> cellComponent;  ///< global component index
  std::vector<int> cellSurface;    ///< gmsh surface tag, for messages
  int componentCount = 0;
};

/// Removes cells of components with heal[c] != 0 that lie on top of another patch of such a
/// component (loose CAD patches that overlap instead of meeting at a seam): a cell goes when
/// its centroid is within dist [m] of a cell of a patch with a lower gmsh tag, measured along
/// that cell's normal with the projection inside it. reach [m] bounds the cell size searched.
/// Returns the number of cells removed.
std::size_t removeOverlappingCells(MeshData& mesh, const std::vector<char>& heal, double dist,
                                   double reach);

/// Merges particles that lie within tol [m] of each other on free (one-cell) edges of cells
/// of components with heal[c] != 0, the seams of loose CAD patches, each with its nearest
/// particle of another patch. Cells that collapse are removed and unused particles dropped.
/// Returns how many particles were merged away.
std::size_t mergeSeamParticles(MeshData& mesh, const std::vector<char>& heal, double tol);

/// Builds positions, cells (oriented consistently per connected patch of each component and
/// then turned to agree with orient[c], or outward from the component centroid when empty),
/// area shares, memberships, fibers and thicknesses into model, whose components must
/// already be filled in. Throws shiprk::Error on zero-area cells, non-manifold edges and
/// near-coincident distinct particles; spacing [m] sets the tolerances.
/// Components with heal[c] != 0 (loose CAD) get a warning instead of an error for
/// non-manifold edges, which healing creates where a patch T-joins another's interior.
void assembleModel(const MeshData& mesh, const std::vector<DirectionField>& orient,
                   const std::vector<char>& heal, double spacing, ParticleModel& model,
                   MeshReport& report);

/// Positions of the points (x[i], y[i], z[i]) along a 3-D Hilbert curve over their bounding
/// cube (21 bits per axis): order[k] is the index of the k-th point on the curve; ties (points
/// in one curve cell) keep their index order. Deterministic.
std::vector<int> hilbertOrder(const std::vector<double>& x, const std::vector<double>& y,
                              const std::vector<double>& z);

/// Renumbers the particles and cells of a model: new particle i is old particle
/// particleOrder[i], new cell m is old cell cellOrder[m] (both permutations). Positions, areas,
/// memberships (fibers, thicknesses), cell nodes (winding kept), cell components and the
/// particle sets (sorted ascending) follow. Throws shiprk::Error when an order is not a
/// permutation of the right size.
void permuteModel(ParticleModel& model, const std::vector<int>& particleOrder,
                  const std::vector<int>& cellOrder);

/// Orders particles (by position) and cells (by centroid) along a Hilbert curve, so that
/// neighbourhoods are close in memory (docs/performance.md). assembleModel calls it.
void spaceFillingOrder(ParticleModel& model);

/// Pieces of the model that are connected through shared particles.
int countPieces(const ParticleModel& model);
/// Pieces of one component connected through shared particles of its own cells.
int countComponentPieces(const ParticleModel& model, int component);

/// The last step of every model source (meshed geometry, imported FE deck): the scene the model
/// was built from, its nominal spacing h [m], the model's own checks, and the time since start.
void finishModel(const Scene& scene, double h, std::chrono::steady_clock::time_point start,
                 ParticleModel& model, MeshReport& rep);

}  // namespace shiprk::mesher
