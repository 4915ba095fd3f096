// Solver stage: RKPM Mindlin (degenerated-continuum) shell, J2 plasticity with σ33 = 0,
// explicit central-difference dynamics or dynamic relaxation (docs/solver.md).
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

/// Refuses, as runAnalysis with `restart` would, a restart of `scene` from `checkpointPath`:
/// a quasi-static scene, no checkpoint there, or a checkpoint of another scene. Reads only, so
/// that a caller can refuse before it writes anything.
void checkRestart(const Scene& scene, const std::string& checkpointPath);

/// Runs a scene on its particle model and writes results. Throws shiprk::RunError with a
/// message naming the particle / stress point, the time and the likely cause on instability,
/// shiprk::Error for a scene it cannot run, and
/// WriteError when an output file cannot be written. A run stopped by a signal returns with
/// RunInfo::signal set and status "stopped: ...", and writes no results file.
RunInfo runAnalysis(const Scene& scene, const ParticleModel& model, const RunOptions& options);

// --- distributed runs (docs/parallel.md) -----------------------------------------------------
/// MPI for its lifetime in a build with SHIPRK_MPI (MPI_Init_thread, MPI_Finalize); nothing in
/// other builds. Under mpirun, runAnalysis then distributes an explicit analysis over the ranks.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

 private:
  bool finalize_ = false;
};
/// This process's rank and the number of ranks (0 and 1 without MPI or outside mpirun).
int mpiRank();
int mpiSize();
/// Waits for every rank (nothing with one).
void mpiBarrier();
/// Ends every rank with `code` (MPI_Abort; with one rank std::exit).
[[noreturn]] void mpiAbort(int code);

}  // namespace shiprk
