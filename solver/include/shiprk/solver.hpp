// Solver stage: RKPM Mindlin (degenerated-continuum) shell, J2 plasticity with σ33 = 0,
// explicit central-difference dynamics or dynamic relaxation (formulation notes §1–7).
#pragma once

#include <functional>
#include <string>

#include "shiprk/error.hpp"
#include "shiprk/model.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"

namespace shiprk {

struct RunOptions {
  std::string resultsPath;  ///< results HDF5 file to write
  int threads = 1;          ///< OpenMP threads
  bool quiet = false;       ///< no progress lines
  bool verbose = false;
  bool checkOnly = false;  ///< set up, report stable step and memory, do not integrate
  /// Receives one progress line at a time (default: stderr).
  std::function<void(const std::string&)> progress;

  // --- checkpoints (explicit dynamics; docs/reliability.md) ----------------------------------
  /// Checkpoint file (e.g. OUT/checkpoint.h5). Empty: no checkpoints, frames go straight into
  /// the results file. Set: checkpoints every solver.checkpoint_interval s of wall time and
  /// every solver.checkpoint_steps steps; frames are kept in PATH-frames/ until the run ends,
  /// when the results file is written from them and the checkpoint and its frames are removed.
  std::string checkpointPath;
  /// Continue from checkpointPath. A run without `restart` refuses to start over an existing
  /// checkpoint (it would lose it).
  bool restart = false;
  /// SIGINT and SIGTERM stop the run at the end of the current step, after a checkpoint
  /// (needs checkpointPath); RunInfo::signal then says which. A second signal kills at once.
  bool handleSignals = false;
  /// Test hook: behave as if SIGTERM arrived during step `stopAfterStep` (0: never).
  long stopAfterStep = 0;
};

// WriteError (shiprk/error.hpp): a write failed; the last checkpoint, if any, is intact.

/// Runs a scene on its particle model and writes results. Throws shiprk::Error with a message
/// naming the particle / stress point, the time and the likely cause on instability, and
/// WriteError when an output file cannot be written. A run stopped by a signal returns with
/// RunInfo::signal set and status "stopped: ...", and writes no results file.
RunInfo runAnalysis(const Scene& scene, const ParticleModel& model, const RunOptions& options);

}  // namespace shiprk
