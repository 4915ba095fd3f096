// Checkpoints of the explicit loop (solver/src/checkpoint.cpp, docs/reliability.md): a run
// stopped after a checkpoint and continued gives the bits of an uninterrupted run; checkpoints
// of another scene or model, corrupted ones and write failures are handled as documented.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "checkpoint.hpp"
#include "shiprk/error.hpp"
#include "shiprk/material_model.hpp"
#include "shiprk/results.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"

namespace fs = std::filesystem;

namespace shiprk {
namespace {

Material plasticSteel() {
  Material m;
  m.name = "steel";
  m.youngsModulus = 210e9;
  m.poissonRatio = 0.3;
  m.density = 7800.0;
  m.yieldStress = 235e6;
  m.isotropicHardening = 250e6;
  return m;
}

// Jittered plastic plate under pressure: every part of the state (plastic material states,
// hourglass resultants, fibers, external forces of the follower pressure) matters.
struct Case {
  ParticleModel model;
  Scene scene;
  explicit Case(const Material& material = plasticSteel())
      : model(makePlateModel(9, 9, 1.0, 1.0, 0.01, material, 0.25, 5)) {
    scene.path = "test-scene";
    scene.text = "checkpoint test scene";
    scene.hash = "0123456789abcdef";
    scene.solver.thicknessPoints = 3;
    BoundarySpec b;
    b.type = "simply_supported";
    b.region.set = "edges";
    scene.boundaries.push_back(b);
    scene.output.gauges.push_back({"centre", {0.5, 0.5, 0.0}});
    scene.output.gauges.push_back({"side", {0.25, 0.5, 0.0}});
    LoadSpec p;
    p.type = "pressure";
    p.params.numbers["magnitude"] = 5e7;
    scene.loads.push_back(p);
    const double dt = 1.5e-6;  // stable step 1.985e-6 s
    scene.solver.timeStep = dt;
    scene.solver.endTime = 300 * dt;
    scene.solver.checkpointSteps = 50;
    scene.output.interval = 40 * dt;
    scene.output.historyInterval = 7 * dt;
  }
};

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("shiprk_checkpoint_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

RunOptions options(const fs::path& dir, bool checkpoints = true) {
  RunOptions o;
  o.resultsPath = (dir / "results.h5").string();
  if (checkpoints) o.checkpointPath = (dir / "checkpoint.h5").string();
  o.quiet = true;
  return o;
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void expectSameResults(const std::string& pa, const std::string& pb) {
  ResultsReader a(pa), b(pb);
  ASSERT_EQ(a.numFrames(), b.numFrames());
  EXPECT_GE(a.numFrames(), 5u);
  for (std::size_t i = 0; i < a.numFrames(); ++i) {
    const Frame fa = a.frame(i), fb = b.frame(i);
    EXPECT_EQ(fa.time, fb.time) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.displacement, fb.displacement)) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.velocity, fb.velocity)) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.fiber, fb.fiber)) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.plasticStrainMax, fb.plasticStrainMax)) << "frame " << i;
    EXPECT_TRUE(sameBits(fa.misesMid, fb.misesMid)) << "frame " << i;
  }
  const History &ha = a.history(), &hb = b.history();
  EXPECT_TRUE(sameBits(ha.time, hb.time));
  EXPECT_TRUE(sameBits(ha.kineticEnergy, hb.kineticEnergy));
  EXPECT_TRUE(sameBits(ha.internalEnergy, hb.internalEnergy));
  EXPECT_TRUE(sameBits(ha.plasticDissipation, hb.plasticDissipation));
  EXPECT_TRUE(sameBits(ha.externalWork, hb.externalWork));
  EXPECT_TRUE(sameBits(ha.hourglassEnergy, hb.hourglassEnergy));
  EXPECT_TRUE(sameBits(ha.rotationalKineticEnergy, hb.rotationalKineticEnergy));
  EXPECT_EQ(ha.hourglassEnergy.size(), ha.time.size());
  ASSERT_EQ(ha.gaugeDisplacement.size(), hb.gaugeDisplacement.size());
  for (std::size_t g = 0; g < ha.gaugeDisplacement.size(); ++g) {
    EXPECT_TRUE(sameBits(ha.gaugeDisplacement[g], hb.gaugeDisplacement[g])) << "gauge " << g;
    EXPECT_TRUE(sameBits(ha.gaugeVelocity[g], hb.gaugeVelocity[g])) << "gauge " << g;
  }
  EXPECT_EQ(a.info().energyImbalance, b.info().energyImbalance);
  EXPECT_EQ(a.info().steps, b.info().steps);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Checkpoint, StoppedAndContinuedRunGivesTheBitsOfAnUninterruptedOne) {
  const Case c;
  const fs::path plain = freshDir("plain"), ref = freshDir("ref"), cut = freshDir("cut");
  runAnalysis(c.scene, c.model, options(plain, false));
  const RunInfo whole = runAnalysis(c.scene, c.model, options(ref));
  EXPECT_EQ(whole.status, "complete");
  EXPECT_FALSE(fs::exists(ref / "checkpoint.h5"));  // removed once the results are complete
  EXPECT_FALSE(fs::exists(ref / "checkpoint-frames"));
  // Spooled frames give the same results file as frames written straight into it.
  expectSameResults((plain / "results.h5").string(), (ref / "results.h5").string());

  RunOptions o = options(cut);
  o.stopAfterStep = 137;  // between checkpoints, a frame and history samples since the last
  const RunInfo stopped = runAnalysis(c.scene, c.model, o);
  EXPECT_EQ(stopped.signal, SIGTERM);
  EXPECT_EQ(stopped.steps, 137);
  EXPECT_NE(stopped.status.find("stopped: SIGTERM at step 137 of 300"), std::string::npos)
      << stopped.status;
  EXPECT_TRUE(fs::exists(cut / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(cut / "results.h5"));  // no half-written results
  EXPECT_NE(describeCheckpoint((cut / "checkpoint.h5").string()).find("step 137 of 300"),
            std::string::npos);

  o.stopAfterStep = 0;
  o.restart = true;
  const RunInfo rest = runAnalysis(c.scene, c.model, o);
  EXPECT_EQ(rest.status, "complete");
  EXPECT_EQ(rest.restartedFrom, 137);
  EXPECT_FALSE(fs::exists(cut / "checkpoint.h5"));
  expectSameResults((ref / "results.h5").string(), (cut / "results.h5").string());
}

// The same with a material of the registry whose state is not j2's: the tabulated steel (history
// ṙ) with the RTCL criterion (history: its damage), 8 doubles per thickness point.
TEST(Checkpoint, TabulatedSteelWithRtclDamageContinuesBitForBit) {
  Material m = plasticSteel();
  m.type = "tabulated";
  m.parameters["flow_curve"] = {0.0, 235e6, 0.01, 260e6, 0.1, 330e6};
  m.cowperSymondsC = 40.4;
  m.cowperSymondsP = 5.0;
  m.failure = "rtcl";
  m.failureParameters["critical_strain"] = 0.02;
  m.failureStrain = 0.02 * 1.65 / std::exp(1.0);
  ASSERT_EQ(materialLayout({m}).stride, 8);
  const Case c(m);
  const fs::path ref = freshDir("rtcl_ref"), cut = freshDir("rtcl_cut");
  const RunInfo whole = runAnalysis(c.scene, c.model, options(ref));
  EXPECT_EQ(whole.status, "complete");
  RunOptions o = options(cut);
  o.stopAfterStep = 137;
  runAnalysis(c.scene, c.model, o);
  o.stopAfterStep = 0;
  o.restart = true;
  const RunInfo rest = runAnalysis(c.scene, c.model, o);
  EXPECT_EQ(rest.status, "complete");
  EXPECT_EQ(rest.restartedFrom, 137);
  expectSameResults((ref / "results.h5").string(), (cut / "results.h5").string());
  // The run is plastic, so the damage history is not trivially zero.
  ResultsReader r((ref / "results.h5").string());
  const Frame last = r.frame(r.numFrames() - 1);
  double rmax = 0.0;
  for (double x : last.plasticStrainMax) rmax = std::max(rmax, x);
  std::printf("largest plastic strain %.4f\n", rmax);
  EXPECT_GT(rmax, 0.0);
}

TEST(Checkpoint, RefusesAnotherSceneOrModelAndAStartOverIt) {
  const Case c;
  const fs::path d = freshDir("refuse");
  RunOptions o = options(d);
  o.stopAfterStep = 60;
  ASSERT_EQ(runAnalysis(c.scene, c.model, o).signal, SIGTERM);
  o.stopAfterStep = 0;

  // Without --restart the run would lose the checkpoint: refused.
  EXPECT_NE(errorOf([&] { runAnalysis(c.scene, c.model, o); }).find("continue it with --restart"),
            std::string::npos);
  o.restart = true;
  Scene other = c.scene;
  other.hash = "fedcba9876543210";
  const std::string e1 = errorOf([&] { runAnalysis(other, c.model, o); });
  EXPECT_NE(e1.find("written for another scene"), std::string::npos) << e1;
  ParticleModel thicker = c.model;
  thicker.memberThickness[0] *= 1.01;
  const std::string e2 = errorOf([&] { runAnalysis(c.scene, thicker, o); });
  EXPECT_NE(e2.find("written for another particle model"), std::string::npos) << e2;
  Scene smallerStep = c.scene;
  smallerStep.solver.timeStep = 1e-6;
  smallerStep.solver.endTime = 600e-6;
  // (Same scene hash on purpose: the step plan is checked on its own.)
  const std::string e3 = errorOf([&] { runAnalysis(smallerStep, c.model, o); });
  EXPECT_NE(e3.find("differs from this run's (600 steps of"), std::string::npos) << e3;
  // The refusals left the checkpoint as it was: it still continues.
  EXPECT_EQ(runAnalysis(c.scene, c.model, o).status, "complete");

  const fs::path none = freshDir("none");
  RunOptions r = options(none);
  r.restart = true;
  EXPECT_NE(errorOf([&] { runAnalysis(c.scene, c.model, r); }).find("no checkpoint to restart"),
            std::string::npos);
}

TEST(Checkpoint, CorruptedCheckpointIsRefused) {
  const Case c;
  const fs::path d = freshDir("corrupt");
  RunOptions o = options(d);
  o.stopAfterStep = 60;
  ASSERT_EQ(runAnalysis(c.scene, c.model, o).signal, SIGTERM);
  const fs::path cp = d / "checkpoint.h5";
  {
    std::fstream f(cp, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(fs::file_size(cp) / 2));
    char b = 0;
    f.read(&b, 1);
    f.seekp(static_cast<std::streamoff>(fs::file_size(cp) / 2));
    b = static_cast<char>(b ^ 0x10);
    f.write(&b, 1);
  }
  o.stopAfterStep = 0;
  o.restart = true;
  const std::string e = errorOf([&] { runAnalysis(c.scene, c.model, o); });
  EXPECT_NE(e.find("checkpoint.h5: checksum mismatch: the file is corrupted"), std::string::npos)
      << e;
}

// A write that fails like a full disk (the SHIPRK_FAIL_WRITE_AFTER_BYTES hook) stops the run
// with a WriteError; the last checkpoint is intact and continues to the same bits.
TEST(Checkpoint, WriteFailureLeavesTheLastCheckpointIntact) {
  const Case c;
  const fs::path ref = freshDir("wf_ref"), d = freshDir("wf");
  runAnalysis(c.scene, c.model, options(ref));
  RunOptions o = options(d);
  o.stopAfterStep = 75;
  ASSERT_EQ(runAnalysis(c.scene, c.model, o).signal, SIGTERM);
  o.stopAfterStep = 0;
  o.restart = true;
  // The next file written (the frame at step 80) takes the process past the limit.
  ::setenv("SHIPRK_FAIL_WRITE_AFTER_BYTES", std::to_string(bytesWritten() + 100).c_str(), 1);
  std::string e;
  try {
    runAnalysis(c.scene, c.model, o);
  } catch (const WriteError& ex) {
    e = ex.what();
  }
  ::unsetenv("SHIPRK_FAIL_WRITE_AFTER_BYTES");
  EXPECT_NE(e.find("write failed: "), std::string::npos) << e;
  EXPECT_NE(e.find("No space left on device"), std::string::npos) << e;
  EXPECT_NE(
      e.find("the last checkpoint " + (d / "checkpoint.h5").string() + " (step 75) is intact"),
      std::string::npos)
      << e;
  EXPECT_FALSE(fs::exists(d / "results.h5"));
  EXPECT_FALSE(fs::exists(d / "checkpoint-frames" / "frame-000002.h5.tmp"));
  EXPECT_NE(describeCheckpoint((d / "checkpoint.h5").string()).find("step 75 of 300"),
            std::string::npos);
  EXPECT_EQ(runAnalysis(c.scene, c.model, o).status, "complete");
  expectSameResults((ref / "results.h5").string(), (d / "results.h5").string());
}

TEST(Checkpoint, ModelFingerprintSeesEveryChange) {
  const Case c;
  const std::string h = modelFingerprint(c.model);
  EXPECT_EQ(h.size(), 16u);
  EXPECT_EQ(h, modelFingerprint(c.model));
  ParticleModel m = c.model;
  m.x[3] = std::nextafter(m.x[3], 1.0);
  EXPECT_NE(modelFingerprint(m), h);
  m = c.model;
  m.materials[0].yieldStress *= 1.5;
  EXPECT_NE(modelFingerprint(m), h);
  m = c.model;
  m.particleSets["edges"].pop_back();
  EXPECT_NE(modelFingerprint(m), h);
  m = c.model;
  m.materials[0].type = "tabulated";
  EXPECT_NE(modelFingerprint(m), h);
  m = c.model;
  m.materials[0].failure = "gl";
  EXPECT_NE(modelFingerprint(m), h);
  m = c.model;
  m.materials[0].parameters["flow_curve"] = {0.0, 235e6};
  EXPECT_NE(modelFingerprint(m), h);
  m = c.model;
  m.materials[0].failureParameters["critical_strain"] = 0.1;
  EXPECT_NE(modelFingerprint(m), h);
}

}  // namespace
}  // namespace shiprk
