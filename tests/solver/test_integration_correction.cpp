// Variationally consistent integration (solver/src/integration_correction.*, docs/solver.md
// "Variationally consistent integration"): the corrected stress-point derivatives satisfy the
// discrete divergence identity Σ_s w_s ∇̃N_I(s) = Σ_b N_I ν w_b, keep (or, in the paper's
// constant mode, break) the derivative reproducing conditions, and pass the membrane patch
// test on a jittered cloud.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "integration_correction.hpp"
#include "integrator.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "shell_state.hpp"
#include "shiprk/results.hpp"
#include "shiprk/solver.hpp"
#include "solver/plate_frequency.hpp"
#include "solver/test_helpers.hpp"
#include "stress_points.hpp"

namespace shiprk {
namespace {

Material steel(double nu = 0.3) {
  Material m;
  m.name = "steel";
  m.youngsModulus = 210e9;
  m.poissonRatio = nu;
  m.density = 7800.0;
  return m;
}

/// A plate (z = 0, [0,1]², n × n) with a web standing on its line y = 0.5 (x–z plane,
/// z ∈ [0, hw], n × nw particles); the junction particles are shared and belong to both.
ParticleModel makeTeeModel(int n, int nw, double hw) {
  ParticleModel m = makePlateModel(n, n, 1.0, 1.0, 0.01, steel());
  const ParticleModel w = makePlateModel(n, nw, 1.0, hw, 0.008, steel());
  const int jMid = (n - 1) / 2;  // plate row at y = 0.5 (n odd)
  std::vector<int> map(w.numParticles());
  std::vector<int> memberOffset = {0}, memberComponent;
  std::vector<double> fiber, thick;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    memberComponent.push_back(0);
    fiber.insert(fiber.end(), {0.0, 0.0, 1.0});
    thick.push_back(0.01);
    const bool junction = std::fabs(m.y[i] - 0.5) < 1e-12;
    if (junction) {
      memberComponent.push_back(1);
      fiber.insert(fiber.end(), {0.0, -1.0, 0.0});
      thick.push_back(0.008);
    }
    memberOffset.push_back(static_cast<int>(memberComponent.size()));
  }
  for (std::size_t i = 0; i < w.numParticles(); ++i) {
    const int iw = static_cast<int>(i) % n, jw = static_cast<int>(i) / n;
    if (jw == 0) {
      map[i] = jMid * n + iw;
      continue;
    }
    map[i] = static_cast<int>(m.x.size());
    m.x.push_back(w.x[i]);
    m.y.push_back(0.5);
    m.z.push_back(w.y[i]);
    m.area.push_back(0.0);
    memberComponent.push_back(1);
    fiber.insert(fiber.end(), {0.0, -1.0, 0.0});
    thick.push_back(0.008);
    memberOffset.push_back(static_cast<int>(memberComponent.size()));
  }
  m.memberOffset = memberOffset;
  m.memberComponent = memberComponent;
  m.fiber = fiber;
  m.memberThickness = thick;
  // Web cells: the plate builder's quads (counter-clockwise about +z of its own x–y) map to
  // x–z, counter-clockwise about −y, the web fiber.
  for (std::size_t c = 0; c < w.numCells(); ++c) {
    for (int k = w.cellOffset[c]; k < w.cellOffset[c + 1]; ++k)
      m.cellNodes.push_back(map[w.cellNodes[k]]);
    m.cellOffset.push_back(static_cast<int>(m.cellNodes.size()));
    m.cellComponent.push_back(1);
  }
  Component web;
  web.name = "web";
  web.kind = "web";
  web.thickness = 0.008;
  web.material = 0;
  m.components.push_back(web);
  std::fill(m.area.begin(), m.area.end(), 0.0);
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    Vec3 cen, nrm;
    double a = 0;
    m.cellGeometry(c, cen, a, nrm);
    for (int k = m.cellOffset[c]; k < m.cellOffset[c + 1]; ++k) m.area[m.cellNodes[k]] += 0.25 * a;
  }
  m.validate();
  return m;
}

double norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/// max over memberships of the tangential |Σ_s w ∇N_I − Σ_b N_I ν w_b| [m].
double identityMismatch(const ParticleModel& m, const StressPoints& sp,
                        const ShapeFunctionTable& t) {
  const std::vector<double> B = vciBoundaryIntegral(m, sp, 2.0);
  const std::vector<double> D = vciDomainIntegral(m, sp, t);
  double worst = 0.0;
  for (std::size_t k = 0; k < m.numMemberships(); ++k) {
    double r[3];
    for (int d = 0; d < 3; ++d) r[d] = B[3 * k + d] - D[3 * k + d];
    const double* y = &m.fiber[3 * k];
    const double rn = r[0] * y[0] + r[1] * y[1] + r[2] * y[2];
    for (int d = 0; d < 3; ++d) r[d] -= rn * y[d];
    worst = std::max(worst, norm3(r));
  }
  return worst;
}

/// Largest violation of the derivative reproducing conditions at the stress points,
/// made dimensionless with the spacing Δ_s: |Σ ∇N_I| Δ and |Σ ∇N_I ⊗ (ξ_I, η_I) − I|
/// (tangential 2 × 2 block), and separately the normal offset term |Σ ∇N_I ζ_I| (curved only).
struct Reproduction {
  double zeroth = 0.0, first = 0.0, normal = 0.0;
};
Reproduction reproduction(const ParticleModel& m, const StressPoints& sp,
                          const ShapeFunctionTable& t) {
  Reproduction r;
  for (std::size_t s = 0; s < sp.size(); ++s) {
    const double* e1 = &sp.e1[3 * s];
    const double* e2 = &sp.e2[3 * s];
    const double* e3 = &sp.e3[3 * s];
    double s0[2] = {0, 0}, s1[2][2] = {{0, 0}, {0, 0}}, sn[2] = {0, 0};
    for (int j = t.offset[s]; j < t.offset[s + 1]; ++j) {
      const int I = t.particle[j];
      const double dx[3] = {m.x[I] - sp.x[s], m.y[I] - sp.y[s], m.z[I] - sp.z[s]};
      const double xi = dx[0] * e1[0] + dx[1] * e1[1] + dx[2] * e1[2];
      const double eta = dx[0] * e2[0] + dx[1] * e2[1] + dx[2] * e2[2];
      const double zeta = dx[0] * e3[0] + dx[1] * e3[1] + dx[2] * e3[2];
      const double g[2] = {t.dNdXi[j], t.dNdEta[j]};
      for (int a = 0; a < 2; ++a) {
        s0[a] += g[a];
        s1[a][0] += g[a] * xi;
        s1[a][1] += g[a] * eta;
        sn[a] += g[a] * zeta;
      }
    }
    const double h = sp.spacing[s];
    for (int a = 0; a < 2; ++a) {
      r.zeroth = std::max(r.zeroth, std::fabs(s0[a]) * h);
      r.normal = std::max(r.normal, std::fabs(sn[a]));
      for (int b = 0; b < 2; ++b) r.first = std::max(r.first, std::fabs(s1[a][b] - (a == b)));
    }
  }
  return r;
}

struct Disc {
  ParticleModel model;
  StressPoints points;
  ShapeFunctionTable table;
  VciReport report;
  Disc(ParticleModel m, bool correct, VciMode mode = VciMode::kReproducing) : model(std::move(m)) {
    points = makeStressPoints(model);
    table = stressPointShapeFunctions(model, points, 2.0);
    if (correct) {
      VciOptions o;
      o.mode = mode;
      report = applyVariationalConsistency(model, points, table, 2.0, o);
    }
  }
};

// The boundary quadrature itself: a closed polygon has Σ_I B_I = ∮ ν = 0 and, since Σ N_I X_I
// reproduces x and 2-point Gauss is exact for linear functions on straight edges,
// Σ_I B_I ⊗ X_I = ∮ ν ⊗ x = area · I (the in-plane block). Round-off: 1e-12 of the area.
TEST(IntegrationCorrection, BoundaryIntegralIsExactForLinearFields) {
  for (const double jitter : {0.0, 0.3}) {
    const ParticleModel m = makePlateModel(11, 8, 1.2, 0.7, 0.01, steel(), jitter, 3);
    const StressPoints sp = makeStressPoints(m);
    std::size_t edges = 0;
    const std::vector<double> B = vciBoundaryIntegral(m, sp, 2.0, &edges);
    EXPECT_EQ(edges, 2u * (10 + 7));
    double s[3] = {0, 0, 0}, sx[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    for (std::size_t k = 0; k < m.numMemberships(); ++k) {
      const double X[3] = {m.x[k], m.y[k], m.z[k]};
      for (int a = 0; a < 3; ++a) {
        s[a] += B[3 * k + a];
        for (int b = 0; b < 3; ++b) sx[a][b] += B[3 * k + a] * X[b];
      }
    }
    const double area = 1.2 * 0.7;
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(s[a], 0.0, 1e-12 * area) << "jitter " << jitter;
      for (int b = 0; b < 3; ++b)
        EXPECT_NEAR(sx[a][b], (a == b && a < 2) ? area : 0.0, 1e-12 * area)
            << "jitter " << jitter << " component " << a << b;
    }
  }
}

// (1) The integration constraint after the correction, for every particle, on a regular and a
// 30%-jittered plate, both modes. Tolerance 1e-10 m on a 1 m plate (the terms are O(Δ) = 0.08 m;
// CG stops at 1e-13 of the initial mismatch).
TEST(IntegrationCorrection, DivergenceIdentityHoldsForEveryParticle) {
  for (const double jitter : {0.0, 0.3})
    for (const VciMode mode : {VciMode::kReproducing, VciMode::kConstant}) {
      const char* name = mode == VciMode::kReproducing ? "reproducing" : "constant";
      Disc before(makePlateModel(13, 13, 1.0, 1.0, 0.01, steel(), jitter, 7), false);
      Disc after(makePlateModel(13, 13, 1.0, 1.0, 0.01, steel(), jitter, 7), true, mode);
      const double m0 = identityMismatch(before.model, before.points, before.table);
      const double m1 = identityMismatch(after.model, after.points, after.table);
      std::printf(
          "VCI %s, jitter %.1f: mismatch %.3e -> %.3e m (report %.3e), CG %d it, max |dgrad| "
          "%.3f/Δ\n",
          name, jitter, m0, m1, after.report.mismatchAfter, after.report.iterations,
          after.report.maxCorrectionRelative);
      EXPECT_GT(m0, 1e-4) << "the uncorrected centroid rule should fail near the edges";
      EXPECT_LT(m1, 1e-10) << name << " jitter " << jitter;
      EXPECT_NEAR(after.report.mismatchBefore, m0, 1e-12);
      EXPECT_TRUE(after.report.converged);
      EXPECT_EQ(after.report.uncorrectable, 0u);
    }
}

// (1b) Reproducing conditions of the derivatives. The default mode keeps Σ ∇̃N_I = 0 and
// Σ ∇̃N_I ⊗ ξ_I = I to round-off (1e-11; uncorrected RK reaches ~1e-13); the paper's constant
// correction breaks them — measured and printed, and bounded below so that the difference
// between the modes stays visible.
TEST(IntegrationCorrection, ReproducingConditionsOfTheDerivatives) {
  for (const double jitter : {0.0, 0.3}) {
    Disc plain(makePlateModel(13, 13, 1.0, 1.0, 0.01, steel(), jitter, 7), false);
    Disc rep(makePlateModel(13, 13, 1.0, 1.0, 0.01, steel(), jitter, 7), true);
    Disc cst(makePlateModel(13, 13, 1.0, 1.0, 0.01, steel(), jitter, 7), true, VciMode::kConstant);
    const Reproduction r0 = reproduction(plain.model, plain.points, plain.table);
    const Reproduction r1 = reproduction(rep.model, rep.points, rep.table);
    const Reproduction r2 = reproduction(cst.model, cst.points, cst.table);
    std::printf(
        "jitter %.1f: |sum dN|*Δ, |sum dN xi - I|: RK %.1e %.1e, VCI-reproducing %.1e %.1e, "
        "VCI-constant %.1e %.1e\n",
        jitter, r0.zeroth, r0.first, r1.zeroth, r1.first, r2.zeroth, r2.first);
    EXPECT_LT(r0.zeroth, 1e-11);
    EXPECT_LT(r0.first, 1e-11);
    EXPECT_LT(r1.zeroth, 1e-11);
    EXPECT_LT(r1.first, 1e-11);
    EXPECT_GT(r2.zeroth, 1e-3);
  }
}

/// The discretisation with its force routine.
struct Shell {
  Disc d;
  std::unique_ptr<ShellForces> forces;
  ShellState state;
  std::vector<double> f, m;
  Shell(ParticleModel model, bool correct, VciMode mode = VciMode::kReproducing)
      : d(std::move(model), correct, mode) {
    forces = std::make_unique<ShellForces>(d.model, d.points, d.table, 3);
    state.initialise(d.model, d.points.size(), 3);
  }
};

/// Max |f| over particles at least 4.5 Δ from the edges of the unit square (their supports
/// see no boundary), in units of σ h Δ.
double interiorForce(const ParticleModel& m, const std::vector<double>& f, double scale) {
  const double dx = 1.0 / 12.0;
  double fmax = 0.0;
  for (std::size_t i = 0; i < m.numParticles(); ++i) {
    const double x = m.x[i], y = m.y[i];
    if (x < 4.5 * dx || x > 1 - 4.5 * dx || y < 4.5 * dx || y > 1 - 4.5 * dx) continue;
    fmax = std::max({fmax, std::fabs(f[3 * i]), std::fabs(f[3 * i + 1]), std::fabs(f[3 * i + 2])});
  }
  return fmax / scale;
}

// (2) Patch test through the linear stiffness operator (exact linear elasticity at the
// reference configuration): u = ε·X gives uniform σ, and the internal force of EVERY particle
// is then h σ·B_I, the boundary traction of that stress; interior ones get none. Tolerance
// 1e-9 of σ h Δ. Without the correction the interior force is 0.40 σ h Δ (the bound 0.1
// checks that the test sees it).
TEST(IntegrationCorrection, PatchTestJitteredLinearOperator) {
  const double E = 210e9, nu = 0.3, h = 0.01, dx = 1.0 / 12.0;
  const double a = 1e-4, b = 0.4e-4, g = 0.6e-4;
  const double c = E / (1 - nu * nu);
  const double sxx = c * (a + nu * b), syy = c * (nu * a + b), sxy = E / (2 * (1 + nu)) * g;
  for (const bool correct : {false, true}) {
    Shell s(makePlateModel(13, 13, 1.0, 1.0, h, steel(), 0.3, 7), correct);
    const std::size_t n = s.d.model.numParticles();
    std::vector<double> du(3 * n, 0.0), dth(3 * n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      du[3 * i] = a * s.d.model.x[i] + 0.5 * g * s.d.model.y[i];
      du[3 * i + 1] = 0.5 * g * s.d.model.x[i] + b * s.d.model.y[i];
    }
    s.forces->applyStiffness(du, dth, s.f, s.m);
    const double fi = interiorForce(s.d.model, s.f, sxx * h * dx);
    std::printf("linear patch test, jitter 0.3, VCI %s: interior |f| = %.3e sigma h dx\n",
                correct ? "on" : "off", fi);
    if (!correct) {
      EXPECT_GT(fi, 0.1);
      continue;
    }
    EXPECT_LT(fi, 1e-9);
    const std::vector<double> B = vciBoundaryIntegral(s.d.model, s.d.points, 2.0);
    double worst = 0.0, mmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double fx = h * (sxx * B[3 * i] + sxy * B[3 * i + 1]);
      const double fy = h * (sxy * B[3 * i] + syy * B[3 * i + 1]);
      worst = std::max({worst, std::fabs(s.f[3 * i] - fx), std::fabs(s.f[3 * i + 1] - fy),
                        std::fabs(s.f[3 * i + 2])});
      for (int d = 0; d < 3; ++d) mmax = std::max(mmax, std::fabs(s.m[3 * i + d]));
    }
    EXPECT_LT(worst, 1e-9 * sxx * h * dx);
    EXPECT_LT(mmax, 1e-9 * sxx * h * dx * h);
  }
}

// (2b) The same through the explicit force routine (rate form, one step). The stress is
// uniform only up to the turn of each stress point's frame within the finite step (0.17 a σ,
// test_shell.cpp), so the stretch is small (a = 1e-8): interior force 1e-7 σ h Δ allows for
// that first-order effect (measured values printed); without VCI it is 0.40 σ h Δ.
TEST(IntegrationCorrection, PatchTestJitteredForceRoutine) {
  const double h = 0.01, dx = 1.0 / 12.0, a = 1e-8;
  for (const bool correct : {false, true}) {
    Shell s(makePlateModel(13, 13, 1.0, 1.0, h, steel(), 0.3, 7), correct);
    const std::size_t n = s.d.model.numParticles();
    for (std::size_t i = 0; i < n; ++i) s.state.v[3 * i] = a * s.d.model.x[i];
    advanceConfiguration(s.state, 1.0, s.forces->membershipParticle());
    s.forces->update(s.state, 1.0, s.f, s.m);
    const double s0 = s.state.material[1].stress[0];
    ASSERT_GT(s0, 0.0);
    const double fi = interiorForce(s.d.model, s.f, s0 * h * dx);
    std::printf("force-routine patch test, jitter 0.3, VCI %s: interior |f| = %.3e sigma h dx\n",
                correct ? "on" : "off", fi);
    if (correct)
      EXPECT_LT(fi, 1e-7);
    else
      EXPECT_GT(fi, 0.1);
  }
}

// Rigid translation of the jittered plate with the corrected table: the default mode keeps
// Σ ∇̃N_I = 0, so there is no strain (E·1e-10, as test_shell.cpp). The paper's constant
// correction does not: the same motion strains the body — the reason it is not the default.
TEST(IntegrationCorrection, RigidTranslationStaysStressFree) {
  for (const VciMode mode : {VciMode::kReproducing, VciMode::kConstant}) {
    Shell s(makePlateModel(9, 9, 1.0, 1.0, 0.02, steel(), 0.3, 7), true, mode);
    const double dt = 1e-5;
    for (std::size_t i = 0; i < s.d.model.numParticles(); ++i) {
      s.state.v[3 * i] = 6.0;
      s.state.v[3 * i + 1] = -8.0;
      s.state.v[3 * i + 2] = 3.0;
    }
    for (int step = 0; step < 20; ++step) {
      advanceConfiguration(s.state, dt, s.forces->membershipParticle());
      s.forces->update(s.state, dt, s.f, s.m);
    }
    double smax = 0.0;
    for (const auto& ms : s.state.material)
      for (int c = 0; c < 5; ++c) smax = std::max(smax, std::fabs(ms.stress[c]));
    const bool rep = mode == VciMode::kReproducing;
    std::printf("rigid translation 10 m/s x 2e-4 s, VCI %s: max |stress| = %.3e Pa\n",
                rep ? "reproducing" : "constant", smax);
    if (rep)
      EXPECT_LT(smax, 210e9 * 1e-10);
    else
      EXPECT_GT(smax, 1e3);
  }
}

// Junction: a web on a plate. Each membership is corrected over its own component, and the
// junction line is a boundary of both; the identity holds per membership (1e-10 m).
TEST(IntegrationCorrection, JunctionComponentsCorrectedSeparately) {
  Disc before(makeTeeModel(9, 5, 0.3), false);
  Disc after(makeTeeModel(9, 5, 0.3), true);
  // Plate: 4 × 8 free edges; web: 8 (free top) + 2 × 4 (ends) + 8 (junction).
  EXPECT_EQ(after.report.boundaryEdges, 32u + 24u);
  const double m0 = identityMismatch(before.model, before.points, before.table);
  const double m1 = identityMismatch(after.model, after.points, after.table);
  std::printf("tee: mismatch %.3e -> %.3e m\n", m0, m1);
  EXPECT_GT(m0, 1e-4);
  EXPECT_LT(m1, 1e-10);
  const Reproduction r = reproduction(after.model, after.points, after.table);
  EXPECT_LT(r.zeroth, 1e-11);
  EXPECT_LT(r.first, 1e-11);
}

// Curved: a cylindrical panel (R = 1 m, 60°, regular and jittered 25%). The tangent planes of
// the stress points in a support differ, and the exact problem is ill-posed there (corrections
// of 280/Δ on the jittered panel without regularisation), so curved components solve it with the
// penalty ε = 1e-4: the identity is met approximately (measured 7.2e-3 → 5.1e-5 m regular,
// 4.3e-2 → 7.4e-5 m jittered). Bounds: the tangential mismatch drops at least 100×, the
// corrections stay below 0.1/Δ, and the derivative reproducing conditions in the tangent plane
// hold to 1e-10.
TEST(IntegrationCorrection, CylindricalPanelFirstOrder) {
  for (const double jitter : {0.0, 0.25}) {
    const ParticleModel m = makeCylinderPatch(13, 13, 1.0, M_PI / 6.0, 1.0, jitter, steel(0.0));
    Disc before(m, false);
    Disc rep(m, true);
    Disc cst(m, true, VciMode::kConstant);
    const double m0 = identityMismatch(before.model, before.points, before.table);
    const double m1 = identityMismatch(rep.model, rep.points, rep.table);
    const double m2 = identityMismatch(cst.model, cst.points, cst.table);
    const Reproduction r1 = reproduction(rep.model, rep.points, rep.table);
    std::printf(
        "cylinder jitter %.2f: tangential mismatch %.3e -> %.3e (reproducing, CG %d it, %s) / "
        "%.3e (constant) m; normal part left %.3e m; sum dN zeta %.2e\n",
        jitter, m0, m1, rep.report.iterations, rep.report.converged ? "converged" : "capped", m2,
        rep.report.normalMismatchDropped, r1.normal);
    EXPECT_LT(m1, 0.01 * m0);
    EXPECT_LT(m2, 0.1 * m0);
    EXPECT_LT(rep.report.maxCorrectionRelative, 0.1);
    EXPECT_TRUE(rep.report.converged);
    EXPECT_LT(r1.zeroth, 1e-10);
    EXPECT_LT(r1.first, 1e-10);
  }
}

// Curved patch test: axial stretch of the cylindrical panel with ν = 0 (uniform axial stress,
// no hoop stress, so interior particles carry no net force in the exact solution), through the
// linear operator. Jittered: 0.34 σ h Δ without, 4.6e-4 with the correction (bound: 100× less).
// Regular: the uncorrected rule is exact by symmetry (4e-15) and the correction makes it WORSE,
// 1.1e-5 σ h Δ (the penalised, first-order correction of the boundary rows leaks inwards);
// bound 1e-4 records that level.
TEST(IntegrationCorrection, CylindricalPanelAxialPatchTest) {
  const double h = 0.01, a = 1e-4;
  for (const double jitter : {0.0, 0.25}) {
    double res[2];
    for (const bool correct : {false, true}) {
      Shell s(makeCylinderPatch(13, 13, 1.0, M_PI / 6.0, 1.0, jitter, steel(0.0)), correct);
      const std::size_t n = s.d.model.numParticles();
      std::vector<double> du(3 * n, 0.0), dth(3 * n, 0.0);
      for (std::size_t i = 0; i < n; ++i) du[3 * i + 1] = a * s.d.model.y[i];
      s.forces->applyStiffness(du, dth, s.f, s.m);
      const double dx = 1.0 / 12.0, sig = 210e9 * a;
      // Interior: 4.5 Δ from the straight edges (y) and the curved ones (arc length).
      double fmax = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double arc = std::atan2(s.d.model.x[i], s.d.model.z[i]) + M_PI / 6.0;
        const double L = M_PI / 3.0, y = s.d.model.y[i];
        if (arc < 4.5 * L / 12 || arc > L - 4.5 * L / 12 || y < 4.5 * dx || y > 1 - 4.5 * dx)
          continue;
        fmax = std::max({fmax, norm3(&s.f[3 * i])});
      }
      res[correct] = fmax / (sig * h * dx);
    }
    std::printf(
        "cylinder axial patch test, jitter %.2f: interior |f| = %.3e (off) -> %.3e (on) "
        "sigma h dx\n",
        jitter, res[0], res[1]);
    if (jitter > 0.0)
      EXPECT_LT(res[1], 0.01 * res[0]);
    else
      EXPECT_LT(res[1], 1e-4);
  }
}

// --- the simply supported plate with the correction on and off -------------------------------

Scene ssPlateScene(bool vci, double hourglass) {
  Scene sc;
  sc.path = "vci-test";
  sc.solver.thicknessPoints = 3;
  sc.solver.integrationCorrection = vci;
  sc.solver.hourglassCoefficient = hourglass;
  BoundarySpec b;
  b.type = "simply_supported";
  b.region.set = "edges";
  sc.boundaries.push_back(b);
  sc.output.gauges.push_back({"centre", {0.5, 0.5, 0.0}});
  return sc;
}

/// Static centre deflection under uniform q over the Timoshenko value 4.062e-3 q a⁴/D (as in
/// test_dynamics.cpp), by dynamic relaxation.
double staticRatio(int nx, bool vci, double hourglass, double jitter = 0.0) {
  const double a = 1.0, h = 0.02, q = 1e3, E = 210e9, nu = 0.3;
  const ParticleModel model = makePlateModel(nx, nx, a, a, h, steel(), jitter, 7);
  Scene sc = ssPlateScene(vci, hourglass);
  sc.solver.analysis = "quasi_static";
  sc.solver.loadSteps = 1;
  sc.solver.residualTolerance = 1e-6;
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = q;
  sc.loads.push_back(p);
  RunOptions o;
  o.quiet = true;
  o.threads = 1;
  o.resultsPath = (std::filesystem::path(::testing::TempDir()) / "vci_static.h5").string();
  runAnalysis(sc, model, o);
  ResultsReader r(o.resultsPath);
  const double D = E * h * h * h / (12 * (1 - nu * nu));
  // Magnitude: the sign convention of pressure is the loads' business, not this test's.
  return std::fabs(r.history().gaugeDisplacement[0].back()) / (4.062e-3 * q * a * a * a * a / D);
}

/// Fundamental frequency over Kirchhoff's ω11 (as in test_dynamics.cpp): free vibration from
/// the mode shape, period from the zero crossings of the physical centre deflection.
double frequencyRatio(int nx, bool vci, double hourglass, double jitter = 0.0) {
  const double a = 1.0, h = 0.02;
  const ParticleModel model = makePlateModel(nx, nx, a, a, h, steel(), jitter, 7);
  const auto f = testing::measurePlateFrequency(ssPlateScene(vci, hourglass), model, a, h);
  return f.measured / f.kirchhoff;  // 0 with fewer than 4 zero crossings
}

// The coarse SS plate (9×9, regular) with and without the correction. On a regular grid the
// correction acts near the edges only. Bounds: each ratio within 8% of the reference (the
// regression bound of test_dynamics.cpp), and the corrected static error not larger than the
// uncorrected one by more than 0.5% (the numbers are printed; docs/solver.md has the table).
TEST(IntegrationCorrection, SimplySupportedPlateCoarseOnOff) {
  const double off = staticRatio(9, false, 0.0), on = staticRatio(9, true, 0.0);
  const double fOff = frequencyRatio(9, false, 0.0), fOn = frequencyRatio(9, true, 0.0);
  std::printf(
      "SS plate 9x9, hourglass 0: static w/w_T off %.4f on %.4f; omega/omega11 off %.4f "
      "on %.4f\n",
      off, on, fOff, fOn);
  EXPECT_NEAR(on, 1.0, 0.08);
  EXPECT_NEAR(fOn, 1.0, 0.08);
  EXPECT_LT(std::fabs(on - 1.0), std::fabs(off - 1.0) + 0.005);
}

// Convergence table (slow: minutes). Run with --gtest_also_run_disabled_tests; sizes from
// SHIPRK_VCI_SIZES (default "9 13 17 25" static, frequency at 9 11 15 21).
TEST(IntegrationCorrection, DISABLED_SimplySupportedPlateConvergenceTable) {
  const char* hgEnv = std::getenv("SHIPRK_VCI_HOURGLASS");
  const double hg = hgEnv ? std::atof(hgEnv) : 0.0;
  const char* jEnv = std::getenv("SHIPRK_VCI_JITTER");
  const double jit = jEnv ? std::atof(jEnv) : 0.0;
  for (int nx : {9, 13, 17, 25}) {
    const double off = staticRatio(nx, false, hg, jit), on = staticRatio(nx, true, hg, jit);
    std::printf("static %dx%d (hourglass %.2f, jitter %.2f): off %.4f on %.4f\n", nx, nx, hg, jit,
                off, on);
    std::fflush(stdout);
    EXPECT_GT(on, 0.0);
  }
  for (int nx : {9, 11, 15, 21}) {
    const double off = frequencyRatio(nx, false, hg, jit), on = frequencyRatio(nx, true, hg, jit);
    std::printf("frequency %dx%d (hourglass %.2f, jitter %.2f): off %.4f on %.4f\n", nx, nx, hg,
                jit, off, on);
    std::fflush(stdout);
    EXPECT_GT(on, 0.0);
  }
}

// Both solvers of the correction system run in parallel (gathered products, dot products in
// fixed chunks; the coarse Cholesky factor is serial): the corrected derivatives are the same bits
// on 1 and 2 threads.
TEST(IntegrationCorrection, OneAndTwoThreadsBitIdentical) {
  const ParticleModel m = makePlateModel(21, 17, 1.0, 0.8, 0.01, steel(), 0.3, 5);
  const StressPoints sp = makeStressPoints(m);
  const ShapeFunctionTable t0 = stressPointShapeFunctions(m, sp, 2.0);
  for (const VciSolver solver : {VciSolver::kTwoLevel, VciSolver::kJacobiCG}) {
    VciOptions o;
    o.solver = solver;
    ShapeFunctionTable t1 = t0, t2 = t0;
    const int before = omp_get_max_threads();
    omp_set_num_threads(1);
    const VciReport r1 = applyVariationalConsistency(m, sp, t1, 2.0, o);
    omp_set_num_threads(2);
    const VciReport r2 = applyVariationalConsistency(m, sp, t2, 2.0, o);
    omp_set_num_threads(before);
    EXPECT_TRUE(r1.converged);
    EXPECT_EQ(r1.twoLevel, solver == VciSolver::kTwoLevel);
    EXPECT_GE(r1.iterations, 1);
    if (solver == VciSolver::kJacobiCG) {
      EXPECT_GT(r1.iterations, 10);
    }
    EXPECT_EQ(r1.iterations, r2.iterations);
    EXPECT_EQ(t1.dNdXi, t2.dNdXi);
    EXPECT_EQ(t1.dNdEta, t2.dNdEta);
    EXPECT_NE(t1.dNdXi, t0.dNdXi);
  }
}

/// max_j |∇̃N_j(a) − ∇̃N_j(b)| Δ_s over the slots, and max_j |∇̃N_j(a) − ∇N_j| Δ_s (the
/// correction itself), both dimensionless.
struct SolverDifference {
  double difference = 0.0, correction = 0.0;
};
SolverDifference solverDifference(const StressPoints& sp, const ShapeFunctionTable& raw,
                                  const ShapeFunctionTable& a, const ShapeFunctionTable& b) {
  SolverDifference d;
  for (std::size_t s = 0; s < sp.size(); ++s)
    for (int j = a.offset[s]; j < a.offset[s + 1]; ++j) {
      const double h = sp.spacing[s];
      d.difference = std::max(d.difference,
                              h * std::hypot(a.dNdXi[j] - b.dNdXi[j], a.dNdEta[j] - b.dNdEta[j]));
      d.correction = std::max(
          d.correction, h * std::hypot(a.dNdXi[j] - raw.dNdXi[j], a.dNdEta[j] - raw.dNdEta[j]));
    }
  return d;
}

// The two-level solver (Jacobi sweeps around a cubic B-spline coarse correction, as the CG's
// preconditioner) gives the corrections of the Jacobi-preconditioned CG to the solver
// tolerance, in fewer iterations: a jittered and a regular plate, the tee (two flat components with
// a junction) and the jittered cylindrical panel (curved: the Tikhonov term). Also the fallback:
// with no room for the coarse factor the Jacobi CG runs, the same bits as asking for it.
TEST(IntegrationCorrection, TwoLevelSolverMatchesJacobiCG) {
  struct Case {
    const char* name;
    ParticleModel model;
  };
  std::vector<Case> cases;
  cases.push_back(
      {"plate 31x25 jitter 0.3", makePlateModel(31, 25, 1.0, 0.8, 0.01, steel(), 0.3, 3)});
  cases.push_back({"plate 41x41 regular", makePlateModel(41, 41, 1.0, 1.0, 0.01, steel())});
  cases.push_back({"tee 9x5", makeTeeModel(9, 5, 0.3)});
  cases.push_back(
      {"cylinder jitter 0.25", makeCylinderPatch(17, 13, 1.0, M_PI / 6, 0.8, 0.25, steel())});
  for (const Case& c : cases) {
    const StressPoints sp = makeStressPoints(c.model);
    const ShapeFunctionTable raw = stressPointShapeFunctions(c.model, sp, 2.0);
    ShapeFunctionTable td = raw, tc = raw, tf = raw;
    VciOptions od, oc, of;
    oc.solver = VciSolver::kJacobiCG;
    of.maxFactorNonZeros = 1;  // the factor does not fit: falls back to the Jacobi CG
    const VciReport rd = applyVariationalConsistency(c.model, sp, td, 2.0, od);
    const VciReport rc = applyVariationalConsistency(c.model, sp, tc, 2.0, oc);
    const VciReport rf = applyVariationalConsistency(c.model, sp, tf, 2.0, of);
    const SolverDifference d = solverDifference(sp, raw, td, tc);
    std::printf(
        "%s: two-level %d it (K %zu nonzeros, coarse %zu unknowns, factor %zu nonzeros), "
        "Jacobi CG %d it; mismatch %.2e / %.2e m; max |dgrad| %.3e, two-level - CG %.2e "
        "(x Delta)\n",
        c.name, rd.iterations, rd.matrixNonZeros, rd.coarseUnknowns, rd.factorNonZeros,
        rc.iterations, rd.mismatchAfter, rc.mismatchAfter, d.correction, d.difference);
    EXPECT_TRUE(rd.twoLevel);
    EXPECT_TRUE(rd.converged);
    EXPECT_TRUE(rc.converged);
    EXPECT_LT(rd.iterations, rc.iterations);
    EXPECT_GT(rd.coarseUnknowns, 0u);
    EXPECT_GT(d.correction, 1e-3);
    EXPECT_LT(d.difference, 1e-11 * d.correction);
    EXPECT_LE(rd.mismatchAfter, std::max(1e-14, 2.0 * rc.mismatchAfter));
    EXPECT_FALSE(rf.twoLevel);
    EXPECT_EQ(rf.iterations, rc.iterations);
    EXPECT_EQ(tf.dNdXi, tc.dNdXi);
    EXPECT_EQ(tf.dNdEta, tc.dNdEta);
  }
}

// Cost on a larger cloud (101 × 101, 30% jitter, 10⁴ particles): prints the wall time and the
// CG iterations; the identity must still hold to 1e-10 m.
TEST(IntegrationCorrection, DISABLED_LargeJitteredPlateCost) {
  const ParticleModel m = makePlateModel(101, 101, 1.0, 1.0, 0.01, steel(), 0.3, 11);
  const StressPoints sp = makeStressPoints(m);
  ShapeFunctionTable t = stressPointShapeFunctions(m, sp, 2.0);
  const auto t0 = std::chrono::steady_clock::now();
  const VciReport r = applyVariationalConsistency(m, sp, t, 2.0, VciOptions{});
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("101x101 jittered: VCI %.2f s (%s), CG %d iterations, mismatch %.3e -> %.3e m\n", sec,
              r.twoLevel ? "two-level" : "Jacobi", r.iterations, r.mismatchBefore, r.mismatchAfter);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(identityMismatch(m, sp, t), 1e-10);
}

}  // namespace
}  // namespace shiprk
