// Zero-energy (hourglass) modes of the one-stress-point-per-cell RKPM shell and their control
// (solver/src/hourglass.hpp, docs/solver.md "Hourglass modes and their control").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "hourglass.hpp"
#include "integrator.hpp"
#include "mass.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "shiprk/material_model.hpp"
#include "solver/test_helpers.hpp"
#include "stress_points.hpp"
#include "time_step.hpp"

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

constexpr int kN = 13;       // particles per side
constexpr double kA = 1.0;   // side [m]
constexpr double kH = 0.02;  // thickness [m]
constexpr double kQ = 0.1;   // hourglass coefficient under test

struct Plate {
  ParticleModel model;
  StressPoints points;
  ShapeFunctionTable table;
  Plate() : model(makePlateModel(kN, kN, kA, kA, kH, steel())) {
    points = makeStressPoints(model);
    table = stressPointShapeFunctions(model, points, 2.0);
  }
  int id(int i, int j) const { return j * kN + i; }
};

enum Dof { kU, kV, kW, kRx, kRy };
const char* dofName(int d) {
  static const char* names[] = {"u", "v", "w", "theta_x", "theta_y"};
  return names[d];
}

/// Generalised displacement with value f(i, j) in one dof.
void pattern(const Plate& p, int dof, double (*f)(int, int, double, double),
             std::vector<double>& du, std::vector<double>& dt) {
  const std::size_t n = p.model.numParticles();
  du.assign(3 * n, 0.0);
  dt.assign(3 * n, 0.0);
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const int I = p.id(i, j);
      const double v = f(i, j, p.model.x[I], p.model.y[I]);
      if (dof <= kW)
        du[3 * I + dof] = v;
      else
        dt[3 * I + (dof - kRx)] = v;
    }
}
double checkerboard(int i, int j, double, double) { return ((i + j) % 2 == 0) ? 1.0 : -1.0; }
double smooth(int, int, double x, double y) {
  return std::sin(M_PI * x / kA) * std::sin(M_PI * y / kA);
}

double energy(ShellForces& f, const std::vector<double>& du, const std::vector<double>& dt,
              std::vector<double>& force, std::vector<double>& moment) {
  f.applyStiffness(du, dt, force, moment);
  double e = 0.0;
  for (std::size_t i = 0; i < du.size(); ++i) e += du[i] * force[i] + dt[i] * moment[i];
  return 0.5 * e;
}

double maxAbs(const std::vector<double>& a) {
  double m = 0.0;
  for (double v : a) m = std::max(m, std::fabs(v));
  return m;
}

// Without stabilisation the checkerboard of every generalised dof is a zero-energy mode: the
// internal force on particles whose stress points all have symmetric supports vanishes to
// round-off. A stress point's support (radius 2Δ, 12 neighbours) is symmetric when it holds no
// edge particle (those carry half the area A_I, which enters the kernel): cells 2 … n−4, so
// particles 4 … n−5 in each direction. Near the edges the truncated supports are not symmetric, so
// the plate as a whole stores some energy; the ratio to a smooth sin·sin mode of the same amplitude
// is printed and bounded (measured values in the message).
TEST(Hourglass, CheckerboardIsZeroEnergyWithoutStabilisation) {
  Plate p;
  ShellForces forces(p.model, p.points, p.table, 3, 0.0);
  std::vector<double> du, dt, f, m, fs, ms;
  for (int dof = kU; dof <= kRy; ++dof) {
    pattern(p, dof, smooth, du, dt);
    const double es = energy(forces, du, dt, fs, ms);
    const double fsMax = std::max(maxAbs(fs), maxAbs(ms) / p.model.nominalSpacing);
    pattern(p, dof, checkerboard, du, dt);
    const double ec = energy(forces, du, dt, f, m);
    double interior = 0.0;
    for (int j = 4; j <= kN - 5; ++j)
      for (int i = 4; i <= kN - 5; ++i) {
        const int I = p.id(i, j);
        for (int d = 0; d < 3; ++d)
          interior = std::max({interior, std::fabs(f[3 * I + d]),
                               std::fabs(m[3 * I + d]) / p.model.nominalSpacing});
      }
    std::printf(
        "Q = 0, checkerboard %-7s: E_cb/E_smooth = %.3e, interior |f|/max|f_smooth| = %.2e\n",
        dofName(dof), ec / es, interior / fsMax);
    EXPECT_GT(es, 0.0);
    // Round-off of a sum of ~12 terms of size |∂N| Δ: 1e-9 of the smooth mode's force is 10⁵×
    // above the measured level and 10⁵× below what an energetic mode gives.
    EXPECT_LT(interior, 1e-9 * fsMax) << dofName(dof);
  }
}

// With Q = 0.1 the checkerboard stores energy in every dof, and the ratio to the smooth mode
// is no longer small.
const char* vectorName(HourglassVector v) {
  return v == HourglassVector::kReproducing ? "reproducing" : "cell corners";
}

TEST(Hourglass, CheckerboardHasEnergyWithStabilisation) {
  for (HourglassVector hv : {HourglassVector::kReproducing, HourglassVector::kCellCorners}) {
    Plate p;
    ShellForces forces(p.model, p.points, p.table, 3, kQ, hv);
    ShellForces bare(p.model, p.points, p.table, 3, 0.0);
    std::vector<double> du, dt, f, m;
    std::printf("%s hourglass vector:\n", vectorName(hv));
    for (int dof = kU; dof <= kRy; ++dof) {
      pattern(p, dof, smooth, du, dt);
      const double es = energy(bare, du, dt, f, m);
      const double esQ = energy(forces, du, dt, f, m);
      pattern(p, dof, checkerboard, du, dt);
      const double e0 = energy(bare, du, dt, f, m);
      const double ec = energy(forces, du, dt, f, m);
      std::printf(
          "Q = %.2f, checkerboard %-7s: E_cb/E_smooth = %.3e (Q = 0: %.3e); smooth mode "
          "stiffened by %.3e\n",
          kQ, dofName(dof), ec / es, e0 / es, esQ / es - 1.0);
      // The operator is linear, so the added energy is exactly the hourglass energy: ½ k (γ·c)²
      // per cell with γ·c = 4 on every square cell (both vectors are normalised so), (n−1)² cells.
      const double dx = kA / (kN - 1), bb = 2.0 / (dx * dx);
      double k[3];
      hourglassStiffness(kQ, 210e9, 0.3, 5.0 / 6.0, kH, dx * dx, bb, k);
      const double kc = dof <= kV ? k[0] : dof == kW ? k[1] : k[2];
      EXPECT_GT(ec - e0, 0.999 * (kN - 1) * (kN - 1) * 0.5 * kc * 16.0) << dofName(dof);
      EXPECT_LT(ec - e0, 1.001 * (kN - 1) * (kN - 1) * 0.5 * kc * 16.0) << dofName(dof);
      EXPECT_GT(ec, 0.0);
    }
  }
}

// The material model's tangent ratio φ (MaterialBatch::tangentRatio) after one uniaxial step of
// a fresh point: an elastic one (a tenth of the yield strain) or a plastic one (ten times it).
double tangentRatio(const Material& m, bool plastic) {
  const double e = (plastic ? 10.0 : 0.1) * m.yieldStress / m.youngsModulus;
  std::vector<double> state(materialLayout({m}).stride, 0.0);
  const double strain[5] = {e, 0, 0, 0, 0};
  bool wasPlastic = !plastic;
  double work = 0.0, phi = -1.0;
  MaterialBatch b;
  b.count = 1;
  b.stride = static_cast<int>(state.size());
  b.dt = 1e-6;
  b.strain = strain;
  b.state = state.data();
  b.plastic = &wasPlastic;
  b.plasticWork = &work;
  b.tangentRatio = &phi;
  EXPECT_TRUE(materialModelOf(m).update(m, b));
  EXPECT_EQ(wasPlastic, plastic);
  return phi;
}

// The current-tangent ratio of hourglass.hpp: φ = 1 elastic, H/(E + H) plastic (the j2 model's);
// membrane = Gauss-weighted mean, bending = ζ²-weighted mean through the thickness.
TEST(Hourglass, TangentRatioFollowsTheYieldStateThroughTheThickness) {
  Material m = steel();
  m.yieldStress = 235e6;
  EXPECT_EQ(tangentRatio(m, false), 1.0);
  EXPECT_EQ(tangentRatio(m, true), 0.0);  // perfectly plastic
  m.isotropicHardening = 2e9;
  m.kinematicHardening = 1e9;
  EXPECT_DOUBLE_EQ(tangentRatio(m, true), 3e9 / (210e9 + 3e9));

  const ThicknessRule r = gaussThicknessRule(3);
  HourglassTangent none;
  EXPECT_EQ(none.membrane(), 1.0);  // nothing added (linear mode): elastic
  EXPECT_EQ(none.bending(), 1.0);
  // Outer points plastic (perfectly plastic), the mid point elastic: the membrane keeps the mid
  // point's weight 8/9 of 2, the bending nothing (ζ = 0 carries no bending).
  // The bending ratio 0 is raised to the floor kFloor.
  HourglassTangent t;
  for (int g = 0; g < 3; ++g) t.add(r.zeta[g], r.weight[g], g == 1 ? 1.0 : 0.0);
  EXPECT_NEAR(t.membrane(), (8.0 / 9.0) / 2.0, 1e-15);
  EXPECT_NEAR(t.bending(), HourglassTangent::kFloor, 1e-15);
  double k[3] = {1.0, 2.0, 3.0};
  t.scale(k);
  EXPECT_NEAR(k[0], 4.0 / 9.0, 1e-15);
  EXPECT_NEAR(k[1], 8.0 / 9.0, 1e-15);
  EXPECT_NEAR(k[2], 3.0 * HourglassTangent::kFloor, 1e-15);
  // All points plastic: both at the floor.
  HourglassTangent all;
  for (int g = 0; g < 3; ++g) all.add(r.zeta[g], r.weight[g], 0.0);
  EXPECT_EQ(all.membrane(), HourglassTangent::kFloor);
  EXPECT_EQ(all.bending(), HourglassTangent::kFloor);
  // The reverse: outer points elastic, mid plastic: bending keeps everything.
  HourglassTangent u;
  for (int g = 0; g < 3; ++g) u.add(r.zeta[g], r.weight[g], g == 1 ? 0.0 : 1.0);
  EXPECT_NEAR(u.membrane(), (10.0 / 9.0) / 2.0, 1e-15);
  EXPECT_NEAR(u.bending(), 1.0, 1e-15);
}

// Through the force routine: a plate yielding everywhere in a uniform biaxial stretch (linear
// velocity field: no hourglass rate of its own) with a small checkerboard velocity on top. After
// one step every stored hourglass resultant is φ = max(kFloor, H/(E + H)) times the elastic
// material's (the floor for a perfectly plastic one), for both hourglass vectors.
TEST(Hourglass, YieldedCellsGetTheTangentHourglassStiffness) {
  for (HourglassVector hv : {HourglassVector::kReproducing, HourglassVector::kCellCorners}) {
    for (double hardening : {0.0, 2.1e9}) {
      Plate p;
      Material plastic = steel();
      plastic.yieldStress = 1e6;  // Pa: the step's stress increment (≈ 3e6 Pa) exceeds it
      plastic.isotropicHardening = hardening;
      ParticleModel pm = p.model;
      pm.materials[0] = plastic;
      const double dt = 1e-7, rate = 100.0, a = 1e-3;  // s, 1/s, m/s
      std::vector<double> hq[2];
      for (int run = 0; run < 2; ++run) {
        const ParticleModel& model = run == 0 ? p.model : pm;
        ShellForces forces(model, p.points, p.table, 3, kQ, hv, /*hourglassTangent=*/true);
        ShellState state;
        state.initialise(model, p.points.size(), 3);
        for (int j = 0; j < kN; ++j)
          for (int i = 0; i < kN; ++i) {
            const int I = p.id(i, j);
            const double c = checkerboard(i, j, 0, 0);
            state.v[3 * I] = rate * (model.x[I] - 0.5 * kA) + a * c;
            state.v[3 * I + 1] = rate * (model.y[I] - 0.5 * kA) + a * c;
            state.v[3 * I + 2] = a * c;
            state.omega[3 * I] = state.omega[3 * I + 1] = a / kH * c;
          }
        std::vector<double> f, m;
        forces.update(state, dt, f, m);
        if (run == 1) {
          for (const auto& ms : state.material)
            ASSERT_GT(ms.plasticStrain, 0.0) << "every thickness point must have yielded";
        }
        hq[run] = state.hourglass;
      }
      const double phi = std::max(HourglassTangent::kFloor, tangentRatio(pm.materials[0], true));
      double largest = 0.0, worst = 0.0;
      for (std::size_t c = 0; c < hq[0].size(); ++c) {
        largest = std::max(largest, std::fabs(hq[0][c]));
        worst = std::max(worst, std::fabs(hq[1][c] - phi * hq[0][c]));
      }
      std::printf("%s, Ep = %.2g Pa: phi = %.4e, max |q_plastic - phi q_elastic| = %.2e of %.2e\n",
                  vectorName(hv), hardening, phi, worst, largest);
      EXPECT_GT(largest, 0.0);
      EXPECT_LT(worst, 1e-9 * largest);
    }
  }
}

// Rigid motions and linear fields: the hourglass forces (Q = 0.1 minus Q = 0) vanish to
// round-off, so the patch test is unaffected.
TEST(Hourglass, NoWorkOnRigidMotionsAndLinearFields) {
  for (HourglassVector hv : {HourglassVector::kReproducing, HourglassVector::kCellCorners}) {
    std::printf("%s hourglass vector:\n", vectorName(hv));
    Plate p;
    ShellForces forces(p.model, p.points, p.table, 3, kQ, hv);
    ShellForces bare(p.model, p.points, p.table, 3, 0.0);
    const std::size_t n = p.model.numParticles();
    std::vector<double> du(3 * n), dt(3 * n), f, m, f0, m0, fc, mc;
    // Reference: the checkerboard's hourglass force per unit amplitude.
    pattern(p, kU, checkerboard, du, dt);
    forces.applyStiffness(du, dt, fc, mc);
    bare.applyStiffness(du, dt, f0, m0);
    double ref = 0.0;
    for (std::size_t i = 0; i < 3 * n; ++i) ref = std::max(ref, std::fabs(fc[i] - f0[i]));
    pattern(p, kRx, checkerboard, du, dt);
    forces.applyStiffness(du, dt, fc, mc);
    bare.applyStiffness(du, dt, f0, m0);
    double refM = 0.0;
    for (std::size_t i = 0; i < 3 * n; ++i) refM = std::max(refM, std::fabs(mc[i] - m0[i]));

    struct Field {
      const char* name;
      double u[3][3];      // du = u·(x, y, 1) rows: components
      double th[3][3];     // dθ likewise
      double twist = 0.0;  // adds twist·x·y to u, v, w and both rotations (bilinear)
    };
    const Field fields[] = {
        {"translation",
         {{0, 0, 1e-3}, {0, 0, -2e-3}, {0, 0, 3e-3}},
         {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}},
        // small rigid rotation θ = (1, 2, 3)e-3: du = θ × x (z = 0), dθ = θ
        {"rotation",
         {{0, -3e-3, 0}, {3e-3, 0, 0}, {2e-3, -1e-3, 0}},
         {{0, 0, 1e-3}, {0, 0, 2e-3}, {0, 0, 3e-3}}},
        {"membrane stretch+shear",
         {{1e-3, 2e-3, 0}, {-5e-4, 3e-3, 0}, {0, 0, 0}},
         {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}},
        {"linear w, linear rotations",
         {{0, 0, 0}, {0, 0, 0}, {2e-3, -1e-3, 5e-4}},
         {{1e-3, -2e-3, 3e-4}, {4e-3, 1e-3, -1e-4}, {0, 0, 0}}},
        {"bilinear (x y) in every dof",
         {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}},
         {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}},
         1e-3},
    };
    for (const Field& fl : fields) {
      for (std::size_t i = 0; i < n; ++i) {
        const double x[3] = {p.model.x[i], p.model.y[i], 1.0};
        for (int d = 0; d < 3; ++d) {
          du[3 * i + d] = fl.u[d][0] * x[0] + fl.u[d][1] * x[1] + fl.u[d][2] * x[2];
          dt[3 * i + d] = fl.th[d][0] * x[0] + fl.th[d][1] * x[1] + fl.th[d][2] * x[2];
          du[3 * i + d] += fl.twist * x[0] * x[1];
          if (d < 2) dt[3 * i + d] += fl.twist * x[0] * x[1];
        }
      }
      forces.applyStiffness(du, dt, f, m);
      bare.applyStiffness(du, dt, f0, m0);
      double df = 0.0, dm = 0.0;
      for (std::size_t i = 0; i < 3 * n; ++i) {
        df = std::max(df, std::fabs(f[i] - f0[i]));
        dm = std::max(dm, std::fabs(m[i] - m0[i]));
      }
      // Amplitudes here are ≤ 3e-3 (× 1 m), the checkerboard's 1: round-off is ~1e-16 × ref.
      std::printf("%-28s hourglass force / checkerboard's: %.2e, moment: %.2e\n", fl.name, df / ref,
                  dm / refM);
      if (fl.twist != 0.0 && hv == HourglassVector::kCellCorners) {
        // The 4-corner γ is not orthogonal to x y: it resists the bilinear twist that RK
        // represents exactly (the reason the reproducing vector is the default).
        // Expected size: twist·(Δ/2)²·(γ·h) over the checkerboard's 1·(γ·h): ~2e-6 × ref.
        EXPECT_GT(df, 1e-8 * ref) << fl.name;
        continue;
      }
      EXPECT_LT(df, 1e-13 * ref) << fl.name;
      EXPECT_LT(dm, 1e-13 * refM) << fl.name;
    }
  }
}

// Free plate, initial checkerboard velocity in w and in θ_x, explicit central difference at
// 0.9 of the estimated stable step, 4000 steps. With Q = 0.1 the energy KE + IE stays at the
// initial KE to 1% and the checkerboard amplitude stays bounded (oscillates); with Q = 0 the
// interior of the plate drifts freely (reported).
// On a curved, unsymmetric stencil the reproducing hourglass vector must still be orthogonal
// to every linear function of the 3-D position: a jittered plate bent into an elliptic
// paraboloid (radii 2 m and 3 m, fibers along the surface normal), loaded with a general linear
// translation field u = A X + b. Without the normal offset in γ's fit, Σ γ_I X_I = e3 Σ γ_I ζ_I
// ≠ 0 and the field gets an hourglass force (measured 9.0e-3 of the checkerboard's per unit
// amplitude); with it, round-off only.
TEST(Hourglass, VectorIsOrthogonalToLinearFieldsOnACurvedStencil) {
  ParticleModel model = makePlateModel(kN, kN, kA, kA, kH, steel(), 0.3, 5);
  const std::size_t n = model.numParticles();
  bendIntoParaboloid(model);
  const StressPoints points = makeStressPoints(model);
  const ShapeFunctionTable table = stressPointShapeFunctions(model, points, 2.0);
  ShellForces forces(model, points, table, 3, kQ, HourglassVector::kReproducing);
  ShellForces bare(model, points, table, 3, 0.0);
  std::vector<double> du(3 * n, 0.0), dt(3 * n, 0.0), f, m, f0, m0;
  // The checkerboard of the translation along z, for scale.
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) du[3 * (j * kN + i) + 2] = 1e-3 * (((i + j) % 2) ? -1.0 : 1.0);
  forces.applyStiffness(du, dt, f, m);
  bare.applyStiffness(du, dt, f0, m0);
  double ref = 0.0;
  for (std::size_t i = 0; i < 3 * n; ++i) ref = std::max(ref, std::fabs(f[i] - f0[i]));
  ASSERT_GT(ref, 0.0);
  const double A[3][3] = {{1e-3, -2e-3, 3e-3}, {2e-3, 5e-4, -1e-3}, {-3e-3, 1e-3, 2e-3}};
  for (std::size_t i = 0; i < n; ++i) {
    const double X[3] = {model.x[i], model.y[i], model.z[i]};
    for (int r = 0; r < 3; ++r)
      du[3 * i + r] = 1e-4 * (r + 1) + A[r][0] * X[0] + A[r][1] * X[1] + A[r][2] * X[2];
  }
  forces.applyStiffness(du, dt, f, m);
  bare.applyStiffness(du, dt, f0, m0);
  double hg = 0.0;
  for (std::size_t i = 0; i < 3 * n; ++i) hg = std::max(hg, std::fabs(f[i] - f0[i]));
  std::printf("curved stencil: hourglass force of a linear field %.3e of the checkerboard's\n",
              hg / ref);
  EXPECT_LT(hg, 1e-10 * ref);
}

TEST(Hourglass, FreePlateCheckerboardVelocityStaysBounded) {
  for (int variant = 0; variant < 3; ++variant) {
    const double Q = variant == 0 ? 0.0 : kQ;
    const HourglassVector hv =
        variant == 2 ? HourglassVector::kCellCorners : HourglassVector::kReproducing;
    Plate p;
    ShellForces forces(p.model, p.points, p.table, 3, Q, hv);
    LumpedMass mass = lumpedMass(p.model, p.points, p.table);
    const StableStep st = estimateStableStep(forces, mass, p.model, p.points);
    const double dt = 0.9 * st.critical;
    const std::size_t n = p.model.numParticles();
    ShellState state;
    state.initialise(p.model, p.points.size(), 3);
    const double v0 = 1.0, w0 = 1.0 / kH;  // m/s, rad/s
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) {
        const int I = p.id(i, j);
        state.v[3 * I + 2] = v0 * checkerboard(i, j, 0, 0);
        state.omega[3 * I] = w0 * checkerboard(i, j, 0, 0);
      }
    std::vector<double> fint(3 * n, 0.0), mint(3 * n, 0.0), zero(3 * n, 0.0), acc, alpha;
    std::vector<double> vOld(3 * n), wOld(3 * n);
    double ke0 = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d)
        ke0 += 0.5 * (mass.mass[i] * state.v[3 * i + d] * state.v[3 * i + d] +
                      mass.inertia[i] * state.omega[3 * i + d] * state.omega[3 * i + d]);
    const int centre = p.id(kN / 2, kN / 2);
    const long steps = 4000;
    double ie = 0.0, worst = 0.0, ampFirst = 0.0, ampSecond = 0.0;
    for (long s = 0; s < steps; ++s) {
      vOld = state.v;
      wOld = state.omega;
      accelerations(mass, zero, zero, fint, mint, acc, alpha);
      advanceVelocities(state, s == 0 ? 0.5 * dt : dt, acc, alpha);
      // KE at t^s from the mean of the half-step velocities, with IE at x^s (before the update).
      double ke = 0.0;
      for (std::size_t i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d) {
          const double v = 0.5 * (vOld[3 * i + d] + state.v[3 * i + d]);
          const double w = 0.5 * (wOld[3 * i + d] + state.omega[3 * i + d]);
          ke += 0.5 * (mass.mass[i] * v * v + mass.inertia[i] * w * w);
        }
      if (s > 0) worst = std::max(worst, std::fabs(ke + ie - ke0) / ke0);
      advanceConfiguration(state, dt, forces.membershipParticle());
      ie += forces.update(state, dt, fint, mint).internalWork;
      const double amp = std::fabs(state.x[3 * centre + 2]);
      (s < steps / 2 ? ampFirst : ampSecond) = std::max(s < steps / 2 ? ampFirst : ampSecond, amp);
    }
    std::printf(
        "%s, Q = %.2f: dt = %.3e s, %ld steps: max |KE+IE-KE0|/KE0 = %.2e, centre |w| max "
        "first half %.3e m, second half %.3e m (free drift would reach %.3e m)\n",
        vectorName(hv), Q, dt, steps, worst, ampFirst, ampSecond, v0 * steps * dt);
    ASSERT_TRUE(std::isfinite(worst));
    if (Q > 0.0) {
      EXPECT_LT(worst, 1e-2);
      EXPECT_LT(ampSecond, 1.2 * ampFirst);  // oscillates, does not grow
      EXPECT_LT(ampSecond, 0.1 * v0 * steps * dt);
    }
  }
}

}  // namespace
}  // namespace shiprk

namespace shiprk {
namespace {

// How far the stable-step estimate (Lanczos, stopped at a residual bound within 1% of the
// Ritz value) is from a far better converged one (400 steps at most, bound within 1e-7), on the
// §4.1 plate's grid (27 × 27, aluminium, h = 6.35 mm), with and without hourglass control. The
// estimate is an upper bound of ω_max² (docs/solver.md): it is above the converged run's Ritz
// value, a lower bound, and at most 1% (in ω²) above its bound.
TEST(Hourglass, StableStepEstimateConvergence) {
  Material al;
  al.name = "al";
  al.youngsModulus = 69e9;
  al.poissonRatio = 0.3;
  al.density = 2700.0;
  const ParticleModel model = makePlateModel(27, 27, 0.254, 0.254, 6.35e-3, al);
  const StressPoints points = makeStressPoints(model);
  const ShapeFunctionTable table = stressPointShapeFunctions(model, points, 2.0);
  for (double Q : {0.0, 0.1}) {
    ShellForces forces(model, points, table, 3, Q, HourglassVector::kReproducing);
    LumpedMass mass = lumpedMass(model, points, table);
    const StableStep a = estimateStableStep(forces, mass, model, points);
    const StableStep b =
        estimateStableStep(forces, mass, model, points, {.iterations = 400, .tolerance = 1e-7});
    std::printf(
        "Q = %.2f: omega_max %.6e (%d steps, %d products), converged %.6e .. %.6e (%d steps); "
        "estimate / converged %.5f; translational %.5e / %.5e, rotational %.5e / %.5e rad/s\n",
        Q, a.omegaMax, a.iterations, a.products, b.omegaMaxRitz, b.omegaMax, b.iterations,
        a.omegaMax / b.omegaMax, a.omegaTranslational, b.omegaTranslational, a.omegaRotational,
        b.omegaRotational);
    EXPECT_LT(b.omegaMax, b.omegaMaxRitz * (1.0 + 1e-7));
    EXPECT_GE(a.omegaMax, b.omegaMaxRitz);
    EXPECT_LE(a.omegaMax, b.omegaMax * std::sqrt(1.0 + kStableStepTolerance));
    EXPECT_GE(a.omegaTranslational, b.omegaTranslational * (1.0 - 1e-7));
    EXPECT_GE(a.omegaRotational, b.omegaRotational * (1.0 - 1e-7));
  }
}

}  // namespace
}  // namespace shiprk

// The corotational hourglass rate (hourglass.hpp): a stencil carrying a hourglass "displacement"
// H that rotates rigidly over a step (frame and H rotated by the same R) has zero rate, while
// the plain projection q Σ γ v does not (it is ω × H in the frame); with the frame at rest the
// two agree.
TEST(Hourglass, CorotationalRateVanishesUnderRigidRotation) {
  const double dt = 1e-6, angle = 0.02;  // s, rad over the step (about e1 of the start frame)
  const double c = std::cos(angle), s = std::sin(angle);
  const double R[3][3] = {{1, 0, 0}, {0, c, -s}, {0, s, c}};
  const double qs[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double qe[3][3];  // rows e_i rotated: q_end = q_start Rᵀ
  for (int i = 0; i < 3; ++i)
    for (int d = 0; d < 3; ++d)
      qe[i][d] = R[d][0] * qs[i][0] + R[d][1] * qs[i][1] + R[d][2] * qs[i][2];
  const double Hs[3] = {1e-5, -2e-5, 3e-4};  // m: mostly transverse (a hinge's kink)
  double He[3], Hv[3];
  for (int d = 0; d < 3; ++d) {
    He[d] = R[d][0] * Hs[0] + R[d][1] * Hs[1] + R[d][2] * Hs[2];
    Hv[d] = (He[d] - Hs[d]) / dt;
  }
  double g[3];
  shiprk::corotationalHourglassRate(qe, qs, He, Hv, dt, g);
  double plain[3];
  for (int i = 0; i < 3; ++i) plain[i] = qe[i][0] * Hv[0] + qe[i][1] * Hv[1] + qe[i][2] * Hv[2];
  const double scale = std::fabs(Hs[2]) * angle / dt;  // |ω × H| [m/s]
  std::printf(
      "rigid rotation: corotational rate %.2e %.2e %.2e, plain projection %.2e %.2e %.2e m/s\n",
      g[0], g[1], g[2], plain[0], plain[1], plain[2]);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::fabs(g[i]), 1e-9 * scale);
  EXPECT_GT(std::fabs(plain[1]), 0.9 * scale);  // the membrane rate the rotation used to feed
  // Frame at rest: the corotational rate is the projection.
  const double v[3] = {0.3, -0.1, 2.0};
  shiprk::corotationalHourglassRate(qs, qs, He, v, dt, g);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(g[i], v[i], 1e-9);
}

namespace shiprk {
namespace {

// HourglassMomentFree (hourglass.hpp) on a skew, non-planar 15-point stencil with a hourglass
// vector orthogonal to the stencil's linear fields only in the plane (so H has all three
// components) and a resultant F not parallel to H: the plain forces γ_I F have no net force but
// the net moment H × F and work on a rigid rotation ω · (H × F); with the correction both the
// moment and the work vanish and the net force stays zero.
TEST(Hourglass, MomentFreeCorrectionCancelsTheTorqueAndTheRotationWork) {
  constexpr int n = 15;
  double x[n][3], gamma[n];
  std::uint64_t seed = 12345;
  auto rnd = [&seed]() {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) / 9007199254740992.0 - 0.5;
  };
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    x[i][0] = 3.0 + 0.8 * rnd();
    x[i][1] = -1.0 + 0.8 * rnd();
    x[i][2] = 0.5 + 0.1 * rnd();  // a crushed, warped stencil
    gamma[i] = rnd();
    sum += gamma[i];
  }
  for (int i = 0; i < n; ++i) gamma[i] -= sum / n;  // Σ γ = 0
  double H[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) H[d] += gamma[i] * x[i][d];
  const double F[3] = {2.0e5, -1.0e5, 3.0e3};  // N per unit γ: mostly membrane
  HourglassMomentFree mf;
  for (int i = 0; i < n; ++i) mf.addPoint(x[i]);
  ASSERT_TRUE(mf.finish());
  double alpha[3];
  ASSERT_TRUE(mf.alpha(H, F, alpha));
  const double omega[3] = {0.3, -2.0, 1.1};  // rad/s
  double net[3] = {0, 0, 0}, moment[3] = {0, 0, 0}, momentPlain[3] = {0, 0, 0};
  double power = 0.0, powerPlain = 0.0, scale = 0.0;
  for (int i = 0; i < n; ++i) {
    double fc[3], f[3], fp[3];
    mf.force(alpha, x[i], fc);
    for (int d = 0; d < 3; ++d) {
      fp[d] = gamma[i] * F[d];
      f[d] = fp[d] + fc[d];
      net[d] += f[d];
      scale = std::max(scale, std::fabs(fp[d]));
    }
    const double r[3] = {x[i][0] - mf.centre[0], x[i][1] - mf.centre[1], x[i][2] - mf.centre[2]};
    const double v[3] = {omega[1] * r[2] - omega[2] * r[1], omega[2] * r[0] - omega[0] * r[2],
                         omega[0] * r[1] - omega[1] * r[0]};
    for (int d = 0; d < 3; ++d) {
      power += f[d] * v[d];
      powerPlain += fp[d] * v[d];
    }
    const double m[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2],
                         r[0] * f[1] - r[1] * f[0]};
    const double mp[3] = {r[1] * fp[2] - r[2] * fp[1], r[2] * fp[0] - r[0] * fp[2],
                          r[0] * fp[1] - r[1] * fp[0]};
    for (int d = 0; d < 3; ++d) moment[d] += m[d], momentPlain[d] += mp[d];
  }
  const double hxf[3] = {H[1] * F[2] - H[2] * F[1], H[2] * F[0] - H[0] * F[2],
                         H[0] * F[1] - H[1] * F[0]};
  const double hxfNorm = std::sqrt(hxf[0] * hxf[0] + hxf[1] * hxf[1] + hxf[2] * hxf[2]);
  std::printf(
      "|H x F| %.3e N m; plain: moment %.3e %.3e %.3e N m, rotation power %.3e W; "
      "corrected: %.2e %.2e %.2e N m, %.2e W\n",
      hxfNorm, momentPlain[0], momentPlain[1], momentPlain[2], powerPlain, moment[0], moment[1],
      moment[2], power);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(momentPlain[d], hxf[d], 1e-9 * hxfNorm);  // the plain forces' torque is H × F
    EXPECT_LT(std::fabs(moment[d]), 1e-9 * hxfNorm);
    EXPECT_LT(std::fabs(net[d]), 1e-9 * scale);
  }
  EXPECT_GT(std::fabs(powerPlain), 0.1 * hxfNorm);  // ω · (H × F), ω of order 1
  EXPECT_LT(std::fabs(power), 1e-9 * hxfNorm);
  // A linear field (H = 0) gets no correction.
  const double zero[3] = {0, 0, 0};
  ASSERT_TRUE(mf.alpha(zero, F, alpha));
  for (int d = 0; d < 3; ++d) EXPECT_EQ(alpha[d], 0.0);
}

/// A 7 × 7 plate (1 m square, 20 mm) driven kinematically, for the hourglass energy tests below:
/// each step sets every particle's velocity v and fiber angular velocity w from
/// field(I, x, c, v, w) (x its position at the step's start, c its checkerboard sign ±1),
/// advances the configuration and the internal forces, and sums the energy increments.
struct DrivenPlate {
  static constexpr int kN = 7;
  static constexpr double kL = 1.0, kH = 0.02;
  ParticleModel model;
  StressPoints points;
  ShapeFunctionTable table;
  ShellForces forces;  // holds references to the three above
  ShellState state;
  std::vector<double> fint, mint;

  DrivenPlate(const Material& m, HourglassVector hv)
      : model(makePlateModel(kN, kN, kL, kL, kH, m)),
        points(makeStressPoints(model)),
        table(stressPointShapeFunctions(model, points, 2.0)),
        forces(model, points, table, 3, kQ, hv, /*tangent*/ true),
        fint(3 * model.numParticles()),
        mint(3 * model.numParticles()) {
    state.initialise(model, points.size(), 3);
  }
  DrivenPlate(const DrivenPlate&) = delete;
  DrivenPlate& operator=(const DrivenPlate&) = delete;

  template <class Field>
  ShellEnergyIncrement drive(int steps, double dt, Field&& field) {
    ShellEnergyIncrement sum;
    const std::size_t n = model.numParticles();
    for (int s = 0; s < steps; ++s) {
      for (std::size_t I = 0; I < n; ++I) {
        const int i = static_cast<int>(I) % kN, j = static_cast<int>(I) / kN;
        const double c = ((i + j) % 2 == 0) ? 1.0 : -1.0;
        field(I, &state.x[3 * I], c, &state.v[3 * I], &state.omega[3 * I]);
      }
      advanceConfiguration(state, dt, forces.membershipParticle());
      const ShellEnergyIncrement de = forces.update(state, dt, fint, mint);
      sum.internalWork += de.internalWork;
      sum.plasticWork += de.plasticWork;
      sum.hourglassWork += de.hourglassWork;
    }
    return sum;
  }
};

// The warship's failure (docs/ship-models.md), on a 7 × 7 plate: crumple it (a checkerboard in
// u and in w over 200 steps, driven kinematically: the stencils carry H ≠ 0 and membrane and
// transverse hourglass resultants of different stiffness, so F is not parallel to H), then spin
// it rigidly a quarter turn about a skew in-plane axis. A rigid spin does no work on a
// conservative internal force system; without the moment-free correction the hourglass forces'
// torque H × F did work ω · (H × F) at every step. Measured before the correction and printed.
TEST(Hourglass, RigidSpinOfACrumpledPlateDoesNoInternalWork) {
  for (HourglassVector hv : {HourglassVector::kReproducing, HourglassVector::kCellCorners}) {
    DrivenPlate plate(steel(), hv);
    const std::size_t n = plate.model.numParticles();
    const double dt = 1e-6;
    // Crumple: 2 mm of checkerboard u and 20 mm of checkerboard w (elastic: 2 mm over 0.17 m
    // cells is a membrane strain of about 1 %, so some points yield).
    const int crumpleSteps = 200;
    const double crumpleWork =
        plate
            .drive(crumpleSteps, dt,
                   [&](std::size_t, const double*, double c, double* v, double* w) {
                     v[0] = c * 2e-3 / (crumpleSteps * dt);
                     v[1] = 0.0;
                     v[2] = c * 20e-3 / (crumpleSteps * dt);
                     for (int d = 0; d < 3; ++d) w[d] = 0.0;
                   })
            .internalWork;
    // Spin about a skew in-plane axis through the plate's centre: a quarter turn.
    const double axis[3] = {1.0 / std::sqrt(5.0), 2.0 / std::sqrt(5.0), 0.0};
    const double w = 200.0;  // rad/s
    const int spinSteps = static_cast<int>(std::lround(0.5 * M_PI / (w * dt)));
    double c[3] = {0, 0, 0};
    for (std::size_t I = 0; I < n; ++I)
      for (int d = 0; d < 3; ++d) c[d] += plate.state.x[3 * I + d] / static_cast<double>(n);
    const double om[3] = {w * axis[0], w * axis[1], w * axis[2]};
    const double spinWork =
        plate
            .drive(spinSteps, dt,
                   [&](std::size_t, const double* x, double, double* vel, double* omega) {
                     // The rigid velocity about the mid-step position: x^{n+1/2} = x^n + ½Δt v.
                     const double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
                     double v[3] = {om[1] * r[2] - om[2] * r[1], om[2] * r[0] - om[0] * r[2],
                                    om[0] * r[1] - om[1] * r[0]};
                     // midpoint correction: v(x + ½Δt v)
                     const double rm[3] = {r[0] + 0.5 * dt * v[0], r[1] + 0.5 * dt * v[1],
                                           r[2] + 0.5 * dt * v[2]};
                     v[0] = om[1] * rm[2] - om[2] * rm[1];
                     v[1] = om[2] * rm[0] - om[0] * rm[2];
                     v[2] = om[0] * rm[1] - om[1] * rm[0];
                     for (int d = 0; d < 3; ++d) {
                       vel[d] = v[d];
                       omega[d] = om[d];
                     }
                   })
            .internalWork;
    std::printf(
        "%s hourglass vector: crumple work %.4e J, work of a quarter-turn rigid spin "
        "%.4e J (%.2e of it)\n",
        vectorName(hv), crumpleWork, spinWork, spinWork / crumpleWork);
    ASSERT_GT(crumpleWork, 0.0);
    EXPECT_LT(std::fabs(spinWork), 1e-3 * crumpleWork) << vectorName(hv);
  }
}

}  // namespace
}  // namespace shiprk

namespace shiprk {
namespace {

// Elastic unloading of the hourglass resultants (shell_kinematics.cpp, hourglassResultants):
// load a checkerboard w (a hourglass mode) while the plate is elastic, then stretch the plate
// biaxially into plastic flow (a linear field: no hourglass rate, but every point yields, so the
// tangent ratio drops to its floor) and, while it flows, take the checkerboard back out. The
// hourglass work of the cycle is what the resultants gave back less what they took: with the
// unloading at the tangent stiffness (the rule before) they gave back more than they took
// (measured −0.7 of the loading work, printed); with elastic unloading the cycle closes at zero.
TEST(Hourglass, ResultantsUnloadElasticallySoACycleNeverGivesBackMoreThanItTook) {
  Material mat = steel();
  mat.yieldStress = 235e6;
  mat.isotropicHardening = 1e9;
  DrivenPlate plate(mat, HourglassVector::kReproducing);
  const double L = DrivenPlate::kL;
  const double dt = 1e-6, amplitude = 5e-3;  // s, m of checkerboard w
  const int steps = 200;
  // strain rate for 0.5 % of biaxial strain over one phase (yield at about 0.08 %)
  const double rate = 5e-3 / (steps * dt);
  auto phase = [&](double wSign, double stretch) {
    return plate
        .drive(steps, dt,
               [&](std::size_t I, const double*, double c, double* v, double* w) {
                 v[0] = stretch * rate * (plate.model.x[I] - 0.5 * L);
                 v[1] = stretch * rate * (plate.model.y[I] - 0.5 * L);
                 v[2] = wSign * c * amplitude / (steps * dt);
                 for (int d = 0; d < 3; ++d) w[d] = 0.0;
               })
        .hourglassWork;
  };
  const double loadWork = phase(+1.0, 0.0);    // elastic: the checkerboard in
  const double flowWork = phase(0.0, 1.0);     // plastic flow, checkerboard held
  const double unloadWork = phase(-1.0, 1.0);  // still flowing: the checkerboard out
  double epMin = 1e9;
  for (const auto& m : plate.state.material) epMin = std::min(epMin, m.plasticStrain);
  const double cycle = loadWork + flowWork + unloadWork;
  std::printf(
      "hourglass work: load %.4e J, flow %.4e J, unload %.4e J; cycle %.4e J (%.3f of "
      "the load); smallest plastic strain %.2e\n",
      loadWork, flowWork, unloadWork, cycle, cycle / loadWork, epMin);
  ASSERT_GT(loadWork, 0.0);
  ASSERT_GT(epMin, 1e-3);  // every thickness point flowed
  EXPECT_GT(cycle, -0.01 * loadWork);
  EXPECT_LT(std::fabs(cycle), 0.05 * loadWork);
}

}  // namespace
}  // namespace shiprk

namespace shiprk {
namespace {

// The energy balance of the hourglass control (hourglass.hpp, stencilHourglassRate): an elastic
// 7 × 7 plate is crumpled (checkerboard u and w: H ≠ 0, and membrane and transverse resultants of
// different stiffness, so F is not parallel to H), then taken round a loop of large in-plane
// shears (x by y, y by x, and both back). Under shear the stress point's frame follows ∂x/∂ξ
// while the stencil turns with its mean spin, so the two spins differ. The forces' work (what the
// energy balance of a run counts) must equal the energy the resultants store: elastic increments
// dissipate nothing. With the frame's spin in the rate the difference (H × F)·(ω_s − ω_frame)
// was energy made or lost with no cause (printed below; the full warship made 10⁸ J so).
TEST(Hourglass, ElasticShearLoopOfACrumpledPlateClosesTheHourglassBalance) {
  DrivenPlate plate(steel(), HourglassVector::kReproducing);
  const double L = DrivenPlate::kL;
  const double dt = 1e-6;
  const int steps = 200;
  double work = 0.0;
  // velocity field of one phase: crumple amplitude (u, w) and shear rates (∂vx/∂y, ∂vy/∂x)
  auto phase = [&](double cu, double cw, double sxy, double syx) {
    work += plate
                .drive(steps, dt,
                       [&](std::size_t, const double* x, double c, double* v, double* w) {
                         const double dx = x[0] - 0.5 * L, dy = x[1] - 0.5 * L;
                         v[0] = c * cu / (steps * dt) + sxy / (steps * dt) * dy;
                         v[1] = syx / (steps * dt) * dx;
                         v[2] = c * cw / (steps * dt);
                         for (int d = 0; d < 3; ++d) w[d] = 0.0;
                       })
                .hourglassWork;
  };
  phase(2e-3, 20e-3, 0.0, 0.0);  // crumple: 2 mm of u, 20 mm of w
  const double crumpled = plate.forces.hourglassStoredEnergy(plate.state);
  const double crumpleWork = work;
  phase(0.0, 0.0, 0.4, 0.0);  // shear strains of 0.4: the frame and the stencil turn apart
  phase(0.0, 0.0, 0.0, 0.4);
  phase(0.0, 0.0, -0.4, 0.0);
  phase(0.0, 0.0, 0.0, -0.4);
  const double stored = plate.forces.hourglassStoredEnergy(plate.state);
  std::printf(
      "crumple: work %.6e J, stored %.6e J; after the shear loop: work %.6e J, stored %.6e J "
      "(work − stored: %.2e of the crumple work)\n",
      crumpleWork, crumpled, work, stored, (work - stored) / crumpleWork);
  ASSERT_GT(crumpleWork, 0.0);
  EXPECT_NEAR(crumpled, crumpleWork, 1e-9 * crumpleWork);
  EXPECT_GT(std::fabs(stored - crumpled), 1e-3 * crumpled);  // the loop did change the resultants
  EXPECT_NEAR(work, stored, 1e-9 * crumpleWork);
  // The per-point shares (the run's closing "hourglass work …" line) add up to the total and are
  // never negative; the crumpled interior holds them, not only the edges.
  std::vector<double> perPoint;
  EXPECT_DOUBLE_EQ(plate.forces.hourglassStoredEnergy(plate.state, &perPoint), stored);
  ASSERT_EQ(perPoint.size(), plate.points.size());
  double sum = 0.0;
  std::size_t holding = 0;
  for (double e : perPoint) {
    EXPECT_GE(e, 0.0);
    sum += e;
    holding += e > 1e-6 * stored;
  }
  EXPECT_NEAR(sum, stored, 1e-12 * stored);
  EXPECT_GT(holding, perPoint.size() / 2);
}

}  // namespace
}  // namespace shiprk
