// Loads of the registry (solver/src/loads.cpp, docs/loads.md): spatially varying pressure
// (expression, CSV table) against analytical resultants; the Taylor plane-wave fluid–structure
// term of underwater_shock against Taylor's (1941) free-plate solution, with its energy
// bookkeeping and its stable-step condition.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "blast.hpp"
#include "loads.hpp"
#include "shiprk/error.hpp"
#include "shiprk/results.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"

namespace shiprk {
namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

LoadSpec pressureSpec(const std::string& key, const std::string& value) {
  LoadSpec l;
  l.type = "pressure";
  l.params.type = "pressure";
  l.params.file = "s.yaml";
  l.params.line = 8;
  l.params.lines[key] = 9;
  l.params.strings[key] = value;
  l.params.numbers["follower"] = 1.0;
  return l;
}

/// Σ_I f_I (the resultant [N]) of the scene's loads at time t in the reference state.
Vec3 resultant(const Scene& sc, const ParticleModel& model, double t) {
  ShellModel shell(sc, model);
  ShellState state;
  state.initialise(model, shell.points.size(), sc.solver.thicknessPoints);
  std::vector<double> f, m;
  shell.loads->evaluate(t, state, f, m);
  Vec3 r{0, 0, 0};
  for (std::size_t i = 0; i < model.numParticles(); ++i)
    for (int d = 0; d < 3; ++d) r[d] += f[3 * i + d];
  return r;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an error";
  return "";
}

// A linear pressure field p = 1e5 (1 + x/2 + y/4) on a 2 m × 1 m plate (+z fibers): the
// resultant is −z ∫ p dA = −1e5 (A + lx² ly/4 + lx ly²/8) = −3.25e5 N. The stress point is the
// area centroid of its cell and the RK functions are a partition of unity, so the one-point rule
// is exact for a linear field on any planar cell: tolerance 1e-10 relative (round-off), on a
// regular and on a 20%-jittered cloud. The curve multiplies: a ramp at half its rise halves it.
TEST(PressureField, LinearExpressionResultantIsExact) {
  const double lx = 2.0, ly = 1.0;
  const double exact = -1e5 * (lx * ly + lx * lx * ly / 4.0 + lx * ly * ly / 8.0);
  for (const double jitter : {0.0, 0.2}) {
    const ParticleModel model = makePlateModel(11, 7, lx, ly, 0.01, elasticSteel(), jitter, 3);
    Scene sc;
    sc.loads.push_back(pressureSpec("expression", "1e5*(1 + x/2 + y/4)"));
    sc.loads.back().curve.kind = "step";
    const Vec3 r = resultant(sc, model, 0.0);
    std::printf("jitter %.1f: resultant z %.12g N (exact %.12g), rel. error %.2e\n", jitter, r[2],
                exact, std::fabs(r[2] / exact - 1.0));
    EXPECT_NEAR(r[2] / exact, 1.0, 1e-10);
    EXPECT_NEAR(r[0], 0.0, 1e-9 * std::fabs(exact));
    EXPECT_NEAR(r[1], 0.0, 1e-9 * std::fabs(exact));
    sc.loads.back().curve.kind = "ramp";
    sc.loads.back().curve.rise = 2.0;
    EXPECT_NEAR(resultant(sc, model, 1.0)[2] / exact, 0.5, 1e-10);
  }
}

// magnitude × expression × curve, with t in the expression: p = 2 · 1e4 (1 + t) x at t = 3.
TEST(PressureField, TimeInTheExpressionAndMagnitudeMultiply) {
  const ParticleModel model = makePlateModel(9, 9, 1.0, 1.0, 0.01, elasticSteel());
  Scene sc;
  sc.loads.push_back(pressureSpec("expression", "1e4*(1 + t)*x"));
  sc.loads.back().params.numbers["magnitude"] = 2.0;
  // ∫ x dA over the unit square = 1/2.
  EXPECT_NEAR(resultant(sc, model, 3.0)[2], -2.0 * 1e4 * 4.0 * 0.5, 1e-6);
  EXPECT_NEAR(resultant(sc, model, 0.0)[2], -2.0 * 1e4 * 1.0 * 0.5, 1e-6);
}

// A 2-D table holding a bilinear field p = 1e5 (1 + x − y/2 + x y) on a grid that does not
// match the particles: interpolation reproduces it exactly, and the one-point rule integrates
// x y exactly on rectangular cells, so the resultant is −1e5 (1 + 1/2 − 1/4 + 1/4) = −1.5e5 N
// on the unit square, to round-off (1e-10). A 1-D table along y gives ∫ (2 + y) dA = 2.5.
TEST(PressureField, TableResultantIsExactForBilinearData) {
  const ParticleModel model = makePlateModel(9, 9, 1.0, 1.0, 0.01, elasticSteel());
  const std::string grid = tempPath("pressure_grid.csv");
  {
    std::ofstream o(grid);
    const double xs[] = {0.0, 0.37, 1.0}, ys[] = {0.0, 0.6, 0.8, 1.0};
    o << "x\\y";
    for (double y : ys) o << ", " << y;
    o << "\n";
    for (double x : xs) {
      o << x;
      for (double y : ys) o << ", " << 1e5 * (1 + x - y / 2 + x * y);
      o << "\n";
    }
  }
  Scene sc;
  sc.loads.push_back(pressureSpec("table", grid));
  sc.loads.back().params.strings["table_axes"] = "xy";
  EXPECT_NEAR(resultant(sc, model, 0.0)[2] / -1.5e5, 1.0, 1e-10);

  const std::string line = tempPath("pressure_line.csv");
  std::ofstream(line) << "y, g\n0, 2\n1, 3\n";
  sc.loads[0] = pressureSpec("table", line);
  sc.loads[0].params.strings["table_axes"] = "y";
  sc.loads[0].params.numbers["magnitude"] = 1e3;
  EXPECT_NEAR(resultant(sc, model, 0.0)[2] / -2.5e3, 1.0, 1e-10);
}

// A table that does not cover the loaded cells warns (nearest-edge values are used); a field
// that is not finite on a loaded cell is refused with the cell's position.
TEST(PressureField, TableOutsideWarnsAndNonFiniteFieldIsAnError) {
  const ParticleModel model = makePlateModel(5, 5, 1.0, 1.0, 0.01, elasticSteel());
  const std::string line = tempPath("pressure_short.csv");
  std::ofstream(line) << "0, 1\n0.5, 1\n";
  Scene sc;
  sc.loads.push_back(pressureSpec("table", line));
  sc.loads[0].params.strings["table_axes"] = "x";
  {
    ShellModel shell(sc, model);
    const auto w = shell.loads->warnings();
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("s.yaml:9: loads.pressure.table: warning: 8 of 16 loaded cells lie "
                        "outside the table's range"),
              std::string::npos)
        << w[0];
  }
  sc.loads[0] = pressureSpec("expression", "sqrt(x - 0.5)");
  const std::string e = errorOf([&] { ShellModel shell(sc, model); });
  EXPECT_EQ(e.rfind("s.yaml:9: loads.pressure.expression: the field is ", 0), 0u) << e;
  EXPECT_NE(e.find("nan at stress point 0 (0.125, 0.125, 0) m, expected a finite value"),
            std::string::npos)
      << e;
}

// --------------------------------------------------------------------------------------------
// Taylor's free plate (G. I. Taylor 1941; Cole 1948, Underwater Explosions). A free plate of
// mass m per area, hit at normal incidence by p_inc = p0 e^{−t/θ}, with the plane-wave term:
// m dv/dt = 2 p_inc − ρc v. With β = ρc/m and ψ = βθ:
//   v(t) = 2 p0 θ / (m (ψ − 1)) · (e^{−t/θ} − e^{−ψ t/θ}),
//   t_max = θ ln ψ / (ψ − 1),   v_max = (2 p0 θ / m) ψ^{ψ/(1−ψ)}.
// Radiated energy E_rad = ρc ∫ v² dt (closed form below).

struct Taylor {
  double p0, theta, m, rhoc;
  double psi() const { return rhoc * theta / m; }
  double K() const { return 2.0 * p0 * theta / (m * (psi() - 1.0)); }
  double v(double t) const { return K() * (std::exp(-t / theta) - std::exp(-psi() * t / theta)); }
  double tMax() const { return theta * std::log(psi()) / (psi() - 1.0); }
  double vMax() const { return 2.0 * p0 * theta / m * std::pow(psi(), psi() / (1.0 - psi())); }
  /// ρc ∫_0^T v² dt per unit area [J/m²].
  double radiated(double T) const {
    const double p = psi(), th = theta;
    return rhoc * K() * K() *
           (th / 2.0 * (1.0 - std::exp(-2.0 * T / th)) -
            2.0 * th / (1.0 + p) * (1.0 - std::exp(-(1.0 + p) * T / th)) +
            th / (2.0 * p) * (1.0 - std::exp(-2.0 * p * T / th)));
  }
};

/// A free 0.2 m square steel plate, 10 mm, +z fibers, fully submerged, with a 1 kg TNT charge
/// 10 m above its centre (188 R0: Zamyshlyaev–Yakovlev far field): over the plate the standoff
/// varies by 1e-4 relative and the arrival time by 0.7 µs against θ = 0.14 ms, so the wave is
/// plane to that accuracy.
constexpr double kSide = 0.2, kThick = 0.01, kStandoff = 10.0, kCharge = 1.0;

LoadSpec shockSpec(bool fsi, bool cavitation = false) {
  LoadSpec l;
  l.type = "underwater_shock";
  l.params.type = "underwater_shock";
  l.params.file = "s.yaml";
  l.params.line = 4;
  l.params.numbers["charge_mass"] = kCharge;
  l.params.vectors["charge_position"] = {kSide / 2, kSide / 2, kStandoff};
  l.params.numbers["fsi"] = fsi ? 1.0 : 0.0;
  // Taylor's solution has no cavitation: the tests of it switch the default cut off.
  l.params.numbers["cavitation"] = cavitation ? 1.0 : 0.0;
  l.params.strings["near_field"] = "extend";
  return l;
}

Taylor taylorForPlate() {
  blast::UnderwaterShock s;
  s.chargeMass = kCharge;
  const blast::ShockPeak pk = s.peakAndDecay(kStandoff);
  return {pk.peak, pk.decay, 7800.0 * kThick, blast::kWaterDensity * blast::kWaterSoundSpeed};
}

// The rigid (translation) mode, integrated as analysis.cpp does it (velocities at half steps,
// the load evaluated at t^n with v^{n−1/2}, external work by the trapezoid rule on the
// mid-step velocity): peak velocity and its time against Taylor within 0.3% and 1% (θ/Δt =
// 1000, the wave plane to 1e-3); the external work, which includes the damping term, equals the
// kinetic energy throughout; the damping term's work matches ρc∫v² of Taylor's v(t) within 0.3%.
TEST(TaylorPlate, RigidModeMatchesTaylorAndEnergyBalances) {
  const ParticleModel model = makePlateModel(5, 5, kSide, kSide, kThick, elasticSteel());
  Scene sc;
  sc.loads.push_back(shockSpec(true));
  ShellModel shell(sc, model);
  const Taylor ref = taylorForPlate();
  std::printf("Taylor plate: p0 %.4g Pa, theta %.4g s, m %.4g kg/m2, psi %.4f\n", ref.p0, ref.theta,
              ref.m, ref.psi());
  ASSERT_GT(ref.psi(), 2.0);  // a regime where the water matters
  const double M = shell.mass.totalMass, A = kSide * kSide;
  EXPECT_NEAR(M, ref.m * A, 1e-9 * M);

  const std::size_t n = model.numParticles();
  ShellState state;
  state.initialise(model, shell.points.size(), 3);
  std::vector<double> f, mo, fInc;
  auto forceZ = [&](double t, double V, std::vector<double>& out) {
    for (std::size_t i = 0; i < n; ++i) state.v[3 * i + 2] = V;
    shell.loads->evaluate(t, state, out, mo);
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) s += out[3 * i + 2];
    return s;
  };
  // Before t = 0.4 µs only the cells nearest the charge are hit; after it all are, with
  // 2 p_inc e^{t_a/θ} (t_a ≤ 0.4 µs): 2 p0 e^{−t/θ} A within 0.3%.
  const double tAll = 1e-6;
  EXPECT_NEAR(forceZ(tAll, 0.0, f) / (-2.0 * ref.p0 * A * std::exp(-tAll / ref.theta)), 1.0, 3e-3);
  struct Run {
    double vPeak = 0, tPeak = 0, wExt = 0, wInc = 0, keMax = 0, imbalance = 0, vEnd = 0;
  };
  const double T = 8.0 * ref.theta;
  auto integrate = [&](double dt) {
    Run r;
    for (std::size_t i = 0; i < n; ++i) state.x[3 * i + 2] = 0.0;
    double V = 0.0, F = forceZ(0.0, 0.0, f), Finc = F;
    V += 0.5 * dt * F / M;
    const long steps = std::lround(T / dt);
    for (long k = 1; k <= steps; ++k) {
      const double t = k * dt;
      for (std::size_t i = 0; i < n; ++i) state.x[3 * i + 2] += dt * V;
      const double Fold = F, FincOld = Finc;
      F = forceZ(t, V, f);          // with the lagged velocity v^{n−1/2}
      Finc = forceZ(t, 0.0, fInc);  // the 2 p_inc part alone
      r.wExt += 0.5 * dt * (Fold + F) * V;
      r.wInc += 0.5 * dt * (FincOld + Finc) * V;
      const double vHalfOld = V;
      V += dt * F / M;
      // KE^n = ½ M v^{n−1/2} v^{n+1/2} (as analysis.cpp): the trapezoid work on v^{n−1/2}
      // equals its increments exactly, so W_ext − KE stays at the O(Δt²) first-half-step term.
      const double ke = 0.5 * M * vHalfOld * V;
      r.keMax = std::max(r.keMax, ke);
      r.imbalance = std::max(r.imbalance, std::fabs(r.wExt - ke));
      const double vFull = -0.5 * (vHalfOld + V);  // speed away from the charge, at t^n
      if (vFull > r.vPeak) r.vPeak = vFull, r.tPeak = t;
    }
    r.vEnd = -V;
    return r;
  };
  const double gamma = ref.rhoc / ref.m;
  for (const double gdt : {0.3, 0.1, 0.03}) {
    const Run c = integrate(gdt / gamma);
    std::printf("gamma dt %.2f: v_max %+.3f%% of Taylor's\n", gdt,
                100.0 * (c.vPeak / ref.vMax() - 1.0));
    // The lagged velocity costs accuracy, not stability: measured +1.2% at 0.3, +0.5% at 0.1.
    EXPECT_NEAR(c.vPeak / ref.vMax(), 1.0, gdt <= 0.1 ? 1e-2 : 2e-2);
  }
  const Run r = integrate(ref.theta / 1000.0);
  const double vPeak = r.vPeak, tPeak = r.tPeak, wExt = r.wExt, wInc = r.wInc, keMax = r.keMax,
               imbalance = r.imbalance, V = -r.vEnd;
  const double rad = wInc - wExt, radRef = ref.radiated(T) * A;
  std::printf(
      "v_max %.6g m/s (Taylor %.6g, %+.3f%%) at %.4g s (Taylor %.4g); no-FSI limit "
      "p0 theta/m = %.4g m/s\n",
      vPeak, ref.vMax(), 100.0 * (vPeak / ref.vMax() - 1.0), tPeak, ref.tMax(),
      ref.p0 * ref.theta / ref.m);
  std::printf(
      "work to 8 theta: 2p_inc part %.6g J, radiated %.6g J (rho c A int v^2: %.6g J, "
      "%+.3f%%), W_ext %.4g J; max KE %.6g J, max |W_ext - KE| %.2e of it\n",
      wInc, rad, radRef, 100.0 * (rad / radRef - 1.0), wExt, keMax, imbalance / keMax);
  EXPECT_NEAR(vPeak / ref.vMax(), 1.0, 3e-3);
  EXPECT_NEAR(tPeak / ref.tMax(), 1.0, 1e-2);
  EXPECT_LT(imbalance, 1e-5 * keMax);
  // The radiated energy (the damping term's work) against ρc A ∫v² dt of Taylor's v(t); by 8θ
  // nearly all the incident work has been radiated back into the water.
  EXPECT_NEAR(rad / radRef, 1.0, 3e-3);
  EXPECT_GT(rad, 0.99 * wInc);
  EXPECT_NEAR(-V / ref.v(T), 1.0, 1e-2);
}

// Cavitation (the default with fsi): the rigid mode integrated as above, with the total
// pressure cut at the cavitation overpressure of a plate with no waterline (depth 0:
// p_v − p_atm ≈ −0.99 bar). Up to the cut it is Taylor's plate: the same peak velocity (the
// pressure reaches 0 at the peak and the floor just after). From the time t_c at which Taylor's
// 2 p_inc − ρc v reaches the floor, the plate moves under the floor alone, m dv/dt = floor: at
// 8θ v = v_Taylor(t_c) + floor (8θ − t_c)/m, within 1%. Without the cut the water took back
// nearly all the momentum (v(8θ) ≈ 1% of v_max, the test above).
TEST(TaylorPlate, CavitationStopsTheWaterPullingThePlateBack) {
  const ParticleModel model = makePlateModel(5, 5, kSide, kSide, kThick, elasticSteel());
  Scene sc;
  sc.loads.push_back(shockSpec(true, /*cavitation*/ true));
  ShellModel shell(sc, model);
  const Taylor ref = taylorForPlate();
  const double floor = blast::cavitationOverpressure(0.0);
  const std::size_t n = model.numParticles();
  const double M = shell.mass.totalMass;
  ShellState state;
  state.initialise(model, shell.points.size(), 3);
  std::vector<double> f, mo;
  auto forceZ = [&](double t, double V) {
    for (std::size_t i = 0; i < n; ++i) state.v[3 * i + 2] = V;
    shell.loads->evaluate(t, state, f, mo);
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += f[3 * i + 2];
    return sum;
  };
  const double T = 8.0 * ref.theta, dt = ref.theta / 1000.0;
  double V = 0.0, F = forceZ(0.0, 0.0), vPeak = 0.0;
  V += 0.5 * dt * F / M;
  const long steps = std::lround(T / dt);
  for (long k = 1; k <= steps; ++k) {
    for (std::size_t i = 0; i < n; ++i) state.x[3 * i + 2] += dt * V;
    const double vHalfOld = V;
    F = forceZ(k * dt, V);
    V += dt * F / M;
    vPeak = std::max(vPeak, -0.5 * (vHalfOld + V));
  }
  // t_c: 2 p0 e^{−t/θ} − ρc v(t) = floor, between Taylor's peak (total 0) and the minimum of
  // his total pressure, −(2 p0/ψ) e^{−τ} at τ = 2θ ln ψ/(ψ − 1) (bisection).
  auto total = [&](double t) {
    return 2.0 * ref.p0 * std::exp(-t / ref.theta) - ref.rhoc * ref.v(t);
  };
  double lo = ref.tMax(), hi = 2.0 * ref.theta * std::log(ref.psi()) / (ref.psi() - 1.0);
  ASSERT_GT(total(lo), floor);
  ASSERT_LT(total(hi), floor);
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (total(mid) > floor ? lo : hi) = mid;
  }
  const double tc = 0.5 * (lo + hi);
  const double vEnd = -V, vExpected = ref.v(tc) + floor / ref.m * (T - tc);
  std::printf(
      "cavitation floor %.4g Pa: v_max %.5g m/s (Taylor %.5g), cut at %.4g s (Taylor's peak at "
      "%.4g s); v(8 theta) %.5g m/s, expected %.5g (without the cut %.4g)\n",
      floor, vPeak, ref.vMax(), tc, ref.tMax(), vEnd, vExpected, ref.v(T));
  EXPECT_NEAR(vPeak / ref.vMax(), 1.0, 3e-3);
  EXPECT_NEAR(vEnd / vExpected, 1.0, 1e-2);
  EXPECT_GT(vEnd, 10.0 * ref.v(T));
}

// The damping-rate bound: at least the rigid-mode rate ρc/(ρh) (a Rayleigh quotient of M⁻¹C,
// so a lower bound of its largest eigenvalue) and not much more (Gershgorin with |N|).
TEST(TaylorPlate, DampingRateBound) {
  const ParticleModel model = makePlateModel(7, 7, kSide, kSide, kThick, elasticSteel(), 0.2, 4);
  Scene sc;
  sc.loads.push_back(shockSpec(true));
  ShellModel shell(sc, model);
  const double rigid = blast::kWaterDensity * blast::kWaterSoundSpeed / (7800.0 * kThick);
  const double g = shell.loads->dampingRate();
  std::printf("damping rate bound %.6g 1/s, rigid-mode rate %.6g 1/s (ratio %.4f)\n", g, rigid,
              g / rigid);
  EXPECT_GE(g, rigid * (1.0 - 1e-12));
  EXPECT_LT(g, 2.0 * rigid);
  sc.loads[0] = shockSpec(false);
  ShellModel off(sc, model);
  EXPECT_EQ(off.loads->dampingRate(), 0.0);
}

// dampedCriticalStep against the modal recurrence of central difference with the lagged
// velocity, x^{n+1} − 2x^n + x^{n−1} = −ω²Δt² x^n − γΔt (x^n − x^{n−1}): 0.5% below the limit
// it stays bounded, 0.5% above it grows, for light to heavy damping.
TEST(TaylorPlate, DampedStableStepIsTheRecurrenceLimit) {
  const double omega = 1.0e5;
  auto grows = [&](double gamma, double dt) {
    double xPrev = 1.0, x = 1.0;
    double peak = 1.0;
    for (int k = 0; k < 20000; ++k) {
      const double xNext = 2.0 * x - xPrev - omega * omega * dt * dt * x - gamma * dt * (x - xPrev);
      xPrev = x, x = xNext;
      peak = std::max(peak, std::fabs(x));
    }
    return peak > 1e3;
  };
  EXPECT_EQ(dampedCriticalStep(2.0 / omega, 0.0), 2.0 / omega);
  for (const double xi : {0.01, 0.1, 0.5, 2.0}) {
    const double gamma = 2.0 * xi * omega;
    const double dtc = dampedCriticalStep(2.0 / omega, gamma);
    EXPECT_NEAR(dtc, 2.0 / omega * (std::sqrt(1 + xi * xi) - xi), 1e-12 * dtc);
    EXPECT_FALSE(grows(gamma, 0.995 * dtc)) << "xi " << xi;
    EXPECT_TRUE(grows(gamma, 1.005 * dtc)) << "xi " << xi;
  }
  // Pure damping: Δt < 2/γ.
  EXPECT_NEAR(dampedCriticalStep(std::numeric_limits<double>::infinity(), 4.0), 0.5, 1e-15);
}

// Where the radiation damping sets the step: a 1 mm plate at 0.5 m spacing with rotational
// inertia scaling (membrane step ≈ 9e-5 s) has ρc/(ρh) ≈ 2e5 1/s, so the damped limit is about 2/γ
// ≈ 1e-5 s. At 0.9 of the damped limit the run completes (stable, but γΔt = 1.8 is coarse); at γΔt
// = 0.1 its energy balance closes within 1%; forced to 1.5× the limit (allow_unstable_step) the
// lagged damping term diverges and the run is stopped.
TEST(TaylorPlate, RadiationDampingLimitsTheStep) {
  const double side = 2.0, h = 1e-3;
  const ParticleModel model = makePlateModel(5, 5, side, side, h, elasticSteel());
  Scene sc;
  sc.path = "thin";
  sc.solver.endTime = 1e-3;
  sc.solver.rotationalInertiaScaling = true;  // else the rotations set a 2e-7 s step
  LoadSpec l = shockSpec(true);
  l.params.numbers["charge_mass"] = 100.0;
  l.params.vectors["charge_position"] = {side / 2, side / 2, 30.0};
  sc.loads.push_back(l);
  RunOptions o;
  o.quiet = true;
  o.checkOnly = true;
  const double damped = runAnalysis(sc, model, o).stableTimeStep;
  sc.loads[0] = shockSpec(false);
  sc.loads[0].params.numbers["charge_mass"] = 100.0;
  sc.loads[0].params.vectors["charge_position"] = {side / 2, side / 2, 30.0};
  const double undamped = runAnalysis(sc, model, o).stableTimeStep;
  const double gamma = blast::kWaterDensity * blast::kWaterSoundSpeed / (7800.0 * h);
  std::printf("thin plate: stable step %.4g s without fsi, %.4g s with (2/gamma = %.4g s)\n",
              undamped, damped, 2.0 / gamma);
  EXPECT_LT(damped, 0.2 * undamped);
  EXPECT_LE(damped, 2.0 / gamma);
  sc.loads[0] = l;
  o.checkOnly = false;
  // Stable but coarse: γΔt = 1.8, the lagged damping term overshoots every step (amplification
  // 1 − γΔt = −0.8), so the energy balance is off by several percent: accuracy wants γΔt ≪ 1.
  const RunInfo coarse = runAnalysis(sc, model, o);
  EXPECT_EQ(coarse.status, "complete");
  // γΔt = 0.1: the balance closes within 1%.
  sc.solver.safetyFactor = 0.1 / (gamma * damped);
  const RunInfo fine = runAnalysis(sc, model, o);
  std::printf("energy imbalance: %.3g at gamma dt = %.3g, %.3g at gamma dt = %.3g\n",
              coarse.energyImbalance, gamma * coarse.timeStep, fine.energyImbalance,
              gamma * fine.timeStep);
  EXPECT_EQ(fine.status, "complete");
  EXPECT_LT(fine.energyImbalance, 1e-2);
  sc.solver.safetyFactor = 0.9;
  sc.solver.timeStep = 1.5 * damped;
  sc.solver.allowUnstableStep = true;
  const std::string e = errorOf([&] { runAnalysis(sc, model, o); });
  EXPECT_NE(e.find("run stopped"), std::string::npos) << e;
}

// The whole solver (elastic free plate, no constraints, runAnalysis) with fsi: true: the
// centre gauge's peak velocity against Taylor within 1% (Δt ≈ θ/40 from the stable step);
// the energy balance, with the radiated energy inside the external work, closes within 0.5%;
// the stable step reported is the damped one. Without fsi the plate keeps accelerating to
// about p0 θ / m (what neglecting the water costs).
TEST(TaylorPlate, SolverRunMatchesTaylor) {
  const ParticleModel model = makePlateModel(5, 5, kSide, kSide, kThick, elasticSteel());
  const Taylor ref = taylorForPlate();
  auto run = [&](bool fsi, RunInfo& info) {
    Scene sc;
    sc.path = "taylor";
    sc.solver.endTime = 6.0 * ref.theta;
    sc.output.historyInterval = 1e-7;  // every step (Δt is a few µs)
    sc.output.gauges.push_back({"centre", {kSide / 2, kSide / 2, 0.0}});
    sc.loads.push_back(shockSpec(fsi));
    const std::string path = tempPath(fsi ? "taylor_fsi.h5" : "taylor_nofsi.h5");
    RunOptions o;
    o.resultsPath = path;
    o.quiet = true;
    info = runAnalysis(sc, model, o);
    ResultsReader r(path);
    return r.history();
  };
  RunInfo on, off;
  const History h = run(true, on);
  const History h0 = run(false, off);
  double vPeak = 0.0, vEnd0 = 0.0;
  for (std::size_t k = 0; k < h.time.size(); ++k)
    vPeak = std::max(vPeak, -h.gaugeVelocity[0][3 * k + 2]);
  vEnd0 = -h0.gaugeVelocity[0].back();
  double imbalance = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < h.time.size(); ++k) {
    imbalance = std::max(imbalance,
                         std::fabs(h.kineticEnergy[k] + h.internalEnergy[k] - h.externalWork[k]));
    scale = std::max(scale, h.kineticEnergy[k]);
  }
  std::printf(
      "solver: dt %.4g s (stable %.4g s, no-fsi stable %.4g s), v_max %.6g m/s (Taylor "
      "%.6g, %+.3f%%), energy imbalance %.2e of max KE; without fsi v(6 theta) %.4g m/s "
      "(p0 theta/m (1 - e^-6) = %.4g)\n",
      on.timeStep, on.stableTimeStep, off.stableTimeStep, vPeak, ref.vMax(),
      100.0 * (vPeak / ref.vMax() - 1.0), imbalance / scale, vEnd0,
      ref.p0 * ref.theta / ref.m * (1.0 - std::exp(-6.0)));
  EXPECT_NEAR(vPeak / ref.vMax(), 1.0, 1e-2);
  EXPECT_LT(imbalance, 5e-3 * scale);
  EXPECT_LT(on.stableTimeStep, off.stableTimeStep);
  EXPECT_NEAR(vEnd0 / (ref.p0 * ref.theta / ref.m * (1.0 - std::exp(-6.0))), 1.0, 2e-2);
}

}  // namespace
}  // namespace shiprk
