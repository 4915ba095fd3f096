// Linear static analysis (solver/src/linear_static.cpp, docs/solver.md "Linear static
// analysis"): the probing colouring and the assembled operator. Runs of scenes:
// tests/validation/test_obstacle_course.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "linear_static.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "stress_points.hpp"
#include "test_helpers.hpp"

namespace shiprk {
namespace {

// A jittered 9 × 9 plate bent into an elliptic paraboloid: curved, unsymmetric stencils.
ParticleModel curvedPlate() {
  ParticleModel model = makePlateModel(9, 9, 1.0, 1.0, 0.01, elasticSteel(), 0.3, 7);
  bendIntoParaboloid(model);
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
    for (int a = c.offset[J]; a < c.offset[J + 1]; ++a)
      EXPECT_EQ(++seen[c.colour[c.coupled[a]]], 1);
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

}  // namespace
}  // namespace shiprk
