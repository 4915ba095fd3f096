// The particle model: what the mesher writes and the solver reads.
//
// Everything is SI (m, kg, s, Pa). Arrays are structure-of-arrays and indexable by
// particle / cell number so that a later MPI partition can take contiguous slices.
// The HDF5 layout of this struct is documented in docs/file-formats.md (group /model).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace shiprk {

using Vec3 = std::array<double, 3>;

/// Material parameters of the shell J2 model (docs/solver.md). A material with an
/// infinite yield stress is linear elastic.
struct Material {
  std::string name;
  double youngsModulus = 0.0;                                    ///< E [Pa]
  double poissonRatio = 0.0;                                     ///< ν [-]
  double density = 0.0;                                          ///< ρ [kg/m³]
  double yieldStress = std::numeric_limits<double>::infinity();  ///< κ0 [Pa]
  double isotropicHardening = 0.0;                               ///< Ep [Pa], κ = κ0 + Ep·r
  double kinematicHardening = 0.0;                               ///< H' [Pa], back-stress modulus
  double cowperSymondsC = 0.0;                                   ///< C [1/s]; 0 = rate independent
  double cowperSymondsP = 0.0;                                   ///< p [-]
  double failureStrain = 0.0;          ///< equivalent plastic strain at failure; 0 = none given
  double shearCorrection = 5.0 / 6.0;  ///< k_s [-]

  bool isElastic() const { return !(yieldStress < std::numeric_limits<double>::infinity()); }
};

/// A component is one plate field, deck, bulkhead, stiffener web or flange. Support domains
/// are cut at component boundaries (docs/solver.md).
struct Component {
  std::string name;
  std::string kind;        ///< "plate", "shell", "hull", "deck", "bulkhead", "web", "flange", ...
  double thickness = 0.0;  ///< h [m]
  int material = -1;       ///< index into ParticleModel::materials
};

/// Particles on the shell mid-surfaces, the integration cells whose centroids become stress
/// points, and named particle sets for boundary conditions and gauges.
struct ParticleModel {
  static constexpr int kSchemaVersion = 2;  // 2: shiprk header in the user block

  // --- particles (size N) -------------------------------------------------------------
  std::vector<double> x, y, z;  ///< reference position X_I [m]
  std::vector<double> area;     ///< area share A_I of the mid-surface [m²]

  // Component membership, CSR over particles: particle I belongs to components
  // memberComponent[memberOffset[I] .. memberOffset[I+1]). A junction particle has several.
  // Each membership entry k carries that component's unit fiber (normal) Y_I^c and thickness.
  std::vector<int> memberOffset;     ///< size N+1
  std::vector<int> memberComponent;  ///< size K
  std::vector<double> fiber;         ///< size 3K, unit vectors, consistently oriented per component
  std::vector<double> memberThickness;  ///< size K [m]

  // --- integration cells (size M): triangles or quads, CSR over cells -----------------------
  std::vector<int>
      cellOffset;  ///< size M+1; 3 or 4 nodes per cell, counter-clockwise about the fiber
  std::vector<int> cellNodes;      ///< particle indices
  std::vector<int> cellComponent;  ///< size M

  std::vector<Component> components;
  std::vector<Material> materials;
  std::map<std::string, std::vector<int>> particleSets;  ///< named sets (edges, loaded patch, ...)

  // --- provenance --------------------------------------------------------------------------
  std::string sceneText;        ///< the scene that built this model (resolved)
  std::string sceneHash;        ///< hex digest of sceneText
  double nominalSpacing = 0.0;  ///< global particle spacing Δ [m]

  std::size_t numParticles() const { return x.size(); }
  std::size_t numCells() const { return cellComponent.size(); }
  std::size_t numMemberships() const { return memberComponent.size(); }

  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  /// Index k of the membership of particle i in component c, or -1.
  int membership(std::size_t i, int c) const {
    for (int k = memberOffset[i]; k < memberOffset[i + 1]; ++k)
      if (memberComponent[k] == c) return k;
    return -1;
  }
  int componentIndex(const std::string& name) const {
    for (std::size_t c = 0; c < components.size(); ++c)
      if (components[c].name == name) return static_cast<int>(c);
    return -1;
  }
  /// Area and centroid of cell m (quads split along the diagonal 0-2).
  void cellGeometry(std::size_t m, Vec3& centroid, double& cellArea, Vec3& normal) const;

  /// Throws shiprk::Error naming the first inconsistency (sizes, indices, non-unit fibers).
  void validate() const;
};

}  // namespace shiprk
