// Mesher stage: scene geometry (built-in generators, .geo, STEP/IGES) → particle model.
// Uses gmsh with its OpenCASCADE kernel; components are fragmented so that junction lines
// share particles, and every particle records the components it belongs to (docs/solver.md).
#pragma once

#include <cstddef>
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
};

/// Builds the particle model of a scene's geometry at its resolution. Throws shiprk::Error
/// naming the scene entry (FILE:LINE) or CAD entity on failure.
ParticleModel buildModel(const Scene& scene, MeshReport* report = nullptr);

/// Writes a ParaView preview (.vtu): cells with component id, thickness and material, and
/// particles as vertex cells. Written atomically.
void writePreview(const std::string& vtuPath, const ParticleModel& model);

}  // namespace shiprk
