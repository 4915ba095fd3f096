// shiprk: the command-line front end. Thin by design: it parses the command line, calls one
// stage library per subcommand, and turns errors into one clear message and a non-zero exit.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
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
  int threads = 0;  // 0 = all cores
  bool verbose = false;
  bool quiet = false;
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

/// Exit statuses of `shiprk run` besides 0 (complete) and 1 (error), docs/reliability.md.
constexpr int kExitStopped = 3;      // stopped by SIGINT/SIGTERM after writing a checkpoint
constexpr int kExitWriteFailed = 4;  // a write failed (disk full, I/O error); checkpoint intact

std::string human(double seconds) {
  std::ostringstream s;
  s.precision(3);
  s << seconds << " s";
  return s.str();
}

int threadsOf(const GlobalOptions& g) { return g.threads > 0 ? g.threads : omp_get_num_procs(); }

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
  const auto model = shiprk::buildModel(scene, &report);
  printWarnings(g, report.warnings);
  if (g.verbose)
    for (const auto& h : report.healed) say(g, "healed: " + h);
  const std::string modelPath = (fs::path(g.outDir) / "model.h5").string();
  const std::string previewPath = (fs::path(g.outDir) / "model-preview.vtu").string();
  model.validate();  // so that what fails below is the write
  try {
    shiprk::writeModel(modelPath, model);
  } catch (const shiprk::Error& e) {
    throw shiprk::WriteError(std::string("disk full / write failed: ") + e.what());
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
  const auto scene = shiprk::parseScene(scenePath);
  printWarnings(g, scene.warnings);
  meshScene(g, scene);
  return 0;
}

int cmdRun(const GlobalOptions& g, const std::string& scenePath, std::string modelPath,
           bool checkOnly, bool restart) {
  fs::create_directories(g.outDir);
  gLog = std::make_unique<RunLog>(fs::path(g.outDir) / "run.log");
  logLine("shiprk " + std::string(SHIPRK_VERSION) + " run " + scenePath + " -o " + g.outDir +
          (restart ? " --restart" : "") + (checkOnly ? " --check" : ""));
  const auto scene = shiprk::parseScene(scenePath);
  printWarnings(g, scene.warnings);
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
    model = shiprk::readModel(modelPath);
  }
  {  // the resolved scene travels with its results
    std::ofstream copy(fs::path(g.outDir) / "scene.yaml");
    copy << scene.text;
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
  opt.checkpointPath = (fs::path(g.outDir) / "checkpoint.h5").string();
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
    say(g, "check: stable time step " + std::to_string(info.stableTimeStep) + " s, using " +
               std::to_string(info.timeStep) + " s");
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
  opt.outDir = g.outDir;
  const auto summary = shiprk::fileKind(resultsPath) == "shiprk-checkpoint"
                           ? postCheckpoint(g, resultsPath, opt, asJson)
                           : shiprk::postProcess(resultsPath, opt);
  if (asJson) {  // the warnings are in it: stdout and stderr stay one JSON document together
    std::cout << summary.json << std::endl;
    return 0;
  }
  for (const auto& w : summary.warnings) {  // with -q too: they may change what the user does
    logLine("WARNING: " + w);
    std::cerr << "WARNING: " << w << "\n";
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
                 std::to_string(j["run"]["time_step_s"].get<double>()) + " s, " +
                 std::to_string(j["frame_times_s"].size()) + " frames");
      say(g, "  peak displacement " + std::to_string(j["peak"]["displacement_m"].get<double>()) +
                 " m, peak plastic strain " +
                 std::to_string(j["peak"]["plastic_strain"].get<double>()));
    }
  }
  return 0;
}

/// Speed against accuracy: the study logic is in post/src/study.cpp; here only the meshing and
/// running of each setting is wired in.
int cmdStudy(const GlobalOptions& g, shiprk::StudyOptions opt, const std::string& tolerance) {
  opt.outDir = g.outDir;
  opt.tolerancePct = shiprk::parseTolerancePct(tolerance);
  if (!g.quiet) opt.say = [](const std::string& line) { std::cout << line << std::endl; };
  const auto runner = [&](const shiprk::Scene& scene, const std::string& runDir) {
    shiprk::MeshReport mesh;
    const auto model = shiprk::buildModel(scene, &mesh);
    shiprk::RunOptions ro;
    ro.resultsPath = (fs::path(runDir) / "results.h5").string();
    ro.threads = threadsOf(g);
    ro.quiet = !g.verbose;
    ro.verbose = g.verbose;
    const auto info = shiprk::runAnalysis(scene, model, ro);
    shiprk::StudyPoint p;
    p.particles = long(model.numParticles());
    p.stressPoints = long(model.numCells());
    p.steps = info.steps;
    p.wallSeconds = info.wallSeconds;
    p.meshSeconds = mesh.seconds;
    p.resultsPath = ro.resultsPath;
    return p;
  };
  const auto report = shiprk::runStudy(opt, runner);
  printWarnings(g, report.warnings);
  std::cout << report.table;
  say(g, "table: " + report.csvPath);
  if (!report.pngPath.empty()) say(g, "picture: " + report.pngPath);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shiprk: meshfree (RKPM) elasto-plastic shell dynamics of ship structures"};
  app.set_version_flag("--version", std::string("shiprk ") + SHIPRK_VERSION);
  app.require_subcommand(1);
  GlobalOptions g;
  auto addCommon = [&](CLI::App* c) {
    c->add_option("-o,--out", g.outDir, "output directory")->capture_default_str();
    c->add_option("-j,--threads", g.threads, "OpenMP threads (default: all cores)");
    c->add_flag("-v,--verbose", g.verbose, "more detail");
    c->add_flag("-q,--quiet", g.quiet, "no progress output");
  };

  std::string scenePath, modelPath, resultsPath, infoPath;
  auto* mesh =
      app.add_subcommand("mesh", "mesh a scene's geometry into a particle model (model.h5)");
  mesh->add_option("SCENE", scenePath, "scene file (YAML)")->required();
  addCommon(mesh);

  bool checkOnly = false, restart = false;
  auto* run = app.add_subcommand("run", "run a scene's analysis (meshes first if needed)");
  run->add_option("SCENE", scenePath, "scene file (YAML)")->required();
  run->add_option("--model", modelPath, "particle model to use instead of OUT/model.h5");
  run->add_flag("--check", checkOnly, "set up and report (stable step, memory), do not integrate");
  run->add_flag("--restart", restart,
                "continue from OUT/checkpoint.h5 (written periodically and on SIGINT/SIGTERM)");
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
  post->add_option("--reference", postOpt.referenceCurve, "reference curve CSV (time_s, value)");
  post->add_option("--width", postOpt.imageWidth, "picture width [px]")->capture_default_str();
  post->add_option("--height", postOpt.imageHeight, "picture height [px]")->capture_default_str();
  post->add_flag("--thick", postOpt.writeThickShell,
                 "also write the shell drawn with its thickness");
  post->add_flag("--json", postJson, "print damage table, gauge peaks and final values as JSON");
  addCommon(post);

  bool infoJson = false;
  auto* info = app.add_subcommand("info", "what a model or results file holds");
  info->add_option("FILE", infoPath, "model.h5 or results.h5")
      ->required()
      ->check(CLI::ExistingFile);
  info->add_flag("--json", infoJson, "machine-readable output");
  addCommon(info);

  shiprk::StudyOptions studyOpt;
  std::string studyTolerance = "2%";
  auto* study =
      app.add_subcommand("study", "speed against accuracy: sweep a scene key, run, compare");
  study->add_option("SCENE", studyOpt.scenePath, "scene file (YAML)")->required();
  study->add_option("--key", studyOpt.key, "dotted scene key to sweep")->capture_default_str();
  study
      ->add_option("--values", studyOpt.values,
                   "settings, coarse to fine (default: the scene's spacing x 2, 1.5, 1, 0.75)")
      ->delimiter(',');
  study->add_option(
      "--output", studyOpt.outputs,
      "what to compare: GAUGE:peak, GAUGE:final, energy, damage, holes, plastic (comma-separated; "
      "default: first gauge's peak and final, energy)");
  study->add_option("--reference", studyOpt.referenceCsv,
                    "reference curve CSV (time_s, value) for the first gauge's peak and final");
  study->add_option("--tolerance", studyTolerance, "accepted error, percent")
      ->capture_default_str();
  addCommon(study);

  auto* example =
      app.add_subcommand("example-scene", "print a complete, commented scene to start from");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (g.threads < 0) {
    std::cerr << "shiprk: error: --threads must be positive\n";
    return 2;
  }
  if (*post) {  // CLI11 reads nan and inf as numbers
    const double th = postOpt.damageThreshold;
    if (post->count("--threshold") > 0 && !(std::isfinite(th) && th > 0.0)) {
      std::cerr << "shiprk: error: --threshold " << th
                << ": expected a finite equivalent plastic strain > 0 (leave it out for the "
                   "material's failure strain)\n";
      return 2;
    }
    for (double t : postOpt.times)
      if (!std::isfinite(t)) {
        std::cerr << "shiprk: error: --times " << t << ": expected finite times in s\n";
        return 2;
      }
  }
  try {
    if (*mesh) return cmdMesh(g, scenePath);
    if (*run) return cmdRun(g, scenePath, modelPath, checkOnly, restart);
    if (*post) return cmdPost(g, resultsPath, postOpt, postJson);
    if (*info) return cmdInfo(g, infoPath, infoJson);
    if (*study) return cmdStudy(g, studyOpt, studyTolerance);
    if (*example) {
      std::cout << shiprk::defaultSceneText();
      return 0;
    }
  } catch (const shiprk::WriteError& e) {
    logLine(std::string("error: ") + e.what());
    std::cerr << "shiprk: error: " << e.what() << "\n";
    return kExitWriteFailed;
  } catch (const shiprk::Error& e) {
    logLine(std::string("error: ") + e.what());
    std::cerr << "shiprk: error: " << e.what() << "\n";
    return 1;
  } catch (const std::string& e) {  // gmsh throws strings
    logLine("error: " + e);
    std::cerr << "shiprk: error: " << e << "\n";
    return 1;
  } catch (const std::exception& e) {
    logLine(std::string("error: ") + e.what());
    std::cerr << "shiprk: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
