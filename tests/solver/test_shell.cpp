// Kinematics and internal forces of the RKPM Hughes–Liu shell (solver/src/shell_kinematics.*,
// docs/solver.md): rigid motions give no stress, a uniform stretch gives uniform stress and
// no net force on interior particles, the quaternion fiber update, the lumped mass.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "integrator.hpp"
#include "mass.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "shell_state.hpp"
#include "solver/test_helpers.hpp"
#include "stress_points.hpp"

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

/// A plate with its discretisation, for driving the kinematics directly.
struct Shell {
  ParticleModel model;
  StressPoints points;
  ShapeFunctionTable table;
  std::unique_ptr<ShellForces> forces;
  ShellState state;
  std::vector<double> f, m;
  Shell(int nx, double h, double jitter = 0.0, int nz = 3) {
    model = makePlateModel(nx, nx, 1.0, 1.0, h, steel(), jitter, 7);
    points = makeStressPoints(model);
    table = stressPointShapeFunctions(model, points, 2.0);
    forces = std::make_unique<ShellForces>(model, points, table, nz);
    state.initialise(model, points.size(), nz);
  }
  double maxStress() const {
    double s = 0.0;
    for (const auto& ms : state.material)
      for (int c = 0; c < 5; ++c) s = std::max(s, std::fabs(ms.stress[c]));
    return s;
  }
  double maxForce() const {
    double s = 0.0;
    for (double c : f) s = std::max(s, std::fabs(c));
    return s;
  }
};

/// x_new = c + Cay(hΩ) (x − c), Cay(A) = (I − A/2)⁻¹(I + A/2): the rotation whose midpoint
/// velocity is exactly ω × (x_mid − c) — the motion for which the rate form must give D = 0.
void cayleyStep(const double w[3], double h, const double c[3], const double x[3], double out[3]) {
  const double W[3][3] = {{0, -w[2], w[1]}, {w[2], 0, -w[0]}, {-w[1], w[0], 0}};
  double A[3][3], B[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      A[i][j] = (i == j) - 0.5 * h * W[i][j];
      B[i][j] = (i == j) + 0.5 * h * W[i][j];
    }
  double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]}, b[3];
  for (int i = 0; i < 3; ++i) b[i] = B[i][0] * r[0] + B[i][1] * r[1] + B[i][2] * r[2];
  // Cramer's rule for A y = b.
  auto det = [](const double M[3][3]) {
    return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
           M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
           M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  };
  const double d = det(A);
  for (int k = 0; k < 3; ++k) {
    double M[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) M[i][j] = j == k ? b[i] : A[i][j];
    out[k] = c[k] + det(M) / d;
  }
}

// Rigid translation at 10 m/s for 200 steps: no strain, no stress, no force.
// Tolerance E·1e-10: round-off of positions ~1 m times 1e-16, divided by Δ ~ 0.1 m.
TEST(ShellKinematics, RigidTranslationGivesNoStress) {
  Shell s(7, 0.02);
  const double dt = 1e-5;
  for (std::size_t i = 0; i < s.model.numParticles(); ++i) {
    s.state.v[3 * i] = 6.0;
    s.state.v[3 * i + 1] = -8.0;
    s.state.v[3 * i + 2] = 3.0;
  }
  for (int step = 0; step < 200; ++step) {
    advanceConfiguration(s.state, dt, s.forces->membershipParticle());
    s.forces->update(s.state, dt, s.f, s.m);
  }
  EXPECT_NEAR(s.state.x[0], 200 * dt * 6.0, 1e-12);
  EXPECT_LT(s.maxStress(), 210e9 * 1e-10);
  EXPECT_LT(s.maxForce(), 210e9 * 1e-10 * 0.02 * 0.1);
}

// A full 360° rigid rotation about a skew axis through an off-plate point, 720 steps, with
// the velocities of the Cayley (midpoint) rotation and ω on the fibers: no stress.
TEST(ShellKinematics, RigidRotation360GivesNoStress) {
  Shell s(7, 0.05, 0.2);
  const int steps = 720;
  const double period = 0.01, h = period / steps;
  // |ω| h = 2 tan(π/steps): the Cayley map then turns by exactly 2π/steps per step.
  const double axis[3] = {1.0 / std::sqrt(14.0), 2.0 / std::sqrt(14.0), 3.0 / std::sqrt(14.0)};
  const double wmag = 2.0 * std::tan(M_PI / steps) / h;
  const double w[3] = {wmag * axis[0], wmag * axis[1], wmag * axis[2]};
  const double c[3] = {0.3, -0.2, 0.4};
  const std::size_t n = s.model.numParticles();
  for (int step = 0; step < steps; ++step) {
    for (std::size_t i = 0; i < n; ++i) {
      double xn[3];
      cayleyStep(w, h, c, &s.state.x[3 * i], xn);
      for (int d = 0; d < 3; ++d) {
        s.state.v[3 * i + d] = (xn[d] - s.state.x[3 * i + d]) / h;
        s.state.omega[3 * i + d] = w[d];
      }
    }
    advanceConfiguration(s.state, h, s.forces->membershipParticle());
    s.forces->update(s.state, h, s.f, s.m);
  }
  // The test's own motion came back to the start (checks the test, not the solver).
  double back = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    back = std::max({back, std::fabs(s.state.x[3 * i] - s.model.x[i]),
                     std::fabs(s.state.x[3 * i + 1] - s.model.y[i]),
                     std::fabs(s.state.x[3 * i + 2] - s.model.z[i])});
  EXPECT_LT(back, 1e-10);
  // The fibers turned once around as well (quaternion update; it turns by |ω|h per step,
  // 2 tan(π/n) instead of 2π/n, so they end 2π³/(3n²)·… ≈ 4e-5 rad off).
  EXPECT_NEAR(s.state.fiber[2], 1.0, 1e-8);
  EXPECT_LT(s.maxStress(), 210e9 * 1e-10);
}

// A pre-stressed plate turned rigidly by 90° about z keeps its local stress: the stress lives
// in the corotational frame. Tolerance 1e-9 relative: round-off over 180 steps.
TEST(ShellKinematics, StressRotatesWithTheBody) {
  Shell s(7, 0.02);
  const std::size_t n = s.model.numParticles();
  const double rate = 1e-4;  // ε̇11 over one step of 1 s
  for (std::size_t i = 0; i < n; ++i) s.state.v[3 * i] = rate * s.model.x[i];
  advanceConfiguration(s.state, 1.0, s.forces->membershipParticle());
  s.forces->update(s.state, 1.0, s.f, s.m);
  const double s11 = s.state.material[0].stress[0];
  ASSERT_GT(s11, 0.0);
  const int steps = 180;
  const double h = 1e-3;
  const double wmag = 2.0 * std::tan(0.25 * M_PI / steps) / h;
  const double w[3] = {0.0, 0.0, wmag}, c[3] = {0.5, 0.5, 0.0};
  for (int step = 0; step < steps; ++step) {
    for (std::size_t i = 0; i < n; ++i) {
      double xn[3];
      cayleyStep(w, h, c, &s.state.x[3 * i], xn);
      for (int d = 0; d < 3; ++d) {
        s.state.v[3 * i + d] = (xn[d] - s.state.x[3 * i + d]) / h;
        s.state.omega[3 * i + d] = w[d];
      }
    }
    advanceConfiguration(s.state, h, s.forces->membershipParticle());
    s.forces->update(s.state, h, s.f, s.m);
  }
  double dev = 0.0;
  for (const auto& ms : s.state.material) dev = std::max(dev, std::fabs(ms.stress[0] - s11));
  EXPECT_LT(dev, 1e-9 * s11);
  // The body now stretches along global y: the edge that was x = 1 is now at y ≈ 1.
  double fy = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (s.model.x[i] > 0.99) fy += s.f[3 * i + 1];
  EXPECT_GT(fy, 0.0);
}

// Patch test: a uniform membrane stretch (ε11, ε22, γ12) gives the same stress at every stress
// point and zero net internal force on interior particles. On a regular grid the stress
// points around an interior particle are symmetric, so that is exact to round-off; tolerance
// 1e-9 of σ h Δ (forces) and 1e-9 of σ (stresses).
TEST(ShellKinematics, MembranePatchTestRegularGrid) {
  Shell s(13, 0.01);
  const std::size_t n = s.model.numParticles();
  const double a = 1e-4, b = 0.4e-4, g = 0.6e-4;
  for (std::size_t i = 0; i < n; ++i) {
    s.state.v[3 * i] = a * s.model.x[i] + 0.5 * g * s.model.y[i];
    s.state.v[3 * i + 1] = 0.5 * g * s.model.x[i] + b * s.model.y[i];
  }
  advanceConfiguration(s.state, 1.0, s.forces->membershipParticle());
  s.forces->update(s.state, 1.0, s.f, s.m);
  const auto r = s.state.material[0];
  // Elastic plane stress of the strain increment, evaluated in the mid configuration
  // (L = V J⁻¹ with J = I + ½∇v): within 1e-4 relative of the small-strain value.
  const double E = 210e9, nu = 0.3, c = E / (1 - nu * nu);
  EXPECT_NEAR(r.stress[0], c * (a + nu * b), 1e-4 * c * a);
  EXPECT_NEAR(r.stress[1], c * (nu * a + b), 1e-4 * c * a);
  EXPECT_NEAR(r.stress[2], E / (2 * (1 + nu)) * g, 1e-4 * c * a);
  double spread = 0.0;
  for (const auto& ms : s.state.material)
    for (int k = 0; k < 5; ++k) spread = std::max(spread, std::fabs(ms.stress[k] - r.stress[k]));
  EXPECT_LT(spread, 1e-9 * r.stress[0]);
  // Interior: particles whose whole support (radius 2Δ) sees only full-support stress points.
  const double dx = 1.0 / 12.0;
  double fmax = 0.0, mmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = s.model.x[i], y = s.model.y[i];
    if (x < 4.5 * dx || x > 1 - 4.5 * dx || y < 4.5 * dx || y > 1 - 4.5 * dx) continue;
    for (int d = 0; d < 3; ++d) {
      fmax = std::max(fmax, std::fabs(s.f[3 * i + d]));
      mmax = std::max(mmax, std::fabs(s.m[3 * i + d]));
    }
  }
  const double scale = r.stress[0] * 0.01 * dx;
  EXPECT_LT(fmax, 1e-9 * scale);
  EXPECT_LT(mmax, 1e-9 * scale * 0.01);
  // Sign: the internal force on the stretched x = 1 side points +x (M a = f_ext − f_int pulls
  // it back), and the right half carries about σ11 h ly.
  double right = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (s.model.x[i] > 0.5 + 1e-9) right += s.f[3 * i];
  EXPECT_GT(right, 0.0);
  EXPECT_NEAR(right, r.stress[0] * 0.01 * 1.0, 0.1 * r.stress[0] * 0.01);
}

// The same stretch on a jittered cloud (30% of the spacing): the stress is still uniform
// (linear completeness of the RK derivatives), but one-point integration per cell does not
// satisfy the RK integration constraint Σ_s w_s ∇N_I(s) = 0, so interior net forces are not
// zero: measured 0.40 σ h Δ at 30% jitter (docs/solver.md, a known limitation of centroid
// integration). The bound 0.6 σ h Δ records that level so that a change shows.
TEST(ShellKinematics, MembranePatchTestJitteredCloud) {
  Shell s(13, 0.01, 0.3);
  const std::size_t n = s.model.numParticles();
  const double a = 1e-4;
  for (std::size_t i = 0; i < n; ++i) s.state.v[3 * i] = a * s.model.x[i];
  advanceConfiguration(s.state, 1.0, s.forces->membershipParticle());
  s.forces->update(s.state, 1.0, s.f, s.m);
  // Each stress point has its own corotational frame (e1 along its reference tangent), so
  // compare the global stress tensors σ = qᵀ σ_l q.
  auto globalStress = [&s](std::size_t p, double out[3][3]) {
    double t1[3], t2[3], q[3][3];
    s.forces->tangents(s.state.x, p, t1, t2);
    const double n1 = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (int d = 0; d < 3; ++d) q[0][d] = t1[d] / n1;
    q[2][0] = q[0][1] * t2[2] - q[0][2] * t2[1];
    q[2][1] = q[0][2] * t2[0] - q[0][0] * t2[2];
    q[2][2] = q[0][0] * t2[1] - q[0][1] * t2[0];
    const double n3 = std::sqrt(q[2][0] * q[2][0] + q[2][1] * q[2][1] + q[2][2] * q[2][2]);
    for (int d = 0; d < 3; ++d) q[2][d] /= n3;
    q[1][0] = q[2][1] * q[0][2] - q[2][2] * q[0][1];
    q[1][1] = q[2][2] * q[0][0] - q[2][0] * q[0][2];
    q[1][2] = q[2][0] * q[0][1] - q[2][1] * q[0][0];
    const double* sl = s.state.material[p * 3 + 1].stress;
    const double S[3][3] = {{sl[0], sl[2], sl[3]}, {sl[2], sl[1], sl[4]}, {sl[3], sl[4], 0.0}};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        out[r][c] = 0.0;
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l) out[r][c] += q[k][r] * S[k][l] * q[l][c];
      }
  };
  double g0[3][3];
  globalStress(0, g0);
  const double s0 = g0[0][0];
  ASSERT_GT(s0, 0.0);
  double spread = 0.0;
  for (std::size_t p = 0; p < s.points.size(); ++p) {
    double g[3][3];
    globalStress(p, g);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) spread = std::max(spread, std::fabs(g[r][c] - g0[r][c]));
  }
  // Bound a·σ: the frame e1 ∝ x,ξ of a cell whose edge is not along the stretch turns by up
  // to a/2 within the step (mid vs end configuration), a first-order effect of the finite
  // increment (measured 0.17 a·σ); on the regular grid every e1 is along x and it vanishes.
  EXPECT_LT(spread, a * s0);
  const double dx = 1.0 / 12.0;
  double fmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = s.model.x[i], y = s.model.y[i];
    if (x < 4.5 * dx || x > 1 - 4.5 * dx || y < 4.5 * dx || y > 1 - 4.5 * dx) continue;
    fmax = std::max({fmax, std::fabs(s.f[3 * i]), std::fabs(s.f[3 * i + 1])});
  }
  RecordProperty("interior_force_over_sigma_h_dx", std::to_string(fmax / (s0 * 0.01 * dx)));
  std::printf("jittered patch: max interior |f| = %.3e of sigma h dx\n", fmax / (s0 * 0.01 * dx));
  EXPECT_LT(fmax, 0.6 * s0 * 0.01 * dx);
}

// Quaternion update: a rotation vector θ turns y by |θ| about θ/|θ| and keeps |y| = 1.
// The direct assembly (one block of stress points per thread adding into the particles, the
// slots that reach back into an earlier block summed after the loop) gives the per-slot buffer's
// bits at any thread count: plastic steps on a jittered paraboloid, both hourglass vectors, the
// tangent-scaled control, and the linear operator of the stable step (ForceAssembly).
TEST(ShellForces, DirectAssemblyGivesTheSlotBuffersBitsAtAnyThreadCount) {
  Material mat = steel();
  mat.yieldStress = 235e6;
  const int threadsBefore = omp_get_max_threads();
  for (const HourglassVector hv : {HourglassVector::kReproducing, HourglassVector::kCellCorners}) {
    ParticleModel model = makePlateModel(17, 17, 1.0, 1.0, 0.01, mat, 0.2, 7);
    bendIntoParaboloid(model);
    const StressPoints points = makeStressPoints(model);
    const ShapeFunctionTable table = stressPointShapeFunctions(model, points, 2.0);
    const std::size_t n = model.numParticles();
    double yielded = 0.0;
    auto run = [&](ForceAssembly assembly, int threads) {
      omp_set_num_threads(threads);
      ShellForces forces(model, points, table, 3, 0.1, hv, /*hourglassTangent*/ true);
      forces.setAssembly(assembly);
      ShellState state;
      state.initialise(model, points.size(), 3);
      for (std::size_t i = 0; i < n; ++i) {  // a dome: bending and stretching, yielding
        const double x = model.x[i] - 0.5, y = model.y[i] - 0.5;
        state.v[3 * i + 2] = 500.0 * (0.5 - x * x - y * y);
        state.omega[3 * i] = 20.0 * y;
      }
      std::vector<double> f, m, all;
      const double dt = 1e-6;
      for (int step = 0; step < 8; ++step) {
        advanceConfiguration(state, dt, forces.membershipParticle());
        const ShellEnergyIncrement e = forces.update(state, dt, f, m);
        all.insert(all.end(), f.begin(), f.end());
        all.insert(all.end(), m.begin(), m.end());
        all.push_back(e.internalWork);
        all.push_back(e.hourglassWork);
      }
      yielded = 0.0;
      for (std::size_t k = 0; k < state.material.size(); ++k)
        yielded += state.material.point(k)[kPlasticStrainSlot] > 0.0;
      std::vector<double> du(3 * n), dth(3 * n);
      for (std::size_t i = 0; i < 3 * n; ++i)
        du[i] = std::sin(0.37 * i), dth[i] = std::cos(0.11 * i);
      forces.applyStiffness(du, dth, f, m);
      all.insert(all.end(), f.begin(), f.end());
      all.insert(all.end(), m.begin(), m.end());
      return all;
    };
    const std::vector<double> reference = run(ForceAssembly::kSlotBuffer, 1);
    EXPECT_GT(yielded, 0.0);
    for (const int threads : {1, 2, 3, 7}) {
      const std::vector<double> direct = run(ForceAssembly::kDirect, threads);
      ASSERT_EQ(direct.size(), reference.size());
      std::size_t differ = 0;
      for (std::size_t i = 0; i < direct.size(); ++i)
        differ += std::memcmp(&direct[i], &reference[i], sizeof(double)) != 0;
      EXPECT_EQ(differ, 0u) << threads << " threads, hourglass vector " << static_cast<int>(hv);
    }
    EXPECT_EQ(run(ForceAssembly::kSlotBuffer, 2), reference);
  }
  omp_set_num_threads(threadsBefore);
}

TEST(ShellKinematics, QuaternionFiberUpdate) {
  double y[3] = {0.0, 0.0, 1.0};
  const double theta[3] = {0.5 * M_PI, 0.0, 0.0};  // 90° about x: z → −y
  rotateFiber(theta, y);
  EXPECT_NEAR(y[0], 0.0, 1e-15);
  EXPECT_NEAR(y[1], -1.0, 1e-15);
  EXPECT_NEAR(y[2], 0.0, 1e-15);
  double u[3] = {0.6, 0.0, 0.8};
  const double t2[3] = {0.3, -0.7, 1.1};
  for (int i = 0; i < 1000; ++i) rotateFiber(t2, u);
  EXPECT_NEAR(std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]), 1.0, 1e-15);
}

// Row-sum mass: Σ m_I = ρ h A (partition of unity, exact); all positive; J = m h²/12.
TEST(ShellMass, RowSumMassIsTotalMass) {
  Shell s(9, 0.02, 0.25);
  const LumpedMass m = lumpedMass(s.model, s.points, s.table);
  EXPECT_NEAR(m.totalMass, 7800.0 * 0.02 * 1.0, 1e-10 * 156.0);
  for (std::size_t i = 0; i < m.mass.size(); ++i) {
    EXPECT_GT(m.mass[i], 0.0);
    EXPECT_NEAR(m.inertia[i], m.mass[i] * 0.02 * 0.02 / 12.0, 1e-12 * m.mass[i]);
  }
}

}  // namespace
}  // namespace shiprk
