// Post stage: ParaView series, damage maps and hole sizes, pictures, time-history tables.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "shiprk/results.hpp"

namespace shiprk {

struct DamageRegion {
  int id = 0;
  int particles = 0;
  double area = 0.0;              ///< [m²]
  double extentMajor = 0.0;       ///< extent along the first principal direction [m]
  double extentMinor = 0.0;       ///< along the second [m]
  Vec3 centroid{};                ///< [m], reference configuration
  Vec3 majorAxis{}, minorAxis{};  ///< unit vectors
  double peakPlasticStrain = 0.0;
  std::vector<std::string> components;
};

struct PostOptions {
  std::string outDir = ".";
  std::vector<double> times;     ///< frames nearest to these; empty = all frames
  double damageThreshold = 0.0;  ///< eq. plastic strain; 0 = material failure strain, else 0.2
  std::string contourField = "plastic_strain";  ///< "plastic_strain", "mises", "displacement"
  int imageWidth = 1200, imageHeight = 800;
  std::vector<double> camera;  ///< position(3) focal(3) up(3); empty = default view
  /// Colour map of the contour: "viridis" (perceptually uniform) or "rainbow" (blue to red).
  std::string colorMap = "viridis";
  std::string referenceCurve;  ///< CSV (time_s, value) drawn beside the first gauge
  bool writeVtk = true, writePictures = true;
  /// Also write the shell as solids (hexahedra/wedges between the surfaces X + u ± h/2·fiber),
  /// a third part of the .pvd. Triples the size of the series, so off by default.
  bool writeThickShell = false;
  /// Also write STEM.xdmf, an XDMF 3 index of the results file itself (all its frames), for
  /// ParaView and meshio; only when post-processing a results file.
  bool writeXdmf = true;
  std::string stem;  ///< prefix of every file written; empty = results file stem
};

struct PostSummary {
  std::vector<std::string> files;     ///< everything written
  std::vector<DamageRegion> damage;   ///< at the last frame
  std::vector<DamageRegion> holes;    ///< torn regions at the last frame (findHoles)
  std::string json;                   ///< damage table, gauge peaks and final values
  std::vector<std::string> warnings;  ///< also in json["warnings"]: what was left out and why
  std::size_t framesWritten = 0;      ///< frames selected and written
  double seconds = 0.0;               ///< wall time of the post stage [s]
};

/// One line for the whole series, e.g. "post: 41 frames → out/results.pvd (82 .vtu), damage
/// table, 3 pictures in 3.2 s".
std::string describePost(const PostSummary& summary);

/// Default damage threshold when neither the user nor the material gives one.
constexpr double kDefaultDamageThreshold = 0.2;

/// Reads a results file (ResultsReader) and writes what `options` asks for under outDir;
/// frames are read one at a time. docs/post.md lists the files, columns and conventions.
/// Throws shiprk::Error on unreadable input or I/O failure.
PostSummary postProcess(const std::string& resultsPath, const PostOptions& options);

/// Same as postProcess(path), on data in memory (frames in time order).
PostSummary postProcess(const ParticleModel& model, const std::vector<Frame>& frames,
                        const History& history, const PostOptions& options);

/// Connected regions of particles whose equivalent plastic strain exceeds the threshold.
/// threshold <= 0: each particle uses its materials' failureStrain (the smallest where it
/// belongs to several), kDefaultDamageThreshold where none is given. Regions are sorted by
/// area, largest first, ids from 1. Conventions (particle value, extents) in docs/post.md.
std::vector<DamageRegion> findDamageRegions(const ParticleModel& model, const Frame& frame,
                                            double threshold);

/// Holes: connected regions of torn (eroded) cells, docs/erosion.md. Two torn cells are joined
/// when they share a particle and lie in one surface (reference normals within 45°), so a tear
/// through a plate and on up a stiffener standing on it gives one hole in each. area = Σ cell
/// areas [m²]; extents and directions as for damage regions, from the cells' corners with no
/// spacing added (docs/post.md, "Holes"). Sorted by area, ids from 1; empty when no material
/// can fail or nothing is torn.
std::vector<DamageRegion> findHoles(const ParticleModel& model, const Frame& frame);

/// The damage table as fixed-width text for a terminal (one line per region).
std::string formatDamageTable(const std::vector<DamageRegion>& regions);

}  // namespace shiprk
