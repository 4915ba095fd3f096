// Several stress points per cell (solver.stress_points_per_cell: 4, solver/src/stress_points.cpp,
// docs/solver.md "Gauss points per cell"): the Gauss points, their weights, the integration
// correction on them, the absence of zero-energy modes without hourglass control, and the
// thread and restart invariance of a run with them.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "integration_correction.hpp"
#include "linear_static.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "shiprk/error.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"
#include "solver/threads_and_restart.hpp"
#include "stress_points.hpp"

namespace shiprk {
namespace {

constexpr double kSupport = 2.0;

ParticleModel patchModel(int n, double jitter, bool curved) {
  ParticleModel m = makePlateModel(n, n, 1.0, 1.0, 0.01, elasticSteel(), jitter);
  if (curved) bendIntoParaboloid(m);
  return m;
}

// One point per cell is today's rule (the cell index is the point's); four per cell are the
// 2 × 2 Gauss points of each quadrilateral, in the cell, in its component, with weights that
// sum to the cell's area, and normals that are unit and turn with the fibers.
TEST(GaussPoints, PointsWeightsAndFrames) {
  for (const bool curved : {false, true}) {
    const ParticleModel model = patchModel(7, 0.3, curved);
    const StressPoints one = makeStressPoints(model, 1);
    ASSERT_EQ(one.size(), model.numCells());
    EXPECT_FALSE(one.multiplePerCell());
    for (std::size_t s = 0; s < one.size(); ++s) EXPECT_EQ(one.cellOf(s), static_cast<int>(s));
    const StressPoints g = makeStressPoints(model, 4);
    ASSERT_EQ(g.size(), 4 * model.numCells());
    EXPECT_TRUE(g.multiplePerCell());
    double worstSum = 0.0, worstUnit = 0.0;
    for (std::size_t m = 0; m < model.numCells(); ++m) {
      Vec3 c, nrm;
      double area = 0.0;
      model.cellGeometry(m, c, area, nrm);
      double sum = 0.0;
      ASSERT_EQ(g.cellPoint[m + 1] - g.cellPoint[m], 4);
      for (int s = g.cellPoint[m]; s < g.cellPoint[m + 1]; ++s) {
        EXPECT_EQ(g.cell[s], static_cast<int>(m));
        EXPECT_EQ(g.component[s], model.cellComponent[m]);
        EXPECT_GT(g.weight[s], 0.0);
        EXPECT_DOUBLE_EQ(g.spacing[s], one.spacing[m]);
        sum += g.weight[s];
        // Inside the cell: closer to the centroid than its farthest corner.
        double far = 0.0;
        for (int k = model.cellOffset[m]; k < model.cellOffset[m + 1]; ++k) {
          const Vec3 p = model.position(model.cellNodes[k]);
          far = std::max(far, std::hypot(p[0] - c[0], p[1] - c[1], p[2] - c[2]));
        }
        EXPECT_LT(std::hypot(g.x[s] - c[0], g.y[s] - c[1], g.z[s] - c[2]), 0.8 * far);
        const double* e3 = &g.e3[3 * s];
        worstUnit = std::max(worstUnit, std::fabs(std::hypot(e3[0], e3[1], e3[2]) - 1.0));
        EXPECT_GT(e3[0] * one.e3[3 * m] + e3[1] * one.e3[3 * m + 1] + e3[2] * one.e3[3 * m + 2],
                  0.99);
        const double* e1 = &g.e1[3 * s];
        EXPECT_LT(std::fabs(e1[0] * e3[0] + e1[1] * e3[1] + e1[2] * e3[2]), 1e-14);
      }
      worstSum = std::max(worstSum, std::fabs(sum - area) / area);
    }
    std::printf("%s: weights sum to the cell areas to %.1e, normals unit to %.1e\n",
                curved ? "paraboloid" : "plate", worstSum, worstUnit);
    EXPECT_LT(worstSum, 1e-14);
    EXPECT_LT(worstUnit, 1e-14);
  }
}

// A triangle gets the 3-point rule: at the barycentric (2/3, 1/6, 1/6) points, a third of its
// area each (a jittered plate whose quadrilaterals are split into two triangles).
TEST(GaussPoints, TrianglesGetTheThreePointRule) {
  ParticleModel model = patchModel(7, 0.3, false);
  std::vector<int> offset{0}, nodes, comp;
  for (std::size_t m = 0; m < model.numCells(); ++m) {
    const int* q = &model.cellNodes[model.cellOffset[m]];
    for (const std::array<int, 3> t :
         {std::array<int, 3>{q[0], q[1], q[2]}, std::array<int, 3>{q[0], q[2], q[3]}}) {
      nodes.insert(nodes.end(), t.begin(), t.end());
      offset.push_back(static_cast<int>(nodes.size()));
      comp.push_back(model.cellComponent[m]);
    }
  }
  model.cellOffset = offset;
  model.cellNodes = nodes;
  model.cellComponent = comp;
  const StressPoints g = makeStressPoints(model, 4);
  ASSERT_EQ(g.size(), 3 * model.numCells());
  for (std::size_t m = 0; m < model.numCells(); ++m) {
    Vec3 c, nrm;
    double area = 0.0;
    model.cellGeometry(m, c, area, nrm);
    ASSERT_EQ(g.cellPoint[m + 1] - g.cellPoint[m], 3);
    for (int q = 0; q < 3; ++q) {
      const int s = g.cellPoint[m] + q;
      EXPECT_NEAR(g.weight[s], area / 3.0, 1e-15 * area);
      Vec3 expect{0, 0, 0};
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = model.position(model.cellNodes[model.cellOffset[m] + k]);
        for (int d = 0; d < 3; ++d) expect[d] += (k == q ? 2.0 / 3.0 : 1.0 / 6.0) * p[d];
      }
      EXPECT_NEAR(g.x[s], expect[0], 1e-15);
      EXPECT_NEAR(g.y[s], expect[1], 1e-15);
    }
  }
}

// The variationally consistent correction on the Gauss points: the integration constraint
// Σ_s w_s ∇̃N_I(s) = boundary integral holds to round-off on the jittered flat plate (where the
// uncorrected 2 × 2 rule misses it, as the one-point rule does).
TEST(GaussPoints, IntegrationCorrectionHoldsOnTheGaussPoints) {
  const ParticleModel model = patchModel(9, 0.3, false);
  const StressPoints g = makeStressPoints(model, 4);
  ShapeFunctionTable table = stressPointShapeFunctions(model, g, kSupport);
  const VciReport r = applyVariationalConsistency(model, g, table, kSupport, VciOptions{});
  std::printf("2 x 2 Gauss points, 30 %% jitter: mismatch %.2e m before, %.2e m after\n",
              r.mismatchBefore, r.mismatchAfter);
  EXPECT_GT(r.mismatchBefore, 1e-4);
  EXPECT_LT(r.mismatchAfter, 1e-13);
}

// Dense eigenvalues of the probed linear stiffness of a free 7 × 7 plate and of a free curved
// (paraboloid) patch with no hourglass control: with one point per cell both have the
// checkerboards as zero-energy modes besides the 6 rigid motions and the n drilling rotations
// (about the fibers, no stiffness; measured 59 = 55 + 4); with the Gauss points only those
// 6 + n are left.
TEST(GaussPoints, NoZeroEnergyModesWithoutHourglassControl) {
  for (const bool curved : {false, true}) {
    const ParticleModel model = patchModel(7, 0.0, curved);
    const std::size_t n = model.numParticles();
    int zeros[2];
    for (const int perCell : {1, 4}) {
      const StressPoints pts = makeStressPoints(model, perCell);
      ShapeFunctionTable table = stressPointShapeFunctions(model, pts, kSupport);
      applyVariationalConsistency(model, pts, table, kSupport);
      ShellForces f(model, pts, table, 3, 0.0, HourglassVector::kReproducing, false,
                    HourglassOptions{0.0, true, 3.0});
      const Eigen::MatrixXd K = Eigen::MatrixXd(assembleLinearStiffness(f, table, n));
      EXPECT_LT((K - K.transpose()).norm(), 1e-9 * K.norm());
      const Eigen::VectorXd ev =
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (K + K.transpose())).eigenvalues();
      const double top = ev.cwiseAbs().maxCoeff();
      int z = 0;
      double next = top;
      for (int i = 0; i < ev.size(); ++i) {
        if (std::fabs(ev[i]) < 1e-8 * top)
          ++z;
        else
          next = std::min(next, std::fabs(ev[i]));
      }
      zeros[perCell == 4] = z;
      std::printf(
          "%s, %d point(s) per cell, no hourglass control: %d zero modes (6 + %zu "
          "expected), smallest other eigenvalue / largest %.2e\n",
          curved ? "paraboloid" : "plate", perCell, z, n, next / top);
    }
    EXPECT_EQ(zeros[1], static_cast<int>(6 + n));
    EXPECT_GT(zeros[0], zeros[1]);
  }
}

// A jittered plastic plate under follower pressure with 4 points per cell: 1 and 2 threads and
// a run stopped at step 137 and restarted from its checkpoint give the same bits, the energy
// balance closes, and the frames hold one value per cell.
TEST(GaussPoints, OneAndTwoThreadsAndRestartAreBitIdentical) {
  const ParticleModel model = jitteredPlasticPlate();
  Scene sc = plasticPlateScene("gauss points test scene");
  sc.solver.stressPointsPerCell = 4;
  const ThreadsAndRestart runs = runAtOneAndTwoThreadsAndRestarted(sc, model, "gp");
  ResultsReader r1((runs.one / "results.h5").string());
  const Frame last = r1.frame(r1.numFrames() - 1);
  EXPECT_EQ(last.plasticStrainMax.size(), model.numCells());
  EXPECT_EQ(last.misesMax.size(), model.numCells());
  EXPECT_GT(*std::max_element(last.plasticStrainMax.begin(), last.plasticStrainMax.end()), 0.0);
  const History& h1 = r1.history();
  const double we = h1.externalWork.back(), ie = h1.internalEnergy.back(),
               ke = h1.kineticEnergy.back();
  std::printf(
      "external %.4e J, internal %.4e J, kinetic %.4e J, hourglass %.1e J: imbalance %.2e\n", we,
      ie, ke, h1.hourglassEnergy.back(), std::fabs(we - ie - ke) / we);
  EXPECT_LT(std::fabs(we - ie - ke), 1e-3 * we);
  EXPECT_EQ(h1.hourglassEnergy.back(), 0.0);
  expectTheSameBits(runs);
}

// The scene key: 1 and 4 are accepted (default 1), anything else is refused with the key named,
// and 4 does not combine with the strain-gradient stabilisation.
TEST(GaussPoints, SceneKey) {
  auto scene = [](const std::string& solver) {
    return "materials:\n  steel: {E: 210e9, nu: 0.3, density: 7850}\n"
           "geometry:\n  - {type: plate, name: p, size: [1, 1], thickness: 0.01, "
           "material: steel}\nresolution: {spacing: 0.25}\n"
           "solver: {end_time: 1e-3, " +
           solver + "}\n";
  };
  EXPECT_EQ(parseSceneText(scene("analysis: dynamic"), "a.yaml").solver.stressPointsPerCell, 1);
  EXPECT_EQ(parseSceneText(scene("stress_points_per_cell: 4"), "a.yaml").solver.stressPointsPerCell,
            4);
  for (const std::string bad :
       {"stress_points_per_cell: 2", "stabilisation: strain_gradient, stress_points_per_cell: 4"}) {
    try {
      parseSceneText(scene(bad), "a.yaml");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("solver.stress_points_per_cell"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace shiprk
