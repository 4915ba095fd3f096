// The linear shell obstacle course (Belytschko et al. 1985; MacNeal & Harder 1985) and the thin
// limits of the plate and the hemisphere, by analysis linear_static on the scenes of
// ship-models/validation/obstacle-course/ at three spacings each. Tolerances and the
// recommended spacings are those of docs/validation.md ("Linear shell obstacle course").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"

namespace shiprk {
namespace {

std::string courseScene(const std::string& name) {
  return std::string(SHIPRK_SOURCE_DIR) + "/ship-models/validation/obstacle-course/" + name;
}

/// Final displacement component `comp` of `gauge` [m] of the scene at `spacing`, with `edit`
/// applied to the parsed scene (thickness, solver keys).
double gaugeDisplacement(const std::string& scene, double spacing, const std::string& gauge,
                         int comp, const std::function<void(Scene&)>& edit = {},
                         std::size_t* particles = nullptr) {
  Scene sc = parseScene(courseScene(scene));
  sc.resolution.spacing = spacing;
  if (edit) edit(sc);
  const ParticleModel model = buildModel(sc);
  if (particles) *particles = model.numParticles();
  RunOptions o;
  o.quiet = true;
  o.threads = 1;
  o.resultsPath = (std::filesystem::path(::testing::TempDir()) / "course.h5").string();
  const RunInfo info = runAnalysis(sc, model, o);
  EXPECT_EQ(info.status, "complete");
  const History h = ResultsReader(o.resultsPath).history();
  std::size_t g = 0;
  while (g < h.gaugeNames.size() && h.gaugeNames[g] != gauge) ++g;
  if (g == h.gaugeNames.size()) ADD_FAILURE() << "no gauge " << gauge;
  return h.gaugeDisplacement[g][3 * (h.time.size() - 1) + comp];
}

struct Convergence {
  std::vector<double> spacing, ratio;
  std::vector<std::size_t> particles;
  /// Observed order from three spacings halving: log2 |r1 − r2| / |r2 − r3| (no reference).
  double order() const {
    return std::log2(std::abs(ratio[0] - ratio[1]) / std::abs(ratio[1] - ratio[2]));
  }
};

/// ratio = sign × displacement / reference at each spacing, printed as a table.
Convergence convergence(const std::string& title, const std::string& scene,
                        const std::vector<double>& spacings, const std::string& gauge, int comp,
                        double reference, const std::function<void(Scene&)>& edit = {}) {
  Convergence c;
  std::printf("%s (reference %.6g m)\n  spacing [m]  particles  result/reference\n", title.c_str(),
              reference);
  for (const double s : spacings) {
    std::size_t n = 0;
    const double r = gaugeDisplacement(scene, s, gauge, comp, edit, &n) / reference;
    c.spacing.push_back(s);
    c.ratio.push_back(r);
    c.particles.push_back(n);
    std::printf("  %10.4g  %9zu  %.4f\n", s, n, r);
  }
  if (spacings.size() == 3) std::printf("  observed order %.2f\n", c.order());
  return c;
}

// Scordelis–Lo roof: vertical deflection at mid-span of the free edge, 0.3024 m; 8, 16, 32
// spacings along the 40° half arc. Recommended: 16 (1.09 m).
TEST(ObstacleCourse, ScordelisLoRoof) {
  const Convergence c = convergence("Scordelis-Lo roof", "scordelis-lo-roof.yaml",
                                    {2.18, 1.09, 0.545}, "free_edge_midspan", 2, -0.3024);
  EXPECT_NEAR(c.ratio[1], 1.0, 0.02);
  EXPECT_NEAR(c.ratio[2], 1.0, 0.02);
  EXPECT_LT(std::abs(c.ratio[2] - 1.0), std::abs(c.ratio[1] - 1.0));
  EXPECT_LT(std::abs(c.ratio[1] - 1.0), std::abs(c.ratio[0] - 1.0));
}

// Pinched cylinder with end diaphragms: radial deflection under the load, 1.82488e-5 m; 16, 32,
// 64 spacings along the quarter arc. Recommended: 32 (14.7 m).
TEST(ObstacleCourse, PinchedCylinder) {
  const Convergence c = convergence("Pinched cylinder", "pinched-cylinder.yaml", {29.5, 14.7, 7.35},
                                    "load_point", 2, -1.82488e-5);
  EXPECT_NEAR(c.ratio[1], 1.0, 0.02);
  EXPECT_NEAR(c.ratio[2], 1.0, 0.02);
}

// Pinched hemisphere with an 18° hole, R/h = 250: radial deflection under both loads (outward
// on x, inward on y), 0.093 m; 12, 24, 48 spacings along the quarter equator. Recommended: 24.
TEST(ObstacleCourse, PinchedHemisphere) {
  const Convergence x = convergence("Pinched hemisphere, outward load", "pinched-hemisphere.yaml",
                                    {1.31, 0.65, 0.327}, "load_x", 0, 0.093);
  const Convergence y = convergence("Pinched hemisphere, inward load", "pinched-hemisphere.yaml",
                                    {1.31, 0.65, 0.327}, "load_y", 1, -0.093);
  for (const Convergence* c : {&x, &y}) {
    EXPECT_NEAR(c->ratio[1], 1.0, 0.02);
    EXPECT_NEAR(c->ratio[2], 1.0, 0.02);
  }
}

// The hemisphere ten times thinner, R/h = 2500 (inextensional bending: the deflection grows as
// 1/h³): within 2 % at the recommended 24 spacings, like R/h = 250. Locking shows here first.
TEST(ObstacleCourse, PinchedHemisphereVeryThin) {
  const double h = 0.004, reference = 0.093 * std::pow(0.04 / h, 3);
  auto thin = [h](Scene& s) { s.geometry[0].thickness = h; };
  const double rx =
      gaugeDisplacement("pinched-hemisphere.yaml", 0.65, "load_x", 0, thin) / reference;
  const double ry =
      -gaugeDisplacement("pinched-hemisphere.yaml", 0.65, "load_y", 1, thin) / reference;
  std::printf("hemisphere R/h = 2500 at 24 spacings: %.4f (outward), %.4f (inward)\n", rx, ry);
  EXPECT_NEAR(rx, 1.0, 0.02);
  EXPECT_NEAR(ry, 1.0, 0.02);
}

// The thin plate, h/a = 1e-3, hard simple support, 16 spacings across: within 0.5 % of the
// Kirchhoff series (no shear locking).
TEST(ObstacleCourse, ThinPlateDoesNotLock) {
  const double E = 210e9, nu = 0.3, h = 0.001;
  const double D = E * h * h * h / (12 * (1 - nu * nu));
  const double r = -gaugeDisplacement("plate-thin.yaml", 0.0625, "centre", 2) / (0.00406235 / D);
  std::printf("thin plate h/a = 1e-3, 16 spacings: %.4f\n", r);
  EXPECT_NEAR(r, 1.0, 0.005);
}

// The small plate of the CLI tests at a load well inside the linear range: the linear static
// deflection is the dynamic relaxation's (to its residual tolerance, 1e-5 here), the run is
// complete, and the strain energy is ½ f·u.
TEST(LinearStaticRuns, SmallLoadAgreesWithDynamicRelaxation) {
  auto sceneText = [](const std::string& analysis) {
    return std::string(
               "materials:\n  al: {E: 69e9, nu: 0.3, density: 2700}\n"
               "geometry:\n  - {type: plate, name: plate, size: [0.254, 0.254], thickness: "
               "6.35e-3, material: al}\n"
               "resolution: {spacing: 0.03175}\n"
               "boundary_conditions:\n  - {type: simply_supported, set: plate.edges}\n"
               "loads:\n  - {type: pressure, magnitude: 1.0e3, curve: constant, follower: "
               "false}\n"
               "output:\n  gauges: [{name: centre, position: [0.127, 0.127, 0]}]\n"
               "solver: {analysis: ") +
           analysis + ", end_time: 1.0, load_steps: 1, residual_tolerance: 1e-6}\n";
  };
  double w[2];
  for (int k = 0; k < 2; ++k) {
    const Scene scene =
        parseSceneText(sceneText(k == 0 ? "linear_static" : "quasi_static"), "small-plate.yaml");
    const ParticleModel model = buildModel(scene);
    RunOptions o;
    o.quiet = true;
    o.resultsPath = (std::filesystem::path(::testing::TempDir()) / "ls.h5").string();
    const RunInfo info = runAnalysis(scene, model, o);
    EXPECT_EQ(info.status, "complete");
    const History h = ResultsReader(o.resultsPath).history();
    w[k] = h.gaugeDisplacement[0][3 * (h.time.size() - 1) + 2];
    if (k == 0) {
      ASSERT_EQ(h.time.size(), 2u);
      const double ie = h.internalEnergy.back(), we = h.externalWork.back();
      EXPECT_NEAR(ie, we, 1e-4 * we);
    }
  }
  std::printf("small plate: linear static %.9e m, dynamic relaxation %.9e m\n", w[0], w[1]);
  EXPECT_LT(w[0], 0.0);
  EXPECT_NEAR(w[0], w[1], 1e-4 * std::abs(w[1]));
}

// Bad use is refused with what to do: prescribed velocities, and a model that can move freely.
TEST(LinearStaticRuns, RefusesPrescribedMotionAndMechanisms) {
  const std::string base =
      "materials:\n  al: {E: 69e9, nu: 0.3, density: 2700}\n"
      "geometry:\n  - {type: plate, name: plate, size: [0.254, 0.254], thickness: 6.35e-3, "
      "material: al}\n"
      "resolution: {spacing: 0.03175}\n"
      "loads:\n  - {type: pressure, magnitude: 1.0e3, curve: constant}\n"
      "solver: {analysis: linear_static, end_time: 1.0}\n";
  RunOptions o;
  o.quiet = true;
  o.resultsPath = (std::filesystem::path(::testing::TempDir()) / "ls-bad.h5").string();
  {
    const Scene scene = parseSceneText(base, "free.yaml");
    const ParticleModel model = buildModel(scene);
    try {
      runAnalysis(scene, model, o);
      ADD_FAILURE() << "a free plate was solved";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("linear static"), std::string::npos) << what;
      EXPECT_NE(what.find("fix, clamped or symmetry"), std::string::npos) << what;
    }
  }
  {
    const Scene scene = parseSceneText(
        base +
            "boundary_conditions:\n  - {type: prescribed_velocity, velocity: [0, 0, 1], set: "
            "plate.edges}\n",
        "moving.yaml");
    const ParticleModel model = buildModel(scene);
    try {
      runAnalysis(scene, model, o);
      ADD_FAILURE() << "a prescribed velocity was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("no prescribed velocities"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace shiprk
