// The pieces of `shiprk study` that need no solver: the scene key override, the Pareto front,
// the observed order, the recommendation, the CSV. The real study runs in tests/cli.
#include <gtest/gtest.h>
#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>

#include "post_fixtures.hpp"
#include "post_internal.hpp"
#include "shiprk/error.hpp"
#include "shiprk/study.hpp"

namespace shiprk {
namespace {

const char* kScene = R"(# a comment
title: test
resolution: {spacing: 0.02, grading: 1.3}
solver:
  end_time: 3e-3
  thickness_points: 3
output:
  gauges: [{name: centre, position: [0.5, 0.3, 0]}]
)";

TEST(StudyOverride, SetsNestedKeyAndKeepsTheRest) {
  const std::string out = overrideSceneKey(kScene, "resolution.spacing", "0.015");
  const YAML::Node n = YAML::Load(out);
  EXPECT_DOUBLE_EQ(n["resolution"]["spacing"].as<double>(), 0.015);
  EXPECT_DOUBLE_EQ(n["resolution"]["grading"].as<double>(), 1.3);
  EXPECT_EQ(n["title"].as<std::string>(), "test");
  EXPECT_DOUBLE_EQ(n["solver"]["end_time"].as<double>(), 3e-3);
  EXPECT_EQ(n["solver"]["thickness_points"].as<int>(), 3);
  EXPECT_EQ(n["output"]["gauges"][0]["name"].as<std::string>(), "centre");
  EXPECT_DOUBLE_EQ(n["output"]["gauges"][0]["position"][1].as<double>(), 0.3);
}

TEST(StudyOverride, AddsMissingKeyAndMap) {
  const YAML::Node a = YAML::Load(overrideSceneKey(kScene, "solver.support_factor", "2.5"));
  EXPECT_DOUBLE_EQ(a["solver"]["support_factor"].as<double>(), 2.5);
  EXPECT_EQ(a["solver"]["thickness_points"].as<int>(), 3);
  const YAML::Node b = YAML::Load(overrideSceneKey(kScene, "extra.deep.key", "7"));
  EXPECT_EQ(b["extra"]["deep"]["key"].as<int>(), 7);
  EXPECT_DOUBLE_EQ(b["resolution"]["spacing"].as<double>(), 0.02);
}

TEST(StudyOverride, RefusesWhatItCannotSet) {
  EXPECT_THROW(overrideSceneKey(kScene, "title.sub", "1"), StudyKeyError);      // title is a scalar
  EXPECT_THROW(overrideSceneKey(kScene, "output.gauges", "1"), StudyKeyError);  // a list
  EXPECT_THROW(overrideSceneKey(kScene, "resolution..spacing", "1"), StudyKeyError);
  EXPECT_THROW(overrideSceneKey(kScene, "output.gauges[0", "1"), StudyKeyError);
  EXPECT_THROW(overrideSceneKey("a: [1, 2", "a", "1"), Error);  // not YAML
}

const char* kListScene = R"(title: lists
geometry:
  - {type: plate, name: deck, size: [1, 2], thickness: 0.01, material: st}
  - {type: plate, name: side, size: [1, 1], thickness: 0.008, material: st}
loads:
  - {type: cabin_blast, charge_position: [0.7, 0.25, 0.75], charge_mass: 0.02,
     components: [deck]}
)";

TEST(StudyOverride, ListItemsVectorComponentsAndNames) {
  bool created = true;
  YAML::Node a = YAML::Load(overrideSceneKey(kListScene, "loads[0].charge_mass", "0.05", &created));
  EXPECT_FALSE(created);
  EXPECT_DOUBLE_EQ(a["loads"][0]["charge_mass"].as<double>(), 0.05);
  EXPECT_DOUBLE_EQ(a["loads"][0]["charge_position"][2].as<double>(), 0.75);
  EXPECT_EQ(a["loads"][0]["components"][0].as<std::string>(), "deck");
  a = YAML::Load(overrideSceneKey(kListScene, "loads[0].charge_position[2]", "0.6"));
  EXPECT_DOUBLE_EQ(a["loads"][0]["charge_position"][2].as<double>(), 0.6);
  EXPECT_DOUBLE_EQ(a["loads"][0]["charge_position"][1].as<double>(), 0.25);
  EXPECT_EQ(a["loads"][0]["charge_position"].size(), 3u);
  a = YAML::Load(overrideSceneKey(kListScene, "geometry[1].thickness", "0.012"));
  EXPECT_DOUBLE_EQ(a["geometry"][1]["thickness"].as<double>(), 0.012);
  EXPECT_DOUBLE_EQ(a["geometry"][0]["thickness"].as<double>(), 0.01);
  a = YAML::Load(overrideSceneKey(kListScene, "geometry.deck.thickness", "0.02"));
  EXPECT_DOUBLE_EQ(a["geometry"][0]["thickness"].as<double>(), 0.02);
  EXPECT_DOUBLE_EQ(a["geometry"][1]["thickness"].as<double>(), 0.008);
  a = YAML::Load(overrideSceneKey(kListScene, "loads.0.charge_position.0", "0.5"));
  EXPECT_DOUBLE_EQ(a["loads"][0]["charge_position"][0].as<double>(), 0.5);
  overrideSceneKey(kListScene, "geometry[0].origin_z", "1", &created);
  EXPECT_TRUE(created);
}

TEST(StudyOverride, UnknownPathNamesWhatIsThere) {
  auto message = [](const std::string& key) {
    try {
      overrideSceneKey(kListScene, key, "1");
    } catch (const StudyKeyError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string a = message("loads[3].charge_mass");
  EXPECT_NE(a.find("loads[3].charge_mass"), std::string::npos) << a;
  EXPECT_NE(a.find("1 items"), std::string::npos) << a;
  const std::string b = message("geometry.hull.thickness");
  EXPECT_NE(b.find("no entry named 'hull'"), std::string::npos) << b;
  EXPECT_NE(b.find("deck, side"), std::string::npos) << b;
  const std::string c = message("loads[0].charge_position[5]");
  EXPECT_NE(c.find("3 items"), std::string::npos) << c;
  const std::string d = message("loads[0].charge_mass.x");
  EXPECT_NE(d.find("single value"), std::string::npos) << d;
}

TEST(StudyOverride, TheRealSceneStillParsesWithTheNewValue) {
  const std::string path = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/cli_small_plate.yaml";
  std::ifstream in(path);
  std::stringstream buf;
  buf << in.rdbuf();
  const Scene s = parseSceneText(overrideSceneKey(buf.str(), "resolution.spacing", "0.0635"), path);
  EXPECT_DOUBLE_EQ(s.resolution.spacing, 0.0635);
  EXPECT_DOUBLE_EQ(s.solver.endTime, 3e-4);
  ASSERT_EQ(s.output.gauges.size(), 1u);
  EXPECT_EQ(s.output.gauges[0].name, "centre");
  // A value the scene's validation refuses is refused after the override too.
  EXPECT_THROW(parseSceneText(overrideSceneKey(buf.str(), "solver.thickness_points", "4"), path),
               Error);
}

TEST(StudyPareto, KeepsOnlyTheUndominated) {
  //                     0     1     2     3     4
  const std::vector<double> cost = {1.0, 2.0, 3.0, 4.0, 2.5};
  const std::vector<double> err = {10.0, 5.0, 6.0, 1.0, 5.0};
  // 2 is dominated by 1 (cheaper and better); 4 by 1 (cheaper, equally good).
  EXPECT_EQ(paretoFront(cost, err), (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_EQ(paretoFront({3.0}, {1.0}), (std::vector<std::size_t>{0}));
  // Equal points dominate neither.
  EXPECT_EQ(paretoFront({1.0, 1.0}, {2.0, 2.0}), (std::vector<std::size_t>{0, 1}));
}

TEST(StudyOrder, RecoversAKnownOrder) {
  auto f = [](double h, double p) { return 1.0 + 0.5 * std::pow(h, p); };
  for (double p : {1.0, 2.0, 3.3}) {
    const auto got = observedOrder(0.04, 0.02, 0.01, f(0.04, p), f(0.02, p), f(0.01, p));
    ASSERT_TRUE(got.has_value()) << p;
    EXPECT_NEAR(*got, p, 1e-9) << "constant ratio 2";
    // Unequal ratios (the plate's 9², 14², 27²: spacings a/8, a/13, a/26), solved by bisection.
    const double a = 0.254;
    const auto un = observedOrder(a / 8, a / 13, a / 26, f(a / 8, p), f(a / 13, p), f(a / 26, p));
    ASSERT_TRUE(un.has_value()) << p;
    EXPECT_NEAR(*un, p, 1e-6) << "ratios 1.625 and 2";
  }
  // Converging from below works as well (differences negative).
  const auto neg = observedOrder(0.04, 0.02, 0.01, 1 - 0.16, 1 - 0.04, 1 - 0.01);
  ASSERT_TRUE(neg.has_value());
  EXPECT_NEAR(*neg, 2.0, 1e-9);
}

TEST(StudyOrder, NotInTheAsymptoticRange) {
  EXPECT_FALSE(observedOrder(0.04, 0.02, 0.01, 1.0, 1.1, 1.05));  // oscillates
  EXPECT_FALSE(observedOrder(0.04, 0.02, 0.01, 1.0, 1.1, 1.3));   // differences grow
  EXPECT_FALSE(observedOrder(0.04, 0.02, 0.01, 1.0, 1.1, 1.2));   // do not shrink
  EXPECT_FALSE(observedOrder(0.04, 0.02, 0.01, 1.0, 1.0, 1.0));   // no difference at all
  EXPECT_FALSE(observedOrder(0.01, 0.02, 0.04, 1.0, 1.1, 1.15));  // not coarse to fine
}

StudyPoint point(double wall, double maxErr) {
  StudyPoint p;
  p.wallSeconds = wall;
  p.maxErrorPct = maxErr;
  return p;
}

TEST(StudyRecommend, CheapestWithinTolerance) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<StudyPoint> pts = {point(1.0, 8.0), point(3.0, 1.5), point(2.0, 1.9),
                                       point(10.0, nan)};
  EXPECT_EQ(recommend(pts, 2.0, 3), std::optional<std::size_t>(2));
  EXPECT_EQ(recommend(pts, 1.6, 3), std::optional<std::size_t>(1));
  EXPECT_EQ(recommend(pts, 10.0, 3), std::optional<std::size_t>(0));
  EXPECT_FALSE(recommend(pts, 1.0, 3).has_value());  // none; the reference (NaN) never counts
  EXPECT_EQ(recommend(pts, 2.0, 2), std::optional<std::size_t>(1));  // 2 left out: next best
}

TEST(StudyOptionsParse, OutputsAndTolerance) {
  const auto o = parseStudyOutputs("centre:peak, centre:final,energy,damage");
  ASSERT_EQ(o.size(), 4u);
  EXPECT_EQ(o[0].gauge, "centre");
  EXPECT_EQ(o[0].kind, "peak");
  EXPECT_EQ(o[1].label(), "centre:final");
  EXPECT_EQ(o[2].label(), "energy");
  const auto more = parseStudyOutputs("holes,plastic");
  ASSERT_EQ(more.size(), 2u);
  EXPECT_EQ(more[0].label(), "holes");
  EXPECT_EQ(more[1].label(), "plastic");
  EXPECT_THROW(parseStudyOutputs("torn"), Error);
  EXPECT_THROW(parseStudyOutputs("centre:max"), Error);
  EXPECT_THROW(parseStudyOutputs("peak"), Error);
  EXPECT_THROW(parseStudyOutputs(""), Error);
  EXPECT_DOUBLE_EQ(parseTolerancePct("2%"), 2.0);
  EXPECT_DOUBLE_EQ(parseTolerancePct("0.5"), 0.5);
  EXPECT_THROW(parseTolerancePct("two"), Error);
  EXPECT_THROW(parseTolerancePct("-1%"), Error);
}

TEST(StudyCsv, HeaderNamesQuantitiesAndUnits) {
  StudyReport r;
  r.outputs = parseStudyOutputs("centre:peak,energy");
  StudyPoint p = point(1.5, 3.0);
  p.value = 0.02;
  p.particles = 81;
  p.measured = {0.05, 0.1};
  p.peakTime = {1.5e-3, std::numeric_limits<double>::quiet_NaN()};
  p.errorPct = {3.0, 0.1};
  p.pareto = true;
  p.values = {"0.02"};
  r.points = {p};
  r.keys = {"resolution.spacing"};
  r.recommended = 0;
  const std::string path = ::testing::TempDir() + "/study_header.csv";
  writeStudyCsv(r, path);
  std::ifstream in(path);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header,
            "resolution.spacing_m,particles,stress_points,steps,wall_s,mesh_s,centre_peak_m,"
            "centre_peak_time_s,centre_peak_error_pct,energy_imbalance_pct,"
            "energy_imbalance_error_pct,max_error_pct,pareto,recommended,status,message");
  EXPECT_EQ(row, "0.02,81,0,0,1.5,0,0.05,0.0015,3,0.1,0.1,3,1,1,ok,");
}

}  // namespace
}  // namespace shiprk

// runStudy from end to end with a runner that writes synthetic results: the peak follows
// f = 0.05 + 40 h² m exactly, so the observed order is 2 and the errors are known.
namespace shiprk {
namespace {

double peakOf(double h) { return 0.05 + 40.0 * h * h; }

/// A synthetic run in runDir: a 5 × 5 plate whose gauge "centre" rises as a sine to `peak` [m]
/// on its last sample, energy imbalance 0.1 %; the point's cost is wallSeconds.
StudyPoint writeSyntheticRun(const std::string& runDir, double peak, long steps,
                             double wallSeconds) {
  const ParticleModel m = test::makePlate(5, 5, 0.2, 0.2, 0.01);
  // 11 samples, the sine's crest on the last: peak = final = amp.
  const double dt = 1e-4, omega = 0.5 * test::kPi / (10 * dt);
  History hist = test::makeHistory(m, 11, dt, peak, omega);
  hist.gaugeNames[1] = "edge";  // the fixture's "edge/0" is not a storable name
  RunInfo info;
  info.energyImbalance = 1e-3;
  info.steps = steps;
  StudyPoint p;
  p.resultsPath = runDir + "/results.h5";
  ResultsWriter w(p.resultsPath, m);
  w.appendFrame(test::makeFrame(m, 0.0, 0.0));
  w.close(hist, info);
  p.wallSeconds = wallSeconds;
  p.particles = long(m.numParticles());
  p.steps = info.steps;
  return p;
}

/// Grey-level variance of a PNG: 0 for a one-colour picture; axes, markers and text give
/// hundreds (test_pictures).
double pictureVariance(const std::string& path) {
  auto png = vtkSmartPointer<vtkPNGReader>::New();
  png->SetFileName(path.c_str());
  png->Update();
  vtkDataArray* px = png->GetOutput()->GetPointData()->GetScalars();
  if (!px) return -1.0;
  double sum = 0, sum2 = 0;
  const vtkIdType n = px->GetNumberOfTuples();
  for (vtkIdType i = 0; i < n; ++i) {
    const double g = px->GetComponent(i, 0);
    sum += g;
    sum2 += g * g;
  }
  return sum2 / n - (sum / n) * (sum / n);
}

TEST(StudyRun, SyntheticRunsGiveKnownErrorsOrderCsvAndPicture) {
  const std::string dir = test::freshDir("study");
  StudyOptions opt;
  opt.scenePath = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/cli_small_plate.yaml";
  opt.values = {{"0.04", "0.02", "0.01"}};
  opt.outputs = "centre:peak,energy";
  opt.tolerancePct = 30.0;
  opt.outDir = dir;
  opt.width = 600;
  opt.height = 400;
  std::vector<double> seen;
  const auto runner = [&](const Scene& scene, const std::string& runDir, int) {
    const double h = scene.resolution.spacing;
    seen.push_back(h);
    return writeSyntheticRun(runDir, peakOf(h), long(1.0 / h), 1e-4 / (h * h));  // cost ∝ 1/h²
  };
  const StudyReport r = runStudy(opt, runner);
  EXPECT_EQ(seen, (std::vector<double>{0.04, 0.02, 0.01}));  // the override reached the scene
  ASSERT_EQ(r.points.size(), 3u);
  ASSERT_TRUE(r.reference.has_value());
  EXPECT_EQ(*r.reference, 2u);
  const double ref = peakOf(0.01);
  EXPECT_NEAR(r.points[0].measured[0], peakOf(0.04), 1e-9);
  EXPECT_NEAR(r.points[0].errorPct[0], 100 * (peakOf(0.04) - ref) / ref, 1e-6);
  EXPECT_NEAR(r.points[1].errorPct[0], 100 * (peakOf(0.02) - ref) / ref, 1e-6);
  EXPECT_TRUE(std::isnan(r.points[2].errorPct[0]));  // the reference itself
  EXPECT_NEAR(r.points[1].measured[1], 0.1, 1e-12);  // energy imbalance [%]
  EXPECT_NE(r.orderText[0].find("p = 2"), std::string::npos) << r.orderText[0];
  // Errors 111% (0.04: 0.114 vs 0.054 m) and 22% (0.02): 0.02 is the cheapest within 30%.
  ASSERT_TRUE(r.recommended.has_value());
  EXPECT_EQ(*r.recommended, 1u);
  EXPECT_TRUE(r.points[0].pareto);
  EXPECT_TRUE(r.points[1].pareto);
  EXPECT_NE(r.table.find("recommended: resolution.spacing = 0.02"), std::string::npos) << r.table;

  const auto rows = test::readCsv(r.csvPath);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0][0], "resolution.spacing_m");
  EXPECT_EQ(rows[0][6], "centre_peak_m");
  EXPECT_EQ(rows[0][rows[0].size() - 3], "recommended");
  EXPECT_EQ(rows[2][rows[0].size() - 3], "1");
  EXPECT_EQ(rows[2][rows[0].size() - 2], "ok");

  // No display, or one refused for a moment (Xvfb resets when a client disconnects): skip, as
  // test_pictures does; a picture that is drawn must not be blank.
  if (r.pngPath.empty()) {
    ASSERT_FALSE(r.warnings.empty());
    if (r.warnings.back().find("no X display") != std::string::npos)
      GTEST_SKIP() << r.warnings.back();
    FAIL() << r.warnings.back();
  }
  EXPECT_GT(pictureVariance(r.pngPath), 50.0);  // not blank
}

// A sweep of a load key is not a convergence study: besides the table, each output is drawn
// against the swept value (study_OUTPUT.png), and a spacing sweep draws no such picture.
TEST(StudyRun, LoadSweepDrawsEachOutputAgainstTheKey) {
  const std::string dir = test::freshDir("study_load");
  StudyOptions opt;
  opt.scenePath = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/cli_small_plate.yaml";
  opt.keys = {"loads[0].magnitude"};
  opt.values = {{"1e6", "3e6", "2e6"}};
  opt.outputs = "centre:peak,energy";
  opt.outDir = dir;
  opt.width = 600;
  opt.height = 400;
  const auto runner = [&](const Scene& scene, const std::string& runDir, int) {
    return writeSyntheticRun(runDir, 1e-8 * scene.loads.at(0).params.number("magnitude"), 10, 1.0);
  };
  const StudyReport r = runStudy(opt, runner);
  ASSERT_EQ(r.points.size(), 3u);
  EXPECT_NEAR(r.points[1].measured[0], 3e-2, 1e-9);  // the peak follows the swept load
  if (r.pngPath.empty() && !r.warnings.empty() &&
      r.warnings.back().find("no X display") != std::string::npos)
    GTEST_SKIP() << r.warnings.back();
  ASSERT_EQ(r.responsePngPaths.size(), 2u) << (r.warnings.empty() ? "" : r.warnings.back());
  EXPECT_EQ(std::filesystem::path(r.responsePngPaths[0]).filename(), "study_centre_peak.png");
  for (const auto& png : r.responsePngPaths)
    EXPECT_GT(pictureVariance(png), 50.0) << png;  // not blank
  // A spacing sweep keeps only the error-against-cost picture.
  StudyOptions spacing = opt;
  spacing.keys.clear();
  spacing.values = {{"0.04", "0.02"}};
  spacing.outDir = test::freshDir("study_load_spacing");
  EXPECT_TRUE(runStudy(spacing, runner).responsePngPaths.empty());
}

// Two keys as a grid, run two at a time; one case fails and the study goes on; --resume keeps
// the finished cases and runs only the failed one again.
TEST(StudyRun, GridInParallelWithAFailedCaseAndResume) {
  const std::string dir = test::freshDir("study_grid");
  StudyOptions opt;
  opt.scenePath = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/cli_small_plate.yaml";
  opt.keys = {"resolution.spacing", "loads[0].magnitude"};
  opt.values = {{"0.04", "0.02", "0.01"}, {"1e6", "2e6"}};
  opt.outputs = "centre:peak";
  opt.outDir = dir;
  opt.picture = false;
  opt.jobs = 2;
  opt.threads = 5;
  std::mutex m;
  std::vector<int> threadsSeen;
  int calls = 0;
  bool failOne = true;
  const auto runner = [&](const Scene& scene, const std::string& runDir, int threads) {
    const double h = scene.resolution.spacing,
                 q = scene.loads.at(0).params.number("magnitude", 0.0);
    std::lock_guard<std::mutex> lock(m);  // the test's HDF5 writes, one at a time
    ++calls;
    threadsSeen.push_back(threads);
    if (failOne && h == 0.02 && q == 1e6) throw RunError("particle 3 blew up at t = 1 ms");
    const ParticleModel model = test::makePlate(5, 5, 0.2, 0.2, 0.01);
    const double dt = 1e-4, omega = 0.5 * test::kPi / (10 * dt);
    History hist = test::makeHistory(model, 11, dt, peakOf(h) * q / 2e6, omega);
    hist.gaugeNames[1] = "edge";
    StudyPoint p;
    p.resultsPath = runDir + "/results.h5";
    ResultsWriter w(p.resultsPath, model);
    w.appendFrame(test::makeFrame(model, 0.0, 0.0));
    w.close(hist, RunInfo{});
    p.wallSeconds = 1e-4 / (h * h);
    return p;
  };
  const StudyReport r = runStudy(opt, runner);
  EXPECT_EQ(calls, 6);
  for (int t : threadsSeen) EXPECT_EQ(t, 2) << "5 threads shared by 2 jobs";
  ASSERT_EQ(r.points.size(), 6u);
  EXPECT_EQ(r.failed, 1u);
  const std::vector<std::vector<std::string>> order = {{"0.04", "1e6"}, {"0.04", "2e6"},
                                                       {"0.02", "1e6"}, {"0.02", "2e6"},
                                                       {"0.01", "1e6"}, {"0.01", "2e6"}};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(r.points[i].values, order[i]) << "case order, whatever finished first";
    if (i == 2) continue;
    EXPECT_EQ(r.points[i].status, "ok") << i;
    const double q = i % 2 == 0 ? 1e6 : 2e6;
    EXPECT_NEAR(r.points[i].measured[0], peakOf(std::stod(order[i][0])) * q / 2e6, 1e-9) << i;
  }
  EXPECT_EQ(r.points[2].status, "failed");
  EXPECT_NE(r.points[2].message.find("blew up"), std::string::npos);
  ASSERT_TRUE(r.reference.has_value());
  EXPECT_EQ(*r.reference, 5u) << "the finest spacing, the last such case";
  EXPECT_NE(r.table.find("failed: particle 3 blew up"), std::string::npos) << r.table;
  EXPECT_NE(r.table.find("1 of 6 cases failed"), std::string::npos) << r.table;
  auto rows = test::readCsv(r.csvPath);
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_EQ(rows[0][0], "resolution.spacing_m");
  EXPECT_EQ(rows[0][1], post::fileSafe("loads[0].magnitude"));
  EXPECT_EQ(rows[3][0], "0.02");
  EXPECT_EQ(rows[3][1], "1e6");
  const std::size_t statusCol = rows[0].size() - 2;
  EXPECT_EQ(rows[3][statusCol], "failed");
  EXPECT_EQ(rows[4][statusCol], "ok");
  EXPECT_EQ(rows[3][statusCol + 1], "particle 3 blew up at t = 1 ms");
  for (int i = 1; i <= 6; ++i)
    EXPECT_EQ(
        YAML::LoadFile(dir + "/run-" + std::to_string(i) + "/scene.yaml")["loads"][0]["magnitude"]
            .as<double>(),
        i % 2 == 1 ? 1e6 : 2e6);

  // Resumed: only the failed case runs again, and the table is the same.
  calls = 0;
  failOne = false;
  opt.resume = true;
  const StudyReport again = runStudy(opt, runner);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(again.failed, 0u);
  for (std::size_t i = 0; i < 6; ++i) {
    if (i != 2) {
      EXPECT_TRUE(again.points[i].resumed) << i;
      EXPECT_DOUBLE_EQ(again.points[i].measured[0], r.points[i].measured[0]) << i;
      EXPECT_DOUBLE_EQ(again.points[i].wallSeconds, r.points[i].wallSeconds) << i;
    }
  }
  EXPECT_FALSE(again.points[2].resumed);
  // Another scene text (another value) is not taken for finished.
  calls = 0;
  opt.values[1] = {"1e6", "3e6"};
  runStudy(opt, runner);
  EXPECT_EQ(calls, 3) << "the three 3e6 cases";
}

// A value the scene refuses is a failed case; a key the scene does not have is a usage error.
TEST(StudyRun, RefusedValueIsAFailedCaseAndAnUnknownKeyAUsageError) {
  const std::string dir = test::freshDir("study_refused");
  StudyOptions opt;
  opt.scenePath = std::string(SHIPRK_SOURCE_DIR) + "/tests/scenes/cli_small_plate.yaml";
  opt.keys = {"resolution.spacing"};
  opt.values = {{"0.04", "-1", "0.02"}};
  opt.outputs = "energy";
  opt.outDir = dir;
  opt.picture = false;
  int calls = 0;
  const auto runner = [&](const Scene&, const std::string& runDir, int) {
    ++calls;
    const ParticleModel model = test::makePlate(3, 3, 0.2, 0.2, 0.01);
    StudyPoint p;
    p.resultsPath = runDir + "/results.h5";
    ResultsWriter w(p.resultsPath, model);
    w.close(test::makeHistory(model, 3, 1e-4, 0.01, 1.0), RunInfo{});
    p.wallSeconds = 1.0;
    return p;
  };
  const StudyReport r = runStudy(opt, runner);
  EXPECT_EQ(calls, 2);
  ASSERT_EQ(r.points.size(), 3u);
  EXPECT_EQ(r.points[1].status, "failed");
  // The message names the run's own scene file, whose lines it counts.
  EXPECT_NE(r.points[1].message.find("run-2/scene.yaml:"), std::string::npos)
      << r.points[1].message;
  EXPECT_NE(r.points[1].message.find("spacing"), std::string::npos) << r.points[1].message;

  opt.keys = {"loads[2].magnitude"};
  opt.values = {{"1", "2"}};
  try {
    runStudy(opt, runner);
    ADD_FAILURE() << "expected a StudyKeyError";
  } catch (const StudyKeyError& e) {
    EXPECT_NE(std::string(e.what()).find("loads[2].magnitude"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1 items"), std::string::npos) << e.what();
  }
  opt.keys = {"solver.end_tiem"};  // mistyped: not in the scene, and the scene refuses it
  try {
    runStudy(opt, runner);
    ADD_FAILURE() << "expected a StudyKeyError";
  } catch (const StudyKeyError& e) {
    EXPECT_NE(std::string(e.what()).find("end_tiem"), std::string::npos) << e.what();
  }
}

TEST(StudyCases, GridAndCsv) {
  StudyOptions opt;
  opt.keys = {"a.b", "c"};
  opt.values = {{"1", "2"}, {"x", "y", "z"}};
  std::vector<std::string> keys;
  const auto grid = studyCases(opt, keys, 0.01);
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(grid[0], (std::vector<std::string>{"1", "x"}));
  EXPECT_EQ(grid[5], (std::vector<std::string>{"2", "z"}));
  EXPECT_EQ(keys, opt.keys);

  StudyOptions d;  // the default sweep
  keys.clear();
  const auto def = studyCases(d, keys, 0.01);
  EXPECT_EQ(keys, (std::vector<std::string>{"resolution.spacing"}));
  ASSERT_EQ(def.size(), 4u);
  EXPECT_DOUBLE_EQ(std::stod(def[0][0]), 0.02);
  EXPECT_DOUBLE_EQ(std::stod(def[3][0]), 0.0075);

  const std::string csv = ::testing::TempDir() + "/study_cases.csv";
  {
    std::ofstream out(csv);
    out << "loads[0].charge_mass, loads[0].charge_position[2]\n0.02,0.75\n# a note\n0.05,0.7\n";
  }
  StudyOptions c;
  c.casesCsv = csv;
  keys.clear();
  const auto rows = studyCases(c, keys, 0.01);
  EXPECT_EQ(keys,
            (std::vector<std::string>{"loads[0].charge_mass", "loads[0].charge_position[2]"}));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1], (std::vector<std::string>{"0.05", "0.7"}));
  {
    std::ofstream out(csv);
    out << "a,b\n1,2\n3\n";
  }
  keys.clear();
  try {
    studyCases(c, keys, 0.01);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("study_cases.csv:3:"), std::string::npos) << e.what();
  }
  StudyOptions bad;
  bad.keys = {"solver.support_factor"};  // no default sweep but for the spacing
  keys.clear();
  EXPECT_THROW(studyCases(bad, keys, 0.01), StudyKeyError);
}

}  // namespace
}  // namespace shiprk
