// The run behind the "1 and 2 threads and a restart give the same bits" tests of the solver's
// options (membrane projection, strain-gradient stabilisation, Gauss points): a jittered plastic
// plate under follower pressure, run whole at 1 and at 2 threads and stopped after step 137 and
// continued from its checkpoint (step 100).
#pragma once

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"

namespace shiprk {

/// 9 × 9 particles on 1 m × 1 m, 10 mm, jitter 0.25; steel yielding at 235 MPa with 250 MPa
/// hardening.
inline ParticleModel jitteredPlasticPlate() {
  Material mat = elasticSteel();
  mat.yieldStress = 235e6;
  mat.isotropicHardening = 250e6;
  return makePlateModel(9, 9, 1.0, 1.0, 0.01, mat, 0.25, 5);
}

/// Simply supported edges, 5e7 Pa follower pressure, Δt = 1e-6 s for 300 steps, a checkpoint
/// every 50 steps, a frame every 40 and a history sample every 7; a gauge at the centre. The
/// caller sets the option under test.
inline Scene plasticPlateScene(const std::string& text) {
  Scene sc;
  sc.path = "test-scene";
  sc.text = text;
  sc.hash = "0123456789abcdef";
  BoundarySpec b;
  b.type = "simply_supported";
  b.region.set = "edges";
  sc.boundaries.push_back(b);
  sc.output.gauges.push_back({"centre", {0.5, 0.5, 0.0}});
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = 5e7;
  sc.loads.push_back(p);
  const double dt = 1.0e-6;
  sc.solver.timeStep = dt;
  sc.solver.endTime = 300 * dt;
  sc.solver.checkpointSteps = 50;
  sc.output.interval = 40 * dt;
  sc.output.historyInterval = 7 * dt;
  return sc;
}

/// The three runs' folders (each with its results.h5).
struct ThreadsAndRestart {
  std::filesystem::path one, two, cut;
};

/// Runs `sc` whole at 1 and at 2 threads, and at 1 thread stopped after step 137 and restarted;
/// `tag` keeps the folders of different tests apart.
inline ThreadsAndRestart runAtOneAndTwoThreadsAndRestarted(const Scene& sc,
                                                           const ParticleModel& model,
                                                           const std::string& tag) {
  namespace fs = std::filesystem;
  auto dir = [&tag](const std::string& name) {
    const fs::path d = fs::path(::testing::TempDir()) / ("shiprk_" + tag + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  };
  auto options = [](const fs::path& d, int threads) {
    RunOptions o;
    o.resultsPath = (d / "results.h5").string();
    o.checkpointPath = (d / "checkpoint.h5").string();
    o.threads = threads;
    o.quiet = true;
    return o;
  };
  ThreadsAndRestart runs{dir("one"), dir("two"), dir("cut")};
  const RunInfo whole = runAnalysis(sc, model, options(runs.one, 1));
  EXPECT_EQ(whole.status, "complete");
  runAnalysis(sc, model, options(runs.two, 2));
  RunOptions o = options(runs.cut, 1);
  o.stopAfterStep = 137;
  runAnalysis(sc, model, o);
  o.stopAfterStep = 0;
  o.restart = true;
  const RunInfo rest = runAnalysis(sc, model, o);
  EXPECT_EQ(rest.restartedFrom, 137);
  return runs;
}

inline bool sameBits(const std::vector<double>& a, const std::vector<double>& c) {
  return a.size() == c.size() &&
         (a.empty() || std::memcmp(a.data(), c.data(), a.size() * sizeof(double)) == 0);
}

/// The 2-thread and the restarted run against the 1-thread one, to the bit: every frame's
/// displacement and plastic strain, the internal, hourglass and kinetic energy histories.
inline void expectTheSameBits(const ThreadsAndRestart& runs) {
  ResultsReader r1((runs.one / "results.h5").string());
  const History& h1 = r1.history();
  for (const std::filesystem::path& other : {runs.two, runs.cut}) {
    ResultsReader r2((other / "results.h5").string());
    ASSERT_EQ(r1.numFrames(), r2.numFrames());
    for (std::size_t i = 0; i < r1.numFrames(); ++i) {
      EXPECT_TRUE(sameBits(r1.frame(i).displacement, r2.frame(i).displacement)) << other << i;
      EXPECT_TRUE(sameBits(r1.frame(i).plasticStrainMax, r2.frame(i).plasticStrainMax)) << other;
    }
    const History& h2 = r2.history();
    EXPECT_TRUE(sameBits(h1.internalEnergy, h2.internalEnergy)) << other;
    EXPECT_TRUE(sameBits(h1.hourglassEnergy, h2.hourglassEnergy)) << other;
    EXPECT_TRUE(sameBits(h1.kineticEnergy, h2.kineticEnergy)) << other;
  }
}

}  // namespace shiprk
