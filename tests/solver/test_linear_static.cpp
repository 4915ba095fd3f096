// Linear static analysis (solver/src/linear_static.cpp, docs/solver.md "Linear static
// analysis"): the probing colouring, the assembled operator, and runs against the dynamic
// relaxation of the same scene.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "linear_static.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "shiprk/error.hpp"
#include "shiprk/mesher.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "stress_points.hpp"
#include "test_helpers.hpp"

namespace shiprk {
namespace {

// A jittered 9 × 9 plate bent into an elliptic paraboloid (radii 2 m and 3 m), fibers along
// the surface normal: curved, unsymmetric stencils.
ParticleModel curvedPlate() {
  ParticleModel model = makePlateModel(9, 9, 1.0, 1.0, 0.01, elasticSteel(), 0.3, 7);
  for (std::size_t i = 0; i < model.numParticles(); ++i) {
    const double x = model.x[i] - 0.5, y = model.y[i] - 0.5;
    model.z[i] = x * x / (2 * 2.0) + y * y / (2 * 3.0);
    const double nx = -x / 2.0, ny = -y / 3.0, len = std::sqrt(nx * nx + ny * ny + 1.0);
    for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k) {
      model.fiber[3 * k] = nx / len;
      model.fiber[3 * k + 1] = ny / len;
      model.fiber[3 * k + 2] = 1.0 / len;
    }
  }
  return model;
}

// No particle may be coupled to two particles of one colour (else a probe's column would
// mix two particles'), and the coupling lists must hold every pair that shares a stress point.
TEST(LinearStatic, ColouringSeparatesEveryCoupledPair) {
  const ParticleModel model = curvedPlate();
  const StressPoints points = makeStressPoints(model);
  const ShapeFunctionTable table = stressPointShapeFunctions(model, points, 2.0);
  const ParticleColouring c = colourCoupledParticles(table, model.numParticles());
  const std::size_t n = model.numParticles();
  for (std::size_t J = 0; J < n; ++J) {
    std::vector<int> seen(c.numColours, 0);
    for (int a = c.offset[J]; a < c.offset[J + 1]; ++a) EXPECT_EQ(++seen[c.colour[c.coupled[a]]], 1);
  }
  for (std::size_t s = 0; s < points.size(); ++s)
    for (int i = table.offset[s]; i < table.offset[s + 1]; ++i)
      for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) {
        const int I = table.particle[i], J = table.particle[j];
        EXPECT_TRUE(std::binary_search(c.coupled.begin() + c.offset[I],
                                       c.coupled.begin() + c.offset[I + 1], J));
      }
  std::printf("81 particles: %d colours\n", c.numColours);
  EXPECT_LT(c.numColours, static_cast<int>(n));
}

// The assembled matrix is the operator: K x = applyStiffness(x) for a random x (hourglass
// control on, curved stencils), and K is symmetric.
TEST(LinearStatic, AssembledMatrixIsTheForceRoutinesLinearOperator) {
  const ParticleModel model = curvedPlate();
  const StressPoints points = makeStressPoints(model);
  const ShapeFunctionTable table = stressPointShapeFunctions(model, points, 2.0);
  ShellForces forces(model, points, table, 3, 0.1, HourglassVector::kReproducing, false,
                     HourglassOptions{-1.0, true, 10.0});
  const std::size_t n = model.numParticles();
  const Eigen::SparseMatrix<double> K = assembleLinearStiffness(forces, table, n);
  std::mt19937 rng(3);
  std::vector<double> du(3 * n), dth(3 * n), f, m;
  Eigen::VectorXd x(6 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      du[3 * i + d] = x[6 * i + d] = 1e-3 * (static_cast<double>(rng() % 2001) / 1000.0 - 1.0);
      dth[3 * i + d] = x[6 * i + 3 + d] = 1e-2 * (static_cast<double>(rng() % 2001) / 1000.0 - 1.0);
    }
  forces.applyStiffness(du, dth, f, m);
  const Eigen::VectorXd Kx = K * x;
  double err = 0.0, ref = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      err = std::max({err, std::abs(Kx[6 * i + d] - f[3 * i + d]),
                      std::abs(Kx[6 * i + 3 + d] - m[3 * i + d])});
      ref = std::max({ref, std::abs(f[3 * i + d]), std::abs(m[3 * i + d])});
    }
  EXPECT_LT(err, 1e-12 * ref);
  const Eigen::SparseMatrix<double> Kt = K.transpose();
  EXPECT_LT((K - Kt).norm(), 1e-10 * K.norm());
}

// The small plate of the CLI tests at a load well inside the linear range: the linear static
// deflection is the dynamic relaxation's (to its residual tolerance, 1e-5 here), the run is
// complete, and the strain energy is ½ f·u.
TEST(LinearStatic, SmallLoadAgreesWithDynamicRelaxation) {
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
    const Scene scene = parseSceneText(sceneText(k == 0 ? "linear_static" : "quasi_static"),
                                       "small-plate.yaml");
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
TEST(LinearStatic, RefusesPrescribedMotionAndMechanisms) {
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
        base + "boundary_conditions:\n  - {type: prescribed_velocity, velocity: [0, 0, 1], set: "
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
