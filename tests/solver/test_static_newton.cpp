// Implicit static analysis (solver/src/static_newton.cpp, docs/solver.md "Implicit static
// analysis"): the incremental residual, its probed tangent and the Cayley fiber rate. Runs of
// scenes: tests/validation/test_static_analysis.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "analysis.hpp"
#include "integrator.hpp"
#include "linear_static.hpp"
#include "solver/test_helpers.hpp"
#include "static_newton.hpp"

namespace shiprk {
namespace {

Scene plainScene() {
  Scene sc;
  sc.path = "static-newton";
  return sc;
}

ParticleModel curvedPlate() {
  ParticleModel model = makePlateModel(9, 9, 1.0, 1.0, 0.01, elasticSteel(), 0.3, 7);
  bendIntoParaboloid(model);
  return model;
}

Eigen::VectorXd randomIncrement(std::size_t n, double du, double dth, unsigned seed) {
  std::mt19937 rng(seed);
  Eigen::VectorXd x(6 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 6; ++d)
      x[6 * i + d] = (d < 3 ? du : dth) * (static_cast<double>(rng() % 2001) / 1000.0 - 1.0);
  return x;
}

// R(θ) y − y = c × (R y + y)/2 for the Cayley vector c of θ, small and large angles.
TEST(StaticNewton, CayleyVectorGivesTheRotationsChordExactly) {
  for (const double t : {1e-6, 1e-3, 0.3, 1.5, 2.5}) {
    const double theta[3] = {t * 0.48, -t * 0.6, t * 0.64};
    double c[3];
    cayleyVector(theta, c);
    const double y0[3] = {0.2, 0.9, -0.3};
    const double ny = std::sqrt(0.04 + 0.81 + 0.09);
    double y[3] = {y0[0] / ny, y0[1] / ny, y0[2] / ny}, yr[3] = {y[0], y[1], y[2]};
    rotateFiber(theta, yr);
    const double m[3] = {0.5 * (y[0] + yr[0]), 0.5 * (y[1] + yr[1]), 0.5 * (y[2] + yr[2])};
    const double cx[3] = {c[1] * m[2] - c[2] * m[1], c[2] * m[0] - c[0] * m[2],
                          c[0] * m[1] - c[1] * m[0]};
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(yr[d] - y[d], cx[d], 1e-14) << t;
  }
}

// The probed tangent at zero increment is the force routine's linear operator (the one linear
// static assembles), and at a finite increment it predicts the residual's change to second
// order: r(Δ ⊕ εx) − r(Δ) + K εx is O(ε²) (⊕: composeIncrement).
TEST(StaticNewton, ProbedTangentIsTheDerivativeOfTheIncrementalResidual) {
  const ParticleModel model = curvedPlate();
  const Scene sc = plainScene();
  ShellModel shell(sc, model);
  const std::size_t n = model.numParticles();
  ShellState base;
  base.initialise(model, shell.points.size(), sc.solver.thicknessPoints);
  ShellState trial = base;
  IncrementResidual residual(shell, 0.0);
  Eigen::SparseMatrix<double> K;
  Eigen::VectorXd r0(6 * n), r1(6 * n);

  // At zero: against the linear operator.
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(6 * n);
  ASSERT_TRUE(residual.evaluate(base, delta, 0.0, trial, r0));
  ASSERT_TRUE(residual.tangent(base, delta, 0.0, r0, K));
  const Eigen::SparseMatrix<double> K0 =
      assembleLinearStiffness(*shell.forces, shell.stressTable, n);
  const Eigen::VectorXd x = randomIncrement(n, 1e-3, 1e-2, 5);
  const double rel0 = (K * x - K0 * x).norm() / (K0 * x).norm();
  std::printf("tangent at 0 against the linear operator: %.3g\n", rel0);
  EXPECT_LT(rel0, 1e-5);

  // At a finite increment (rotations of 0.05 rad, strains of 1e-3).
  delta = randomIncrement(n, 2e-3, 5e-2, 9);
  ASSERT_TRUE(residual.evaluate(base, delta, 0.0, trial, r0));
  ASSERT_TRUE(residual.tangent(base, delta, 0.0, r0, K));
  double prev = 0.0;
  for (const double eps : {1e-2, 1e-3}) {
    const Eigen::VectorXd step = eps * x;
    Eigen::VectorXd moved(6 * n);
    composeIncrement(delta, x, eps, moved);  // the corrections Newton makes: spatial rotations
    ASSERT_TRUE(residual.evaluate(base, moved, 0.0, trial, r1));
    const double err = (r1 - r0 + K * step).norm() / (r1 - r0).norm();
    std::printf("ε %.0e: linearisation error %.3g\n", eps, err);
    if (prev > 0.0) {
      EXPECT_LT(err, 0.2 * prev);  // O(ε): the error falls with ε
    }
    EXPECT_LT(err, 0.05);
    prev = err;
  }
}

// Composing rotations: R(out) = R(α step) R(delta); a drilling-free rotation of a fiber keeps
// the fiber's image and has no component along the fiber.
TEST(StaticNewton, RotationCompositionAndTheMinimalRotation) {
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(6), step = Eigen::VectorXd::Zero(6), out(6);
  delta << 0.1, 0, 0, 0.3, -0.2, 0.5;
  step << 0, 0.2, 0, -0.1, 0.4, 0.2;
  composeIncrement(delta, step, 0.5, out);
  EXPECT_DOUBLE_EQ(out[0], 0.1);
  EXPECT_DOUBLE_EQ(out[1], 0.1);
  const double y0[3] = {0.0, 0.6, 0.8};
  double a[3] = {y0[0], y0[1], y0[2]}, b[3] = {y0[0], y0[1], y0[2]};
  rotateFiber(&delta[3], a);
  const double half[3] = {0.5 * step[3], 0.5 * step[4], 0.5 * step[5]};
  rotateFiber(half, a);
  rotateFiber(&out[3], b);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(a[d], b[d], 1e-14);
  double m[3], c[3] = {y0[0], y0[1], y0[2]};
  minimalRotation(y0, &out[3], m);
  EXPECT_NEAR(m[0] * y0[0] + m[1] * y0[1] + m[2] * y0[2], 0.0, 1e-15);
  rotateFiber(m, c);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(c[d], b[d], 1e-14);
}

}  // namespace
}  // namespace shiprk
