// Pre-run estimate of a run's memory and output size, and a check against what the machine
// has, so that a run that cannot write its results fails before it starts instead of at the
// frame that fills the disk.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "shiprk/model.hpp"
#include "shiprk/scene.hpp"

namespace shiprk {

/// What a run will need. Estimates, not measurements: the memory items are the solver's
/// arrays (see estimate.cpp for what each one counts), the output items the HDF5 results file
/// (data bytes plus a measured per-dataset overhead, docs/file-formats.md).
struct RunEstimate {
  std::size_t particles = 0, memberships = 0, stressPoints = 0;
  int thicknessPoints = 0;
  std::size_t frames = 0, historySamples = 0, gauges = 0;

  // --- memory [bytes] ---------------------------------------------------------------------
  std::uint64_t modelMemory = 0;          ///< the ParticleModel arrays
  std::uint64_t particleStateMemory = 0;  ///< state and work vectors per particle / membership
  std::uint64_t materialStateMemory = 0;  ///< stress, back stress, ε_p per stress × thickness point
  std::uint64_t shapeFunctionMemory = 0;  ///< CSR tables of the stress points and particles
  std::uint64_t historyMemory = 0;        ///< histories kept until the end of the run
  std::uint64_t forceMemory = 0;          ///< internal-force buffers: per CSR slot, linear state
  std::uint64_t constraintMemory = 0;  ///< essential constraints (rows, G M⁻¹ Gᵀ and its LDLᵀ)
  std::uint64_t setupMemory = 0;       ///< transient of the set-up: the VCI system and its solver
  std::uint64_t baselineMemory = 0;    ///< the process with its libraries loaded, before the run
  std::size_t constraintRows = 0;
  double neighbours = 0.0;  ///< mean support size of a stress point used
  /// Peak resident memory of the process: the baseline plus the larger of the set-up peak
  /// (model, stress-point table and the VCI transient) and the state the run holds (every
  /// item above but the transient).
  std::uint64_t memoryBytes = 0;

  // --- output [bytes] -----------------------------------------------------------------------
  std::uint64_t modelOutput = 0;    ///< /model and the root attributes
  std::uint64_t frameOutput = 0;    ///< one frame
  std::uint64_t historyOutput = 0;  ///< /history and /run
  std::uint64_t outputBytes = 0;    ///< modelOutput + frames × frameOutput + historyOutput

  /// One paragraph for `shiprk run --check`: counts, memory and output with their parts.
  std::string describe() const;
};

/// Estimates a run of `model` with `thicknessPoints` points through the thickness (n_z), writing
/// `frames` frames and `historySamples` history samples at `gauges` gauges. `neighbours` is the
/// mean support size of a stress point (about 12 for the default support factor; the solver
/// prints the real one).
/// `constraintRows`: rows of the essential boundary conditions; `integrationCorrection`: the
/// VCI set-up runs (solver.integration_correction).
RunEstimate estimateRun(const ParticleModel& model, int thicknessPoints, std::size_t frames,
                        std::size_t historySamples = 0, std::size_t gauges = 0,
                        double neighbours = 12.0, std::size_t constraintRows = 0,
                        bool integrationCorrection = true);

/// The same for the run `scene` describes: n_z, frames and history samples as the solver writes
/// them (dynamic: end_time / output.interval + 1, default 21 frames and 501 samples;
/// quasi-static: one per load step + 1), its gauges, the constraint rows its boundary
/// conditions make on the model, and the neighbours meanNeighbours() expects.
RunEstimate estimateRun(const ParticleModel& model, const Scene& scene);

/// The same for a model not made yet, of about `particles` particles (one component per
/// particle, quads, a tenth more neighbours than a square grid; no constraints): for the
/// mesher's check before it meshes.
RunEstimate estimateRunOfSize(double particles, const Scene& scene);

/// Mean number of particles in a stress point's support for support factor ĉ: π (ĉ Δ_s)² over
/// the particle area around the cell, Δ_s the solver's support spacing (√2 × the largest
/// centroid-to-node distance), so that distorted and triangular cells count their larger
/// supports (π ĉ² on a square grid).
double meanNeighbours(const ParticleModel& model, double supportFactor);

/// Free memory and disk [bytes]; 0 means unknown (the check is then skipped).
struct AvailableResources {
  std::uint64_t memory = 0;  ///< MemAvailable of /proc/meminfo
  std::uint64_t disk = 0;    ///< std::filesystem::space(outDir).available
};

/// What this machine has now for a run writing into `outDir` (which may not exist yet: the
/// nearest existing parent is asked).
AvailableResources availableResources(const std::string& outDir);

/// Throws shiprk::Error with the numbers when the output will not fit on the disk of `outDir`.
/// Returns a warning (empty if none) when the memory estimate exceeds 80 % of the available
/// memory. The second form takes the available amounts, for tests and for callers that know.
std::string checkResources(const RunEstimate& estimate, const std::string& outDir);
std::string checkResources(const RunEstimate& estimate, const std::string& outDir,
                           const AvailableResources& available);

}  // namespace shiprk
