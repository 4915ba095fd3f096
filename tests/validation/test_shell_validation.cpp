// Validation of the RKPM shell against analytical and published references (docs/validation.md) at
// resolutions too slow for the unit suite (label validation). Tolerances are the table's;
// docs/solver.md has the numbers.
#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "integrator.hpp"
#include "shiprk/results.hpp"
#include "shiprk/solver.hpp"
#include "solver/mindlin_plate_reference.hpp"
#include "solver/plate_frequency.hpp"
#include "solver/test_helpers.hpp"

namespace shiprk {
namespace {

Material steel() {
  Material m;
  m.name = "steel";
  m.youngsModulus = 210e9;
  m.poissonRatio = 0.3;
  m.density = 7800.0;
  return m;
}

// Simple support of the shear-deformable shell. The scene's `simply_supported` holds the
// translation along the fiber only, the edge rotations stay free: a Mindlin "soft" support,
// whose twisting moment must vanish at the edge; the Kirchhoff plate of Timoshenko's series
// has M_ns ≠ 0 there (w = 0 along the edge fixes w,s as well). The Mindlin analogue of
// Kirchhoff's support is the "hard" one, which also holds the rotation about the edge normal
// (rx on the edges x = 0, a; ry on y = 0, a). The soft support releases M_ns in a boundary layer
// of width h/sqrt(12κ) and is more flexible by O(h/a) (docs/solver.md, "Simple supports").
// The scene's hard simple support on the square plate's four edges: `edge_direction` along
// each edge (the x = const edges run along y).
void addHardSupport(Scene& sc) {
  for (const char* edge : {"edge_x0", "edge_x1", "edge_y0", "edge_y1"}) {
    BoundarySpec b;
    b.type = "simply_supported";
    b.region.set = edge;
    b.edgeDirection = edge[5] == 'x' ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
    sc.boundaries.push_back(b);
  }
}

// `hard`: the scene's hard support, `edge_direction` on each edge.
double staticRatio(int nx, bool hard = false, long* iterations = nullptr) {
  const double a = 1.0, h = 0.02, q = 1e3, E = 210e9, nu = 0.3;
  const ParticleModel model = makePlateModel(nx, nx, a, a, h, steel());
  Scene sc;
  sc.path = "validation";
  sc.solver.analysis = "quasi_static";
  sc.solver.loadSteps = 1;
  sc.solver.residualTolerance = 1e-6;
  if (!hard) {
    BoundarySpec b;
    b.type = "simply_supported";
    b.region.set = "edges";
    sc.boundaries.push_back(b);
  } else {
    addHardSupport(sc);
  }
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = q;
  sc.loads.push_back(p);
  sc.output.gauges.push_back({"centre", {0.5, 0.5, 0.0}});
  RunOptions o;
  o.quiet = true;
  o.resultsPath = (std::filesystem::path(::testing::TempDir()) / "plate_static.h5").string();
  const RunInfo info = runAnalysis(sc, model, o);
  if (iterations) *iterations = info.steps;
  ResultsReader r(o.resultsPath);
  const double D = E * h * h * h / (12 * (1 - nu * nu));
  // A positive pressure pushes against the +z fiber: the deflection is along −z.
  return -r.history().gaugeDisplacement[0].back() / (4.062e-3 * q * a * a * a * a / D);
}

// The hard-supported plate by a direct solve of the shell's linear system: K from the force
// routine's linear mode (ShellForces::applyStiffness, bending dofs w, θx, θy; the flat plate's
// membrane part decouples), the pressure load of the scene, and the physical constraints
// Σ_J N_J(X_I) (w, θ_n)_J = 0 of the edge particles as Lagrange multipliers. Independent of
// the dynamic relaxation, the constraint machinery and the finite-rotation update; the test
// below checks the scene's hard support (`edge_direction`) against it.
double hardSupportDirectRatio(int nx) {
  const double a = 1.0, h = 0.02, q = 1e3, E = 210e9, nu = 0.3;
  const ParticleModel model = makePlateModel(nx, nx, a, a, h, steel());
  Scene sc;
  sc.path = "validation";
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = q;
  sc.loads.push_back(p);
  ShellModel shell(sc, model);
  const int n = static_cast<int>(model.numParticles()), nd = 3 * n;
  ShellState state;
  state.initialise(model, shell.points.size(), sc.solver.thicknessPoints);
  std::vector<double> fext, mext, du(3 * n), dth(3 * n), f, m;
  shell.loads->evaluate(0.0, state, fext, mext);
  // K by probing: particles of stride 9 in i and j share no stress point (their couplings reach
  // 2 × the support radius, < 4 spacings), so one linear evaluation yields 81 columns at once.
  std::vector<Eigen::Triplet<double>> trip;
  constexpr int kStride = 9;
  for (int cj = 0; cj < kStride; ++cj)
    for (int ci = 0; ci < kStride; ++ci)
      for (int k = 0; k < 3; ++k) {
        std::fill(du.begin(), du.end(), 0.0);
        std::fill(dth.begin(), dth.end(), 0.0);
        for (int j = cj; j < nx; j += kStride)
          for (int i = ci; i < nx; i += kStride)
            (k == 0 ? du[3 * (j * nx + i) + 2] : dth[3 * (j * nx + i) + k - 1]) = 1.0;
        shell.forces->applyStiffness(du, dth, f, m);
        for (int J = 0; J < n; ++J) {
          // The probed particle nearest to J in index (the only one it can couple to).
          const int jx = J % nx, jy = J / nx;
          const int ix = ci + kStride * static_cast<int>(std::lround(double(jx - ci) / kStride));
          const int iy = cj + kStride * static_cast<int>(std::lround(double(jy - cj) / kStride));
          if (ix < 0 || ix >= nx || iy < 0 || iy >= nx) continue;
          const int col = 3 * (iy * nx + ix) + k;
          const double v[3] = {f[3 * J + 2], m[3 * J], m[3 * J + 1]};
          for (int r = 0; r < 3; ++r)
            if (v[r] != 0.0) trip.emplace_back(3 * J + r, col, v[r]);
        }
      }
  {
    Eigen::SparseMatrix<double> K0(nd, nd);
    K0.setFromTriplets(trip.begin(), trip.end());
    const Eigen::SparseMatrix<double> K0t = K0.transpose();
    EXPECT_LT((K0 - K0t).norm(), 1e-10 * K0.norm());  // a misattributed column breaks symmetry
  }
  int rows = 0;
  auto constrain = [&](int particle, int dof) {  // dof 0: w, 1: θx, 2: θy (physical values)
    const auto& t = shell.particleTable;
    for (int k = t.offset[particle]; k < t.offset[particle + 1]; ++k) {
      trip.emplace_back(nd + rows, 3 * t.particle[k] + dof, t.N[k]);
      trip.emplace_back(3 * t.particle[k] + dof, nd + rows, t.N[k]);
    }
    ++rows;
  };
  for (const int i : model.particleSets.at("edges")) constrain(i, 0);
  for (const int i : model.particleSets.at("edge_x0")) constrain(i, 1);
  for (const int i : model.particleSets.at("edge_x1")) constrain(i, 1);
  for (const int i : model.particleSets.at("edge_y0")) constrain(i, 2);
  for (const int i : model.particleSets.at("edge_y1")) constrain(i, 2);
  Eigen::SparseMatrix<double> K(nd + rows, nd + rows);
  K.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nd + rows);
  for (int i = 0; i < n; ++i) {
    rhs[3 * i] = fext[3 * i + 2];
    rhs[3 * i + 1] = mext[3 * i];
    rhs[3 * i + 2] = mext[3 * i + 1];
  }
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(K);
  EXPECT_EQ(lu.info(), Eigen::Success);
  const Eigen::VectorXd u = lu.solve(rhs);
  EXPECT_LT((K * u - rhs).norm(), 1e-8 * rhs.norm());
  const int c = model.particleSets.at("centre")[0];
  double w = 0.0;
  const auto& t = shell.particleTable;
  for (int k = t.offset[c]; k < t.offset[c + 1]; ++k) w += t.N[k] * u[3 * t.particle[k]];
  const double D = E * h * h * h / (12 * (1 - nu * nu));
  return -w / (4.062e-3 * q * a * a * a * a / D);
}

// Simply supported square plate (hard support), uniform pressure, 9², 17², 33² particles: the
// error must fall with resolution and be within 2% of Timoshenko's series at the finest
// (table A), and within 0.5% of the shell's own theory, first-order shear deformation (the
// Navier series with the shear term, w/w_Kirchhoff = 1.0021 here).
TEST(ShellValidation, SimplySupportedPlateStaticConvergence) {
  const testing::MindlinPlate plate{1.0, 0.02, 210e9, 0.3, 5.0 / 6.0};
  const double fsdt = testing::navierCentreCoefficient(plate, true) / 4.062e-3;
  std::vector<double> err;
  double r = 0.0;
  for (int nx : {9, 17, 33}) {
    r = hardSupportDirectRatio(nx);
    err.push_back(std::fabs(r - 1.0));
    std::printf("SS plate (hard) static %dx%d: w / w_Timoshenko = %.4f (first-order shear %.4f)\n",
                nx, nx, r, fsdt);
  }
  EXPECT_LT(err[1], err[0]);
  EXPECT_LT(err[2], err[1]);
  EXPECT_LT(err[2], 0.02);
  EXPECT_NEAR(r / fsdt, 1.0, 0.005);
}

// The scene's hard support (`simply_supported` with `edge_direction`) solved by dynamic
// relaxation must give the direct solve's deflection: the two share the stiffness but not the
// solution path (finite rotations, constraint projection, the relaxation's convergence test).
// It must also converge promptly: holding only the rotation about the edge normal, the
// relaxation crept through the free drilling rotation (9²: 868 775 iterations, 4% short).
TEST(ShellValidation, HardSupportByRelaxationMatchesTheDirectSolve) {
  long iterations = 0;
  const double relaxed = staticRatio(9, true, &iterations);
  const double direct = hardSupportDirectRatio(9);
  std::printf("SS plate (hard) 9x9: relaxation %.5f in %ld iterations, direct %.5f\n", relaxed,
              iterations, direct);
  EXPECT_NEAR(relaxed / direct, 1.0, 0.002);
  EXPECT_LT(iterations, 20000);
}

// The scene's soft support at 33²: the reference is the same Reissner–Mindlin plate with the
// same soft support solved independently (MITC4, edge-graded 128² elements, which resolve the
// boundary layer; it reproduces the Navier series for the hard support). Soft is +1.9% over
// Timoshenko at a/h = 50, which the shell must reproduce (within 0.5%), not remove.
TEST(ShellValidation, SimplySupportedPlateSoftSupportStatic) {
  const double h = 0.02;
  const testing::MindlinPlate plate{1.0, h, 210e9, 0.3, 5.0 / 6.0};
  const double soft = testing::mitc4CentreCoefficient(plate, false, 128, 0.9) / 4.062e-3;
  const double hard = testing::mitc4CentreCoefficient(plate, true, 128, 0.9) / 4.062e-3;
  const double r = staticRatio(33);
  std::printf("SS plate (soft) static 33x33: w / w_Timoshenko = %.4f; MITC4 soft %.4f, hard %.4f\n",
              r, soft, hard);
  EXPECT_GT(soft, hard * 1.01);  // the boundary layer is not negligible at a/h = 50
  EXPECT_NEAR(r / soft, 1.0, 0.005);
}

// Fundamental frequency of the simply supported plate at 21×21, h/a = 1/50: within 2% of
// ω11 = 2π²/a² sqrt(D/(ρh)) (table A).
TEST(ShellValidation, SimplySupportedPlateFrequencyFine) {
  const double a = 1.0, h = 0.02;
  const ParticleModel model = makePlateModel(21, 21, a, a, h, steel());
  Scene sc;
  sc.path = "validation";
  BoundarySpec b;
  b.type = "simply_supported";
  b.region.set = "edges";
  sc.boundaries.push_back(b);
  const auto f = testing::measurePlateFrequency(sc, model, a, h);
  ASSERT_GE(f.crossings, 4u);
  const double measured = f.measured, omega = f.kirchhoff;
  std::printf("SS plate 21x21 (soft): omega11 %.2f rad/s, Kirchhoff %.2f, ratio %.4f\n", measured,
              omega, measured / omega);
  EXPECT_NEAR(measured / omega, 1.0, 0.02);

  // The hard support is the one Kirchhoff's ω11 assumes: it must be stiffer than the soft one
  // and at least as close to ω11.
  sc.boundaries.clear();
  addHardSupport(sc);
  const auto g = testing::measurePlateFrequency(sc, model, a, h);
  ASSERT_GE(g.crossings, 4u);
  std::printf("SS plate 21x21 (hard): omega11 %.2f rad/s, ratio %.4f\n", g.measured,
              g.measured / omega);
  EXPECT_GT(g.measured, measured);
  EXPECT_LE(std::fabs(g.measured / omega - 1.0), std::fabs(measured / omega - 1.0));
}

}  // namespace
}  // namespace shiprk
