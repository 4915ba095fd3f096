// The hooks of the explicit loop: energy watch, output, checkpoints, progress (run_hooks.hpp).
#include "run_hooks.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "shiprk/error.hpp"

namespace shiprk {

std::string clockText(double s) {
  char b[32];
  if (s < 120.0)
    std::snprintf(b, sizeof b, "%.1fs", s);
  else
    std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return b;
}

namespace {

/// What the deformed state shows at a blow-up, for the report: the most distorted cell (signed
/// area of its current corner polygon, oriented by its current fibers, over its reference area:
/// ≤ 0 inverted, < 0.1 collapsed) and the largest equivalent plastic strain if above 100%.
/// Empty if neither is remarkable.
std::string deformedStateFindings(const ShellModel& shell, const ShellState& state) {
  const ParticleModel& m = shell.model;
  std::string out;
  double minRatio = std::numeric_limits<double>::infinity();
  std::size_t worstCell = 0;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    const int b = m.cellOffset[c], e = m.cellOffset[c + 1], comp = m.cellComponent[c];
    double a[3] = {0, 0, 0}, a0[3] = {0, 0, 0}, f[3] = {0, 0, 0};
    for (int k = b; k < e; ++k) {
      const int i = m.cellNodes[k], j = m.cellNodes[k + 1 < e ? k + 1 : b];
      const double* p = &state.x[3 * i];
      const double* q = &state.x[3 * j];
      a[0] += p[1] * q[2] - p[2] * q[1];
      a[1] += p[2] * q[0] - p[0] * q[2];
      a[2] += p[0] * q[1] - p[1] * q[0];
      a0[0] += m.y[i] * m.z[j] - m.z[i] * m.y[j];
      a0[1] += m.z[i] * m.x[j] - m.x[i] * m.z[j];
      a0[2] += m.x[i] * m.y[j] - m.y[i] * m.x[j];
      const int mk = m.membership(static_cast<std::size_t>(i), comp);
      if (mk >= 0)
        for (int d = 0; d < 3; ++d) f[d] += state.fiber[3 * mk + d];
    }
    const double ref = std::sqrt(a0[0] * a0[0] + a0[1] * a0[1] + a0[2] * a0[2]);
    const double fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (!(ref > 0.0) || !(fn > 0.0)) continue;
    const double ratio = (a[0] * f[0] + a[1] * f[1] + a[2] * f[2]) / (fn * ref);
    if (ratio < minRatio || !std::isfinite(ratio)) {
      minRatio = ratio;
      worstCell = c;
      if (!std::isfinite(ratio)) break;
    }
  }
  char b[512];
  if (minRatio < 0.1) {
    Vec3 centroid, normal;
    double area = 0.0;
    m.cellGeometry(worstCell, centroid, area, normal);
    std::snprintf(b, sizeof b,
                  "cell %zu (reference centroid (%.6g, %.6g, %.6g) m) is %s (signed area %.3g of "
                  "its reference area)",
                  worstCell, centroid[0], centroid[1], centroid[2],
                  minRatio <= 0.0 ? "inverted" : "collapsed", minRatio);
    out = b;
  }
  const int nz = shell.forces->thicknessPoints();
  double rmax = 0.0;
  std::size_t rs = 0;
  for (std::size_t s = 0; s < shell.points.size(); ++s)
    for (int g = 0; g < nz; ++g) {
      const double r = state.material.plasticStrain(s * nz + g);
      if (r > rmax || !std::isfinite(r)) {
        rmax = r;
        rs = s;
        if (!std::isfinite(r)) break;
      }
    }
  if (rmax > 1.0 || !std::isfinite(rmax)) {
    const Material& mat = shell.forces->material(rs);
    std::snprintf(b, sizeof b,
                  "stress point %zu at (%.6g, %.6g, %.6g) m has an equivalent plastic strain of "
                  "%.3g%s",
                  rs, shell.points.x[rs], shell.points.y[rs], shell.points.z[rs], rmax,
                  mat.failureStrain > 0.0 && rmax > mat.failureStrain
                      ? (", beyond the material's failure strain " + num(mat.failureStrain) +
                         " (fracture is not modelled)")
                            .c_str()
                      : "");
    out += (out.empty() ? "" : "; ") + std::string(b);
  }
  if (!out.empty())
    out = "the deformed state shows: " + out +
          " — the deformation is beyond what the particle spacing can follow there (refine "
          "it) or the load beyond what the structure carries without fracture; ";
  return out;
}

}  // namespace

[[noreturn]] void reportBlowUp(const ShellModel& shell, const ShellState& state, long step,
                               double dt, const StableStep& st, const std::string& what) {
  const std::size_t n = shell.model.numParticles();
  std::size_t worst = 0;
  double vmax = -1.0;
  bool nan = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double* v = &state.v[3 * i];
    const double s = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (!std::isfinite(s)) {
      if (!nan) worst = i;
      nan = true;
    } else if (!nan && s > vmax) {
      vmax = s, worst = i;
    }
  }
  const std::string findings = deformedStateFindings(shell, state);
  std::string cause;
  if (dt > st.critical)
    cause = "the time step " + num(dt) + " s is above the estimated stable step " +
            num(st.critical) + " s: lower solver.time_step or remove it";
  else
    cause = std::string(findings.empty() ? "likely" : "other possible") +
            " causes: a time step too large for the deformed state (lower "
            "solver.safety_factor, now giving " +
            num(dt) + " s of stable " + num(st.critical) +
            " s), a material instability (softening or a bad material law), or a strongly "
            "distorted or inverted stress point near that particle";
  char where[256];
  std::snprintf(where, sizeof where,
                "run stopped: %s at t = %.6g s (step %ld); particle %zu at (%.6g, %.6g, %.6g) m "
                "has the largest velocity (%s m/s); ",
                what.c_str(), state.time, step, worst, shell.model.x[worst], shell.model.y[worst],
                shell.model.z[worst], nan ? "NaN/Inf" : num(std::sqrt(vmax)).c_str());
  throw RunError(where + findings + cause);
}

// --- energy watch ------------------------------------------------------------------------------

bool EnergyWatch::endOfStep(const StepView& v) {
  const Energies& e = v.energies;
  loop_.wMax = std::max(loop_.wMax, std::fabs(e.external));
  // A distributed run: the energies are the same bits on every rank, so all ranks stop here
  // together and gather the state the report reads.
  const bool blowUp = !std::isfinite(e.kinetic) || !std::isfinite(e.internal) ||
                      (v.step > 10 && e.kinetic > 2.0 * (e.initialKinetic + loop_.wMax) + floor_);
  if (blowUp) v.stepper.gatherState(v.state);
  if (!std::isfinite(e.kinetic) || !std::isfinite(e.internal))
    reportBlowUp(shell_, v.state, v.step, v.dt, st_, "a velocity or stress became NaN/Inf");
  if (v.step > 10 && e.kinetic > 2.0 * (e.initialKinetic + loop_.wMax) + floor_)
    reportBlowUp(shell_, v.state, v.step, v.dt, st_,
                 "the kinetic energy (" + num(e.kinetic) +
                     " J) grew beyond twice the energy put in (" +
                     num(e.initialKinetic + loop_.wMax) + " J)");
  return true;
}

void EnergyWatch::failed(const StepView& v, const std::string& what) {
  v.stepper.gatherState(v.state);  // every rank fails the step together (distributed_forces)
  reportBlowUp(shell_, v.state, v.step, v.dt, st_, what);
}

// --- checkpoints -------------------------------------------------------------------------------

CheckpointHook::CheckpointHook(const ShellModel& shell, const RunOptions& options,
                               std::string modelHash, LoopState& loop, RunOutput& output,
                               RunInfo& info, const RunClock& clock, double wallBefore,
                               long checkpointStep)
    : shell_(shell),
      options_(options),
      path_(options.checkpointPath),
      loop_(loop),
      output_(output),
      info_(info),
      clock_(clock),
      wallBefore_(wallBefore),
      modelHash_(std::move(modelHash)),
      checkpointStep_(checkpointStep),
      lastCheckpoint_(clock.elapsed()) {}

void CheckpointHook::begin(const StepView&) {
  signals_.emplace(options_.handleSignals && active());
  lastCheckpoint_ = clock_.elapsed();
}

std::string CheckpointHook::intact() const {
  if (checkpointStep_ > 0)
    return "; the last checkpoint " + path_ + " (step " + std::to_string(checkpointStep_) +
           ") is intact: continue with --restart once the cause is fixed";
  return active() ? "; no checkpoint was written yet" : "";
}

void CheckpointHook::write(const StepView& v, bool collective) {
  writeCheckpoint(path_, shell_.scene, modelHash_, v.state, v.stepper.externalForce(),
                  v.stepper.externalMoment(), loop_, output_,
                  collective && part_ ? &*part_ : nullptr);
}

bool CheckpointHook::endOfStep(const StepView& v) {
  if (!active() || v.last) return true;
  const SolverControls& ctl = shell_.scene.solver;
  const long step = v.step, nsteps = v.nsteps;
  const bool sixteenth = (step & 15) == 0;
  int signal = StopSignals::pending();
  bool clockDue = ctl.checkpointInterval > 0.0 && sixteenth &&
                  clock_.elapsed() - lastCheckpoint_ >= ctl.checkpointInterval;
  if (agree_) {
    // Each rank has its own signal and clock: every 16th step the ranks agree on the largest
    // signal and on whether any rank's interval is up (one max-reduction of 2·signal + due).
    if (sixteenth) {
      const double agreed = agree_(2.0 * signal + (clockDue ? 1.0 : 0.0));
      signal = static_cast<int>(agreed / 2.0);
      clockDue = agreed - 2.0 * signal > 0.0;
    } else {
      signal = 0;  // noticed at the next 16th step
    }
  }
  int stop = signal;
  if (options_.stopAfterStep == step) stop = SIGTERM;  // the same step on every rank
  const bool due =
      stop != 0 || (ctl.checkpointSteps > 0 && step % ctl.checkpointSteps == 0) || clockDue;
  if (!due) return true;
  const double w0 = clock_.elapsed();
  loop_.step = step;
  loop_.wallSeconds = wallBefore_ + w0;
  guardWrite([&] { write(v, true); }, intact());  // distributed: every rank its own rows
  checkpointStep_ = step;
  lastCheckpoint_ = clock_.elapsed();
  std::error_code ec;
  const auto bytes = writes_ ? std::filesystem::file_size(path_, ec) : 0;
  const double took = lastCheckpoint_ - w0;
  output_.progress("checkpoint: step " + std::to_string(step) + " of " + std::to_string(nsteps) +
                   " (t = " + num(v.time) + " s) in " + path_ + ", " +
                   std::to_string(ec ? 0 : bytes) + " bytes in " +
                   (took < 1.0 ? num(took) + " s" : clockText(took)) + "; " +
                   std::to_string(bytesWritten()) + " bytes written by this process");
  if (stop == 0) return true;
  stop_ = stop;
  info_.signal = stop;
  info_.steps = step;
  info_.status = "stopped: " + signalName(stop) + " at step " + std::to_string(step) + " of " +
                 std::to_string(nsteps);
  info_.wallSeconds = wallBefore_ + clock_.elapsed();
  output_.progress("stopped by " + signalName(stop) + " at step " + std::to_string(step) + " of " +
                   std::to_string(nsteps) + " (t = " + num(v.time) +
                   " s); continue with --restart");
  return false;
}

void CheckpointHook::writeFinal(const StepView& v) {
  if (!active() || !writes_) return;
  try {
    loop_.step = v.nsteps;
    loop_.wallSeconds = info_.wallSeconds;
    write(v, false);  // rank 0 alone, from the gathered state
    checkpointStep_ = v.nsteps;
  } catch (const Error&) {
  }
}

// --- output ------------------------------------------------------------------------------------

OutputHook::OutputHook(const ShellModel& shell, RunOutput& output, LoopState& loop,
                       const CheckpointHook& checkpoints)
    : output_(output), loop_(loop), checkpoints_(checkpoints) {
  const Scene& scene = shell.scene;
  const double end = scene.solver.endTime;
  frameDt_ = scene.output.interval > 0.0 ? scene.output.interval : end / 20.0;
  histDt_ = scene.output.historyInterval > 0.0 ? scene.output.historyInterval : end / 500.0;
}

void OutputHook::setup(const StepView& v) {
  output_.sample(0.0, v.state, v.state.v, v.energies, v.dt);
  output_.frame(v.state, v.state.v);
  loop_.nextFrame += frameDt_;
  loop_.nextSample += histDt_;
}

bool OutputHook::endOfStep(const StepView& v) {
  const double t = v.time, dt = v.dt;
  try {
    const bool sample = sampleDue(v);
    const bool due = frameDue(v);
    if (!sample && !due) return true;
    const std::vector<double>& vFull = v.stepper.fullStepVelocity(v.state);  // once for both
    if (sample) {
      output_.sample(t, v.state, vFull, v.energies, dt);
      if (!hourglassWarned_)
        if (const std::string w = hourglassEnergyWarning(v.energies, t); !w.empty()) {
          output_.progress("WARNING: " + w);
          hourglassWarned_ = true;
        }
      while (loop_.nextSample <= t + 1e-9 * dt) loop_.nextSample += histDt_;
    }
    if (due) {
      output_.frame(v.state, vFull);
      while (loop_.nextFrame <= t + 1e-9 * dt) loop_.nextFrame += frameDt_;
    }
  } catch (const WriteError& ex) {
    throw WriteError(ex.what() + checkpoints_.intact());
  }
  return true;
}

// --- progress ----------------------------------------------------------------------------------

ProgressHook::ProgressHook(const ShellModel& shell, RunOutput& output, const LoopState& loop,
                           const RunInfo& info, const RunClock& clock, double wallBefore,
                           double energyFloor)
    : shell_(shell),
      output_(output),
      loop_(loop),
      info_(info),
      clock_(clock),
      wallBefore_(wallBefore),
      energyFloor_(energyFloor),
      canFail_(shell.forces->canFail()),
      lastProgress_(clock.elapsed()),
      loopStart_(lastProgress_) {}

void ProgressHook::begin(const StepView&) {
  lastProgress_ = clock_.elapsed();
  loopStart_ = lastProgress_;
}

std::string ProgressHook::erodedNote(const ShellState& state) const {
  if (!canFail_) return "";
  std::size_t n = 0;
  for (std::size_t s = 0; s < shell_.points.size(); ++s) n += shell_.forces->isEroded(state, s);
  return std::to_string(n) + " stress points eroded";
}

bool ProgressHook::endOfStep(const StepView& v) {
  if ((v.step & 15) != 0) return true;
  const double now = clock_.elapsed();
  bool due = now - lastProgress_ >= 2.0;
  if (agree_) due = agree_(due);
  if (!due) return true;
  if (sync_) sync_(v.state);
  lastProgress_ = now;
  const double nsteps = static_cast<double>(v.nsteps);
  const double frac = static_cast<double>(v.step) / nsteps;
  const double done0 = static_cast<double>(info_.restartedFrom) / nsteps;
  const Energies& e = v.energies;
  const double scale = std::max(e.initialKinetic + loop_.wMax, energyFloor_);
  output_.progress("step " + std::to_string(v.step) + "  t " + num(v.time) + " s  Δt " + num(v.dt) +
                   " s  energy error " + num(100.0 * e.error() / scale) + "%  " +
                   (canFail_ ? erodedNote(v.state) + "  " : std::string()) + num(100.0 * frac) +
                   "% done  elapsed " + clockText(wallBefore_ + now) + "  ETA " +
                   clockText(remainingSeconds(frac, done0, now - loopStart_)));
  return true;
}

}  // namespace shiprk
