// Pre-run estimate of memory and output (shiprk/estimate.hpp): the output estimate against
// files the writer really writes, and the resource check with injected free amounts.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "shiprk/error.hpp"
#include "shiprk/estimate.hpp"
#include "shiprk/model.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"

namespace fs = std::filesystem;

namespace {

/// side × side particles on a plate with (side-1)² quads, one set of one edge.
shiprk::ParticleModel plate(int side) {
  shiprk::ParticleModel m;
  const std::size_t n = static_cast<std::size_t>(side) * side;
  for (std::size_t i = 0; i < n; ++i) {
    m.x.push_back(0.01 * static_cast<double>(i % side));
    m.y.push_back(0.01 * static_cast<double>(i / side));
    m.z.push_back(0.0);
    m.area.push_back(1e-4);
    m.memberOffset.push_back(static_cast<int>(i));
    m.memberComponent.push_back(0);
    m.fiber.insert(m.fiber.end(), {0.0, 0.0, 1.0});
    m.memberThickness.push_back(0.01);
  }
  m.memberOffset.push_back(static_cast<int>(n));
  m.cellOffset.push_back(0);
  for (int j = 0; j + 1 < side; ++j)
    for (int i = 0; i + 1 < side; ++i) {
      const int a = j * side + i;
      m.cellNodes.insert(m.cellNodes.end(), {a, a + 1, a + side + 1, a + side});
      m.cellOffset.push_back(static_cast<int>(m.cellNodes.size()));
      m.cellComponent.push_back(0);
    }
  m.components = {{"plate", "plate", 0.01, 0}};
  m.materials.resize(1);
  m.materials[0].name = "steel";
  m.materials[0].youngsModulus = 210e9;
  m.materials[0].poissonRatio = 0.3;
  m.materials[0].density = 7850;
  for (int i = 0; i < side; ++i) m.particleSets["edge"].push_back(i);
  m.sceneText = std::string(2000, 'x');
  m.sceneHash = "0123456789abcdef";
  m.nominalSpacing = 0.01;
  return m;
}

/// Writes a results file with every frame field, `samples` history samples at 2 gauges.
std::uintmax_t writtenSize(const fs::path& p, const shiprk::ParticleModel& m, std::size_t frames,
                           std::size_t samples) {
  const std::size_t n = m.numParticles(), k = m.numMemberships(), c = m.numCells();
  {
    shiprk::ResultsWriter w(p.string(), m);
    for (std::size_t f = 0; f < frames; ++f) {
      shiprk::Frame fr;
      fr.time = 1e-3 * static_cast<double>(f);
      fr.displacement.assign(3 * n, 1e-3);
      fr.velocity.assign(3 * n, 0.5);
      fr.fiber.assign(3 * k, 0.0);
      for (auto* v : {&fr.plasticStrainMid, &fr.plasticStrainMax, &fr.misesMid, &fr.misesMax,
                      &fr.thicknessStrain})
        v->assign(c, 1.0);
      fr.particlePlasticStrainMax.assign(n, 0.0);
      w.appendFrame(fr);
    }
    shiprk::History h;
    for (auto* v : {&h.time, &h.kineticEnergy, &h.internalEnergy, &h.plasticDissipation,
                    &h.externalWork, &h.timeStep})
      v->assign(samples, 1.0);
    for (const char* g : {"mid", "edge"}) {
      h.gaugeNames.push_back(g);
      h.gaugeParticle.push_back(0);
      h.gaugePosition.push_back({0, 0, 0});
      h.gaugeDisplacement.emplace_back(3 * samples, 0.0);
      h.gaugeVelocity.emplace_back(3 * samples, 0.0);
    }
    shiprk::RunInfo info;
    info.sceneText = m.sceneText;
    w.close(h, info);
  }
  return fs::file_size(p);
}

fs::path temp(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / "shiprk_estimate";
  fs::create_directories(dir);
  return dir / name;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const shiprk::Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// The output estimate is data bytes plus a fixed per-dataset / per-group overhead; against real
// files it must be within 10 % of the size (and per frame within 5 %), small and large.
TEST(Estimate, OutputMatchesWrittenFiles) {
  for (const int side : {20, 120}) {
    const shiprk::ParticleModel m = plate(side);
    const std::size_t frames = 12, samples = 400;
    const std::uintmax_t none = writtenSize(temp("none.h5"), m, 0, samples);
    const std::uintmax_t full = writtenSize(temp("full.h5"), m, frames, samples);
    const shiprk::RunEstimate e = shiprk::estimateRun(m, 3, frames, samples, 2);
    const double perFrame = static_cast<double>(full - none) / static_cast<double>(frames);
    std::printf(
        "side %d: file %ju B, estimate %ju B (%+.1f %%); frame %.0f B, estimate %ju B "
        "(%+.1f %%)\n",
        side, full, static_cast<std::uintmax_t>(e.outputBytes),
        100.0 * (static_cast<double>(e.outputBytes) / static_cast<double>(full) - 1.0), perFrame,
        static_cast<std::uintmax_t>(e.frameOutput),
        100.0 * (static_cast<double>(e.frameOutput) / perFrame - 1.0));
    EXPECT_NEAR(static_cast<double>(e.outputBytes), static_cast<double>(full), 0.10 * full)
        << "side " << side;
    EXPECT_NEAR(static_cast<double>(e.frameOutput), perFrame, 0.05 * perFrame) << "side " << side;
  }
}

TEST(Estimate, MemoryItemsFollowTheArrays) {
  const shiprk::ParticleModel m = plate(30);  // 900 particles, 841 cells
  const shiprk::RunEstimate three = shiprk::estimateRun(m, 3, 10);
  const shiprk::RunEstimate five = shiprk::estimateRun(m, 5, 10);
  // 12 doubles per MaterialState, in the state and in the force operator's linear state.
  EXPECT_EQ(three.materialStateMemory, 841u * 3u * 96u * 2u);
  EXPECT_EQ(five.materialStateMemory - three.materialStateMemory, 841u * 2u * 96u * 2u);
  // 12 neighbours per stress point: index + N + two derivatives and what the neighbour search
  // leaves resident (48 B); per particle: index + N.
  EXPECT_EQ(three.shapeFunctionMemory, 841u * 12u * 48u + 842u * 4u + 900u * 12u * 12u + 901u * 4u);
  // The VCI set-up: 920 B per stress-point slot, only when the correction runs.
  EXPECT_EQ(three.setupMemory, 841u * 12u * 920u);
  EXPECT_EQ(shiprk::estimateRun(m, 3, 10, 0, 0, 12.0, 0, false).setupMemory, 0u);
  // Constraint rows: 3.5 KB each.
  EXPECT_EQ(shiprk::estimateRun(m, 3, 10, 0, 0, 12.0, 100).constraintMemory, 350000u);
  // The peak: the process, then the larger of the set-up peak and the run's state.
  const std::uint64_t setupPeak = three.modelMemory + three.shapeFunctionMemory + three.setupMemory;
  const std::uint64_t state = three.modelMemory + three.particleStateMemory +
                              three.materialStateMemory + three.shapeFunctionMemory +
                              three.forceMemory + three.constraintMemory + three.historyMemory;
  EXPECT_EQ(three.memoryBytes, three.baselineMemory + std::max(setupPeak, state));
  EXPECT_GT(three.baselineMemory, 50'000'000u);
  EXPECT_EQ(three.outputBytes - shiprk::estimateRun(m, 3, 0).outputBytes, 10 * three.frameOutput);
  EXPECT_NE(three.describe().find("900 particles, 841 stress points x 3 thickness points"),
            std::string::npos)
      << three.describe();
  EXPECT_THROW(shiprk::estimateRun(m, 0, 1), shiprk::Error);
}

// On a square grid a stress point's support holds π ĉ² particles' area; a grid stretched 2:1
// has the larger support spacing of its cells (Δ² = (dx² + dy²)/2 over dx dy).
TEST(Estimate, MeanNeighboursFollowTheCells) {
  const double pi = 3.14159265358979323846;
  shiprk::ParticleModel m = plate(30);
  EXPECT_NEAR(shiprk::meanNeighbours(m, 2.0), 4.0 * pi, 1e-9);
  for (double& y : m.y) y *= 2.0;
  for (double& a : m.area) a *= 2.0;
  EXPECT_NEAR(shiprk::meanNeighbours(m, 2.0), 4.0 * pi * (1.0 + 4.0) / 2.0 / 2.0, 1e-9);
}

// Before meshing: the items of a model of a given size grow with it, affinely.
TEST(Estimate, OfSizeGrowsWithTheParticles) {
  shiprk::Scene scene;
  scene.solver.endTime = 0.01;
  const shiprk::RunEstimate a = shiprk::estimateRunOfSize(1e4, scene);
  const shiprk::RunEstimate b = shiprk::estimateRunOfSize(2e4, scene);
  const shiprk::RunEstimate huge = shiprk::estimateRunOfSize(1e9, scene);
  EXPECT_EQ(a.particles, 10000u);
  EXPECT_NEAR(static_cast<double>(b.memoryBytes - b.baselineMemory),
              2.0 * static_cast<double>(a.memoryBytes - a.baselineMemory),
              0.01 * static_cast<double>(a.memoryBytes));
  EXPECT_GT(huge.memoryBytes, 1'000'000'000'000u);  // about 1.5 KB per particle at least
}

TEST(Estimate, FromASceneCountsFramesAndSamplesAsTheSolverWrites) {
  const shiprk::ParticleModel m = plate(10);
  shiprk::Scene scene;
  scene.solver.endTime = 0.01;
  scene.solver.thicknessPoints = 5;
  scene.output.gauges.resize(3);
  shiprk::RunEstimate e = shiprk::estimateRun(m, scene);
  EXPECT_EQ(e.frames, 21u);           // 20 intervals over the run, both ends
  EXPECT_EQ(e.historySamples, 501u);  // 500 intervals
  EXPECT_EQ(e.gauges, 3u);
  EXPECT_EQ(e.thicknessPoints, 5);
  scene.output.interval = 0.003;  // frames at 0, 3, 6, 9 ms and the last one at 10 ms
  EXPECT_EQ(shiprk::estimateRun(m, scene).frames, 5u);
  scene.solver.analysis = "quasi_static";
  scene.solver.loadSteps = 8;
  e = shiprk::estimateRun(m, scene);
  EXPECT_EQ(e.frames, 9u);
  EXPECT_EQ(e.historySamples, 9u);
  // Shape-function entries follow the neighbours of the cells: 4π for the default ĉ = 2 on
  // the square grid.
  EXPECT_EQ(e.shapeFunctionMemory,
            shiprk::estimateRun(m, 5, 9, 9, 3, shiprk::meanNeighbours(m, 2.0)).shapeFunctionMemory);
  EXPECT_NEAR(e.neighbours, 4.0 * 3.14159265358979323846, 1e-9);
}

TEST(Estimate, CheckResourcesRefusesOutputThatDoesNotFitAndWarnsAboutMemory) {
  const shiprk::RunEstimate e = shiprk::estimateRun(plate(50), 3, 100, 1000, 2);
  ASSERT_GT(e.outputBytes, 1000000u);
  const std::string out = "/some/out";
  // Disk: one byte too little is an error with the numbers; exactly enough is not.
  const std::string msg = errorOf([&] { shiprk::checkResources(e, out, {0, e.outputBytes - 1}); });
  EXPECT_EQ(msg.find(out + ": the results will not fit: they need about "), 0u) << msg;
  EXPECT_NE(msg.find("100 frames x "), std::string::npos) << msg;
  EXPECT_NE(msg.find("free; write fewer frames"), std::string::npos) << msg;
  EXPECT_EQ(shiprk::checkResources(e, out, {0, e.outputBytes}), "");
  // Memory: up to 80 % of the available memory is fine, above is a warning, not an error.
  const std::uint64_t mem = e.memoryBytes;
  EXPECT_EQ(shiprk::checkResources(e, out, {mem * 10 / 8 + 10, e.outputBytes}), "");
  const std::string warn = shiprk::checkResources(e, out, {mem * 10 / 9, e.outputBytes});
  EXPECT_NE(warn.find("over 80 % of the"), std::string::npos) << warn;
  const std::string over = shiprk::checkResources(e, out, {mem / 2, e.outputBytes});
  EXPECT_NE(over.find("more than the"), std::string::npos) << over;
  // Unknown amounts (0) are not checked.
  EXPECT_EQ(shiprk::checkResources(e, out, {0, 0}), "");
}

TEST(Estimate, AvailableResourcesOfThisMachine) {
  const shiprk::AvailableResources a =
      shiprk::availableResources((temp("") / "not" / "yet" / "made").string());
  EXPECT_GT(a.disk, 0u);  // asked of the nearest existing parent
  if (fs::exists("/proc/meminfo")) {
    EXPECT_GT(a.memory, 0u);
  }
  EXPECT_EQ(shiprk::checkResources(shiprk::estimateRun(plate(5), 3, 1), temp("").string()), "");
}

namespace {

/// Runs SHIPRK_BINARY with `args` in a child (output to `log`) and returns its exit status and
/// its own peak resident memory [bytes] (wait4's ru_maxrss, KiB).
std::pair<int, std::uint64_t> runChild(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {SHIPRK_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);  // or the child inherits and writes again what the test printed so far
  const pid_t pid = fork();
  if (pid == 0) {
    if (std::freopen(log.c_str(), "w", stdout) && std::freopen(log.c_str(), "a", stderr))
      execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  if (pid < 0 || wait4(pid, &status, 0, &usage) != pid) return {-1, 0};
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1,
          static_cast<std::uint64_t>(usage.ru_maxrss) * 1024u};
}

/// The memory estimate against the peak resident memory of `shiprk run --check` (which sets
/// up everything a run holds, VCI and constraints included, and stops before integrating):
/// within 25 %. The model is meshed first by a separate `shiprk mesh`, so that the measured
/// peak is the run's, not gmsh's.
void expectEstimateMatchesRunCheck(const std::string& scene) {
  const fs::path path = fs::path(SHIPRK_SOURCE_DIR) / scene;
  const fs::path out = temp(fs::path(scene).stem().string() + "-check");
  fs::remove_all(out);
  const auto mesh =
      runChild({"mesh", path.string(), "-o", out.string(), "-q"}, out.string() + ".mesh.log");
  ASSERT_EQ(mesh.first, 0) << scene << ": see " << out << ".mesh.log";
  const auto check = runChild({"run", "--check", path.string(), "-o", out.string(), "-q"},
                              out.string() + ".check.log");
  ASSERT_EQ(check.first, 0) << scene << ": see " << out << ".check.log";
  const shiprk::RunEstimate e = shiprk::estimateRun(shiprk::readModel((out / "model.h5").string()),
                                                    shiprk::parseScene(path.string()));
  const double measured = static_cast<double>(check.second);
  std::printf("%s: estimate %.1f MB, peak of run --check %.1f MB (%+.1f %%)\n  %s\n", scene.c_str(),
              1e-6 * static_cast<double>(e.memoryBytes), 1e-6 * measured,
              100.0 * (static_cast<double>(e.memoryBytes) / measured - 1.0), e.describe().c_str());
  EXPECT_NEAR(static_cast<double>(e.memoryBytes), measured, 0.25 * measured) << scene;
}

}  // namespace

// Run times on 2 shared cores: plate 3 s, cabin about 30 s (the VCI set-up of 25 000
// particles), reduced warship about 30 s (7 s of it meshing).
TEST(Estimate, MemoryMatchesThePeakOfARunCheckOnThePlate) {
  expectEstimateMatchesRunCheck("ship-models/plate/plate.yaml");
}
TEST(Estimate, MemoryMatchesThePeakOfARunCheckOnTheCabin) {
  expectEstimateMatchesRunCheck("ship-models/cabin/cabin.yaml");
}
TEST(Estimate, MemoryMatchesThePeakOfARunCheckOnTheReducedWarship) {
  expectEstimateMatchesRunCheck("ship-models/warship/warship-reduced.yaml");
}
