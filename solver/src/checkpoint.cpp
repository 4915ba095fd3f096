// Checkpoint files of the explicit loop and the stop signals (checkpoint.hpp).
#include "checkpoint.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <optional>
#include <type_traits>

#include "shiprk/error.hpp"
#include "shiprk/results.hpp"

namespace shiprk {
namespace {

constexpr const char* kContent = "explicit-state";

// The material states are written as the doubles they are made of: `stride` per thickness
// point (material_state.hpp; the layout follows from the model's materials through the registry,
// and the model hash covers the materials' types and parameters).

class Fnv {
 public:
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= c[i];
      h_ *= 0x100000001b3ULL;
    }
  }
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  template <class T>
  void array(const std::vector<T>& v) {
    value(v.size());
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
  void text(const std::string& s) {
    value(s.size());
    bytes(s.data(), s.size());
  }
  std::string hex() const {
    char b[24];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h_));
    return b;
  }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

// Loop scalars in a fixed order: the file holds them as two arrays "loop_real", "loop_int".
enum Real {
  kDt,
  kTime,
  kKinetic,
  kInternal,
  kPlastic,
  kExternal,
  kInitialKinetic,
  kWMax,
  kNextFrame,
  kNextSample,
  kWall,
  kMaxEnergy,
  kHourglass,
  kReals
};
enum Int {
  kStep,
  kSteps,
  kFrames,
  kParticles,
  kMemberships,
  kMaterialPoints,
  kGauges,
  kMaterialStride,
  kInts
};

struct HistoryArray {
  const char* name;
  std::vector<double> History::*member;
};
const HistoryArray kHistory[] = {
    {"history_time", &History::time},
    {"history_kinetic_energy", &History::kineticEnergy},
    {"history_internal_energy", &History::internalEnergy},
    {"history_plastic_dissipation", &History::plasticDissipation},
    {"history_external_work", &History::externalWork},
    {"history_time_step", &History::timeStep},
    {"history_hourglass_energy", &History::hourglassEnergy},
    {"history_rotational_kinetic_energy", &History::rotationalKineticEnergy},
};

std::string num17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

volatile std::sig_atomic_t gSignal = 0;

extern "C" void onStopSignal(int sig) {
  if (gSignal != 0) {  // second signal: the user means it
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  gSignal = sig;
  static const char msg[] =
      "\nshiprk: stop requested: writing a checkpoint at the end of this step (signal again to "
      "kill at once)\n";
  const ssize_t ignored = ::write(STDERR_FILENO, msg, sizeof msg - 1);
  (void)ignored;
}

}  // namespace

std::string modelFingerprint(const ParticleModel& m) {
  Fnv h;
  h.array(m.x);
  h.array(m.y);
  h.array(m.z);
  h.array(m.area);
  h.array(m.memberOffset);
  h.array(m.memberComponent);
  h.array(m.fiber);
  h.array(m.memberThickness);
  h.array(m.cellOffset);
  h.array(m.cellNodes);
  h.array(m.cellComponent);
  for (const Component& c : m.components) {
    h.text(c.name);
    h.text(c.kind);
    h.value(c.thickness);
    h.value(c.material);
  }
  for (const Material& mat : m.materials) {
    h.text(mat.name);
    for (double v : {mat.youngsModulus, mat.poissonRatio, mat.density, mat.yieldStress,
                     mat.isotropicHardening, mat.kinematicHardening, mat.cowperSymondsC,
                     mat.cowperSymondsP, mat.failureStrain, mat.shearCorrection})
      h.value(v);
    h.text(mat.type);
    h.text(mat.failure);
    for (const auto& [key, values] : mat.parameters) {
      h.text(key);
      h.array(values);
    }
    for (const auto& [key, value] : mat.failureParameters) {
      h.text(key);
      h.value(value);
    }
  }
  for (const auto& [name, ids] : m.particleSets) {
    h.text(name);
    h.array(ids);
  }
  h.value(m.nominalSpacing);
  return h.hex();
}

void writeCheckpoint(const std::string& path, const Scene& scene, const std::string& modelHash,
                     const ShellState& s, const std::vector<double>& fext,
                     const std::vector<double>& mext, const LoopState& loop,
                     const RunOutput& output, const CheckpointPart* part) {
  const History& h = output.history;
  std::optional<RecordWriter> writer;
  if (part)
    writer.emplace(path, kContent, part->mpiComm);
  else
    writer.emplace(path, kContent);
  RecordWriter& w = *writer;
  // An array of `per` doubles per item: this rank's items [b, e) of a collective checkpoint,
  // else the whole array.
  const auto rows = [&](const char* name, const std::vector<double>& v, std::size_t b,
                        std::size_t e, std::size_t per) {
    if (!part) return w.doubles(name, v.data(), v.size());
    w.rows(name, v.data() + b * per, b * per, (e - b) * per, v.size());
  };
  const std::size_t ns = part && part->points > 0 ? part->points : 1;
  const std::size_t p0 = part ? part->particle0 : 0, p1 = part ? part->particle1 : 0;
  const std::size_t k0 = part ? part->member0 : 0, k1 = part ? part->member1 : 0;
  const std::size_t s0 = part ? part->point0 : 0, s1 = part ? part->point1 : 0;
  w.text("scene_hash", scene.hash);
  w.text("scene_text", scene.text);
  w.text("model_hash", modelHash);
  w.text("written", utcNow());
  double real[kReals] = {};
  real[kDt] = loop.dt;
  real[kTime] = s.time;
  real[kKinetic] = loop.energies.kinetic;
  real[kInternal] = loop.energies.internal;
  real[kPlastic] = loop.energies.plastic;
  real[kExternal] = loop.energies.external;
  real[kInitialKinetic] = loop.energies.initialKinetic;
  real[kWMax] = loop.wMax;
  real[kNextFrame] = loop.nextFrame;
  real[kNextSample] = loop.nextSample;
  real[kWall] = loop.wallSeconds;
  real[kMaxEnergy] = output.maxEnergy();
  real[kHourglass] = loop.energies.hourglass;
  w.doubles("loop_real", real, kReals);
  std::vector<std::int64_t> ints(kInts, 0);
  ints[kStep] = loop.step;
  ints[kSteps] = loop.nsteps;
  ints[kFrames] = static_cast<std::int64_t>(output.frames());
  ints[kParticles] = static_cast<std::int64_t>(s.x.size() / 3);
  ints[kMemberships] = static_cast<std::int64_t>(s.fiber.size() / 3);
  ints[kMaterialPoints] = static_cast<std::int64_t>(s.material.size());
  ints[kGauges] = static_cast<std::int64_t>(h.gaugeDisplacement.size());
  ints[kMaterialStride] = s.material.stride();
  w.integers("loop_int", ints);
  rows("x", s.x, p0, p1, 3);
  rows("v", s.v, p0, p1, 3);
  rows("omega", s.omega, p0, p1, 3);
  rows("fiber", s.fiber, k0, k1, 3);
  rows("fiber_prev", s.fiberPrev, k0, k1, 3);
  rows("material", s.material.data(), s0, s1, s.material.data().size() / ns);
  rows("hourglass", s.hourglass, s0, s1, s.hourglass.size() / ns);
  if (!s.strainGradient.empty())  // solver.stabilisation: strain_gradient only
    rows("strain_gradient", s.strainGradient, s0, s1, s.strainGradient.size() / ns);
  rows("fext", fext, p0, p1, 3);
  rows("mext", mext, p0, p1, 3);
  for (const auto& a : kHistory) {
    const std::vector<double>& v = h.*a.member;
    w.doubles(a.name, v.data(), v.size());
  }
  for (std::size_t g = 0; g < h.gaugeDisplacement.size(); ++g) {
    w.doubles("gauge_displacement_" + std::to_string(g), h.gaugeDisplacement[g].data(),
              h.gaugeDisplacement[g].size());
    w.doubles("gauge_velocity_" + std::to_string(g), h.gaugeVelocity[g].data(),
              h.gaugeVelocity[g].size());
  }
  w.commit();
}

namespace {

/// Refuses a record that is not a checkpoint, or a checkpoint of another scene.
void checkCheckpointScene(const RecordReader& r, const std::string& path, const Scene& scene) {
  if (r.content() != kContent)
    throw Error(path + ": holds a '" + r.content() + "' record, not a checkpoint of a run");
  const std::string sceneHash = r.text("scene_hash");
  if (sceneHash != scene.hash)
    throw Error(path + ": the checkpoint was written for another scene (scene hash " + sceneHash +
                ", " + scene.path + " has " + scene.hash +
                "): --restart continues only the scene it was written for, unchanged. Run that "
                "scene (the checkpoint keeps its text), or remove " +
                path + " to start this one from the beginning");
}

}  // namespace

void checkCheckpointScene(const std::string& path, const Scene& scene) {
  checkCheckpointScene(RecordReader(path), path, scene);
}

LoopState readCheckpoint(const std::string& path, const Scene& scene, const std::string& modelHash,
                         long nsteps, double dt, ShellState& s, std::vector<double>& fext,
                         std::vector<double>& mext, RunOutput& output) {
  const RecordReader r(path);
  checkCheckpointScene(r, path, scene);
  const std::string model = r.text("model_hash");
  if (model != modelHash)
    throw Error(path + ": the checkpoint was written for another particle model (model hash " +
                model + ", this model " + modelHash +
                "): restart with the model it was written with (--model), or remove " + path +
                " to start again");
  double real[kReals] = {};
  r.doubles("loop_real", real, kReals);
  const std::vector<std::int64_t> ints = r.integers("loop_int");
  if (ints.size() != kInts)
    throw Error(path + ": loop_int has " + std::to_string(ints.size()) + " values, expected " +
                std::to_string(static_cast<int>(kInts)));
  if (ints[kSteps] != nsteps || real[kDt] != dt)
    throw Error(path + ": the checkpoint's step plan (" + std::to_string(ints[kSteps]) +
                " steps of " + num17(real[kDt]) + " s) differs from this run's (" +
                std::to_string(nsteps) + " steps of " + num17(dt) +
                " s), so the run cannot continue it bit for bit (another shiprk build may "
                "estimate another stable step); remove " +
                path + " to start again");
  if (ints[kParticles] != static_cast<std::int64_t>(s.x.size() / 3) ||
      ints[kMemberships] != static_cast<std::int64_t>(s.fiber.size() / 3) ||
      ints[kMaterialPoints] != static_cast<std::int64_t>(s.material.size()) ||
      ints[kGauges] != static_cast<std::int64_t>(output.history.gaugeDisplacement.size()) ||
      ints[kMaterialStride] != s.material.stride())
    throw Error(path +
                ": the checkpoint's sizes (particles, memberships, material points, "
                "gauges, material state per point) differ from this run's");
  // step == nsteps: every step was done and only the results were left to write.
  if (ints[kStep] < 1 || ints[kStep] > nsteps || ints[kFrames] < 1)
    throw Error(path + ": step " + std::to_string(ints[kStep]) + " and " +
                std::to_string(ints[kFrames]) + " frames are not a checkpoint of a run of " +
                std::to_string(nsteps) + " steps");
  r.doubles("x", s.x.data(), s.x.size());
  r.doubles("v", s.v.data(), s.v.size());
  r.doubles("omega", s.omega.data(), s.omega.size());
  r.doubles("fiber", s.fiber.data(), s.fiber.size());
  r.doubles("fiber_prev", s.fiberPrev.data(), s.fiberPrev.size());
  r.doubles("material", s.material.data().data(), s.material.data().size());
  r.doubles("hourglass", s.hourglass.data(), s.hourglass.size());
  // Empty without the strain-gradient stabilisation (and absent from older checkpoints).
  if (r.has("strain_gradient")) s.strainGradient = r.doubles("strain_gradient");
  fext.resize(s.x.size());
  mext.resize(s.x.size());
  r.doubles("fext", fext.data(), fext.size());
  r.doubles("mext", mext.data(), mext.size());
  History& h = output.history;
  for (const auto& a : kHistory) h.*a.member = r.doubles(a.name);
  for (const auto& a : kHistory)
    if ((h.*a.member).size() != h.time.size())
      throw Error(path + ": " + a.name + " and history_time differ in length");
  for (std::size_t g = 0; g < h.gaugeDisplacement.size(); ++g) {
    h.gaugeDisplacement[g] = r.doubles("gauge_displacement_" + std::to_string(g));
    h.gaugeVelocity[g] = r.doubles("gauge_velocity_" + std::to_string(g));
    if (h.gaugeDisplacement[g].size() != 3 * h.time.size() ||
        h.gaugeVelocity[g].size() != 3 * h.time.size())
      throw Error(path + ": gauge " + std::to_string(g) + " does not have one sample per time");
  }
  s.time = real[kTime];
  output.restore(real[kMaxEnergy], static_cast<std::size_t>(ints[kFrames]));
  LoopState loop;
  loop.step = static_cast<long>(ints[kStep]);
  loop.nsteps = nsteps;
  loop.dt = dt;
  loop.energies.kinetic = real[kKinetic];
  loop.energies.internal = real[kInternal];
  loop.energies.plastic = real[kPlastic];
  loop.energies.hourglass = real[kHourglass];
  loop.energies.external = real[kExternal];
  loop.energies.initialKinetic = real[kInitialKinetic];
  loop.wMax = real[kWMax];
  loop.nextFrame = real[kNextFrame];
  loop.nextSample = real[kNextSample];
  loop.wallSeconds = real[kWall];
  return loop;
}

std::string describeCheckpoint(const std::string& path) {
  const RecordReader r(path);
  if (r.content() != kContent)
    throw Error(path + ": holds a '" + r.content() + "' record, not a checkpoint of a run");
  double real[kReals] = {};
  r.doubles("loop_real", real, kReals);
  const std::vector<std::int64_t> ints = r.integers("loop_int");
  if (ints.size() != kInts) throw Error(path + ": loop_int has the wrong length");
  return "step " + std::to_string(ints[kStep]) + " of " + std::to_string(ints[kSteps]) +
         " (t = " + num(real[kTime]) + " s), written " + r.text("written");
}

std::string signalName(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}

StopSignals::StopSignals(bool install) {
  gSignal = 0;
  if (!install) return;
  installed_ = true;
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // an interrupted write goes on: the step ends normally
  for (auto [sig, old] : {std::pair{SIGINT, &oldInt_}, std::pair{SIGTERM, &oldTerm_}}) {
    sigaction(sig, nullptr, old);
    if (old->sa_handler == SIG_IGN) continue;  // nohup, background jobs: leave it ignored
    sigaction(sig, &sa, nullptr);
  }
}

StopSignals::~StopSignals() {
  if (!installed_) return;
  sigaction(SIGINT, &oldInt_, nullptr);
  sigaction(SIGTERM, &oldTerm_, nullptr);
}

int StopSignals::pending() { return static_cast<int>(gSignal); }

}  // namespace shiprk
