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

/// Material parameters. `type` names the material model (solver/materials/, docs/material.md)
/// and `failure` the failure criterion; both are looked up in the registry
/// (shiprk/material_model.hpp). The named numbers are those of the built-in models (the J2 model
/// uses all of them; the tabulated one the elastic ones and Cowper–Symonds); a model's other
/// parameters live in `parameters` by scene key. A material with an infinite yield stress is
/// linear elastic (J2).
struct Material {
  std::string name;
  std::string type = "j2";                                       ///< material model
  double youngsModulus = 0.0;                                    ///< E [Pa]
  double poissonRatio = 0.0;                                     ///< ν [-]
  double density = 0.0;                                          ///< ρ [kg/m³]
  double yieldStress = std::numeric_limits<double>::infinity();  ///< κ0 [Pa]
  double isotropicHardening = 0.0;                               ///< Ep [Pa], κ = κ0 + Ep·r
  double kinematicHardening = 0.0;                               ///< H' [Pa], back-stress modulus
  double cowperSymondsC = 0.0;                                   ///< C [1/s]; 0 = rate independent
  double cowperSymondsP = 0.0;                                   ///< p [-]
  /// The plastic_strain criterion's failure strain; for any criterion an equivalent plastic
  /// strain every failed point has reached (the post stage's damage threshold). 0 = none.
  double failureStrain = 0.0;
  double shearCorrection = 5.0 / 6.0;  ///< k_s [-]
  /// Failure criterion type; empty: "plastic_strain" if failureStrain > 0, else none.
  std::string failure;
  /// A model's parameters without a named member, by scene key (a number is one value, a curve
  /// its x0 y0 x1 y1 … pairs).
  std::map<std::string, std::vector<double>> parameters;
  /// The failure criterion's parameters by key.
  std::map<std::string, double> failureParameters;

  bool isElastic() const { return !(yieldStress < std::numeric_limits<double>::infinity()); }
  /// The failure criterion in effect ("" = none).
  std::string failureType() const {
    if (!failure.empty()) return failure;
    return failureStrain > 0.0 ? "plastic_strain" : "";
  }
  /// parameters[key][0], or fallback when absent.
  double parameter(const std::string& key, double fallback = 0.0) const {
    const auto it = parameters.find(key);
    return it == parameters.end() || it->second.empty() ? fallback : it->second[0];
  }
  double failureParameter(const std::string& key, double fallback = 0.0) const {
    const auto it = failureParameters.find(key);
    return it == failureParameters.end() ? fallback : it->second;
  }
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
