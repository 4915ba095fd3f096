// The strain-gradient stabilisation of the one-point shell integration
// (solver/src/strain_gradient.hpp, docs/solver.md "Strain-gradient stabilisation").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <vector>

#include "integrator.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "shiprk/results.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"
#include "solver/threads_and_restart.hpp"
#include "strain_gradient.hpp"
#include "stress_points.hpp"

namespace shiprk {
namespace {

constexpr int kN = 9;
constexpr double kSupport = 2.0;

struct Patch {
  ParticleModel model;
  StressPoints points;
  ShapeFunctionTable table;
  explicit Patch(double jitter, bool curved, double thickness = 0.02)
      : model(makePlateModel(kN, kN, 1.0, 1.0, thickness, elasticSteel(), jitter)) {
    if (curved) bendIntoParaboloid(model);
    points = makeStressPoints(model);
    table = stressPointShapeFunctions(model, points, kSupport);
  }
  ShellForces forces(StrainGradientTerms terms) const {
    ShellForces f(model, points, table, 3, 0.0);
    StrainGradientTable t = strainGradientTable(model, points, table, kSupport);
    t.terms = terms;
    f.enableStrainGradient(std::move(t), false);
    return f;
  }
};

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// Σ_I Ψ^ij_I f(X_I) = f,ij for every quadratic f of the tangent offsets, on a jittered flat
// cloud and a jittered paraboloid (where the offsets are the stencil's tangent projections).
TEST(StrainGradient, ImplicitSecondDerivativesReproduceQuadratics) {
  for (const bool curved : {false, true}) {
    const Patch p(0.3, curved);
    const StrainGradientTable t = strainGradientTable(p.model, p.points, p.table, kSupport);
    EXPECT_EQ(t.singular, 0u);
    double worst = 0.0;
    for (std::size_t s = 0; s < p.points.size(); ++s) {
      double sum[3][6] = {};  // Ψ^ξξ, Ψ^ξη, Ψ^ηη against 1, ξ, η, ξ², ξη, η²
      for (int j = p.table.offset[s]; j < p.table.offset[s + 1]; ++j) {
        const int I = p.table.particle[j];
        const double d[3] = {p.model.x[I] - p.points.x[s], p.model.y[I] - p.points.y[s],
                             p.model.z[I] - p.points.z[s]};
        const double* e1 = &p.points.e1[3 * s];
        const double* e2 = &p.points.e2[3 * s];
        const double xi = d[0] * e1[0] + d[1] * e1[1] + d[2] * e1[2];
        const double eta = d[0] * e2[0] + d[1] * e2[1] + d[2] * e2[2];
        const double f[6] = {1.0, xi, eta, xi * xi, xi * eta, eta * eta};
        const double psi[3] = {t.Nxx[j], t.Nxy[j], t.Nyy[j]};
        for (int k = 0; k < 3; ++k)
          for (int c = 0; c < 6; ++c) sum[k][c] += psi[k] * f[c];
      }
      const double expect[3][6] = {{0, 0, 0, 2, 0, 0}, {0, 0, 0, 0, 1, 0}, {0, 0, 0, 0, 0, 2}};
      const double scale = 1.0 / (0.125 * 0.125);  // 1/Δ², the size of one Ψ
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 6; ++c) {
          // Ψ·1 ~ 1/Δ², Ψ·ξ ~ 1/Δ, Ψ·ξ² ~ 1: each against its own scale.
          const double unit = c == 0 ? scale : c < 3 ? scale * 0.125 : 1.0;
          worst = std::max(worst, std::fabs(sum[k][c] - expect[k][c]) / unit);
        }
    }
    std::printf("%s: worst reproduction error %.2e\n", curved ? "paraboloid" : "flat", worst);
    EXPECT_LT(worst, 1e-10);
  }
}

TEST(StrainGradient, CellSecondMomentsOfARectangle) {
  const ParticleModel m = makePlateModel(5, 3, 1.0, 0.4, 0.01, elasticSteel());
  const StressPoints pts = makeStressPoints(m);
  const double dx = 0.25, dy = 0.2;
  for (std::size_t s = 0; s < pts.size(); ++s) {
    double M[3];
    cellSecondMoments(m, pts, s, M);
    EXPECT_NEAR(M[0], dx * dx * dx * dy / 12.0, 1e-15);
    EXPECT_NEAR(M[1], 0.0, 1e-15);
    EXPECT_NEAR(M[2], dx * dy * dy * dy / 12.0, 1e-15);
  }
}

// The linear operator is symmetric, rigid motions and linear fields give it no stabilisation
// force, and every checkerboard (u, v, w, both in-plane rotations) stores energy: the modes the
// one-point integration misses are controlled with the material's own stiffness.
TEST(StrainGradient, SymmetricNoForceOnLinearFieldsAndTheCheckerboardsHaveEnergy) {
  for (const StrainGradientTerms terms :
       {StrainGradientTerms::kFull, StrainGradientTerms::kDirectional}) {
    const Patch p(0.0, false);
    ShellForces sg = p.forces(terms);
    ShellForces bare(p.model, p.points, p.table, 3, 0.0);
    const std::size_t n = p.model.numParticles();
    std::vector<double> du(3 * n), dt(3 * n), f(3 * n), m(3 * n), fb(3 * n), mb(3 * n);
    auto energy = [&](ShellForces& forces) {
      forces.applyStiffness(du, dt, f, m);
      return 0.5 * (dot(du, f) + dot(dt, m));
    };
    // Linear fields: a stretch with shear and a rigid rotation (small).
    for (std::size_t I = 0; I < n; ++I) {
      const double x = p.model.x[I], y = p.model.y[I];
      du[3 * I] = 1e-3 * x + 2e-4 * y;
      du[3 * I + 1] = -3e-4 * x + 5e-4 * y;
      du[3 * I + 2] = 1e-3 * (x - y);
      dt[3 * I] = -1e-3;  // θ_x with w,y = −1e-3: no transverse shear
      dt[3 * I + 1] = -1e-3;
      dt[3 * I + 2] = 0.0;
    }
    sg.applyStiffness(du, dt, f, m);
    bare.applyStiffness(du, dt, fb, mb);
    double diff = 0.0, size = 0.0;
    for (std::size_t i = 0; i < 3 * n; ++i) {
      diff = std::max({diff, std::fabs(f[i] - fb[i]), std::fabs(m[i] - mb[i])});
      size = std::max(size, std::fabs(fb[i]));
    }
    EXPECT_LT(diff, 1e-9 * size);
    // Symmetry on two random fields.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> a(3 * n), at(3 * n), b(3 * n), bt(3 * n);
    for (std::size_t i = 0; i < 3 * n; ++i) a[i] = u(rng), at[i] = u(rng), b[i] = u(rng);
    for (std::size_t i = 0; i < 3 * n; ++i) bt[i] = u(rng);
    sg.applyStiffness(a, at, f, m);
    const double ab = dot(b, f) + dot(bt, m);
    sg.applyStiffness(b, bt, f, m);
    const double ba = dot(a, f) + dot(at, m);
    EXPECT_NEAR(ab, ba, 1e-10 * std::fabs(ab));
    // Checkerboards against a smooth mode of the same amplitude.
    for (int dof = 0; dof < 5; ++dof) {
      auto fill = [&](bool checker) {
        std::fill(du.begin(), du.end(), 0.0);
        std::fill(dt.begin(), dt.end(), 0.0);
        for (std::size_t I = 0; I < n; ++I) {
          const int i = static_cast<int>(I) % kN, j = static_cast<int>(I) / kN;
          const double v = checker ? ((i + j) % 2 == 0 ? 1.0 : -1.0)
                                   : std::sin(M_PI * p.model.x[I]) * std::sin(M_PI * p.model.y[I]);
          if (dof < 3)
            du[3 * I + dof] = 1e-3 * v;
          else
            dt[3 * I + dof - 3] = 1e-3 * v;
        }
      };
      fill(false);
      const double es = energy(bare);
      fill(true);
      const double ec = energy(sg), ecBare = energy(bare);
      std::printf("%s, dof %d: checkerboard energy / smooth %.3e (without: %.3e)\n",
                  terms == StrainGradientTerms::kFull ? "full" : "directional", dof, ec / es,
                  ecBare / es);
      EXPECT_GT(ec, 10.0 * ecBare) << dof;
    }
  }
}

// A finite rigid rotation of a strained paraboloid patch: the resultants built up by the
// strain stay what they were (stored in the corotational frame), and the rotation does no
// stabilisation work; an elastic deformation's work equals the stored energy.
TEST(StrainGradient, RigidRotationDoesNoWorkAndTheElasticWorkIsStored) {
  const Patch p(0.2, true);
  ShellForces forces = p.forces(StrainGradientTerms::kFull);
  ShellState state;
  state.initialise(p.model, p.points.size(), 3);
  const std::size_t n = p.model.numParticles();
  std::vector<double> f(3 * n), m(3 * n);
  const double dt = 1e-5;
  double work = 0.0;
  // Deform: a quadratic-plus-cubic displacement rate over 50 steps (elastic).
  for (int step = 0; step < 50; ++step) {
    for (std::size_t I = 0; I < n; ++I) {
      const double x = p.model.x[I] - 0.5, y = p.model.y[I] - 0.5;
      state.v[3 * I] = 1e-2 * x * y;
      state.v[3 * I + 1] = 1e-2 * x * x * y;
      state.v[3 * I + 2] = 2e-2 * x * x * x;
      state.omega[3 * I] = 1e-2 * y * y;
      state.omega[3 * I + 1] = -1e-2 * x * y;
      state.omega[3 * I + 2] = 0.0;
    }
    advanceConfiguration(state, dt, forces.membershipParticle());
    work += forces.update(state, dt, f, m).hourglassWork;
  }
  const double stored = forces.hourglassStoredEnergy(state);
  const std::vector<double> before = state.strainGradient;
  std::printf("deformation: stabilisation work %.6e J, stored %.6e J\n", work, stored);
  ASSERT_GT(work, 0.0);
  EXPECT_NEAR(stored, work, 1e-3 * work);
  // Rigid rotation about z through the patch's centre, a quarter turn in 200 steps.
  const int steps = 200;
  const double w = 0.5 * M_PI / (steps * dt);
  double spinWork = 0.0;
  for (int step = 0; step < steps; ++step) {
    for (std::size_t I = 0; I < n; ++I) {
      const double x = state.x[3 * I] - 0.5, y = state.x[3 * I + 1] - 0.5;
      // Velocities rigid about the mid configuration of the step (the midpoint rule).
      const double h = 0.5 * w * dt;
      const double xm = (x - h * y) / (1.0 + h * h) * 1.0, ym = (y + h * x) / (1.0 + h * h);
      state.v[3 * I] = -w * ym;
      state.v[3 * I + 1] = w * xm;
      state.v[3 * I + 2] = 0.0;
      state.omega[3 * I] = state.omega[3 * I + 1] = 0.0;
      state.omega[3 * I + 2] = w;
    }
    advanceConfiguration(state, dt, forces.membershipParticle());
    spinWork += forces.update(state, dt, f, m).hourglassWork;
  }
  double change = 0.0, size = 0.0;
  for (std::size_t k = 0; k < before.size(); ++k) {
    change = std::max(change, std::fabs(state.strainGradient[k] - before[k]));
    size = std::max(size, std::fabs(before[k]));
  }
  std::printf(
      "quarter turn: stabilisation work %.2e of the deformation's, resultants changed by "
      "%.2e of their size\n",
      spinWork / work, change / size);
  EXPECT_LT(std::fabs(spinWork), 1e-6 * work);
  EXPECT_LT(change, 1e-6 * size);
}

// A jittered plastic plate under follower pressure with solver.stabilisation: strain_gradient
// (the stress-gradient resultants yield with their thickness points): 1 and 2 threads give the
// same bits, and a run stopped at step 137 and continued from its checkpoint (step 100) gives the
// bits of the uninterrupted one.
TEST(StrainGradient, OneAndTwoThreadsAndRestartAreBitIdentical) {
  const ParticleModel model = jitteredPlasticPlate();
  Scene sc = plasticPlateScene("strain-gradient test scene");
  sc.solver.stabilisation = "strain_gradient";
  const ThreadsAndRestart runs = runAtOneAndTwoThreadsAndRestarted(sc, model, "sg");
  ResultsReader r1((runs.one / "results.h5").string());
  const Frame last = r1.frame(r1.numFrames() - 1);
  EXPECT_GT(*std::max_element(last.plasticStrainMax.begin(), last.plasticStrainMax.end()), 0.0);
  const History& h1 = r1.history();
  EXPECT_GT(h1.hourglassEnergy.back(), 0.0);  // the stabilisation works, reported as hourglass
  std::printf("internal %.4e J, stabilisation %.4e J, plastic %.4e J\n", h1.internalEnergy.back(),
              h1.hourglassEnergy.back(), h1.plasticDissipation.back());
  expectTheSameBits(runs);
}

}  // namespace
}  // namespace shiprk
