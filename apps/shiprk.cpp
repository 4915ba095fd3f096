// shiprk: the command-line front end. Thin by design: it parses the command line, calls one
// stage library per subcommand, and turns errors into one clear message and a non-zero exit.
#include <fcntl.h>
#include <omp.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "shiprk/error.hpp"
#include "shiprk/estimate.hpp"
#include "shiprk/mesher.hpp"
#include "shiprk/post.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "shiprk/study.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct GlobalOptions {
  std::string outDir = "out";
  int threads = 0;  // 0 = OMP_NUM_THREADS if set, else all cores
  bool verbose = false;
  bool quiet = false;
  std::size_t maxParticles = 0;  // mesh, run: refuse a mesh estimated above this; 0 = memory only
};

/// OUT/run.log of `shiprk run`: every line the run prints, with -q too, each after a UTC
/// timestamp; appended to, so a continued run adds to the log of the run it continues.
class RunLog {
 public:
  explicit RunLog(const fs::path& path) : out_(path, std::ios::app) {}
  void write(const std::string& text) {
    if (!out_) return;  // the log is a convenience: a full disk must not stop the run here
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) out_ << stamp() << "  " << line << '\n';
    out_.flush();
  }

 private:
  static std::string stamp() {
    const auto now = std::chrono::system_clock::now();
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) % 1000;
    std::tm tm{};
    gmtime_r(&t, &tm);
    char b[40];
    const std::size_t n = std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S", &tm);
    std::snprintf(b + n, sizeof b - n, ".%03dZ", static_cast<int>(ms.count()));
    return b;
  }
  std::ofstream out_;
};
std::unique_ptr<RunLog> gLog;  // set by `run` once the output directory exists

void logLine(const std::string& line) {
  if (gLog) gLog->write(line);
}

void say(const GlobalOptions& g, const std::string& line) {
  logLine(line);
  if (!g.quiet) std::cout << line << std::endl;
}

/// Exit statuses of every subcommand (docs/cli.md).
constexpr int kExitInput = 1;        // a scene, model or results file missing or wrong
constexpr int kExitUsage = 2;        // the command line
constexpr int kExitStopped = 3;      // stopped by SIGINT/SIGTERM after writing a checkpoint
constexpr int kExitWriteFailed = 4;  // a write failed (disk full, I/O error); checkpoint intact
constexpr int kExitRunFailed = 5;    // the analysis blew up, diverged or did not converge
constexpr int kExitBusy = 6;         // the output folder is in use by another shiprk process

/// A command line that cannot be carried out as given (exit 2).
class UsageError : public shiprk::Error {
 public:
  using Error::Error;
};

/// The output folder is locked by another shiprk process (exit 6).
class FolderBusy : public shiprk::Error {
 public:
  using Error::Error;
};

/// Three significant digits: "1.19e-06", "0.25", "1.23e+03".
std::string sig3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string human(double seconds) { return sig3(seconds) + " s"; }

/// More threads than this many per core only make the threads wait on each other (spinning
/// barriers), and far more end in libgomp failing to create them.
constexpr int kThreadsPerCore = 4;

/// -j N, else OMP_NUM_THREADS, else all cores; refuses counts beyond kThreadsPerCore per core.
int resolveThreads(int requested) {
  const int cores = omp_get_num_procs();
  const int limit = kThreadsPerCore * cores;
  const auto refuse = [&](const std::string& given) {
    return UsageError(given + ": more than " + std::to_string(kThreadsPerCore) +
                      " threads per core (" + std::to_string(cores) +
                      " cores here), expected 1 to " + std::to_string(limit));
  };
  if (requested > 0) {
    if (requested > limit) throw refuse("--threads " + std::to_string(requested));
    return requested;
  }
  if (const char* env = std::getenv("OMP_NUM_THREADS"); env && *env) {
    // libgomp's form is a list ("4,2") for nested levels: the first is the one used here.
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(env, &end, 10);
    if (end != env && v > 0 && (*end == '\0' || *end == ',')) {
      if (v > limit || errno == ERANGE) throw refuse(std::string("OMP_NUM_THREADS=") + env);
      return static_cast<int>(v);
    }
  }
  return cores;
}

int threadsOf(const GlobalOptions& g) { return g.threads; }

/// Takes an exclusive lock on DIR/.lock (creating DIR) for the rest of the process's life, so
/// that two shiprk processes never write into one output folder. The lock is flock(2)'s: the
/// kernel drops it when the process ends, however it ends, so a stale lock file locks nothing.
/// The holder's PID is written into the file for the message of the one refused.
void lockOutputFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw shiprk::WriteError(dir.string() + ": cannot create the output folder: " + ec.message());
  const fs::path path = dir / ".lock";
  // Kept open to the end (never closed): closing the descriptor would release the lock.
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw shiprk::WriteError(path.string() +
                             ": cannot create the lock file: " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (err != EWOULDBLOCK) {
      ::close(fd);
      throw shiprk::WriteError(path.string() +
                               ": cannot lock the output folder: " + std::strerror(err));
    }
    char buf[32] = {};
    const ssize_t got = ::pread(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    std::string pid = got > 0 ? std::string(buf, static_cast<std::size_t>(got)) : "";
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    throw FolderBusy(dir.string() + ": the output folder is in use by another shiprk process" +
                     (pid.empty() ? std::string() : " (PID " + pid + ")") +
                     ", expected a folder no other shiprk is writing: wait for it to end, or "
                     "choose another -o");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
    throw shiprk::WriteError(path.string() +
                             ": cannot write the lock file: " + std::strerror(errno));
}

/// Refuses, before anything reads it, an input that is missing or is not a regular file.
void checkInputFile(const std::string& path, const std::string& expected) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT) {
      std::error_code ec;
      throw shiprk::Error(path + ": not found (looked in " + fs::absolute(path, ec).string() +
                          "), expected " + expected);
    }
    throw shiprk::Error(path + ": cannot read it: " + std::strerror(err) + ", expected " +
                        expected);
  }
  if (S_ISDIR(st.st_mode)) throw shiprk::Error(path + ": is a directory, expected " + expected);
  if (!S_ISREG(st.st_mode))
    throw shiprk::Error(path + ": is " +
                        (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                         : S_ISFIFO(st.st_mode)                     ? "a pipe"
                         : S_ISSOCK(st.st_mode)                     ? "a socket"
                                                                    : "not a regular file") +
                        ", expected " + expected);
}

/// A study's case scene (run-K/scene.yaml) is an edited copy: its relative files (a .geo, a
/// pressure table) are the original scene's, whose folder the study passes in this variable.
constexpr const char* kSceneFileDirVariable = "SHIPRK_SCENE_FILE_DIR";

shiprk::Scene readScene(const std::string& path) {
  checkInputFile(path, "a scene file (YAML)");
  const char* dir = std::getenv(kSceneFileDirVariable);
  if (!dir || !*dir) return shiprk::parseScene(path);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return shiprk::parseSceneText(text.str(), path, dir);
}

void printWarnings(const GlobalOptions& g, const std::vector<std::string>& warnings) {
  (void)g;  // warnings are shown even with -q: they may change what the user does next
  for (const auto& w : warnings) {
    logLine("warning: " + w);
    std::cerr << "shiprk: warning: " << w << "\n";
  }
}

/// Meshes the scene into DIR/model.h5 (and a preview) and returns the model.
shiprk::ParticleModel meshScene(const GlobalOptions& g, const shiprk::Scene& scene) {
  fs::create_directories(g.outDir);
  shiprk::MeshReport report;
  shiprk::MeshLimits limits;
  limits.maxParticles = g.maxParticles;
  const auto model = shiprk::buildModel(scene, &report, limits);
  printWarnings(g, report.warnings);
  if (g.verbose)
    for (const auto& h : report.healed) say(g, "healed: " + h);
  const std::string modelPath = (fs::path(g.outDir) / "model.h5").string();
  const std::string previewPath = (fs::path(g.outDir) / "model-preview.vtu").string();
  model.validate();  // so that what fails below is the write
  try {
    shiprk::writeModel(modelPath, model);
  } catch (const shiprk::Error& e) {
    throw shiprk::WriteError(std::string("write failed: ") + e.what());
  }
  shiprk::writePreview(previewPath, model);
  say(g, "mesh: " + std::to_string(model.numParticles()) + " particles, " +
             std::to_string(model.numCells()) + " stress points, " +
             std::to_string(model.components.size()) + " components in " + human(report.seconds));
  say(g, "model: " + modelPath);
  say(g, "preview: " + previewPath);
  return model;
}

int cmdMesh(const GlobalOptions& g, const std::string& scenePath) {
  const auto scene = readScene(scenePath);
  lockOutputFolder(g.outDir);
  printWarnings(g, scene.warnings);
  meshScene(g, scene);
  return 0;
}

/// What a model given with --model and the scene disagree on, for a warning; empty if they
/// agree. The model keeps the text of the scene it was meshed from (h5io.cpp): the scene's
/// geometry, resolution and materials are compared with that scene's, so that another load
/// case of the same structure is no reason to warn.
std::string modelSceneMismatch(const shiprk::ParticleModel& model, const shiprk::Scene& scene,
                               const std::string& modelPath) {
  if (model.sceneHash == scene.hash) return "";
  const std::string tail = "; run it with the scene it was meshed from, or mesh this one";
  if (model.sceneText.empty())
    return modelPath + " does not record the scene it was meshed from" + tail;
  shiprk::Scene built;
  try {
    built = shiprk::parseSceneText(model.sceneText, scene.path);
  } catch (const shiprk::Error&) {  // e.g. its CAD file is not beside this scene
    return "the model " + modelPath + " was meshed from another scene than " + scene.path +
           " (or another version of it)" + tail;
  }
  const auto geometry = [](const shiprk::Scene& sc) {
    std::string d;
    for (const auto& gs : sc.geometry)
      d += (d.empty() ? "" : ", ") + gs.name + " (" + sig3(gs.thickness) + " m, " + gs.material +
           ")";
    return "[" + d + "]";
  };
  const auto materials = [](const shiprk::Scene& sc) {
    std::string d;
    for (const auto& [name, m] : sc.materials) d += (d.empty() ? "" : ", ") + name;
    return "[" + d + "]";
  };
  std::vector<std::string> differ;
  if (geometry(scene) != geometry(built))
    differ.push_back("geometry: " + geometry(built) + " against " + geometry(scene));
  if (scene.resolution.spacing != built.resolution.spacing)
    differ.push_back("resolution.spacing: " + sig3(built.resolution.spacing) + " m against " +
                     sig3(scene.resolution.spacing) + " m");
  if (materials(scene) != materials(built))
    differ.push_back("materials: " + materials(built) + " against " + materials(scene));
  if (differ.empty()) return "";
  std::string what;
  for (const auto& d : differ) what += (what.empty() ? "" : ", ") + d;
  return "the model " + modelPath + " was meshed from another scene than " + scene.path +
         ": they differ in " + what + tail;
}

/// `shiprk run` on ranks 1 … N−1 of a distributed run (docs/parallel.md): rank 0 takes the
/// folder, logs, meshes and writes; these wait for its model, then compute their part quietly.
int cmdRunFollower(const GlobalOptions& g, const std::string& scenePath, std::string modelPath,
                   bool checkOnly, bool restart) {
  const auto scene = readScene(scenePath);
  shiprk::mpiBarrier();  // rank 0 has the model
  if (modelPath.empty()) modelPath = (fs::path(g.outDir) / "model.h5").string();
  const shiprk::ParticleModel model = shiprk::readModel(modelPath);
  shiprk::RunOptions opt;
  opt.threads = threadsOf(g);
  opt.checkOnly = checkOnly;
  opt.quiet = true;
  // The checkpoint's schedule and signals are agreed by every rank; rank 0 writes it, every
  // rank reads it on --restart (docs/parallel.md).
  opt.checkpointPath = (fs::path(g.outDir) / "checkpoint.h5").string();
  opt.restart = restart;
  opt.handleSignals = true;
  const auto info = shiprk::runAnalysis(scene, model, opt);
  return info.signal != 0 ? kExitStopped : 0;
}

int cmdRun(const GlobalOptions& g, const std::string& scenePath, std::string modelPath,
           bool checkOnly, bool restart) {
  const int ranks = shiprk::mpiSize();
  if (ranks > 1 && shiprk::mpiRank() != 0)
    return cmdRunFollower(g, scenePath, modelPath, checkOnly, restart);
  lockOutputFolder(g.outDir);
  gLog = std::make_unique<RunLog>(fs::path(g.outDir) / "run.log");
  logLine("shiprk " + std::string(SHIPRK_VERSION) + " run " + scenePath + " -o " + g.outDir +
          (restart ? " --restart" : "") + (checkOnly ? " --check" : ""));
  const auto scene = readScene(scenePath);
  printWarnings(g, scene.warnings);
  const std::string checkpointPath = (fs::path(g.outDir) / "checkpoint.h5").string();
  // A refused restart must leave the unfinished run as it was: refuse before meshing or
  // writing scene.yaml.
  if (restart && !checkOnly) shiprk::checkRestart(scene, checkpointPath);
  shiprk::ParticleModel model;
  if (modelPath.empty()) {
    const fs::path p = fs::path(g.outDir) / "model.h5";
    bool reusable = fs::exists(p);
    if (reusable) {
      try {
        model = shiprk::readModel(p.string());
      } catch (const shiprk::Error& e) {  // an unreadable or older model is only a cache here
        say(g, std::string("run: cannot reuse ") + e.what() + "; meshing again");
        reusable = false;
      }
    }
    if (reusable) {
      if (model.sceneHash != scene.hash) {
        say(g,
            "run: " + p.string() + " was built from another version of the scene; meshing again");
        model = meshScene(g, scene);
      }
    } else {
      model = meshScene(g, scene);
    }
  } else {
    checkInputFile(modelPath, "a particle model (model.h5)");
    model = shiprk::readModel(modelPath);
    if (const std::string w = modelSceneMismatch(model, scene, modelPath); !w.empty())
      printWarnings(g, {w});
  }
  {  // the resolved scene travels with its results
    std::ofstream copy(fs::path(g.outDir) / "scene.yaml");
    copy << scene.text;
  }
  if (ranks > 1) {  // the other ranks read the model now (cmdRunFollower)
    say(g, "run: " + std::to_string(ranks) + " ranks (docs/parallel.md)");
    shiprk::mpiBarrier();
  }
  const shiprk::RunEstimate estimate = shiprk::estimateRun(model, scene);
  say(g, estimate.describe());
  if (const std::string w = shiprk::checkResources(estimate, g.outDir); !w.empty())
    printWarnings(g, {w});
  shiprk::RunOptions opt;
  opt.resultsPath = (fs::path(g.outDir) / "results.h5").string();
  opt.threads = threadsOf(g);
  opt.verbose = g.verbose;
  opt.checkOnly = checkOnly;
  opt.checkpointPath = checkpointPath;
  opt.restart = restart;
  opt.handleSignals = true;
  // Progress goes to the log always and to the terminal unless -q.
  opt.quiet = false;
  const bool quiet = g.quiet;
  opt.progress = [quiet](const std::string& line) {
    logLine(line);
    if (!quiet) std::cerr << line << '\n';
  };
  const auto info = shiprk::runAnalysis(scene, model, opt);
  if (checkOnly) {
    say(g, "check: stable time step " + human(info.stableTimeStep) + ", using " +
               human(info.timeStep));
    return 0;
  }
  if (info.signal != 0) {  // shown with -q too: the user asked for it and must know what to do
    const std::string msg = "run: " + info.status + ": the checkpoint " + opt.checkpointPath +
                            " holds the run; continue it with: shiprk run " + scenePath + " -o " +
                            g.outDir + " --restart";
    logLine(msg);
    std::cerr << "shiprk: " << msg << "\n";
    return kExitStopped;
  }
  say(g, "run: " + std::to_string(info.steps) + " steps in " + human(info.wallSeconds) + " on " +
             (ranks > 1 ? std::to_string(ranks) + " ranks × " : std::string()) +
             std::to_string(info.threads) + " thread(s), status " + info.status +
             (info.restartedFrom > 0 ? " (continued from the checkpoint at step " +
                                           std::to_string(info.restartedFrom) + ")"
                                     : ""));
  say(g, "results: " + opt.resultsPath);
  return 0;
}

/// Frames of an unfinished run (stopped, killed or blown up after a checkpoint): the model of
/// its output folder and the frames spooled beside the checkpoint. The time histories are in
/// the checkpoint's own format and are left out (they come with the finished results).
shiprk::PostSummary postCheckpoint(const GlobalOptions& g, const std::string& path,
                                   const shiprk::PostOptions& opt, bool asJson) {
  const fs::path cp(path);
  const fs::path modelPath = cp.parent_path() / "model.h5";
  if (!fs::exists(modelPath))
    throw shiprk::Error(path + ": a checkpoint; its run's model " + modelPath.string() +
                        " is not there (a run given --model keeps it elsewhere): copy it there");
  const shiprk::ParticleModel model = shiprk::readModel(modelPath.string());
  const fs::path spool = cp.parent_path() / (cp.stem().string() + "-frames");
  std::vector<shiprk::Frame> frames;
  for (std::size_t i = 0;; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame-%06zu.h5", i);
    if (!fs::exists(spool / name)) break;
    frames.push_back(shiprk::readFrameFile((spool / name).string()));
  }
  if (frames.empty())
    throw shiprk::Error(path + ": a checkpoint without spooled frames in " + spool.string());
  if (!asJson)
    say(g, "post: an unfinished run: " + std::to_string(frames.size()) +
               " frames to t = " + std::to_string(frames.back().time) + " s from " +
               spool.string() + " (no time histories: they come with the finished results)");
  return shiprk::postProcess(model, frames, shiprk::History{}, opt);
}

int cmdPost(const GlobalOptions& g, const std::string& resultsPath, shiprk::PostOptions opt,
            bool asJson) {
  checkInputFile(resultsPath, "a results file (results.h5) or a checkpoint (checkpoint.h5)");
  lockOutputFolder(g.outDir);
  opt.outDir = g.outDir;
  const auto summary = shiprk::fileKind(resultsPath) == "shiprk-checkpoint"
                           ? postCheckpoint(g, resultsPath, opt, asJson)
                           : shiprk::postProcess(resultsPath, opt);
  // Warnings on stderr with -q and --json too: they may change what the user does next (with
  // --json they are also in the document on stdout).
  for (const auto& w : summary.warnings) {
    logLine("WARNING: " + w);
    std::cerr << "WARNING: " << w << "\n";
  }
  if (asJson) {
    std::cout << summary.json << std::endl;
    return 0;
  }
  say(g, shiprk::formatDamageTable(summary.damage));
  if (!summary.holes.empty()) {
    say(g, "holes (torn cells):");
    say(g, shiprk::formatDamageTable(summary.holes));
  }
  if (g.verbose)
    for (const auto& f : summary.files) say(g, "wrote " + f);
  say(g, shiprk::describePost(summary));
  // The contour picture is the one the user wants first: say it last, where the eye lands.
  const std::string contour = "_" + opt.contourField + ".png";
  for (const auto& f : summary.files)
    if (f.ends_with(contour)) say(g, "picture: " + f);
  return 0;
}

json modelJson(const shiprk::ParticleModel& m) {
  json j;
  j["particles"] = m.numParticles();
  j["stress_points"] = m.numCells();
  j["memberships"] = m.numMemberships();
  j["nominal_spacing_m"] = m.nominalSpacing;
  j["scene_hash"] = m.sceneHash;
  json comps = json::array();
  for (const auto& c : m.components)
    comps.push_back({{"name", c.name},
                     {"kind", c.kind},
                     {"thickness_m", c.thickness},
                     {"material", c.material >= 0 && c.material < int(m.materials.size())
                                      ? m.materials[c.material].name
                                      : ""}});
  j["components"] = comps;
  json mats = json::array();
  for (const auto& mat : m.materials) mats.push_back(mat.name);
  j["materials"] = mats;
  json sets = json::object();
  for (const auto& [name, ids] : m.particleSets) sets[name] = ids.size();
  j["particle_sets"] = sets;
  return j;
}

int cmdInfo(const GlobalOptions& g, const std::string& path, bool asJson) {
  checkInputFile(path, "a model or results file (model.h5, results.h5)");
  const std::string kind = shiprk::fileKind(path);
  json j;
  j["file"] = path;
  j["kind"] = kind;
  if (kind == "shiprk-model") {
    j["model"] = modelJson(shiprk::readModel(path));
  } else {
    shiprk::ResultsReader r(path);
    j["model"] = modelJson(r.model());
    const auto& info = r.info();
    j["run"] = {{"version", info.version},
                {"scene_hash", info.sceneHash},
                {"build_flags", info.buildFlags},
                {"threads", info.threads},
                {"steps", info.steps},
                {"wall_seconds", info.wallSeconds},
                {"time_step_s", info.timeStep},
                {"stable_time_step_s", info.stableTimeStep},
                {"end_time_s", info.endTime},
                {"status", info.status},
                {"energy_imbalance", info.energyImbalance}};
    j["frame_times_s"] = r.frameTimes();
    double peak = 0.0, peakEqps = 0.0;
    for (std::size_t f = 0; f < r.numFrames(); ++f) {
      const auto fr = r.frame(f);
      for (std::size_t i = 0; i + 2 < fr.displacement.size(); i += 3)
        peak = std::max(
            peak, std::hypot(fr.displacement[i], fr.displacement[i + 1], fr.displacement[i + 2]));
      for (double e : fr.plasticStrainMax) peakEqps = std::max(peakEqps, e);
    }
    j["peak"] = {{"displacement_m", peak}, {"plastic_strain", peakEqps}};
    const auto& h = r.history();
    json gauges = json::array();
    for (std::size_t k = 0; k < h.gaugeNames.size(); ++k) {
      double gp = 0.0;
      const auto& d = h.gaugeDisplacement[k];
      for (std::size_t i = 0; i + 2 < d.size(); i += 3)
        gp = std::max(gp, std::hypot(d[i], d[i + 1], d[i + 2]));
      gauges.push_back({{"name", h.gaugeNames[k]}, {"peak_displacement_m", gp}});
    }
    j["gauges"] = gauges;
  }
  if (asJson) {
    std::cout << j.dump(2) << std::endl;
  } else {
    const auto& m = j["model"];
    say(g, path + ": " + kind);
    say(g, "  particles " + std::to_string(m["particles"].get<long>()) + ", stress points " +
               std::to_string(m["stress_points"].get<long>()) + ", components " +
               std::to_string(m["components"].size()) + ", materials " +
               std::to_string(m["materials"].size()));
    for (const auto& c : m["components"])
      say(g, "  component " + c["name"].get<std::string>() + " (" + c["kind"].get<std::string>() +
                 "), h = " + std::to_string(c["thickness_m"].get<double>()) + " m, " +
                 c["material"].get<std::string>());
    if (j.contains("run")) {
      say(g, "  run: " + j["run"]["status"].get<std::string>() + ", " +
                 std::to_string(j["run"]["steps"].get<long>()) + " steps, dt " +
                 human(j["run"]["time_step_s"].get<double>()) + ", " +
                 std::to_string(j["frame_times_s"].size()) + " frames");
      say(g, "  peak displacement " + std::to_string(j["peak"]["displacement_m"].get<double>()) +
                 " m, peak plastic strain " +
                 std::to_string(j["peak"]["plastic_strain"].get<double>()));
    }
  }
  return 0;
}

/// Runs this shiprk binary with `args`, standard output and error appended to `logPath`;
/// returns its exit status (128 + n when killed by signal n). Posix_spawn, not fork: the
/// study's worker threads call it at once.
int spawnShiprk(const std::vector<std::string>& args, const std::string& logPath) {
  std::vector<std::string> all = {"/proc/self/exe"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, logPath.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    throw shiprk::RunError("cannot start shiprk for a study run: " + std::string(strerror(rc)));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR)
      throw shiprk::RunError("waiting for a study run: " + std::string(strerror(errno)));
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WEXITSTATUS(status);
}

/// The last "shiprk: error: ..." line of a run's log, without the prefix.
std::string lastErrorLine(const std::string& logPath) {
  std::ifstream in(logPath);
  std::string line, last;
  const std::string prefix = "shiprk: error: ";
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) last = line.substr(prefix.size());
  return last;
}

/// Speed against accuracy: the study logic is in post/src/study.cpp; here only the meshing and
/// running of each case is wired in. Each case is a `shiprk mesh` and a `shiprk run` of its
/// run-K/scene.yaml in a process of its own: gmsh and the HDF5 library are not thread-safe, a
/// case that crashes takes only itself down, and the run's own messages name its scene file.
int cmdStudy(const GlobalOptions& g, shiprk::StudyOptions opt, const std::string& tolerance) {
  checkInputFile(opt.scenePath, "a scene file (YAML)");
  lockOutputFolder(g.outDir);
  opt.outDir = g.outDir;
  opt.tolerancePct = shiprk::parseTolerancePct(tolerance);
  opt.threads = threadsOf(g);
  if (!g.quiet) opt.say = [](const std::string& line) { std::cout << line << std::endl; };
  // Set once, before any case is spawned (the children inherit it).
  setenv(kSceneFileDirVariable, fs::absolute(opt.scenePath).parent_path().c_str(), 1);
  std::mutex hdf5;
  const auto runner = [&](const shiprk::Scene&, const std::string& runDir, int threads) {
    const std::string scene = (fs::path(runDir) / "scene.yaml").string();
    const std::string log = (fs::path(runDir) / "study-run.log").string();
    std::error_code ec;
    fs::remove(log, ec);
    const std::vector<std::string> common = {"-o", runDir, "-j", std::to_string(threads), "-q"};
    auto step = [&](const std::string& command) {
      std::vector<std::string> args = {command, scene};
      args.insert(args.end(), common.begin(), common.end());
      const int status = spawnShiprk(args, log);
      if (status == 0) return;
      std::string why = lastErrorLine(log);
      if (why.empty()) why = "no message (see " + log + ")";
      throw shiprk::RunError("shiprk " + command + " exit status " + std::to_string(status) + ": " +
                             why);
    };
    const auto t0 = std::chrono::steady_clock::now();
    step("mesh");
    const double meshSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    step("run");
    shiprk::StudyPoint p;
    p.resultsPath = (fs::path(runDir) / "results.h5").string();
    std::lock_guard<std::mutex> lock(hdf5);
    shiprk::ResultsReader reader(p.resultsPath);
    p.particles = long(reader.model().numParticles());
    p.stressPoints = long(reader.model().numCells());
    p.steps = reader.info().steps;
    p.wallSeconds = reader.info().wallSeconds;
    p.meshSeconds = meshSeconds;
    return p;
  };
  const auto report = shiprk::runStudy(opt, runner);
  printWarnings(g, report.warnings);
  std::cout << report.table;
  say(g, "table: " + report.csvPath);
  if (!report.pngPath.empty()) say(g, "picture: " + report.pngPath);
  for (const auto& png : report.responsePngPaths) say(g, "picture: " + png);
  return report.failed > 0 ? kExitRunFailed : 0;
}

/// `example-scene -o FILE|DIR`: the scene into FILE, or DIR/example-scene.yaml; never over an
/// existing file, and complete or not at all (written to a temporary name, renamed in).
int cmdExampleScene(const GlobalOptions& g, const std::string& target) {
  if (target.empty()) {
    std::cout << shiprk::defaultSceneText();
    return 0;
  }
  fs::path file = target;
  std::error_code ec;
  const bool dir = fs::is_directory(target, ec) || target.back() == '/';
  if (dir) {
    lockOutputFolder(target);
    file = fs::path(target) / "example-scene.yaml";
  } else if (file.has_parent_path() && !fs::is_directory(file.parent_path(), ec)) {
    throw UsageError(target + ": the folder " + file.parent_path().string() +
                     " does not exist, expected -o FILE in an existing folder, or -o DIR/");
  }
  if (fs::exists(file, ec))
    throw UsageError(file.string() +
                     ": exists, expected a new file (remove it, or choose another "
                     "-o)");
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << shiprk::defaultSceneText();
    out.flush();
    if (!out) {
      const int err = errno;
      out.close();
      fs::remove(tmp, ec);
      throw shiprk::WriteError(tmp.string() + ": write failed: " + std::strerror(err));
    }
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw shiprk::WriteError(file.string() + ": write failed: " + ec.message());
  }
  say(g, "scene: " + file.string());
  return 0;
}

/// Levenshtein distance, for "did you mean" on a mistyped subcommand.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// "unknown command 'rnu', did you mean 'run'?" when WORD is not a subcommand; empty if it is.
std::string unknownCommand(const CLI::App& app, const std::string& word) {
  std::string best;
  std::size_t bestDistance = std::string::npos;
  std::string all;
  for (const CLI::App* sub : app.get_subcommands({})) {
    const std::string& name = sub->get_name();
    if (name == word) return "";
    all += (all.empty() ? "" : ", ") + name;
    const std::size_t d = editDistance(word, name);
    if (d < bestDistance) bestDistance = d, best = name;
  }
  std::string msg = "unknown command '" + word + "'";
  // A transposition costs 2; more than that and half the word is another word.
  if (bestDistance <= 2 && bestDistance < word.size()) msg += ", did you mean '" + best + "'?";
  return msg + " (commands: " + all + "; shiprk --help)";
}

int fail(int code, const std::string& what) {
  logLine("error: " + what);
  std::cerr << "shiprk: error: " << what << "\n";
  // Under mpirun a rank that fails alone would leave the others waiting: end them all.
  if (shiprk::mpiSize() > 1) shiprk::mpiAbort(code);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  const shiprk::MpiSession mpi(&argc, &argv);  // MPI builds under mpirun (docs/parallel.md)
  CLI::App app{"shiprk: meshfree (RKPM) elasto-plastic shell dynamics of ship structures"};
  app.set_version_flag("--version", std::string("shiprk ") + SHIPRK_VERSION);
  app.require_subcommand(1);
  GlobalOptions g;
  auto addCommon = [&](CLI::App* c) {
    c->add_option("-o,--out", g.outDir, "output directory")->capture_default_str();
    c->add_option("-j,--threads", g.threads,
                  "OpenMP threads (default: OMP_NUM_THREADS if set, else all cores)");
    c->add_flag("-v,--verbose", g.verbose, "more detail");
    c->add_flag("-q,--quiet", g.quiet, "no progress output");
  };

  std::string scenePath, modelPath, resultsPath, infoPath;
  auto* mesh =
      app.add_subcommand("mesh", "mesh a scene's geometry into a particle model (model.h5)");
  mesh->add_option("SCENE", scenePath, "scene file (YAML)")->required();
  const auto maxParticles = [&](CLI::App* c) {
    c->add_option("--max-particles", g.maxParticles,
                  "refuse, before meshing, a mesh estimated above N particles (default: what "
                  "the memory holds)")
        ->check(CLI::PositiveNumber);
  };
  maxParticles(mesh);
  addCommon(mesh);

  bool checkOnly = false, restart = false;
  auto* run = app.add_subcommand("run", "run a scene's analysis (meshes first if needed)");
  run->add_option("SCENE", scenePath, "scene file (YAML)")->required();
  run->add_option("--model", modelPath, "particle model to use instead of OUT/model.h5");
  run->add_flag("--check", checkOnly, "set up and report (stable step, memory), do not integrate");
  run->add_flag("--restart", restart,
                "continue from OUT/checkpoint.h5 (written periodically and on SIGINT/SIGTERM)");
  maxParticles(run);
  addCommon(run);

  shiprk::PostOptions postOpt;
  bool postJson = false;
  auto* post = app.add_subcommand("post", "VTK series, damage table, pictures from a results file");
  post->add_option("RESULTS", resultsPath,
                   "results file (results.h5), or the checkpoint.h5 of an unfinished run")
      ->required();
  post->add_option("--field", postOpt.contourField,
                   "contour field: plastic_strain, mises, displacement")
      ->capture_default_str();
  post->add_option("--times", postOpt.times, "frames nearest to these times [s] (default: all)");
  post->add_option(
      "--threshold", postOpt.damageThreshold,
      "damage threshold on equivalent plastic strain (default: material failure strain, else 0.2)");
  post->add_option("--camera", postOpt.camera, "camera: position(3) focal point(3) view-up(3) [m]")
      ->expected(9);
  post->add_option("--colormap", postOpt.colorMap, "contour colour map: viridis or rainbow")
      ->check(CLI::IsMember({"viridis", "rainbow"}))
      ->capture_default_str();
  post->add_option("--reference", postOpt.referenceCurve, "reference curve CSV (time_s, value)");
  post->add_option("--width", postOpt.imageWidth, "picture width [px]")->capture_default_str();
  post->add_option("--height", postOpt.imageHeight, "picture height [px]")->capture_default_str();
  post->add_flag("--thick", postOpt.writeThickShell,
                 "also write the shell drawn with its thickness");
  post->add_flag("--json", postJson, "print damage table, gauge peaks and final values as JSON");
  addCommon(post);

  bool infoJson = false;
  auto* info = app.add_subcommand("info", "what a model or results file holds");
  info->add_option("FILE", infoPath, "model.h5 or results.h5")->required();
  info->add_flag("--json", infoJson, "machine-readable output");
  addCommon(info);

  shiprk::StudyOptions studyOpt;
  std::string studyTolerance = "2%";
  auto* study =
      app.add_subcommand("study", "speed against accuracy: sweep a scene key, run, compare");
  study->add_option("SCENE", studyOpt.scenePath, "scene file (YAML)")->required();
  std::vector<std::string> studyValues;
  study
      ->add_option("--key", studyOpt.keys,
                   "scene path to sweep, e.g. resolution.spacing, loads[0].charge_mass, "
                   "geometry.NAME.thickness; repeat with --values for a grid (default: "
                   "resolution.spacing)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  study
      ->add_option("--values", studyValues,
                   "the key's settings, comma-separated, coarse to fine; one --values after each "
                   "--key (default: the scene's spacing x 2, 1.5, 1, 0.75)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  study->add_option("--cases", studyOpt.casesCsv,
                    "CSV of cases instead of --key/--values: a header of keys, one case a row");
  study->add_option("-J,--jobs", studyOpt.jobs, "cases run at once, sharing the -j threads")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  study->add_flag("--resume", studyOpt.resume,
                  "keep the cases that finished before with the same scene text, run the rest");
  study->add_option(
      "--output", studyOpt.outputs,
      "what to compare: GAUGE:peak, GAUGE:final, energy, damage, holes, plastic (comma-separated; "
      "default: first gauge's peak and final, energy)");
  study->add_option("--reference", studyOpt.referenceCsv,
                    "reference curve CSV (time_s, value) for the first gauge's peak and final");
  study->add_option("--tolerance", studyTolerance, "accepted error, percent")
      ->capture_default_str();
  addCommon(study);

  std::string exampleOut;
  bool exampleQuiet = false;
  auto* example =
      app.add_subcommand("example-scene", "print a complete, commented scene to start from");
  example->add_option("-o,--out", exampleOut,
                      "write it to FILE, or to DIR/example-scene.yaml (default: standard output)");
  example->add_flag("-q,--quiet", exampleQuiet, "do not say where it was written");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with status 0; every other parse error is a usage
    // error (CLI11's own statuses, 100 and up, are not part of shiprk's table).
    if (e.get_exit_code() == 0) return app.exit(e);
    if (argc > 1 && argv[1][0] != '-')
      if (const std::string msg = unknownCommand(app, argv[1]); !msg.empty())
        return fail(kExitUsage, msg);
    app.exit(e);
    return kExitUsage;
  }
  if (g.threads < 0)
    return fail(kExitUsage, "--threads " + std::to_string(g.threads) +
                                ": expected a positive number of threads");
  if (*post) {  // CLI11 reads nan and inf as numbers
    const double th = postOpt.damageThreshold;
    if (post->count("--threshold") > 0 && !(std::isfinite(th) && th > 0.0)) {
      std::cerr << "shiprk: error: --threshold " << th
                << ": expected a finite equivalent plastic strain > 0 (leave it out for the "
                   "material's failure strain)\n";
      return kExitUsage;
    }
    for (double t : postOpt.times)
      if (!std::isfinite(t)) {
        std::cerr << "shiprk: error: --times " << t << ": expected finite times in s\n";
        return kExitUsage;
      }
  }
  try {
    if (*example) {
      g.quiet = exampleQuiet;
      return cmdExampleScene(g, exampleOut);
    }
    g.threads = resolveThreads(g.threads);
    if (*mesh) return cmdMesh(g, scenePath);
    if (*run) return cmdRun(g, scenePath, modelPath, checkOnly, restart);
    if (*post) return cmdPost(g, resultsPath, postOpt, postJson);
    if (*info) return cmdInfo(g, infoPath, infoJson);
    if (*study) {
      for (const auto& list : studyValues) {
        std::vector<std::string> v;
        std::stringstream in(list);
        for (std::string item; std::getline(in, item, ',');) v.push_back(item);
        studyOpt.values.push_back(v);
      }
      return cmdStudy(g, studyOpt, studyTolerance);
    }
  } catch (const UsageError& e) {
    return fail(kExitUsage, e.what());
  } catch (const shiprk::StudyKeyError& e) {
    return fail(kExitUsage, e.what());
  } catch (const FolderBusy& e) {
    return fail(kExitBusy, e.what());
  } catch (const shiprk::WriteError& e) {
    return fail(kExitWriteFailed, e.what());
  } catch (const shiprk::RunError& e) {
    return fail(kExitRunFailed, e.what());
  } catch (const shiprk::Error& e) {
    return fail(kExitInput, e.what());
  } catch (const std::string& e) {  // gmsh throws strings: about the geometry it was given
    return fail(kExitInput, e);
  } catch (const fs::filesystem_error& e) {  // creating folders and renaming files
    return fail(kExitWriteFailed, e.what());
  } catch (const std::bad_alloc&) {
    return fail(kExitRunFailed, "out of memory");
  } catch (const std::exception& e) {
    return fail(kExitRunFailed, e.what());
  }
  return 0;
}
