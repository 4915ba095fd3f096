// Mesher stage: scene geometry (built-in generators, .geo, STEP/IGES) → particle model.
// Uses gmsh with its OpenCASCADE kernel; components are fragmented so that junction lines
// share particles, and every particle records the components it belongs to (docs/solver.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "shiprk/model.hpp"
#include "shiprk/scene.hpp"

namespace shiprk {

struct MeshReport {
  std::vector<std::string> warnings;  ///< e.g. too few particles across a stiffener web
  std::vector<std::string> healed;    ///< what healing did (sewn edges, merged seam particles)
  double seconds = 0.0;               ///< wall time of meshing
  int connectedPieces = 0;            ///< pieces of the model connected through shared particles
  std::size_t mergedParticles = 0;    ///< seam particles merged by healing
  double estimatedParticles = 0.0;    ///< the estimate made before meshing (MeshEstimate)
};

/// What a scene's mesh will be, estimated from its geometry before gmsh meshes it.
struct MeshEstimate {
  /// Σ over surfaces of area / local spacing², with box and sphere refinements (their share
  /// of the surface at their spacing, and the band where the size grades back) and component
  /// refinements counted.
  double particles = 0.0;
  double area = 0.0;                 ///< surface area [m²]
  std::uint64_t meshMemory = 0;      ///< peak memory of meshing [bytes]
  std::uint64_t runMemory = 0;       ///< peak memory of a run of the model (estimateRunOfSize)
  double refinementParticles = 0.0;  ///< the part the largest refinement region adds
  int refinement = -1;               ///< that region (index into resolution.refine), -1: none
};

/// Limits buildModel refuses a scene above, before meshing.
struct MeshLimits {
  std::size_t maxParticles = 0;   ///< 0: no limit but memory (`--max-particles`)
  std::uint64_t memoryBytes = 0;  ///< 0: this machine's physical memory
};

/// Estimates the mesh of a scene without meshing it (the geometry is built, not meshed).
MeshEstimate estimateMesh(const Scene& scene);

/// Builds the particle model of a scene's geometry at its resolution. Throws shiprk::Error
/// naming the scene entry (FILE:LINE) or CAD entity on failure, and before meshing when the
/// estimate (MeshEstimate) is above the limits, with the spacing that would fit.
ParticleModel buildModel(const Scene& scene, MeshReport* report = nullptr,
                         const MeshLimits& limits = {});

/// Writes a ParaView preview (.vtu): cells with component id, thickness and material, and
/// particles as vertex cells. Written atomically.
void writePreview(const std::string& vtuPath, const ParticleModel& model);

}  // namespace shiprk
