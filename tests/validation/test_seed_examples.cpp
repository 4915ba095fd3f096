// The seed's examples (Peng et al. 2019, Sections 4.1–4.4): the comparison machinery, the scenes of
// ship-models/validation/, and the runs that fit the default test time (label validation).
// The quasi-static runs (§4.3, §4.4) are in tests/validation_slow/ (label slow).
// docs/validation.md has the numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"
#include "shiprk/post.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "validation/compare.hpp"
#include "validation/seed_runs.hpp"

namespace shiprk::validation {
namespace {

namespace fs = std::filesystem;

std::string writeTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(::testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p.string();
}

// ---- machinery ---------------------------------------------------------------------------

TEST(CompareCsv, ReadsNamedColumnsWithScaleAndEitherSeparator) {
  const std::string p = writeTemp("cmp_ok.csv",
                                  "time_s, ux_m ,uz_m\n"
                                  "0,1,-2\n"
                                  "1e-3;2;-4.5\r\n"
                                  "\n"
                                  "2e-3,3,-5\n");
  const Curve c = readCsvColumns(p, "time_s", "uz_m", -1e3);
  ASSERT_EQ(c.t.size(), 3u);
  EXPECT_DOUBLE_EQ(c.t[1], 1e-3);
  EXPECT_DOUBLE_EQ(c.v[0], 2000.0);
  EXPECT_DOUBLE_EQ(c.v[1], 4500.0);
  EXPECT_DOUBLE_EQ(c.v[2], 5000.0);
}

TEST(CompareCsv, ReportsMissingColumnBadNumberAndTimeOrder) {
  const std::string p = writeTemp("cmp_bad.csv", "time_s,w_m\n0,1\n1,x2\n");
  try {
    readCsvColumns(p, "time_s", "uz_m");
    FAIL() << "missing column accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("time_s, w_m"), std::string::npos) << e.what();
  }
  try {
    readCsvColumns(p, "time_s", "w_m");
    FAIL() << "bad number accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'x2'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
  }
  const std::string q = writeTemp("cmp_order.csv", "time_s,w_m\n0,1\n0,2\n");
  EXPECT_THROW(readCsvColumns(q, "time_s", "w_m"), Error);
  EXPECT_THROW(readCsvColumns(writeTemp("cmp_empty.csv", "time_s,w_m\n"), "time_s", "w_m"), Error);
}

// The FE reference's own summary (plate_summary_ss-movable_5ms.csv, QEPH 64²) must come out of
// its curve: peak and time exactly (7 digits written), min and max over 2.5–5 ms exactly, the
// mean within 0.1% (the summary's mean is a sample mean, ours a time average).
TEST(CompareCsv, PeakAndWindowReproduceTheReferenceSummary) {
  const std::string dir =
      std::string(SHIPRK_SOURCE_DIR) + "/tests/validation/reference-data/plate-step-pressure/";
  const Curve c = readCsvColumns(dir + "qeph_64x64_ss-movable_5ms.csv", "time_s", "w_centre_m");
  const Peak pk = peakOf(c);
  EXPECT_NEAR(pk.value, 0.0585497, 1e-7);
  EXPECT_NEAR(pk.t, 0.00153004, 1e-8);
  const WindowStats w = windowOf(c, 2.5e-3, 5e-3);
  EXPECT_NEAR(w.min, 0.0557054, 1e-7);
  EXPECT_NEAR(w.max, 0.0580627, 1e-7);
  EXPECT_NEAR(w.mean, 0.0568252, 1e-3 * 0.0568252);
}

TEST(CompareCurve, WindowMeanIsATimeAverage) {
  // 1 + sin over whole periods, sampled unevenly: the time average is 1.
  Curve c;
  for (int i = 0; i <= 4000; ++i) {
    const double s = i / 4000.0, t = 2.0 * s * s;  // denser near t = 0
    c.t.push_back(t);
    c.v.push_back(1.0 + std::sin(2.0 * M_PI * t));
  }
  const WindowStats w = windowOf(c, 0.0, 2.0);
  EXPECT_NEAR(w.mean, 1.0, 1e-5);
  EXPECT_NEAR(w.max, 2.0, 1e-5);
  EXPECT_NEAR(w.min, 0.0, 1e-5);
  EXPECT_THROW(windowOf(c, 5.0, 6.0), Error);
  EXPECT_NEAR(valueAt(c, 0.25), 2.0, 1e-5);
  EXPECT_DOUBLE_EQ(percentDifference(72.3, 59.0), 100.0 * 13.3 / 59.0);
}

TEST(ConvergenceOrder, RecoversTheOrderOfSyntheticData) {
  auto f = [](double h, double p) { return 0.059 + 0.3 * std::pow(h, p); };
  for (double p : {0.7, 1.0, 2.0, 3.5}) {
    // constant ratio: the closed form ln(|f1 − f2| / |f2 − f3|) / ln r
    const double h1 = 0.25, h2 = 0.125, h3 = 0.0625;
    const ConvergenceOrder o = observedOrder(f(h1, p), f(h2, p), f(h3, p), h1, h2, h3);
    EXPECT_NEAR(o.p, p, 1e-8) << "r = 2";
    const double closed =
        std::log(std::fabs((f(h1, p) - f(h2, p)) / (f(h2, p) - f(h3, p)))) / std::log(2.0);
    EXPECT_NEAR(o.p, closed, 1e-8);
    EXPECT_FALSE(o.oscillatory);
    // the plate's unequal ratios: 5², 9², 27² particles, h = a/4, a/8, a/26
    const ConvergenceOrder u =
        observedOrder(f(1.0 / 4, p), f(1.0 / 8, p), f(1.0 / 26, p), 1.0 / 4, 1.0 / 8, 1.0 / 26);
    EXPECT_NEAR(u.p, p, 1e-8) << "r = 2, 3.25";
  }
}

TEST(ConvergenceOrder, FlagsOscillationAndDivergence) {
  const ConvergenceOrder osc = observedOrder(1.0, 0.5, 0.625, 0.4, 0.2, 0.1);
  EXPECT_TRUE(osc.oscillatory);
  EXPECT_NEAR(osc.p, 2.0, 1e-8);  // magnitudes 0.5 and 0.125
  // error growing with refinement: no positive order
  EXPECT_TRUE(std::isnan(observedOrder(1.0, 1.1, 1.4, 0.4, 0.2, 0.1).p));
  EXPECT_TRUE(std::isnan(observedOrder(1.0, 1.0, 1.0, 0.4, 0.2, 0.1).p));
  EXPECT_THROW(observedOrder(1, 2, 3, 0.1, 0.2, 0.4), Error);
}

// ---- scenes ------------------------------------------------------------------------------

struct SceneCase {
  const char* file;
  std::size_t particlesMin, particlesMax;  // exact for the structured plates; the unstructured
                                           // panel and hemisphere within a few percent
  bool expectThicknessWarning;             // the dimensionless hemisphere
};

class SeedScene : public ::testing::TestWithParam<SceneCase> {};

// Every scene parses, meshes to the particle count it states, and its boundary conditions,
// loads and gauges resolve on the model (solver set-up only, no integration).
TEST_P(SeedScene, ParsesMeshesAndSetsUp) {
  const SceneCase& sc = GetParam();
  const Scene scene = parseScene(sceneFile(sc.file));
  bool thicknessWarning = false;
  for (const auto& w : scene.warnings) {
    std::printf("  warning: %s\n", w.c_str());
    thicknessWarning = thicknessWarning || w.find("thickness") != std::string::npos;
  }
  EXPECT_EQ(thicknessWarning, sc.expectThicknessWarning);
  const ParticleModel model = buildModel(scene);
  std::printf("  %s: %zu particles\n", sc.file, model.numParticles());
  EXPECT_GE(model.numParticles(), sc.particlesMin);
  EXPECT_LE(model.numParticles(), sc.particlesMax);
  if (std::string(sc.file).rfind("hemisphere", 0) == 0) {
    // the quarter model with the 18° polar hole: nothing above the hole's edge or outside
    // 0 ≤ azimuth ≤ 90°, and the hole's edge is reached
    const double zHole = 10.0 * std::cos(18.0 * M_PI / 180.0);
    double zMax = -1.0;
    for (std::size_t i = 0; i < model.numParticles(); ++i) {
      EXPECT_GE(model.x[i], -1e-9);
      EXPECT_GE(model.y[i], -1e-9);
      zMax = std::max(zMax, model.z[i]);
    }
    EXPECT_NEAR(zMax, zHole, 1e-6);
  }
  RunOptions o;
  o.quiet = true;
  o.checkOnly = true;
  o.resultsPath = (fs::path(::testing::TempDir()) / "check.h5").string();
  EXPECT_NO_THROW(runAnalysis(scene, model, o));
}

INSTANTIATE_TEST_SUITE_P(
    Validation, SeedScene,
    ::testing::Values(SceneCase{"plate-4.1-5x5.yaml", 25, 25, false},
                      SceneCase{"plate-4.1-9x9.yaml", 81, 81, false},
                      SceneCase{"plate-4.1-27x27.yaml", 729, 729, false},
                      SceneCase{"morino-panel-coarse.yaml", 540, 570, false},
                      SceneCase{"morino-panel-fine.yaml", 2200, 2300, false},
                      SceneCase{"plate-inflation-4.3.yaml", 2401, 2401, false},
                      SceneCase{"hemisphere-4.4-inward.yaml", 2595, 3171, true},
                      SceneCase{"hemisphere-4.4-outward.yaml", 2595, 3171, true}),
    [](const auto& p) {
      std::string n = p.param.file;
      n = n.substr(0, n.find(".yaml"));
      for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return n;
    });

// ---- the runs (about a minute each on one core) ---------------------------------------------

// §4.1 at 5², 9², 27² to 5 ms. The criterion, at the seed's finest plate (27²): peak
// centre deflection and its mean over 2.5–5 ms (the residual about which the plate oscillates)
// within 5% of the FE reference (QEPH 128²). Also the seed's finding that the plate converges
// towards the FE answer (each refinement closer; with the default tangent hourglass stiffness and
// its floor, 5²/9²/27² are −27%/−9%/−0.2% in peak, docs/validation.md), and the
// gauge CSV written by post, read back with the comparison tool, must equal the results file's
// history. Observed orders printed (h = a/4, a/8, a/26).
TEST(SeedPlate41, FinestPlateWithinFivePercentOfFe) {
  const FeRef ref = plateReference();
  const char* files[3] = {"plate-4.1-5x5.yaml", "plate-4.1-9x9.yaml", "plate-4.1-27x27.yaml"};
  PlateNumbers n[3];
  for (int k = 0; k < 3; ++k) {
    const SeedRun run = runScene(files[k], 1);
    const Curve w = gaugeCurve(run.history, "centre", 2, -1.0);
    n[k] = plateNumbers(w);
    printPlate(files[k], n[k], ref);
    std::printf("      %ld steps, dt %.3g s (stable %.3g s), %.1f s wall\n", run.info.steps,
                run.info.timeStep, run.info.stableTimeStep, run.info.wallSeconds);
    if (k == 0) {
      PostOptions po;
      po.outDir = (fs::path(::testing::TempDir()) / "post41").string();
      po.writeVtk = false;
      po.writePictures = false;
      po.stem = "p";
      postProcess(run.resultsPath, po);
      const Curve csv = readCsvColumns(po.outDir + "/p_gauge_centre.csv", "time_s", "uz_m", -1.0);
      ASSERT_EQ(csv.t.size(), w.t.size());
      for (std::size_t i = 0; i < w.t.size(); i += 97) EXPECT_NEAR(csv.v[i], w.v[i], 1e-9);
    }
  }
  const double a = 0.254;
  const ConvergenceOrder pPeak =
      observedOrder(n[0].peak.value, n[1].peak.value, n[2].peak.value, a / 4, a / 8, a / 26);
  const ConvergenceOrder pMean =
      observedOrder(n[0].window.mean, n[1].window.mean, n[2].window.mean, a / 4, a / 8, a / 26);
  std::printf("[4.1] observed order: peak p = %.2f%s, mean p = %.2f%s\n", pPeak.p,
              pPeak.oscillatory ? " (oscillatory)" : "", pMean.p,
              pMean.oscillatory ? " (oscillatory)" : "");
  for (int k = 1; k < 3; ++k) {
    EXPECT_LT(std::fabs(n[k].peak.value - ref.peak), std::fabs(n[k - 1].peak.value - ref.peak));
    EXPECT_LT(std::fabs(n[k].window.mean - ref.mean), std::fabs(n[k - 1].window.mean - ref.mean));
  }
  EXPECT_LT(std::fabs(percentDifference(n[2].peak.value, ref.peak)), 5.0);
  EXPECT_LT(std::fabs(percentDifference(n[2].window.mean, ref.mean)), 5.0);
}

// §4.2 coarse (555 particles) and fine (2251; the seed's finest had 2242) to 1 ms, crown gauge near
// z = 0.167 m. The criterion on the fine model: peak and permanent set (mean over
// 0.6–1.0 ms) within 5% of the FE 64 × 112 QEPH run.
TEST(SeedMorino42, FinePanelWithinFivePercentOfFe) {
  const MorinoNumbers ref = morinoReference();
  MorinoNumbers n[2];
  const char* files[2] = {"morino-panel-coarse.yaml", "morino-panel-fine.yaml"};
  for (int k = 0; k < 2; ++k) {
    const SeedRun run = runScene(files[k], 1);
    n[k] = morinoNumbers(gaugeCurve(run.history, "crown_z167", 1, -1.0));
    printMorino(files[k], n[k], run);
    std::printf("      %ld steps, dt %.3g s, %.1f s wall\n", run.info.steps, run.info.timeStep,
                run.info.wallSeconds);
  }
  EXPECT_LT(std::fabs(percentDifference(n[1].peak.value, ref.peak.value)), 5.0);
  EXPECT_LT(std::fabs(percentDifference(n[1].window.mean, ref.window.mean)), 5.0);
}

}  // namespace
}  // namespace shiprk::validation
