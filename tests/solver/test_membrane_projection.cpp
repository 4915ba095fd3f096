// The projected membrane strain of the one-point shell integration
// (solver/src/membrane_projection.hpp, docs/solver.md "Projected membrane strain").
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <vector>

#include "integration_correction.hpp"
#include "linear_static.hpp"
#include "membrane_projection.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"
#include "solver/threads_and_restart.hpp"
#include "stress_points.hpp"

namespace shiprk {
namespace {

constexpr double kSupport = 2.0;

struct Patch {
  ParticleModel model;
  StressPoints points;
  ShapeFunctionTable table;
  Patch(int n, double jitter, bool curved)
      : model(makePlateModel(n, n, 1.0, 1.0, 0.01, elasticSteel(), jitter)) {
    if (curved) bendIntoParaboloid(model);
    points = makeStressPoints(model);
    table = stressPointShapeFunctions(model, points, kSupport);
    applyVariationalConsistency(model, points, table, kSupport);
  }
  ShellForces forces(bool projected, double q = 0.1) const {
    ShellForces f(model, points, table, 3, q, HourglassVector::kReproducing, false,
                  HourglassOptions{-1.0, true, 3.0});
    if (projected) f.enableMembraneProjection(membranePatches(points));
    return f;
  }
};

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// The coefficients at every point of a jittered curved cloud: the symmetric mean's sum to 1
// and are self-adjoint in the area-weighted inner product (w_s α_st = w_t α_ts), the linear
// fit's sum to 1 and have no first moment; the patches stay in their component and within the
// radius, and the transposed lists hold every forward slot once.
TEST(MembraneProjection, PatchCoefficientsAndTranspose) {
  const Patch p(11, 0.3, true);
  for (const MembraneProjection kind :
       {MembraneProjection::kSymmetricMean, MembraneProjection::kLinearFit}) {
    const MembranePatches mp = membranePatches(p.points, kMembranePatchRadius, kind);
    ASSERT_EQ(mp.size(), p.points.size());
    std::vector<int> seen(mp.point.size(), 0);
    std::size_t smallest = 1000, largest = 0;
    double worst = 0.0;
    for (std::size_t s = 0; s < mp.size(); ++s) {
      double a = 0.0, ax = 0.0, ay = 0.0;
      const double* e1 = &p.points.e1[3 * s];
      const double* e2 = &p.points.e2[3 * s];
      bool self = false;
      for (int j = mp.offset[s]; j < mp.offset[s + 1]; ++j) {
        const int t = mp.point[j];
        self = self || t == static_cast<int>(s);
        EXPECT_EQ(p.points.component[t], p.points.component[s]);
        const double d[3] = {p.points.x[t] - p.points.x[s], p.points.y[t] - p.points.y[s],
                             p.points.z[t] - p.points.z[s]};
        EXPECT_LT(std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]),
                  kMembranePatchRadius * 0.5 * (p.points.spacing[s] + p.points.spacing[t]));
        a += mp.alpha[j];
        ax += mp.alpha[j] * (e1[0] * d[0] + e1[1] * d[1] + e1[2] * d[2]) / p.points.spacing[s];
        ay += mp.alpha[j] * (e2[0] * d[0] + e2[1] * d[1] + e2[2] * d[2]) / p.points.spacing[s];
      }
      EXPECT_TRUE(self);
      worst = std::max(worst, std::fabs(a - 1.0));
      if (kind == MembraneProjection::kLinearFit)
        worst = std::max({worst, std::fabs(ax), std::fabs(ay)});
      const std::size_t count = mp.offset[s + 1] - mp.offset[s];
      smallest = std::min(smallest, count);
      largest = std::max(largest, count);
      for (int k = mp.tOffset[s]; k < mp.tOffset[s + 1]; ++k) {
        const int j = mp.tSlot[k], o = mp.tPoint[k];
        EXPECT_EQ(mp.point[j], static_cast<int>(s));
        EXPECT_GE(j, mp.offset[o]);
        EXPECT_LT(j, mp.offset[o + 1]);
        ++seen[j];
        if (kind == MembraneProjection::kSymmetricMean) {
          // α_os against α_so: s's forward patch holds o too.
          double back = -1.0;
          for (int i = mp.offset[s]; i < mp.offset[s + 1]; ++i)
            if (mp.point[i] == o) back = mp.alpha[i];
          ASSERT_GE(back, 0.0);
          const double lhs = p.points.weight[o] * mp.alpha[j], rhs = p.points.weight[s] * back;
          worst = std::max(worst, std::fabs(lhs - rhs) / std::max(lhs, rhs));
        }
      }
    }
    std::printf("%s: patches of %zu to %zu points; defects %.1e\n",
                kind == MembraneProjection::kLinearFit ? "linear fit" : "symmetric mean", smallest,
                largest, worst);
    EXPECT_LT(worst, 1e-12);
    for (const int c : seen) EXPECT_EQ(c, 1);
  }
}

// The rotations in and out of the global frame are transposes of each other, with the
// engineering shear of the rate and the plain shear of the resultant: n · Π_s(M_t) =
// m · Π_t(N_s) for two unrelated frames, and a lamina's own rate comes back unchanged.
TEST(MembraneProjection, FrameRotationsAreTransposes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto randomFrame = [&](double q[3][3]) {
    const Eigen::Matrix3d Q =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) q[r][c] = Q(r, c);
  };
  double worst = 0.0, back = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    double qs[3][3], qt[3][3], m[3], n[3], M[6], N[6], a[3], b[3], r[3];
    randomFrame(qs);
    randomFrame(qt);
    for (int c = 0; c < 3; ++c) m[c] = u(rng), n[c] = u(rng);
    membraneRateToGlobal(qt, m, M);
    membraneRateFromGlobal(qs, M, a);
    membraneResultantToGlobal(qs, n, N);
    membraneResultantFromGlobal(qt, N, b);
    const double lhs = n[0] * a[0] + n[1] * a[1] + n[2] * a[2];
    const double rhs = m[0] * b[0] + m[1] * b[1] + m[2] * b[2];
    worst = std::max(worst, std::fabs(lhs - rhs));
    membraneRateFromGlobal(qt, M, r);
    for (int c = 0; c < 3; ++c) back = std::max(back, std::fabs(r[c] - m[c]));
  }
  EXPECT_LT(worst, 1e-14);
  EXPECT_LT(back, 1e-15);
}

// On a jittered curved patch (the integration correction on, hourglass control on) the
// projected operator is symmetric, a small rigid rotation gives it no force, and on the flat
// jittered plate a uniform membrane stretch gives the same forces as without the projection
// (the membrane patch test: interior particles none, edge particles h σ·B_I).
TEST(MembraneProjection, SymmetricRigidFreeAndPassesTheMembranePatchTest) {
  for (const bool curved : {false, true}) {
    const Patch p(9, 0.3, curved);
    ShellForces proj = p.forces(true), bare = p.forces(false);
    const std::size_t n = p.model.numParticles();
    std::vector<double> du(3 * n), dt(3 * n), f, m, fb, mb;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> a(3 * n), at(3 * n), b(3 * n), bt(3 * n);
    for (std::size_t i = 0; i < 3 * n; ++i) a[i] = u(rng), at[i] = u(rng), b[i] = u(rng);
    for (std::size_t i = 0; i < 3 * n; ++i) bt[i] = u(rng);
    proj.applyStiffness(a, at, f, m);
    const double ab = dot(b, f) + dot(bt, m);
    proj.applyStiffness(b, bt, f, m);
    const double ba = dot(a, f) + dot(at, m);
    EXPECT_NEAR(ab, ba, 1e-11 * std::fabs(ab)) << curved;
    // A small rigid rotation θ about (0.3, −0.5, 0.8): du = θ × x, every fiber turned by θ.
    const double th[3] = {0.3e-3, -0.5e-3, 0.8e-3};
    for (std::size_t I = 0; I < n; ++I) {
      const double x[3] = {p.model.x[I], p.model.y[I], p.model.z[I]};
      du[3 * I] = th[1] * x[2] - th[2] * x[1];
      du[3 * I + 1] = th[2] * x[0] - th[0] * x[2];
      du[3 * I + 2] = th[0] * x[1] - th[1] * x[0];
      for (int d = 0; d < 3; ++d) dt[3 * I + d] = th[d];
    }
    proj.applyStiffness(du, dt, f, m);
    // Against the force of a unit-scale stretch of the same size.
    double rigid = 0.0;
    for (std::size_t i = 0; i < 3 * n; ++i) rigid = std::max(rigid, std::fabs(f[i]));
    for (std::size_t I = 0; I < n; ++I) {
      du[3 * I] = 1e-3 * p.model.x[I] + 4e-4 * p.model.y[I];
      du[3 * I + 1] = 4e-4 * p.model.x[I] - 6e-4 * p.model.y[I];
      du[3 * I + 2] = 0.0;
      for (int d = 0; d < 3; ++d) dt[3 * I + d] = 0.0;
    }
    proj.applyStiffness(du, dt, f, m);
    double size = 0.0;
    for (std::size_t i = 0; i < 3 * n; ++i) size = std::max(size, std::fabs(f[i]));
    std::printf("%s: symmetry %.1e, rigid rotation force / stretch force %.1e\n",
                curved ? "paraboloid" : "plate", std::fabs(ab - ba) / std::fabs(ab), rigid / size);
    EXPECT_LT(rigid, 1e-9 * size) << curved;
    if (curved) continue;
    bare.applyStiffness(du, dt, fb, mb);
    double diff = 0.0;
    for (std::size_t i = 0; i < 3 * n; ++i)
      diff = std::max({diff, std::fabs(f[i] - fb[i]), std::fabs(m[i] - mb[i])});
    std::printf("plate, uniform stretch: projected − standard force %.1e of the largest\n",
                diff / size);
    EXPECT_LT(diff, 1e-9 * size);
  }
}

// The stiffness of a small free plate and of a free curved (paraboloid) patch, assembled by
// probing with the widened colouring: the projection adds no zero-energy mode. The zero modes
// (below 1e-8 of the largest eigenvalue; the first non-zero one is at 2.3e-7) are the 6 rigid
// motions and one drilling rotation (about the fiber, which has no stiffness) per particle,
// with the projection as without it, and the smallest non-zero eigenvalue does not fall. Without
// any hourglass control the 4 checkerboards of the flat plate are zero modes in both; on the
// paraboloid the projection then has 2 more eigenvalues between 1e-8 and 1e-7 (printed).
TEST(MembraneProjection, NoSpuriousZeroEnergyModes) {
  for (const bool curved : {false, true}) {
    const Patch p(7, 0.0, curved);
    const std::size_t n = p.model.numParticles();
    for (const double q : {0.1, 0.0}) {
      int zeros[2];
      double smallest[2];
      for (const bool projected : {false, true}) {
        ShellForces f = p.forces(projected, q);
        const ShapeFunctionTable coupling =
            projected ? membraneCouplingTable(p.table, f.membranePatches()) : p.table;
        const Eigen::MatrixXd K = Eigen::MatrixXd(assembleLinearStiffness(f, coupling, n));
        const Eigen::MatrixXd Ks = 0.5 * (K + K.transpose());
        EXPECT_LT((K - K.transpose()).norm(), 1e-9 * K.norm());
        const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Ks).eigenvalues();
        const double top = ev.cwiseAbs().maxCoeff();
        int z = 0;
        double next = top;
        for (int i = 0; i < ev.size(); ++i) {
          if (std::fabs(ev[i]) < 1e-8 * top)
            ++z;
          else
            next = std::min(next, std::fabs(ev[i]));
        }
        zeros[projected] = z;
        smallest[projected] = next / top;
        int below[5] = {0, 0, 0, 0, 0};
        for (int i = 0; i < ev.size(); ++i)
          for (int k = 0; k < 5; ++k)
            if (std::fabs(ev[i]) < std::pow(10.0, -11 + k) * top) ++below[k];
        std::printf(
            "  %s: eigenvalues below 1e-11, 1e-10, 1e-9, 1e-8, 1e-7 of the largest: %d %d "
            "%d %d %d\n",
            projected ? "projected" : "standard", below[0], below[1], below[2], below[3], below[4]);
      }
      std::printf(
          "%s, Q = %.1f, %zu particles: zero modes %d standard, %d projected; smallest "
          "other eigenvalue / largest %.2e, %.2e\n",
          curved ? "paraboloid" : "plate", q, n, zeros[0], zeros[1], smallest[0], smallest[1]);
      EXPECT_EQ(zeros[1], zeros[0]);
      if (q > 0.0) {
        EXPECT_EQ(zeros[1], static_cast<int>(6 + n));
        EXPECT_GT(smallest[1], 0.5 * smallest[0]);
      }
    }
  }
}

// A jittered plastic plate under follower pressure with the projected membrane strain: 1 and 2
// threads and a run stopped at step 137 and restarted from its checkpoint give the same bits,
// and the energy balance closes (external work = internal + kinetic).
TEST(MembraneProjection, OneAndTwoThreadsAndRestartAreBitIdentical) {
  const ParticleModel model = jitteredPlasticPlate();
  Scene sc = plasticPlateScene("membrane projection test scene");
  sc.solver.membraneStrain = "projected";
  const ThreadsAndRestart runs = runAtOneAndTwoThreadsAndRestarted(sc, model, "mp");
  ResultsReader r1((runs.one / "results.h5").string());
  const Frame last = r1.frame(r1.numFrames() - 1);
  EXPECT_GT(*std::max_element(last.plasticStrainMax.begin(), last.plasticStrainMax.end()), 0.0);
  const History& h1 = r1.history();
  const double we = h1.externalWork.back(), ie = h1.internalEnergy.back(),
               ke = h1.kineticEnergy.back();
  std::printf("external %.4e J, internal %.4e J, kinetic %.4e J, plastic %.4e J: imbalance %.2e\n",
              we, ie, ke, h1.plasticDissipation.back(), std::fabs(we - ie - ke) / we);
  EXPECT_LT(std::fabs(we - ie - ke), 1e-3 * we);
  expectTheSameBits(runs);
}

// The scene key: standard and projected are accepted, anything else is refused with the key
// named, and the projection does not combine with the strain-gradient stabilisation.
TEST(MembraneProjection, SceneKey) {
  auto scene = [](const std::string& solver) {
    return std::string(
               "materials:\n  al: {E: 69e9, nu: 0.3, density: 2700}\n"
               "geometry:\n  - {type: plate, name: plate, size: [0.25, 0.25], thickness: "
               "6e-3, material: al}\n"
               "resolution: {spacing: 0.05}\nsolver: {end_time: 1, ") +
           solver + "}\n";
  };
  EXPECT_EQ(parseSceneText(scene("membrane_strain: projected"), "a.yaml").solver.membraneStrain,
            "projected");
  EXPECT_EQ(parseSceneText(scene("analysis: dynamic"), "a.yaml").solver.membraneStrain, "standard");
  try {
    parseSceneText(scene("membrane_strain: assumed"), "a.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("solver.membrane_strain"), std::string::npos);
  }
  EXPECT_THROW(
      parseSceneText(scene("stabilisation: strain_gradient, membrane_strain: projected"), "a.yaml"),
      Error);
}

}  // namespace
}  // namespace shiprk
