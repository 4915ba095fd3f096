// The benchmark suite of the performance targets (docs/performance.md): one table row per
// (model, threads).
//
//   build/bench/shiprk_bench [--quick] [--huge] [--cabin] [--warship] [--plate41 SIDE ...]
//                            [--phases] [--threads LIST] [--steps N] [--no-plates]
//                            [--sides 100,200,...] [--phases-only] [--vci-solver
//                            twolevel|cg] [--no-vci]
//
//   default      square plates (1 m, 10 mm, simply supported, 2 MPa step pressure) of 10 000,
//                40 000 and 160 000 particles, elastic and plastic (normal_steel); estimated half
//                an hour, most of it the VCI set-up of the 160 000 plates
//   --quick      10 000 and 40 000 particles only
//   --huge       also 640 000 particles (hours: the VCI set-up grows with the square of the
//                particle count, docs/performance.md)
//   --cabin      the cabin at 10 mm (ship-models/cabin/cabin-10mm.yaml)
//   --warship    the warship-class model (ship-models/warship/warship.yaml, 0.4 m)
//   --plate41 S  time to solution: the seed's §4.1 plate, S × S particles, the full 5 ms
//   --phases     the set-up split into its parts (stress points, shape functions, VCI, ...)
//   --no-vci     plates without the integration correction (solver.integration_correction:
//                false, as the warship scene runs): the same step cost, a set-up without the VCI
//                solve, so that 160 000 and 640 000 particles fit in minutes
//   --repeat N   --ab: N old/new pairs per thread count (the summary takes each one's fastest)
//   --ab         A/B: every model and thread count twice, the force assembly of before (the
//                per-slot buffer, ForceAssembly::kSlotBuffer: "[old]") and the new one (kDirect:
//                "[new]"), back to back in this process; prints new/old, both speed-ups, both
//                memories and whether the results are bit-identical
//   --vci-solver the VCI system's solver in the phases: twolevel (the default, the two-grid
//                preconditioned CG) or cg (the Jacobi-preconditioned CG of before); with
//                --phases-only the plastic plates are skipped (their set-up is the elastic one)
//
// Run from the checkout's root (the ship-model paths are relative). Per model the set-up is
// timed from the start of runAnalysis to its first progress line (neighbour search, shape
// functions, VCI, mass, stable step, constraints, loads); the step cost between the first and
// the last progress line of the time loop (so without the set-up and the two frames written at
// the loop's ends; a run too short for two progress lines falls back to the time from the end
// of the set-up to the end of the run). Plates run 4·10⁶ particle-steps, 64 to 400 steps. Peak
// memory is the resident-set high-water mark of the run (reset before it) above the resident set
// before it, plus the model's arrays; bytes per particle divide that by the particles. "dt/FE" is
// the step used over the finite-element rule Δ/c (c the plate wave speed, Δ the cell size) at the
// same spacing.
#include <malloc.h>
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "integration_correction.hpp"
#include "mass.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "stress_points.hpp"
#include "time_step.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// kB value of a line "Key:   123 kB" in /proc/self/status.
double procStatusKiB(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(key);
  while (std::getline(f, line))
    if (line.compare(0, n, key) == 0) return std::atof(line.c_str() + n + 1);
  return 0.0;
}

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void resetPeakRss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
}

std::size_t modelBytes(const shiprk::ParticleModel& m) {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t s = b(m.x) + b(m.y) + b(m.z) + b(m.area) + b(m.memberOffset) + b(m.memberComponent) +
                  b(m.fiber) + b(m.memberThickness) + b(m.cellOffset) + b(m.cellNodes) +
                  b(m.cellComponent);
  for (const auto& [name, v] : m.particleSets) s += b(v);
  return s;
}

std::string plateScene(int side, const std::string& kind, bool vci) {
  const double length = 1.0, spacing = length / (side - 1);
  std::ostringstream s;
  s.precision(17);
  std::string mat = "{E: 210e9, nu: 0.3, density: 7800}";
  if (kind == "plastic") mat = "{base: normal_steel}";
  s << "title: benchmark plate\nmaterials:\n  steel: " << mat << "\n"
    << "geometry:\n  - {type: plate, name: plate, size: [" << length << ", " << length
    << "], thickness: 0.01, material: steel}\n"
    << "resolution: {spacing: " << spacing << "}\n"
    << "boundary_conditions:\n  - {type: simply_supported, set: plate.edges}\n"
    << "loads:\n  - {type: pressure, magnitude: 2e6, curve: step, components: [plate]}\n"
    << "solver: {end_time: 1.0" << (vci ? "" : ", integration_correction: false") << "}\n";
  return s.str();
}

struct Case {
  std::string name;
  shiprk::Scene scene;
  int steps = 0;  // 0: from the particle count
};

struct Row {
  double setup = 0, loop = 0, wall = 0, us = 0, peakMiB = 0, bytesPerParticle = 0;
  /// The same interval's CPU time of the process (user + system) per particle-step and thread:
  /// on a loaded machine the one-thread cost that counts (it leaves out the time the process
  /// waits for a core; two threads' includes their spinning at barriers).
  double cpuUs = 0;
  double dt = 0, stable = 0, elementBound = 0, yielded = 0;
  double setupHwmKiB = 0, setupRssKiB = 0, rss0KiB = 0, hwmKiB = 0;
  long steps = 0;
  std::vector<double> displacement, internalEnergy;  ///< last frame; history (A/B check)
};

/// One full run at `threads`, nsteps steps of the scene's own step (found by a check run).
Row runOnce(const shiprk::Scene& base, const shiprk::ParticleModel& model, int threads, long nsteps,
            double dt, const std::string& dir) {
  shiprk::Scene scene = base;
  scene.solver.timeStep = dt;
  scene.solver.endTime = nsteps * dt * (1 - 1e-12);
  scene.output.interval = scene.solver.endTime;
  scene.output.historyInterval = scene.solver.endTime;
  shiprk::RunOptions opt;
  opt.threads = threads;
  opt.resultsPath = dir + "/results.h5";
  Row row;
  Clock::time_point t0;
  double first = -1.0;
  long stepFirst = -1, stepLast = -1;
  double timeFirst = 0.0, timeLast = 0.0, cpuFirst = 0.0, cpuLast = 0.0;
  opt.progress = [&](const std::string& line) {
    if (first < 0.0) {
      first = since(t0);
      row.setupHwmKiB = procStatusKiB("VmHWM:");
      row.setupRssKiB = procStatusKiB("VmRSS:");
    }
    if (line.rfind("step ", 0) == 0) {
      // Progress lines of the time loop (every 16 steps, at most one per 2 s): the steps between
      // the first and the last cost what the loop costs, without the set-up and the frames
      // written at its two ends.
      const long step = std::atol(line.c_str() + 5);
      const double now = since(t0);
      const double cpu = processCpuSeconds();
      if (stepFirst < 0) stepFirst = step, timeFirst = now, cpuFirst = cpu;
      stepLast = step, timeLast = now, cpuLast = cpu;
    }
    const char* key = "element bound \xce\x94/c ";
    const auto p = line.find(key);
    if (p != std::string::npos) row.elementBound = std::atof(line.c_str() + p + std::strlen(key));
  };
  malloc_trim(0);
  const double rss0 = procStatusKiB("VmRSS:");
  resetPeakRss();
  t0 = Clock::now();
  const shiprk::RunInfo info = shiprk::runAnalysis(scene, model, opt);
  row.wall = since(t0);
  const double hwm = procStatusKiB("VmHWM:");
  row.rss0KiB = rss0;
  row.hwmKiB = hwm;
  row.setup = first;
  row.loop = row.wall - first;
  row.steps = info.steps;
  row.dt = info.timeStep;
  row.stable = info.stableTimeStep;
  row.cpuUs = stepLast > stepFirst
                  ? 1e6 * (cpuLast - cpuFirst) /
                        (static_cast<double>(stepLast - stepFirst) * model.numParticles() * threads)
                  : 0.0;
  row.us = stepLast > stepFirst
               ? 1e6 * (timeLast - timeFirst) /
                     (static_cast<double>(stepLast - stepFirst) * model.numParticles())
               : 1e6 * row.loop / (static_cast<double>(info.steps) * model.numParticles());
  const double bytes = (hwm - rss0) * 1024.0 + static_cast<double>(modelBytes(model));
  row.peakMiB = bytes / (1024.0 * 1024.0);
  row.bytesPerParticle = bytes / model.numParticles();
  const shiprk::ResultsReader r(opt.resultsPath);
  const shiprk::Frame f = r.frame(r.numFrames() - 1);
  row.displacement = f.displacement;
  row.internalEnergy = r.history().internalEnergy;
  std::size_t y = 0;
  for (double e : f.plasticStrainMax) y += e > 0.0;
  row.yielded = f.plasticStrainMax.empty() ? 0.0 : 100.0 * y / f.plasticStrainMax.size();
  return row;
}

/// The set-up split into its parts (at the current thread count).
void printPhases(const shiprk::Scene& scene, const shiprk::ParticleModel& model, int threads,
                 shiprk::VciSolver vciSolver) {
  using namespace shiprk;
  omp_set_num_threads(threads);
  const double a = scene.solver.supportFactor;
  auto t = Clock::now();
  StressPoints points = makeStressPoints(model);
  const double tPoints = since(t);
  t = Clock::now();
  ShapeFunctionTable table = stressPointShapeFunctions(model, points, a);
  const double tTable = since(t);
  t = Clock::now();
  VciReport vci;
  VciOptions vciOptions;
  vciOptions.solver = vciSolver;
  if (scene.solver.integrationCorrection)
    vci = applyVariationalConsistency(model, points, table, a, vciOptions);
  const double tVci = since(t);
  t = Clock::now();
  const ShapeFunctionTable ptable = particleShapeFunctions(model, a);
  const double tParticle = since(t);
  t = Clock::now();
  LumpedMass mass = lumpedMass(model, points, table);
  const double tMass = since(t);
  t = Clock::now();
  ShellForces forces(model, points, table, scene.solver.thicknessPoints,
                     scene.solver.hourglassCoefficient, HourglassVector::kReproducing,
                     scene.solver.hourglassStiffness == "tangent",
                     HourglassOptions{scene.solver.membraneHourglassCoefficient,
                                      scene.solver.hourglassBasis == "quadratic",
                                      scene.solver.membraneHourglassCurvature});
  const double tForces = since(t);
  t = Clock::now();
  const StableStep st =
      estimateStableStep(forces, mass, model, points,
                         {.scaleRotationalInertia = scene.solver.rotationalInertiaScaling});
  const double tStable = since(t);
  std::printf(
      "  phases (%d thread%s): stress points %.3f s, shape functions %.3f s, VCI %.3f s (%s, %d "
      "CG iterations, K %zu nonzeros, coarse %zu unknowns / factor %zu nonzeros, mismatch %.2e -> "
      "%.2e m), particle table "
      "%.3f s, mass %.3f s, force set-up %.3f s, stable step %.3f s (%d products with K, "
      "Lanczos)\n",
      threads, threads > 1 ? "s" : "", tPoints, tTable, tVci, vci.twoLevel ? "two-level" : "Jacobi",
      vci.iterations, vci.matrixNonZeros, vci.coarseUnknowns, vci.factorNonZeros,
      vci.mismatchBefore, vci.mismatchAfter, tParticle, tMass, tForces, tStable, st.products);
  (void)ptable;
  std::fflush(stdout);
}

void header() {
  std::printf("%-24s %9s %9s %2s %3s %5s %8s %8s %8s %8s %7s %9s %9s %6s %6s %s\n", "model",
              "particles", "stress_pt", "nz", "thr", "steps", "wall_s", "us/p/st", "setup_s",
              "peak_MB", "B/part", "dt_s", "dFE_s", "dt/FE", "yield%", "notes");
}

}  // namespace

int main(int argc, char** argv) {
  bool plates = true, quick = false, huge = false, cabin = false, warship = false, phases = false;
  bool phasesOnly = false, plateVci = true, ab = false;
  shiprk::VciSolver vciSolver = shiprk::VciSolver::kTwoLevel;
  std::vector<int> plate41, threadList = {1, 2}, sidesArg;
  int forcedSteps = 0, repeat = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      quick = true;
    } else if (a == "--huge") {
      huge = true;
    } else if (a == "--cabin") {
      cabin = true;
    } else if (a == "--warship") {
      warship = true;
    } else if (a == "--phases") {
      phases = true;
    } else if (a == "--plate41") {
      while (i + 1 < argc && std::isdigit(static_cast<unsigned char>(argv[i + 1][0])))
        plate41.push_back(std::atoi(argv[++i]));
      if (plate41.empty()) plate41 = {27};
    } else if (a == "--threads" && i + 1 < argc) {
      threadList.clear();
      std::stringstream s(argv[++i]);
      for (std::string t; std::getline(s, t, ',');) threadList.push_back(std::atoi(t.c_str()));
    } else if (a == "--steps" && i + 1 < argc) {
      forcedSteps = std::atoi(argv[++i]);
    } else if (a == "--sides" && i + 1 < argc) {
      sidesArg.clear();
      std::stringstream s(argv[++i]);
      for (std::string t; std::getline(s, t, ',');) sidesArg.push_back(std::atoi(t.c_str()));
    } else if (a == "--vci-solver" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v != "twolevel" && v != "cg") {
        std::fprintf(stderr, "shiprk_bench: --vci-solver takes twolevel or cg, not %s\n",
                     v.c_str());
        return 2;
      }
      vciSolver = v == "cg" ? shiprk::VciSolver::kJacobiCG : shiprk::VciSolver::kTwoLevel;
    } else if (a == "--phases-only") {
      phases = phasesOnly = true;
    } else if (a == "--no-vci") {
      plateVci = false;
    } else if (a == "--no-plates") {
      plates = false;
    } else if (a == "--ab") {
      ab = true;
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(
          stderr,
          "usage: shiprk_bench [--quick] [--huge] [--cabin] [--warship] [--plate41 "
          "SIDE ...] [--phases] [--threads 1,2] [--steps N] [--no-plates] [--sides "
          "100,200] [--phases-only] [--vci-solver twolevel|cg] [--no-vci] [--ab] [--repeat N]\n");
      return 2;
    }
  }
  const auto dir = std::filesystem::temp_directory_path() /
                   ("shiprk_bench_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::create_directories(dir);
  std::vector<int> sides = {100, 200, 400};
  if (quick) sides = {100, 200};
  if (huge) sides.push_back(800);
  if (!sidesArg.empty()) sides = sidesArg;
  std::vector<Case> cases;
  if (!plates) sides.clear();
  for (const int side : sides)
    for (const char* kind : {"elastic", "plastic"}) {
      if (phasesOnly && std::string(kind) == "plastic") continue;  // the same set-up
      cases.push_back(
          {"plate-" + std::string(kind) + "-" + std::to_string(side) + (plateVci ? "" : "-novci"),
           shiprk::parseSceneText(plateScene(side, kind, plateVci), "bench-plate.yaml"), 0});
    }
  if (cabin)
    cases.push_back({"cabin-10mm", shiprk::parseScene("ship-models/cabin/cabin-10mm.yaml"), 0});
  if (warship)
    cases.push_back({"warship-0.4m", shiprk::parseScene("ship-models/warship/warship.yaml"), 300});

  std::printf("shiprk_bench: %d hardware threads, OpenMP max %d; results in %s\n",
              static_cast<int>(std::thread::hardware_concurrency()), omp_get_max_threads(),
              dir.c_str());
  header();
  int status = 0;
  struct Done {
    std::string name;
    int threads;
    double us, setup, bytes, speedup;
    int kernel = -1;        ///< --ab: 0 old (slot buffer), 1 new (direct); −1 the default
    bool identical = true;  ///< --ab, new: the same last frame and energies as old
    double maxDifference = 0.0;
    double cpuUs = 0.0;  ///< Row::cpuUs
  };
  std::vector<Done> done;
  for (Case& c : cases) {
    try {
      const auto tm = Clock::now();
      const shiprk::ParticleModel model = shiprk::buildModel(c.scene);
      const double meshSeconds = since(tm);
      const std::size_t n = model.numParticles();
      if (phases)
        for (const int t : threadList) printPhases(c.scene, model, t, vciSolver);
      if (phasesOnly) continue;
      // The step the solver would choose (check-only run: set-up, no steps).
      shiprk::RunOptions check;
      check.quiet = true;
      check.checkOnly = true;
      check.threads = threadList.back();
      shiprk::Scene probe = c.scene;
      probe.solver.endTime = 1.0;
      const shiprk::RunInfo ci = shiprk::runAnalysis(probe, model, check);
      const double dt = c.scene.solver.timeStep ? *c.scene.solver.timeStep
                                                : c.scene.solver.safetyFactor * ci.stableTimeStep;
      long steps = forcedSteps > 0 ? forcedSteps : c.steps;
      if (steps <= 0) steps = std::clamp(static_cast<long>(4e6 / n), 64L, 400L);
      // --ab: the kernel of before (the per-slot force buffer, ForceAssembly::kSlotBuffer) and
      // the new one (kDirect), back to back at each thread count, same model and step.
      std::vector<int> kernels = {-1};
      if (ab) kernels = {0, 1};
      double base[2] = {0.0, 0.0};
      for (const int threads : threadList)
        for (int rep = 0; rep < repeat; ++rep)
          for (const int kernel : kernels) {
            shiprk::setDefaultForceAssembly(kernel == 0 ? shiprk::ForceAssembly::kSlotBuffer
                                                        : shiprk::ForceAssembly::kDirect);
            const Row r = runOnce(c.scene, model, threads, steps, dt, dir.string());
            static Row oldRow;
            const int k = std::max(kernel, 0);
            if (threads == threadList.front() && (rep == 0 || r.us < base[k])) base[k] = r.us;
            const std::string name = c.name + (kernel == 0 ? "[old]" : kernel == 1 ? "[new]" : "");
            std::printf(
                "%-24s %9zu %9zu %2d %3d %5ld %8.2f %8.3f %8.2f %8.0f %7.0f %9.3e %9.3e %6.2f "
                "%6.1f",
                name.c_str(), n, model.numCells(), c.scene.solver.thicknessPoints, threads, r.steps,
                r.wall, r.us, r.setup, r.peakMiB, r.bytesPerParticle, r.dt, r.elementBound,
                r.elementBound > 0 ? r.dt / r.elementBound : 0.0, r.yielded);
            Done d{c.name,
                   threads,
                   r.us,
                   r.setup,
                   r.bytesPerParticle,
                   threads == threadList.front() ? 1.0 : base[k] / r.us,
                   kernel};
            d.cpuUs = r.cpuUs;
            if (kernel == 1) {
              d.identical = r.displacement == oldRow.displacement &&
                            r.internalEnergy == oldRow.internalEnergy && r.dt == oldRow.dt;
              for (std::size_t i = 0; i < r.displacement.size() && i < oldRow.displacement.size();
                   ++i)
                d.maxDifference = std::max(d.maxDifference,
                                           std::fabs(r.displacement[i] - oldRow.displacement[i]));
            }
            if (kernel == 0) oldRow = r;
            done.push_back(d);
            if (threads == threadList.front())
              std::printf(" mesh %.1f s, stable %.3e s", meshSeconds, r.stable);
            else
              std::printf(" speed-up %.2fx", base[k] / r.us);
            if (r.cpuUs > 0.0) std::printf(", cpu %.3f us/p/st/thread", r.cpuUs);
            if (kernel == 1)
              std::printf(", new/old %.3f, %s", r.us / oldRow.us,
                          d.identical ? "results identical to old" : "RESULTS DIFFER from old");
            std::printf("\n");
            std::printf(
                "  memory %s, %d thread%s: B/particle above the run's start + model: set-up peak "
                "%.0f, "
                "at the loop's start %.0f, run peak %.0f\n",
                c.name.c_str(), threads, threads > 1 ? "s" : "",
                ((r.setupHwmKiB - r.rss0KiB) * 1024.0 + modelBytes(model)) / n,
                ((r.setupRssKiB - r.rss0KiB) * 1024.0 + modelBytes(model)) / n,
                ((r.hwmKiB - r.rss0KiB) * 1024.0 + modelBytes(model)) / n);
            std::fflush(stdout);
          }
    } catch (const std::exception& e) {
      std::printf("%-24s failed: %s\n", c.name.c_str(), e.what());
      std::fflush(stdout);
      status = 1;
    }
  }

  // The performance targets against what this run measured, with the gap where one is missed.
  const auto verdict = [](bool met) { return met ? "met" : "MISSED"; };
  // --ab: per model and thread count, new against old in this run; with --repeat the fastest
  // run of each (the least disturbed by other load), the speed-ups from those.
  auto best = [&](const std::string& name, int kernel, int threads) {
    const Done* b = nullptr;
    for (const Done& e : done)
      if (e.kernel == kernel && e.name == name && e.threads == threads && (!b || e.us < b->us))
        b = &e;
    return b;
  };
  for (std::size_t i = 0; i < done.size(); ++i) {
    const Done& d = done[i];
    if (d.kernel != 1 || best(d.name, 1, d.threads) != &d) continue;
    const Done* o = best(d.name, 0, d.threads);
    const Done* o1 = best(d.name, 0, threadList.front());
    const Done* n1 = best(d.name, 1, threadList.front());
    if (!o || !o1 || !n1) continue;
    bool identical = true;
    double maxDifference = 0.0;
    for (const Done& e : done)
      if (e.kernel == 1 && e.name == d.name) {
        identical = identical && e.identical;
        maxDifference = std::max(maxDifference, e.maxDifference);
      }
    const double ratio = d.us / o->us, sOld = o1->us / o->us, sNew = n1->us / d.us;
    double cpuOld = 0.0, cpuNew = 0.0;  // the least CPU time of each (the least disturbed)
    for (const Done& e : done)
      if (e.name == d.name && e.threads == d.threads && e.cpuUs > 0.0 && e.kernel >= 0) {
        double& c = e.kernel == 0 ? cpuOld : cpuNew;
        if (c == 0.0 || e.cpuUs < c) c = e.cpuUs;
      }
    if (cpuOld > 0.0 && cpuNew > 0.0)
      std::printf(
          "ab %s, %d thread%s: CPU time per particle-step and thread old %.3f us, new %.3f us, "
          "new/old %.3f\n",
          d.name.c_str(), d.threads, d.threads > 1 ? "s" : "", cpuOld, cpuNew,
          cpuOld > 0.0 ? cpuNew / cpuOld : 0.0);
    std::printf(
        "ab %s, %d thread%s (best of %d): old %.3f us, new %.3f us per particle-step, new/old "
        "%.3f%s; speed-up over 1 thread old %.2fx, new %.2fx%s; B/particle old %.0f, new %.0f "
        "(%s); results %s (max |du| %.3g m)\n",
        d.name.c_str(), d.threads, d.threads > 1 ? "s" : "", repeat, o->us, d.us, ratio,
        d.threads == 1 ? (ratio <= 0.55 ? " against <= 0.55: met" : " against <= 0.55: MISSED")
                       : "",
        sOld, sNew,
        d.threads == 2
            ? (sNew >= 1.85 ? " (new against >= 1.85x: met)" : " (new against >= 1.85x: MISSED)")
            : "",
        o->bytes, d.bytes,
        d.bytes <= 2048.0 ? "new against <= 2048: met" : "new against <= 2048: MISSED",
        identical ? "bit-identical in every pair" : "DIFFER", maxDifference);
  }
  for (const Done& d : done) {
    if (d.name.rfind("warship", 0) != 0 || d.kernel == 0) continue;
    if (best(d.name, d.kernel, d.threads) != &d) continue;  // --repeat: the fastest run
    if (d.threads == 1)
      std::printf(
          "target %s, 1 thread: %.3f us/particle/step against <= 1.0 (stretch 0.6): %s, %+.0f%%; "
          "set-up %.1f s against <= 10 s: %s; %.0f B/particle against <= 2048: %s, %+.0f%%\n",
          d.name.c_str(), d.us, verdict(d.us <= 1.0), 100.0 * (d.us / 1.0 - 1.0), d.setup,
          verdict(d.setup <= 10.0), d.bytes, verdict(d.bytes <= 2048.0),
          100.0 * (d.bytes / 2048.0 - 1.0));
    else
      std::printf("target %s, %d threads: speed-up %.2fx against >= 1.8x: %s; set-up %.1f s: %s\n",
                  d.name.c_str(), d.threads, d.speedup, verdict(d.speedup >= 1.8), d.setup,
                  verdict(d.setup <= 10.0));
  }
  // Cost flat within 20% over the plate sizes (one thread, per kind).
  for (const char* kind : {"plate-elastic-", "plate-plastic-"}) {
    double lo = 1e300, hi = 0.0;
    int count = 0;
    for (const Done& d : done)
      if (d.threads == threadList.front() && d.name.rfind(kind, 0) == 0 && d.kernel != 0) {
        lo = std::min(lo, d.us), hi = std::max(hi, d.us);
        ++count;
      }
    if (count > 1)
      std::printf(
          "target %s*, %d sizes: cost per particle-step from %.3f to %.3f us, spread %.0f%% "
          "against <= 20%%: %s\n",
          kind, count, lo, hi, 100.0 * (hi / lo - 1.0), verdict(hi <= 1.2 * lo));
  }
  std::fflush(stdout);

  // Time to solution: the §4.1 plate, 5 ms, at the given resolutions (threads: the last).
  for (const int side : plate41) {
    try {
      std::ifstream f("ship-models/validation/plate-4.1-27x27.yaml");
      std::stringstream text;
      text << f.rdbuf();
      std::string s = text.str();
      const std::string key = "spacing: ";
      const auto p = s.find(key);
      if (p == std::string::npos) throw shiprk::Error("plate-4.1-27x27.yaml: no spacing");
      const auto e = s.find_first_of(" }", p + key.size());
      std::ostringstream sp;
      sp.precision(17);
      sp << 0.254 / (side - 1);
      s.replace(p + key.size(), e - p - key.size(), sp.str());
      const shiprk::Scene scene =
          shiprk::parseSceneText(s, "ship-models/validation/plate-4.1-bench.yaml");
      const auto t0 = Clock::now();
      const shiprk::ParticleModel model = shiprk::buildModel(scene);
      shiprk::RunOptions opt;
      opt.quiet = true;
      opt.threads = threadList.back();
      opt.resultsPath = (dir / "plate41.h5").string();
      const shiprk::RunInfo info = shiprk::runAnalysis(scene, model, opt);
      const double wall = since(t0);
      const shiprk::ResultsReader r(opt.resultsPath);
      const auto& w = r.history().gaugeDisplacement.at(0);
      double peak = 0.0;
      for (std::size_t k = 2; k < w.size(); k += 3) peak = std::max(peak, -w[k]);
      std::printf(
          "plate-4.1 %dx%d: %zu particles, %ld steps of %.3e s (stable %.3e s), 5 ms in %.2f s "
          "wall (%d thread%s, mesh + set-up + run), peak centre deflection %.3f mm\n",
          side, side, model.numParticles(), info.steps, info.timeStep, info.stableTimeStep, wall,
          opt.threads, opt.threads > 1 ? "s" : "", 1e3 * peak);
      std::fflush(stdout);
    } catch (const std::exception& e) {
      std::printf("plate-4.1 %dx%d failed: %s\n", side, side, e.what());
      status = 1;
    }
  }
  std::filesystem::remove_all(dir);
  return status;
}
