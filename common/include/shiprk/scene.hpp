// A scene: what to model and how to analyse it, read from a YAML file (docs/scene-format.md).
// SI units throughout. parseScene() validates everything and throws one shiprk::Error whose
// message holds every problem found, one per line, each "FILE:LINE: key: what, expected" (sorted
// by line); warnings are collected in Scene::warnings.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "shiprk/model.hpp"

namespace shiprk {

/// A loose set of named numeric / string / vector parameters with the line each came from,
/// used for the parts of a scene whose keys depend on a type (geometry generators, loads).
struct ParamSet {
  std::string type;  ///< e.g. "plate", "cylindrical_panel", "step_file"
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> strings;
  std::map<std::string, std::vector<double>> vectors;
  std::map<std::string, int> lines;  ///< key → line in the scene file (for errors)
  std::string file;                  ///< scene file path, for errors
  int line = 0;                      ///< line of the entry itself

  bool has(const std::string& k) const {
    return numbers.count(k) || strings.count(k) || vectors.count(k);
  }
  double number(const std::string& k, double fallback) const {
    auto it = numbers.find(k);
    return it == numbers.end() ? fallback : it->second;
  }
  /// Required number; throws shiprk::Error naming the entry's line and the key if missing.
  double number(const std::string& k) const;
  std::string string(const std::string& k, const std::string& fallback) const {
    auto it = strings.find(k);
    return it == strings.end() ? fallback : it->second;
  }
  std::vector<double> vector(const std::string& k, std::vector<double> fallback) const {
    auto it = vectors.find(k);
    return it == vectors.end() ? fallback : it->second;
  }
  int lineOf(const std::string& k) const {
    auto it = lines.find(k);
    return it == lines.end() ? line : it->second;
  }
};

/// Piecewise-linear time curve (value × magnitude). Kinds: constant, step (0 before t0, 1 after),
/// ramp (0→1 over [t0, t0+rise], then 1), exponential (exp(−(t−t0)/tau) after t0), table.
struct TimeCurve {
  std::string kind = "constant";
  double t0 = 0.0, rise = 0.0, tau = 0.0;
  std::vector<double> times, values;  ///< for kind == "table"
  double operator()(double t) const;
};

/// Which particles / cells something applies to. All given criteria must hold; none = all.
struct Region {
  std::vector<std::string> components;       ///< component names
  std::string set;                           ///< named particle set of the model
  std::optional<std::array<double, 6>> box;  ///< xmin ymin zmin xmax ymax zmax [m], inclusive
  /// Boundary conditions only: of the particles the other criteria select, the one nearest this
  /// point [m] (a point that holds at every spacing, where a box may fall between particles).
  /// Applied by particleMask() alone.
  std::optional<std::array<double, 3>> nearest;
  /// Particle test: a membership in a matching component, in the set, inside the box.
  /// Throws shiprk::Error if the set does not exist in the model. O(set size) per call: for
  /// whole-model loops use particleMask().
  bool contains(const ParticleModel& model, std::size_t particle) const;
  /// Cell test: its component matches, all its nodes are in the set, its centroid is in the box.
  bool containsCell(const ParticleModel& model, std::size_t cell) const;
  /// contains() for every particle at once, O(N + set size); 1 = inside.
  std::vector<char> particleMask(const ParticleModel& model) const;
  /// containsCell() for every cell at once; 1 = inside.
  std::vector<char> cellMask(const ParticleModel& model) const;
  bool empty() const { return components.empty() && set.empty() && !box && !nearest; }
};

/// Component reference grammar (docs/scene-format.md): "P*" matches names starting with P;
/// "N" matches the component N and every component "N.<part>" a generator N made.
bool componentNameMatches(const std::string& pattern, const std::string& name);

/// A geometry entry: a built-in generator or a CAD file, producing one or more components.
struct GeometrySpec {
  ParamSet params;         ///< type + generator parameters (dimensions, counts, file name, scale)
  std::string name;        ///< component name, or prefix for generators that make several
  std::string material;    ///< default material for the components it makes
  double thickness = 0.0;  ///< default thickness [m]
  /// Per-component overrides for generators that make several components ("web", "flange").
  std::map<std::string, double> thicknessOf;
  std::map<std::string, std::string> materialOf;
};

struct RefinementRegion {
  std::string shape;        ///< "box", "sphere", "component"
  std::vector<double> box;  ///< xmin ymin zmin xmax ymax zmax
  Vec3 centre{};
  double radius = 0.0;
  std::string component;
  double spacing = 0.0;  ///< target spacing inside [m]
};

struct Resolution {
  double spacing = 0.0;  ///< global particle spacing Δ [m]
  std::vector<RefinementRegion> refine;
  double grading = 1.3;  ///< growth ratio of spacing away from refined regions
};

/// Essential boundary condition, imposed on physical values (docs/solver.md).
struct BoundarySpec {
  std::string type;  ///< "simply_supported", "clamped", "symmetry", "fix", "prescribed_velocity"
  Region region;
  std::array<bool, 6> dofs{};  ///< for "fix": ux uy uz rx ry rz
  Vec3 normal{};               ///< for "symmetry": plane normal
  /// For "simply_supported": the direction of the supported edge. Given, the support is hard:
  /// the rotations about the in-plane edge normal and about the fiber are held too, the one
  /// about the edge stays free (docs/scene-format.md).
  std::optional<Vec3> edgeDirection;
  Vec3 velocity{};  ///< for "prescribed_velocity" [m/s]
  TimeCurve curve;
  int line = 0;
};

/// A load; type-specific numbers live in params (documented per type in docs/scene-format.md).
struct LoadSpec {
  std::string type;  ///< "pressure", "point_force", "gravity", "cabin_blast", "underwater_shock"
  Region region;
  ParamSet params;
  TimeCurve curve;
  int line = 0;
};

struct InitialCondition {
  std::string type = "velocity";  ///< "velocity": v = value (vector) or speed along the fiber
  Region region;
  Vec3 velocity{};
  double normalSpeed = 0.0;  ///< speed along the fiber (normal) [m/s], used when nonzero
  int line = 0;
};

struct Gauge {
  std::string name;
  Vec3 position{};
};

struct OutputSpec {
  double interval = 0.0;            ///< time between field frames [s]; 0 = 20 frames over the run
  double historyInterval = 0.0;     ///< time between history samples [s]; 0 = every ~1/500 of run
  std::vector<std::string> fields;  ///< empty = all
  std::vector<Gauge> gauges;
};

struct SolverControls {
  std::string analysis = "dynamic";  ///< "dynamic", "quasi_static", "static" or "linear_static"
  double endTime = 0.0;              ///< [s]
  double safetyFactor = 0.9;         ///< on the stable time step
  std::optional<double> timeStep;    ///< user-forced Δt [s]
  bool allowUnstableStep = false;    ///< run with a forced Δt above the stable one
  int thicknessPoints = 3;           ///< n_z: 2, 3 or 5
  double supportFactor = 2.0;        ///< ĉ, support radius a = ĉ·Δ
  bool rotationalInertiaScaling = false;
  /// With rotationalInertiaScaling: the rotational frequencies are put at 1/margin of the
  /// translational ω_max instead of at it, so that cells crushed during the run (whose
  /// transverse-shear stiffness grows as 1/stretch²) stay under the step (docs/solver.md).
  double rotationalInertiaMargin = 1.0;
  double hourglassCoefficient = 0.1;  ///< Q of the transverse and bending hourglass stiffness
  /// Q of the membrane hourglass stiffness (docs/solver.md, "Hourglass modes": the membrane
  /// part is what locks curved thin shells).
  double membraneHourglassCoefficient = -1.0;  ///< < 0: hourglassCoefficient
  /// β of the curvature scaling of the membrane coefficient, 1 / (1 + (β Δ² κ / t)²); 0 = off.
  double membraneHourglassCurvature = 3.0;
  /// "quadratic" (default): the hourglass vector leaves every quadratic field free;
  /// "bilinear": only the fields the RK basis reproduces (and the position).
  std::string hourglassBasis = "quadratic";
  /// "tangent" (default): hourglass stiffness scaled by the current material tangent of the
  /// cell's thickness points, at least 0.3 of the elastic one; "elastic": from the elastic moduli
  /// (docs/solver.md, hourglass section).
  std::string hourglassStiffness = "tangent";
  /// "hourglass" (default): one stress point per cell with the hourglass control above;
  /// "strain_gradient": the strain-gradient (naturally stabilised) integration instead, with the
  /// material's own stiffness and no coefficient; the hourglass keys are then not used
  /// (docs/solver.md, "Strain-gradient stabilisation").
  std::string stabilisation = "hourglass";
  /// With stabilisation: strain_gradient, which gradient components are kept: "directional"
  /// (default: ε11, γ13 along η, ε22, γ23 along ξ) or "full" (all).
  std::string strainGradientTerms = "directional";
  /// Basis of the stress points' RK shape functions: "bilinear" [1, ξ, η, ξη] (default) or
  /// "quadratic" [1, ξ, η, ξ², ξη, η²] in the point's tangent coordinates (docs/solver.md).
  std::string shapeFunctionBasis = "bilinear";
  /// Membrane strain of the stress points: "standard" (default, each point's own) or
  /// "projected": its projection on a constant over the patch of neighbouring stress points, a
  /// B-bar on the membrane part against membrane locking (docs/solver.md, "Projected membrane
  /// strain").
  std::string membraneStrain = "standard";
  /// Stress points per cell: 1 (default: the centroid, with the hourglass control) or 4 (the
  /// Gauss rule: 2 × 2 points on a quadrilateral, 3 on a triangle, each with its share of the
  /// cell's area; no hourglass control; docs/solver.md, "Gauss points per cell").
  int stressPointsPerCell = 1;
  /// Variationally consistent integration: correct the stress-point derivatives so that the
  /// one-point integration satisfies the divergence identity (docs/solver.md).
  bool integrationCorrection = true;
  // quasi-static (dynamic relaxation)
  int loadSteps = 20;
  /// Relative residual force norm per load step; none given: 1e-3 (quasi_static), 1e-6 (static).
  std::optional<double> residualTolerance;
  int maxNewtonIterations = 20;  ///< static: Newton iterations per increment before it is cut
  /// static: "when_slow" (default) keeps the factorised tangent while the residual falls at
  /// least fourfold per iteration; "every_iteration" assembles one at every iteration.
  std::string tangentUpdate = "when_slow";
  /// static: "none" takes every Newton step whole (step cutting handles divergence); "energy"
  /// searches along the step for a root of the energy δ·r (Crisfield); "auto" (default) starts
  /// with the mode that converged the last increment and retries a failed one with the other.
  std::string lineSearch = "auto";
  /// static and linear_static: the sparse direct solver, "auto" (default: UMFPACK where the
  /// build has it and the BLAS is OpenBLAS, else SparseLU), "umfpack" or "sparse_lu".
  std::string linearSolver = "auto";
  /// static: an increment has also converged when the energy norm |δ·r| of an iteration falls
  /// to this fraction of its first iteration's (the residual's round-off floor of thin shells).
  double energyTolerance = 1e-12;
  /// static: "load_control" (default: the load factor in load_steps increments) or
  /// "arc_length" (Crisfield's cylindrical arc length: the load factor is an unknown, so limit
  /// points and snap-through are followed; docs/solver.md, "Arc-length continuation").
  std::string continuation = "load_control";
  int arcLengthSteps = 100;     ///< arc_length: the most steps before the run stops
  double stopLoadFactor = 1.0;  ///< arc_length: stop once λ reaches this (of the end_time load)
  /// arc_length: stop once a particle has moved this far [m]; none: no such stop.
  std::optional<double> stopDisplacement;
  double checkpointInterval = 600.0;  ///< [s] of wall time between checkpoints; 0 = none
  int checkpointSteps = 0;            ///< steps between checkpoints; 0 = none
};

struct Scene {
  std::string path;  ///< the file it came from
  std::string text;  ///< its text
  std::string hash;  ///< hex digest of text
  std::string title;
  std::map<std::string, Material> materials;
  std::vector<GeometrySpec> geometry;
  Resolution resolution;
  std::vector<BoundarySpec> boundaries;
  std::vector<LoadSpec> loads;
  std::vector<InitialCondition> initial;
  OutputSpec output;
  SolverControls solver;
  std::vector<std::string> warnings;  ///< non-fatal findings, already worded for the user
};

/// Reads and validates a scene file. Throws shiprk::Error ("FILE:LINE: key: what, expected").
Scene parseScene(const std::string& path);
/// Same, from text (path is used in messages and to resolve relative geometry files; with
/// fileDir, relative files resolve there instead: an edited copy of a scene written elsewhere).
Scene parseSceneText(const std::string& text, const std::string& path,
                     const std::string& fileDir = {});

/// Built-in materials by name (seed Table 1: "normal_steel", "low_alloy_steel"; and
/// "aluminium_6061_t6" of the Morino panel).
std::optional<Material> builtinMaterial(const std::string& name);

/// Hex digest (FNV-1a 64, 16 lowercase hex digits) used for scene hashes and checksums.
std::string hashHex(const std::string& data);

/// A complete, commented scene (the seed §4.1 plate under step pressure) that parses; what
/// `shiprk` prints as a starting point.
std::string defaultSceneText();

}  // namespace shiprk
