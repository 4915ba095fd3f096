// Checkpoints of the explicit loop (docs/reliability.md): everything the central-difference loop
// carries from one step to the next, written atomically with the shiprk header (whole-file hash)
// and read back bit for bit, so that a continued run gives the same bits as an uninterrupted one.
// Also the stop signals (SIGINT, SIGTERM) that end a run after a checkpoint.
#pragma once

#include <csignal>
#include <cstddef>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "shell_state.hpp"

namespace shiprk {

/// What the explicit loop keeps between steps besides the ShellState, fext/mext and the output.
struct LoopState {
  long step = 0;    ///< last completed step
  long nsteps = 0;  ///< steps of the whole run
  double dt = 0.0;  ///< [s]
  Energies energies;
  double wMax = 0.0;                         ///< largest |W_ext| so far [J]
  double nextFrame = 0.0, nextSample = 0.0;  ///< [s]
  double wallSeconds = 0.0;                  ///< compute time of the run so far, all segments [s]
};

/// FNV-1a 64 of every array and value of the model (16 hex digits).
std::string modelFingerprint(const ParticleModel& model);

/// A checkpoint written by every rank of a distributed run together (parallel HDF5): the MPI
/// communicator (MPI_Comm_c2f) and this rank's contiguous ranges [begin, end) of the
/// particles, the memberships and the stress points, whose entries it holds current.
struct CheckpointPart {
  int mpiComm = -1;
  std::size_t particle0 = 0, particle1 = 0;
  std::size_t member0 = 0, member1 = 0;
  std::size_t point0 = 0, point1 = 0;
  std::size_t points = 0;  ///< stress points of the model
};

/// Writes the checkpoint to PATH.tmp and renames it to PATH: the previous checkpoint stays
/// until the new one is complete. Throws shiprk::Error naming the file on I/O failure. With
/// `part`, collective: every rank writes its own rows of the per-particle, per-membership and
/// per-point arrays into the one file (the same datasets in global order); the loop's values
/// and the histories are rank 0's, and every rank throws if the file could not be completed.
void writeCheckpoint(const std::string& path, const Scene& scene, const std::string& modelHash,
                     const ShellState& state, const std::vector<double>& fext,
                     const std::vector<double>& mext, const LoopState& loop,
                     const RunOutput& output, const CheckpointPart* part = nullptr);

/// Refuses, saying why, PATH if it is not a checkpoint or one written for another scene.
void checkCheckpointScene(const std::string& path, const Scene& scene);

/// Reads PATH into `state` (initialised to the model's sizes), fext, mext and the output's
/// histories. Refuses, saying why, a checkpoint of another scene or model, or of another step
/// plan (nsteps, dt: another build may estimate another stable step).
LoopState readCheckpoint(const std::string& path, const Scene& scene, const std::string& modelHash,
                         long nsteps, double dt, ShellState& state, std::vector<double>& fext,
                         std::vector<double>& mext, RunOutput& output);

/// "step S of N (t = T s), written DATE" for messages; throws if PATH is not a checkpoint.
std::string describeCheckpoint(const std::string& path);

/// SIGINT / SIGTERM handlers for its lifetime (a signal the process ignores stays ignored, so
/// `nohup` and background jobs behave as before). The first signal sets pending(); a second
/// one restores the default action and kills the process at once.
class StopSignals {
 public:
  explicit StopSignals(bool install);
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  /// The signal received, 0 if none.
  static int pending();

 private:
  bool installed_ = false;
  struct sigaction oldInt_ {
  }, oldTerm_{};
};

/// "SIGINT", "SIGTERM", or "signal N".
std::string signalName(int sig);

}  // namespace shiprk
