// Running the seed-example scenes of ship-models/validation/ in-process and reducing their
// gauge histories to the numbers of docs/validation.md. Shared by tests/validation/ and
// tests/validation_slow/.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "shiprk/mesher.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "validation/compare.hpp"

namespace shiprk::validation {

inline std::string sceneFile(const std::string& name) {
  return std::string(SHIPRK_SOURCE_DIR) + "/ship-models/validation/" + name;
}

inline std::string referenceDir() { return std::string(SHIPRK_SOURCE_DIR) + "/tests/validation/reference-data/"; }

struct SeedRun {
  std::string resultsPath;
  History history;
  RunInfo info;
  std::size_t particles = 0;
};

/// Parses, meshes and runs a scene of ship-models/validation/; the results go to the test's
/// temporary folder.
inline SeedRun runScene(const std::string& name, int threads) {
  const Scene scene = parseScene(sceneFile(name));
  const ParticleModel model = buildModel(scene);
  RunOptions o;
  o.quiet = true;
  o.threads = threads;
  o.resultsPath = (std::filesystem::path(::testing::TempDir()) / (name + ".h5")).string();
  SeedRun r;
  r.resultsPath = o.resultsPath;
  r.particles = model.numParticles();
  r.info = runAnalysis(scene, model, o);
  ResultsReader reader(o.resultsPath);
  r.history = reader.history();
  return r;
}

/// Component `comp` (0 = x, 1 = y, 2 = z) of the gauge's displacement [m] × scale against the
/// history's time column (s, or the load factor of a quasi-static run).
inline Curve gaugeCurve(const History& h, const std::string& gauge, int comp, double scale) {
  std::size_t g = 0;
  while (g < h.gaugeNames.size() && h.gaugeNames[g] != gauge) ++g;
  if (g == h.gaugeNames.size()) throw Error("", 0, gauge, "no such gauge in the history");
  Curve c;
  c.t = h.time;
  for (std::size_t s = 0; s < h.time.size(); ++s)
    c.v.push_back(scale * h.gaugeDisplacement[g][3 * s + comp]);
  return c;
}

// ---- §4.1 plate ----------------------------------------------------------------------------

/// FE reference numbers [m, s], computed here from the finest FE curve (QEPH 128²) with the
/// same functions as ours.
struct FeRef {
  double peak = 0.0, peakTime = 0.0, mean = 0.0, min = 0.0, max = 0.0;
};

struct PlateNumbers {
  Peak peak;
  WindowStats window;  ///< 2.5–5 ms
};

inline PlateNumbers plateNumbers(const Curve& w) { return {peakOf(w), windowOf(w, 2.5e-3, 5e-3)}; }

inline FeRef plateReference() {
  const Curve c =
      readCsvColumns(referenceDir() + "plate-step-pressure/qeph_128x128_ss-movable_5ms.csv",
                     "time_s", "w_centre_m");
  const PlateNumbers n = plateNumbers(c);
  return {n.peak.value, n.peak.t, n.window.mean, n.window.min, n.window.max};
}

inline void printPlate(const std::string& what, const PlateNumbers& n, const FeRef& r) {
  std::printf(
      "[4.1] %s: peak %.2f mm at %.3f ms (FE %.2f at %.3f, %+.1f%%); mean 2.5-5 ms %.2f mm "
      "[%.2f, %.2f] (FE %.2f [%.2f, %.2f], %+.1f%%)\n",
      what.c_str(), 1e3 * n.peak.value, 1e3 * n.peak.t, 1e3 * r.peak, 1e3 * r.peakTime,
      percentDifference(n.peak.value, r.peak), 1e3 * n.window.mean, 1e3 * n.window.min,
      1e3 * n.window.max, 1e3 * r.mean, 1e3 * r.min, 1e3 * r.max,
      percentDifference(n.window.mean, r.mean));
}

// ---- §4.2 Morino panel -----------------------------------------------------------------------

struct MorinoNumbers {
  Peak peak;           ///< downward crown displacement, positive [m]
  WindowStats window;  ///< 0.6–1.0 ms
};

inline MorinoNumbers morinoNumbers(const Curve& down) {
  return {peakOf(down), windowOf(down, 0.6e-3, 1.0e-3)};
}

/// The FE gauge nearest z = 0.167 m, finest mesh (QEPH 64 × 112), downward positive.
inline MorinoNumbers morinoReference() {
  return morinoNumbers(readCsvColumns(referenceDir() + "morino-panel/qeph_64x112_to1ms_gauges.csv",
                                      "time_s", "uy_crown_z167_m", -1.0));
}

inline void printMorino(const std::string& what, const MorinoNumbers& n, const SeedRun& run) {
  const MorinoNumbers r = morinoReference();
  std::printf(
      "[4.2] %s (%zu particles, initial kinetic energy %.1f J = %.3f x nominal 1768.65 J): "
      "peak %.2f mm at %.3f ms (FE %.2f at %.3f, %+.1f%%); mean 0.6-1 ms %.2f mm [%.2f, %.2f] "
      "(FE %.2f [%.2f, %.2f], %+.1f%%)\n",
      what.c_str(), run.particles, run.history.kineticEnergy.front(),
      run.history.kineticEnergy.front() / 1768.65, 1e3 * n.peak.value, 1e3 * n.peak.t,
      1e3 * r.peak.value, 1e3 * r.peak.t, percentDifference(n.peak.value, r.peak.value),
      1e3 * n.window.mean, 1e3 * n.window.min, 1e3 * n.window.max, 1e3 * r.window.mean,
      1e3 * r.window.min, 1e3 * r.window.max, percentDifference(n.window.mean, r.window.mean));
}

}  // namespace shiprk::validation
