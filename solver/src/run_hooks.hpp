// The hooks of the explicit loop (stepper.hpp), in the order runAnalysis gives them:
//   EnergyWatch     NaN/Inf and runaway kinetic energy: the blow-up report (before any output)
//   OutputHook      history samples and frames when due, the hourglass energy warning
//   CheckpointHook  checkpoints when due, and the stop on SIGINT/SIGTERM (after a checkpoint)
//   ProgressHook    a progress line every 2 s of wall time (checked every 16 steps)
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include "checkpoint.hpp"
#include "stepper.hpp"
#include "time_step.hpp"

namespace shiprk {

/// Wall time since the run began [s].
class RunClock {
 public:
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// "12.3s" below two minutes, "4m05s" above.
std::string clockText(double seconds);

/// Throws the blow-up report (RunError): the particle with the largest velocity, time, step,
/// what the deformed state shows, the likely causes.
[[noreturn]] void reportBlowUp(const ShellModel& shell, const ShellState& state, long step,
                               double dt, const StableStep& st, const std::string& what);

/// Updates the largest |W_ext| and stops the run with the blow-up report on NaN/Inf in the
/// kinetic or internal energy, or a kinetic energy beyond twice the energy put in (after step
/// 10), and when a step's stress update failed.
class EnergyWatch : public StepHook {
 public:
  EnergyWatch(const ShellModel& shell, const StableStep& st, LoopState& loop)
      : shell_(shell), st_(st), loop_(loop), floor_(1e-30 * shell.mass.totalMass) {}
  bool endOfStep(const StepView& v) override;
  void failed(const StepView& v, const std::string& what) override;
  /// The energy scale below which the energy checks do not count [J].
  double floor() const { return floor_; }

 private:
  const ShellModel& shell_;
  const StableStep& st_;
  LoopState& loop_;
  double floor_;
};

/// Writes checkpoints when due (checkpoint_steps, checkpoint_interval, a stop signal,
/// RunOptions::stopAfterStep) and stops the run after the checkpoint of a signal. Inactive
/// without a checkpoint path. intact() says, for a write error's message, what is left.
class CheckpointHook : public StepHook {
 public:
  /// modelHash: modelFingerprint of the model (written into each checkpoint); checkpointStep:
  /// the step of the checkpoint a restart began from (0: none).
  CheckpointHook(const ShellModel& shell, const RunOptions& options, std::string modelHash,
                 LoopState& loop, RunOutput& output, RunInfo& info, const RunClock& clock,
                 double wallBefore, long checkpointStep);
  /// Installs the stop signals' handlers (RunOptions::handleSignals) for the loop.
  void begin(const StepView& v) override;
  bool endOfStep(const StepView& v) override;
  bool active() const { return !path_.empty(); }
  /// Whether this rank writes (and removes) the checkpoint file: rank 0 of a distributed run.
  bool writes() const { return writes_; }
  /// "; the last checkpoint PATH (step S) is intact: ..." or "; no checkpoint was written yet".
  std::string intact() const;
  /// The checkpoint of the finished run whose results could not be written (best effort). A
  /// distributed run: rank 0 alone, from the state gathered (gatherCheckpointState) before.
  void writeFinal(const StepView& v);
  /// The signal that stopped the run (0: none).
  int stoppedBy() const { return stop_; }
  /// Distributed runs: a signal and the wall-clock interval, which each rank sees on its own,
  /// are agreed across the ranks every 16 steps (`agree` is the max-reduction, collective), and
  /// every rank writes its `part` of each checkpoint into the one file (collective, parallel
  /// HDF5). Only the rank with `writes` (rank 0) removes the file, and writes writeFinal's
  /// alone (from the gathered state).
  void agreeAcross(std::function<double(double)> agree, const CheckpointPart& part, bool writes) {
    agree_ = std::move(agree);
    part_ = part;
    writes_ = writes;
  }

 private:
  /// `collective`: all ranks together (with part_), else this rank alone.
  void write(const StepView& v, bool collective);
  const ShellModel& shell_;
  const RunOptions& options_;
  const std::string& path_;
  LoopState& loop_;
  RunOutput& output_;
  RunInfo& info_;
  const RunClock& clock_;
  const double wallBefore_;
  const std::string modelHash_;
  std::optional<StopSignals> signals_;
  long checkpointStep_;  ///< step of the last good checkpoint, 0: none
  double lastCheckpoint_;
  int stop_ = 0;
  std::function<double(double)> agree_;
  bool writes_ = true;
  std::optional<CheckpointPart> part_;
};

/// History samples and frames at the output times; the hourglass energy warning (once).
class OutputHook : public StepHook {
 public:
  OutputHook(const ShellModel& shell, RunOutput& output, LoopState& loop,
             const CheckpointHook& checkpoints);
  /// The initial sample and frame (step 0) and the first output times.
  void setup(const StepView& v) override;
  bool endOfStep(const StepView& v) override;
  /// Whether endOfStep writes a history sample after this step.
  bool sampleDue(const StepView& v) const {
    return v.time >= loop_.nextSample - 1e-9 * v.dt || v.last;
  }
  /// Whether endOfStep writes a frame after this step.
  bool frameDue(const StepView& v) const {
    return v.time >= loop_.nextFrame - 1e-9 * v.dt || v.last;
  }

 private:
  RunOutput& output_;
  LoopState& loop_;
  const CheckpointHook& checkpoints_;
  double frameDt_, histDt_;
  bool hourglassWarned_ = false;  // once per run segment
};

/// "step S  t T s  Δt ...  energy error ...  ETA ..." every 2 s of wall time.
class ProgressHook : public StepHook {
 public:
  ProgressHook(const ShellModel& shell, RunOutput& output, const LoopState& loop,
               const RunInfo& info, const RunClock& clock, double wallBefore, double energyFloor);
  /// Starts the clocks of the progress lines and the ETA: the set-up does not count.
  void begin(const StepView& v) override;
  bool endOfStep(const StepView& v) override;
  /// "N stress points eroded" where a material can fail, else empty.
  std::string erodedNote(const ShellState& state) const;
  /// Distributed runs: whether a line is due is agreed across the ranks (`agree` of this rank's
  /// answer, collective), and `sync` completes the state before the line reads it.
  void agreeAcross(std::function<bool(bool)> agree, std::function<void(ShellState&)> sync) {
    agree_ = std::move(agree);
    sync_ = std::move(sync);
  }

 private:
  const ShellModel& shell_;
  RunOutput& output_;
  const LoopState& loop_;
  const RunInfo& info_;
  const RunClock& clock_;
  const double wallBefore_, energyFloor_;
  const bool canFail_;
  double lastProgress_, loopStart_;
  std::function<bool(bool)> agree_;
  std::function<void(ShellState&)> sync_;
};

/// Distributed runs: every particle's and stress point's state on every rank
/// (CentralDifference::gatherState) before a step's history sample (the gauges) or frame reads
/// them; placed before the OutputHook. Between outputs each rank holds its own and its ghosts.
class StateSync : public StepHook {
 public:
  explicit StateSync(const OutputHook& output) : output_(output) {}
  bool endOfStep(const StepView& v) override {
    if (output_.sampleDue(v) || output_.frameDue(v)) v.stepper.gatherState(v.state);
    return true;
  }

 private:
  const OutputHook& output_;
};

}  // namespace shiprk
