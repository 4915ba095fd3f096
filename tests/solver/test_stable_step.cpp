// The stable-step estimate (time_step.hpp): the Lanczos bound of ω_max against a dense
// eigensolve of the assembled generalized problem K x = λ M x on tiny models, its
// reproducibility over thread counts, and the detection of a stiffness that is not positive.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "shiprk/error.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"
#include "time_step.hpp"

namespace shiprk {
namespace {

/// The largest eigenvalues of M^{-1/2} K M^{-1/2} of the translations, the rotations and all
/// dofs, K assembled column by column from applyStiffness, M the lumped mass as it is now
/// (after the estimate: the rotational inertia as scaled), the rotational block with the
/// unscaled inertia. Also the asymmetry ‖K − Kᵀ‖/‖K‖ and the smallest full eigenvalue.
struct Dense {
  double translational = 0.0, rotational = 0.0, full = 0.0, smallest = 0.0, asymmetry = 0.0;
};

Dense denseEigenvalues(ShellForces& forces, const LumpedMass& mass) {
  const std::size_t n = mass.mass.size();
  const Eigen::Index dofs = static_cast<Eigen::Index>(6 * n);
  Eigen::MatrixXd K(dofs, dofs);
  std::vector<double> u(3 * n), t(3 * n), f, m;
  for (Eigen::Index j = 0; j < dofs; ++j) {
    std::fill(u.begin(), u.end(), 0.0);
    std::fill(t.begin(), t.end(), 0.0);
    if (j < static_cast<Eigen::Index>(3 * n))
      u[static_cast<std::size_t>(j)] = 1.0;
    else
      t[static_cast<std::size_t>(j) - 3 * n] = 1.0;
    forces.applyStiffness(u, t, f, m);
    for (std::size_t i = 0; i < 3 * n; ++i) {
      K(static_cast<Eigen::Index>(i), j) = f[i];
      K(static_cast<Eigen::Index>(3 * n + i), j) = m[i];
    }
  }
  Dense d;
  d.asymmetry = (K - K.transpose()).norm() / K.norm();
  Eigen::VectorXd w(dofs), wr(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      w(static_cast<Eigen::Index>(3 * i + c)) = 1.0 / std::sqrt(mass.mass[i]);
      w(static_cast<Eigen::Index>(3 * n + 3 * i + c)) = 1.0 / std::sqrt(mass.inertia[i]);
      wr(static_cast<Eigen::Index>(3 * i + c)) =
          std::sqrt(mass.inertiaScale) / std::sqrt(mass.inertia[i]);
    }
  const Eigen::MatrixXd S = 0.5 * (K + K.transpose());
  const Eigen::MatrixXd B = w.asDiagonal() * S * w.asDiagonal();
  const Eigen::Index h = static_cast<Eigen::Index>(3 * n);
  const Eigen::MatrixXd BT = B.topLeftCorner(h, h);
  const Eigen::MatrixXd BR = wr.asDiagonal() * S.bottomRightCorner(h, h) * wr.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
  es.compute(B, Eigen::EigenvaluesOnly);
  d.full = es.eigenvalues()(dofs - 1);
  d.smallest = es.eigenvalues()(0);
  es.compute(BT, Eigen::EigenvaluesOnly);
  d.translational = es.eigenvalues()(h - 1);
  es.compute(BR, Eigen::EigenvaluesOnly);
  d.rotational = es.eigenvalues()(h - 1);
  return d;
}

/// A plate of one component folded back on itself along x = 0.5 (the part beyond turned by
/// 180° − φ about that line), fibers along the cell normals: for a small opening angle φ the
/// support domains reach across the fold to fibers pointing the other way, the defect that made
/// the warship's stiffness not positive at its fine bow (docs/ship-models.md).
ParticleModel foldedPlate(double phiDegrees) {
  ParticleModel m = makePlateModel(11, 5, 1.0, 0.4, 0.01, elasticSteel());
  const double p = phiDegrees * M_PI / 180.0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    if (m.x[i] <= 0.5) continue;
    const double s = m.x[i] - 0.5;
    m.x[i] = 0.5 - s * std::cos(p);
    m.z[i] = s * std::sin(p);
    m.fiber[3 * i] = -std::sin(p);
    m.fiber[3 * i + 2] = -std::cos(p);
  }
  quarterCellAreas(m);
  return m;
}

Scene plainScene(bool scaling = false, double margin = 1.0) {
  Scene sc;
  sc.path = "stable-step";
  sc.solver.rotationalInertiaScaling = scaling;
  sc.solver.rotationalInertiaMargin = margin;
  return sc;
}

/// The estimate, with the inertia scaling it finds applied to shell.mass (as runAnalysis does).
StableStep estimate(const Scene& sc, ShellModel& shell) {
  const StableStep st =
      estimateStableStep(*shell.forces, shell.mass, shell.model, shell.points,
                         {.scaleRotationalInertia = sc.solver.rotationalInertiaScaling,
                          .rotationalMargin = sc.solver.rotationalInertiaMargin});
  scaleRotationalInertia(shell.mass, st.inertiaScale);
  return st;
}

// The Lanczos estimate of each block against the dense eigenvalues of the assembled problem: a
// plate (jittered) and a cylindrical patch, thin (the rotations limit the step) and with the
// rotational inertia scaled to the translational frequency (margin 1: the scaled fiber modes
// and the translational ones crowd the top of the full spectrum) or to half of it (margin 2,
// as the warship runs). Every estimate is above the dense value and, as its residual bound is
// within kStableStepTolerance of a Rayleigh quotient, at most 1% above it (λ = ω²; the
// translational and rotational blocks 2%); the Ritz value is below it. The operator is
// symmetric to rounding.
TEST(StableStep, LanczosBoundIsAboveTheDenseEigenvalueAndWithinOnePercent) {
  const Material mat = elasticSteel();
  struct Case {
    const char* name;
    ParticleModel model;
  };
  const Case cases[] = {
      {"plate 6x6 h 0.02 jitter 0.2", makePlateModel(6, 6, 1.0, 1.0, 0.02, mat, 0.2, 3)},
      {"cylinder 6x6 R 1 h 0.01", makeCylinderPatch(6, 6, 1.0, 0.5, 0.8, 0.0, mat)},
      {"cylinder 7x5 R 0.5 h 0.03 jitter 0.2",
       makeCylinderPatch(7, 5, 0.5, 0.6, 0.5, 0.2, mat, 0.03)},
  };
  const double tol = kStableStepTolerance;
  for (const Case& c : cases)
    for (const double margin : {0.0, 1.0, 2.0}) {
      const Scene sc = plainScene(margin > 0.0, margin > 0.0 ? margin : 1.0);
      ShellModel shell(sc, c.model);
      const StableStep st = estimate(sc, shell);
      const Dense d = denseEigenvalues(*shell.forces, shell.mass);
      const double full = st.omegaMax * st.omegaMax, t = st.omegaTranslational,
                   r = st.omegaRotational;
      std::printf(
          "%s, scaling %s: omega_max %.6e (Ritz %.6e) dense %.6e: +%.3f%%; translational "
          "+%.3f%%, rotational +%.3f%% (lambda); inertia x %.4g, %d steps, %d products\n",
          c.name, margin > 0.0 ? (margin > 1.0 ? "margin 2" : "margin 1") : "off", st.omegaMax,
          st.omegaMaxRitz, std::sqrt(d.full), 100.0 * (full / d.full - 1.0),
          100.0 * (t * t / d.translational - 1.0), 100.0 * (r * r / d.rotational - 1.0),
          st.inertiaScale, st.iterations, st.products);
      EXPECT_LT(d.asymmetry, 1e-12) << c.name;
      EXPECT_GT(d.smallest, -1e-9 * d.full) << c.name;  // positive (null space to rounding)
      EXPECT_EQ(st.indefiniteParticle, -1) << c.name;
      EXPECT_GE(full, d.full * (1.0 - 1e-12)) << c.name;
      EXPECT_LE(full, d.full * (1.0 + tol)) << c.name;
      EXPECT_LE(st.omegaMaxRitz * st.omegaMaxRitz, d.full * (1.0 + 1e-12)) << c.name;
      const double blockTol = kBlockToleranceFactor * tol;
      EXPECT_GE(t * t, d.translational * (1.0 - 1e-12)) << c.name;
      EXPECT_LE(t * t, d.translational * (1.0 + blockTol)) << c.name;
      EXPECT_GE(r * r, d.rotational * (1.0 - 1e-12)) << c.name;
      EXPECT_LE(r * r, d.rotational * (1.0 + blockTol)) << c.name;
      EXPECT_NEAR(st.critical, 2.0 / st.omegaMax, 0.0);
      EXPECT_LT(st.products, 3 * 40);
    }
}

// The Gershgorin bound (gershgorinStableStep) is above the dense λ_max and the Lanczos estimate
// on the same models and mass (scaled inertia included), needs 6 products per colour, and is
// the same bits on 1 and 2 threads. How loose it is gets printed.
TEST(StableStep, GershgorinBoundIsAboveTheDenseEigenvalueAndTheLanczosEstimate) {
  const Material mat = elasticSteel();
  const ParticleModel models[] = {makePlateModel(6, 6, 1.0, 1.0, 0.02, mat, 0.2, 3),
                                  makeCylinderPatch(7, 5, 0.5, 0.6, 0.5, 0.2, mat, 0.03)};
  const int threadsBefore = omp_get_max_threads();
  for (const ParticleModel& model : models)
    for (const double margin : {0.0, 2.0}) {
      const Scene sc = plainScene(margin > 0.0, margin > 0.0 ? margin : 1.0);
      ShellModel shell(sc, model);
      const StableStep st = estimate(sc, shell);
      const Dense d = denseEigenvalues(*shell.forces, shell.mass);
      omp_set_num_threads(1);
      const GershgorinBound g = gershgorinStableStep(*shell.forces, shell.mass, shell.stressTable);
      omp_set_num_threads(2);
      const GershgorinBound g2 = gershgorinStableStep(*shell.forces, shell.mass, shell.stressTable);
      std::printf(
          "Gershgorin omega %.6e, Lanczos %.6e, dense %.6e: bound / dense %.3f (lambda %.3f), %d "
          "products, limiting particle %ld\n",
          g.omegaMax, st.omegaMax, std::sqrt(d.full), g.omegaMax / std::sqrt(d.full),
          g.omegaMax * g.omegaMax / d.full, g.products, g.limitingParticle);
      EXPECT_GE(g.omegaMax * g.omegaMax, d.full * (1.0 - 1e-12));
      EXPECT_GE(g.omegaMax, st.omegaMax);
      EXPECT_EQ(g.products % 6, 0);
      EXPECT_NEAR(g.critical, 2.0 / g.omegaMax, 0.0);
      EXPECT_EQ(g.omegaMax, g2.omegaMax);
      EXPECT_EQ(g.limitingParticle, g2.limitingParticle);
    }
  omp_set_num_threads(threadsBefore);
}

// A stiffness that is not positive (the folded plate at 10°, dense smallest eigenvalue
// negative) is found: the negative Ritz value (a Rayleigh quotient, so not below the smallest
// eigenvalue) and the particle of its Ritz vector, where the two sides are within a support radius;
// no stable step (critical 0), and the run refuses to start naming the cause. The plate folded at
// 60° is positive.
TEST(StableStep, FoldedPlateWithFibersAgainstEachOtherIsNotPositive) {
  const ParticleModel folded = foldedPlate(10.0);
  const Scene sc = plainScene();
  {
    ShellModel shell(sc, folded);
    const StableStep st = estimate(sc, shell);
    const Dense d = denseEigenvalues(*shell.forces, shell.mass);
    ASSERT_GE(st.indefiniteParticle, 0);
    const std::size_t p = static_cast<std::size_t>(st.indefiniteParticle);
    std::printf(
        "folded 10 deg: %s Ritz value %.4e, dense smallest %.4e, largest %.4e; particle %zu "
        "at (%.3f, %.3f, %.3f)\n",
        st.indefiniteBlock.c_str(), st.indefiniteEigenvalue, d.smallest, d.full, p, folded.x[p],
        folded.y[p], folded.z[p]);
    EXPECT_LT(d.smallest, 0.0);
    EXPECT_LT(st.indefiniteEigenvalue, 0.0);
    EXPECT_GE(st.indefiniteEigenvalue, d.smallest * (1.0 + 1e-9));
    EXPECT_FALSE(st.indefiniteBlock.empty());
    // Where the support domains (radius 2 spacings) reach across the fold: a particle of the
    // other side (fiber the other way) within that radius.
    double across = 1e300;
    for (std::size_t i = 0; i < folded.numParticles(); ++i)
      if ((folded.fiber[3 * i + 2] > 0.0) != (folded.fiber[3 * p + 2] > 0.0))
        across = std::min(across, std::hypot(folded.x[i] - folded.x[p], folded.y[i] - folded.y[p],
                                             folded.z[i] - folded.z[p]));
    EXPECT_LT(across, 2.0 * folded.nominalSpacing);
    EXPECT_EQ(st.critical, 0.0);
    EXPECT_EQ(st.omegaMax, 0.0);
  }
  {
    Scene run = sc;
    run.solver.endTime = 1e-3;
    RunOptions o;
    o.threads = 1;
    o.quiet = true;
    o.checkOnly = true;
    try {
      runAnalysis(run, folded, o);
      ADD_FAILURE() << "the folded plate ran";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("no stable step exists"), std::string::npos) << e.what();
    }
  }
  const ParticleModel open = foldedPlate(60.0);
  ShellModel shell(sc, open);
  const StableStep st = estimate(sc, shell);
  const Dense d = denseEigenvalues(*shell.forces, shell.mass);
  EXPECT_GT(d.smallest, -1e-9 * d.full);
  EXPECT_EQ(st.indefiniteParticle, -1);
  EXPECT_GT(st.critical, 0.0);
}

// 1 and 2 threads give the same bits: the reductions sum fixed chunks in a fixed order (a plate
// of 1 600 particles, so that each block spans several chunks).
TEST(StableStep, OneAndTwoThreadsBitIdentical) {
  const ParticleModel model = makePlateModel(40, 40, 1.0, 1.0, 0.01, elasticSteel(), 0.25, 5);
  const Scene sc = plainScene(true, 2.0);
  StableStep st[2];
  for (int k = 0; k < 2; ++k) {
    omp_set_num_threads(k + 1);
    ShellModel shell(sc, model);
    st[k] = estimate(sc, shell);
  }
  omp_set_num_threads(1);
  std::printf("40x40: omega_max %.6e (Ritz %.6e), %d steps, %d products, limited at %ld\n",
              st[0].omegaMax, st[0].omegaMaxRitz, st[0].iterations, st[0].products,
              st[0].limitingParticle);
  EXPECT_EQ(st[0].omegaMax, st[1].omegaMax);
  EXPECT_EQ(st[0].omegaMaxRitz, st[1].omegaMaxRitz);
  EXPECT_EQ(st[0].omegaTranslational, st[1].omegaTranslational);
  EXPECT_EQ(st[0].omegaRotational, st[1].omegaRotational);
  EXPECT_EQ(st[0].inertiaScale, st[1].inertiaScale);
  EXPECT_EQ(st[0].critical, st[1].critical);
  EXPECT_EQ(st[0].iterations, st[1].iterations);
  EXPECT_EQ(st[0].products, st[1].products);
  EXPECT_EQ(st[0].limitingParticle, st[1].limitingParticle);
  EXPECT_GE(st[0].limitingParticle, 0);
}

}  // namespace
}  // namespace shiprk
