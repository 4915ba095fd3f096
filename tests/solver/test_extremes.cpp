// Stability at the extremes: every extreme either runs with a bounded energy error
// or stops with a clear message, and a results file never holds a NaN. Each test states the
// bound it asserts; the measured values are in docs/accuracy-vs-cost.md, "Stability at the
// extremes". Related tests kept where they are: the 5%-under / 5%-over step and the 1.5×
// blow-up (test_dynamics.cpp StableStepRefusal, BlowUpIsCaught), the checkerboard hourglass
// mode (test_hourglass.cpp), the warning for a stiffener with 3 particles across
// (tests/mesher/test_mesher.cpp StiffenedPanel.TeeProfilesCrossingAndWarningForThinWeb).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "integrator.hpp"
#include "j2.hpp"
#include "shiprk/error.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"

namespace shiprk {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Seed Table 1 normal steel: κ0 235 MPa, Ep 250 MPa, Cowper–Symonds C 40.4 /s, p 5.
Material normalSteel() { return *builtinMaterial("normal_steel"); }

/// A results path in the test temporary directory, unique to this process (two builds may run
/// the suite at the same time).
std::string tempPath(const std::string& name) {
  const std::filesystem::path p(name);
  return (std::filesystem::path(::testing::TempDir()) /
          (p.stem().string() + "_" + std::to_string(::getpid()) + p.extension().string()))
      .string();
}

RunOptions quiet(const std::string& path = "") {
  RunOptions o;
  o.resultsPath = path;
  o.threads = 1;
  o.quiet = true;
  return o;
}

StableStep checkStep(Scene sc, const ParticleModel& m) {
  RunOptions o = quiet();
  o.checkOnly = true;
  if (!(sc.solver.endTime > 0.0)) sc.solver.endTime = 1.0;
  sc.solver.timeStep.reset();
  const RunInfo r = runAnalysis(sc, m, o);
  StableStep st;
  st.critical = r.stableTimeStep;
  return st;
}

/// The same estimate with its parts (ω of each block, inertia scale, Δ/c), from the pieces
/// runAnalysis uses.
StableStep stepParts(const Scene& sc, const ParticleModel& m) {
  ShellModel shell(sc, m);
  return estimateStableStep(*shell.forces, shell.mass, m, shell.points,
                            {.scaleRotationalInertia = sc.solver.rotationalInertiaScaling,
                             .rotationalMargin = sc.solver.rotationalInertiaMargin});
}

Scene supportedPlate(const std::string& support = "simply_supported") {
  Scene sc;
  sc.path = "extreme-scene";
  BoundarySpec b;
  b.type = support;
  b.region.set = "edges";
  sc.boundaries.push_back(b);
  return sc;
}

/// Initial normal velocity on the central patch [0.25, 0.75]² of a plate of side L.
void centralPatchVelocity(Scene& sc, double L, double speed) {
  InitialCondition ic;
  ic.region.box = std::array<double, 6>{0.25 * L, 0.25 * L, -1, 0.75 * L, 0.75 * L, 1};
  ic.normalSpeed = speed;
  sc.initial.push_back(ic);
}

/// What a results file holds, checked value by value.
struct Scan {
  bool exists = false;
  bool finite = true;  ///< every frame field and history value is finite
  std::size_t frames = 0;
  double energyError = 0;                ///< max over samples |KE + IE − KE0 − W| / scale
  double firstHalf = 0, secondHalf = 0;  ///< the same over the first / second half
  double scale = 0;                      ///< max over samples of KE, IE, |W|, KE0 [J]
  double maxMises = 0;                   ///< over frames and stress points [Pa]
  double maxPlastic = 0;                 ///< max equivalent plastic strain
  double maxDisplacement = 0;            ///< max |u| component [m]
};

bool allFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

Scan scanResults(const std::string& path) {
  Scan s;
  s.exists = std::filesystem::exists(path);
  if (!s.exists) return s;
  ResultsReader r(path);
  s.frames = r.numFrames();
  for (std::size_t i = 0; i < s.frames; ++i) {
    const Frame f = r.frame(i);
    for (const auto* v :
         {&f.displacement, &f.velocity, &f.fiber, &f.plasticStrainMid, &f.plasticStrainMax,
          &f.misesMid, &f.misesMax, &f.thicknessStrain, &f.particlePlasticStrainMax})
      s.finite = s.finite && allFinite(*v);
    for (double x : f.misesMax) s.maxMises = std::max(s.maxMises, x);
    for (double x : f.plasticStrainMax) s.maxPlastic = std::max(s.maxPlastic, x);
    for (double x : f.displacement) s.maxDisplacement = std::max(s.maxDisplacement, std::fabs(x));
  }
  const History& h = r.history();
  for (const auto* v :
       {&h.time, &h.kineticEnergy, &h.internalEnergy, &h.plasticDissipation, &h.externalWork,
        &h.timeStep, &h.hourglassEnergy, &h.rotationalKineticEnergy})
    s.finite = s.finite && allFinite(*v);
  for (const auto& g : h.gaugeDisplacement) s.finite = s.finite && allFinite(g);
  if (h.time.empty()) return s;
  const double ke0 = h.kineticEnergy.front();
  s.scale = ke0;
  for (std::size_t k = 0; k < h.time.size(); ++k)
    s.scale =
        std::max({s.scale, h.kineticEnergy[k], h.internalEnergy[k], std::fabs(h.externalWork[k])});
  const double tMid = 0.5 * h.time.back();
  for (std::size_t k = 0; k < h.time.size(); ++k) {
    const double err =
        std::fabs(h.kineticEnergy[k] + h.internalEnergy[k] - ke0 - h.externalWork[k]) / s.scale;
    s.energyError = std::max(s.energyError, err);
    double& half = h.time[k] <= tMid ? s.firstHalf : s.secondHalf;
    half = std::max(half, err);
  }
  return s;
}

/// Runs sc at `safety` × the estimated stable step for `steps` steps and scans the results.
Scan runSteps(Scene sc, const ParticleModel& m, long steps, const std::string& name,
              double safety = 0.9, RunInfo* infoOut = nullptr) {
  const double dt = safety * checkStep(sc, m).critical;
  sc.solver.timeStep = dt;
  sc.solver.endTime = static_cast<double>(steps) * dt;
  if (!(sc.output.historyInterval > 0.0))
    sc.output.historyInterval = std::max(1L, steps / 200) * dt;
  if (!(sc.output.interval > 0.0)) sc.output.interval = sc.solver.endTime / 10.0;
  const std::string path = tempPath(name + ".h5");
  std::filesystem::remove(path);
  const RunInfo info = runAnalysis(sc, m, quiet(path));
  std::printf("  %s: %ld steps of %.3e s in %.2f s\n", name.c_str(), info.steps, info.timeStep,
              info.wallSeconds);
  EXPECT_EQ(info.status, "complete");
  EXPECT_EQ(info.steps, steps);
  if (infoOut) *infoOut = info;
  return scanResults(path);
}

// --- very thin and thick plates ----------------------------------------------------------------

/// Free vibration at 0.9 and at 0.45 of the estimated step (the same time span): the energy
/// error of central difference measured this way (KE of the mean of two half-step velocities,
/// IE by the trapezoidal rule) is O((ω Δt)²) for each excited mode and oscillates; it must not
/// grow (second half of the run within 1.5× the first) and must fall at least 3× (4× expected)
/// when the step is halved — bounded, second-order, no drift.
struct StepHalving {
  Scan full, half;
};
StepHalving freeVibrationAtTwoSteps(const Scene& sc, const ParticleModel& m, long steps,
                                    const std::string& name) {
  StepHalving r;
  r.full = runSteps(sc, m, steps, name + "_09", 0.9);
  r.half = runSteps(sc, m, 2 * steps, name + "_045", 0.45);
  std::printf(
      "%s: energy error %.3e at 0.9 (first half %.3e, second %.3e), %.3e at 0.45: "
      "ratio %.2f; max |u| %.3e m\n",
      name.c_str(), r.full.energyError, r.full.firstHalf, r.full.secondHalf, r.half.energyError,
      r.full.energyError / r.half.energyError, r.full.maxDisplacement);
  EXPECT_TRUE(r.full.finite && r.half.finite);
  EXPECT_GT(r.full.maxDisplacement, 0.0);
  EXPECT_LT(r.full.secondHalf, 1.5 * r.full.firstHalf);
  EXPECT_GT(r.full.energyError / r.half.energyError, 3.0);
  return r;
}

// h/L = 1e-4 (1 m plate, 0.1 mm thick, 9×9, simply supported). Stable step: without rotational
// inertia scaling the rotational (transverse shear) block sets it, ω_rot ≈ sqrt(12 k_s G/ρ)/h,
// so the step is proportional to h: from h = 1 mm to 0.1 mm it must shrink 10× (asserted
// within 15%). With scaling the step follows the translational block: independent of h (within
// 5%) and within a factor 2 of Δ/c. Free vibration (central patch at 1 mm/s) with scaling,
// 10 000 steps at 0.9 of the step: energy error below 10% of KE0 — the scaled rotational
// inertia puts the fiber modes, which the patch excites, at ω_max, where the O((ωΔt)²) error
// of the energy measure is largest — and the step-halving checks of freeVibrationAtTwoSteps.
TEST(Extremes, VeryThinPlateStableStepAndEnergy) {
  const double L = 1.0;
  const Material mat = elasticSteel();
  const ParticleModel thin = makePlateModel(9, 9, L, L, 1e-4 * L, mat);
  const ParticleModel thick10 = makePlateModel(9, 9, L, L, 1e-3 * L, mat);
  Scene sc = supportedPlate();
  const StableStep a = stepParts(sc, thin), b = stepParts(sc, thick10);
  std::printf(
      "h/L=1e-4 unscaled: dt %.4e s (w_T %.4e, w_R %.4e); h/L=1e-3: dt %.4e s; ratio %.3f\n",
      a.critical, a.omegaTranslational, a.omegaRotational, b.critical, b.critical / a.critical);
  EXPECT_NEAR(b.critical / a.critical, 10.0, 1.5);
  EXPECT_GT(a.omegaRotational, 100.0 * a.omegaTranslational);
  const double ksG = mat.shearCorrection * mat.youngsModulus / (2 * (1 + mat.poissonRatio));
  const double omegaShear = std::sqrt(12.0 * ksG / mat.density) / (1e-4 * L);
  std::printf("  w_R / (sqrt(12 k G / rho)/h) = %.3f\n", a.omegaRotational / omegaShear);
  EXPECT_NEAR(a.omegaRotational / omegaShear, 1.0, 0.2);

  sc.solver.rotationalInertiaScaling = true;
  const StableStep as = stepParts(sc, thin), bs = stepParts(sc, thick10);
  std::printf("scaled: h/L=1e-4 dt %.4e s (inertia x %.3e), h/L=1e-3 dt %.4e s; Delta/c %.4e s\n",
              as.critical, as.inertiaScale, bs.critical, as.elementBound);
  EXPECT_NEAR(as.critical / bs.critical, 1.0, 0.05);
  EXPECT_GT(as.critical, 0.5 * as.elementBound);
  EXPECT_LT(as.critical, 2.0 * as.elementBound);
  EXPECT_GT(as.critical / a.critical, 100.0);

  centralPatchVelocity(sc, L, 1e-3);
  const StepHalving r = freeVibrationAtTwoSteps(sc, thin, 10000, "extreme_thin");
  EXPECT_LT(r.full.energyError, 0.10);

  // A margin puts the rotational modes at 1/margin of the translational ω_max: the inertia
  // scale grows by margin², the step does not fall (it rises a little: at margin 1 the fiber
  // modes coupled with the translational ones lifted the full ω_max; measured +4.5%), and the
  // fiber modes' error term (ωΔt)² falls: the energy error of the same free vibration drops
  // (measured 0.047 against 0.094; the margin-1 run has drifted towards the 0.10 bound above
  // with the hourglass changes).
  sc.solver.rotationalInertiaMargin = 2.0;
  const StableStep am = stepParts(sc, thin);
  std::printf("margin 2: inertia x %.4e (x %.4f of margin 1), dt %.4e s\n", am.inertiaScale,
              am.inertiaScale / as.inertiaScale, am.critical);
  EXPECT_NEAR(am.inertiaScale / as.inertiaScale, 4.0, 4.0 * 1e-9);
  EXPECT_GE(am.critical, as.critical);
  EXPECT_LT(am.critical, 1.1 * as.critical);
  // A forced step below the one the translational modes need (solver.time_step) scales the
  // inertia only as far as that step needs: the reference frequency 2 × ω_t (half the step)
  // gives a quarter of the scale, and the fibers stay at 1/margin of it; a reference below ω_t
  // changes nothing.
  {
    ShellModel shell(sc, thin);
    const StableStep half = estimateStableStep(*shell.forces, shell.mass, thin, shell.points,
                                               {.scaleRotationalInertia = true,
                                                .rotationalMargin = 2.0,
                                                .referenceOmega = 2.0 * am.omegaTranslational});
    std::printf("forced half step: inertia x %.4e (x %.4f of the own step's), dt %.4e s\n",
                half.inertiaScale, half.inertiaScale / am.inertiaScale, half.critical);
    EXPECT_NEAR(half.inertiaScale / am.inertiaScale, 0.25, 1e-9);
    // The estimate only finds the factor: the mass is scaled by the caller.
    EXPECT_EQ(shell.mass.inertiaScale, 1.0);
    EXPECT_GT(half.critical, 0.5 * am.critical);  // still stable at half the own step
    const StableStep below = estimateStableStep(*shell.forces, shell.mass, thin, shell.points,
                                                {.scaleRotationalInertia = true,
                                                 .rotationalMargin = 2.0,
                                                 .referenceOmega = 0.5 * am.omegaTranslational});
    EXPECT_NEAR(below.inertiaScale / am.inertiaScale, 1.0, 1e-9);
  }
  const auto rm = runSteps(sc, thin, 10000, "extreme_thin_margin_09", 0.9);
  std::printf("margin 2: energy error %.3e (margin 1: %.3e)\n", rm.energyError, r.full.energyError);
  EXPECT_TRUE(rm.finite);
  EXPECT_LT(rm.energyError, 0.8 * r.full.energyError);
}

// h/L = 0.3 (1 m plate, 0.3 m thick, 9×9), simply supported, free vibration from a central
// patch velocity, 5000 steps at 0.9 of the estimated step: energy error below 10% of KE0 (the
// thick plate's thickness-shear modes, near ω_max, are excited), plus the step-halving checks.
TEST(Extremes, ThickPlateEnergy) {
  const double L = 1.0;
  const ParticleModel model = makePlateModel(9, 9, L, L, 0.3 * L, elasticSteel());
  Scene sc = supportedPlate();
  centralPatchVelocity(sc, L, 1.0);
  const StableStep st = stepParts(sc, model);
  std::printf("h/L=0.3: dt %.4e s (w_T %.4e, w_R %.4e rad/s), Delta/c %.4e s\n", st.critical,
              st.omegaTranslational, st.omegaRotational, st.elementBound);
  const StepHalving r = freeVibrationAtTwoSteps(sc, model, 5000, "extreme_thick");
  EXPECT_LT(r.full.energyError, 0.10);
}

// --- rigid rotations of several turns ---------------------------------------------------------

// A free plate spinning about its normal through its centre, three full turns, through
// runAnalysis (one initial-velocity region per particle: v = ω × (X − c)). The only stress is
// the physical centrifugal one, of order ρω²R² (R the half diagonal): asserted below 2 ρω²R²,
// which here is ~1e-5·E, where a formulation that is not objective would give a strain of
// order one after 6π of rotation. KE + IE stays at KE0 to 1%.
TEST(Extremes, SpinThreeTurnsAboutNormal) {
  const double L = 1.0, h = 0.02;
  const ParticleModel model = makePlateModel(7, 7, L, L, h, elasticSteel(), 0.2, 11);
  Scene sc;
  sc.path = "extreme-spin";
  sc.solver.rotationalInertiaScaling = true;
  const double dt = 0.9 * checkStep(sc, model).critical;
  const long steps = 30000;
  const double turns = 3.0;
  const double omega = turns * 2.0 * kPi / (static_cast<double>(steps) * dt);
  // Centre of mass of the lumped masses (the jittered cloud is not symmetric).
  ShellModel shell(sc, model);
  double cx = 0, cy = 0;
  for (std::size_t i = 0; i < model.numParticles(); ++i) {
    cx += shell.mass.mass[i] * model.x[i];
    cy += shell.mass.mass[i] * model.y[i];
  }
  cx /= shell.mass.totalMass;
  cy /= shell.mass.totalMass;
  for (std::size_t i = 0; i < model.numParticles(); ++i) {
    InitialCondition ic;
    const double e = 1e-9;
    ic.region.box = std::array<double, 6>{model.x[i] - e, model.y[i] - e, -e,
                                          model.x[i] + e, model.y[i] + e, e};
    ic.velocity = {-omega * (model.y[i] - cy), omega * (model.x[i] - cx), 0.0};
    sc.initial.push_back(ic);
  }
  sc.output.gauges.push_back({"corner", {L, L, 0.0}});
  RunInfo info;
  const Scan s = runSteps(sc, model, steps, "extreme_spin", 0.9, &info);
  const double R = std::sqrt(0.5) * L;
  const double centrifugal = elasticSteel().density * omega * omega * R * R;
  std::printf(
      "spin %.1f turns, omega %.3f rad/s, dt %.3e s: max Mises %.4e Pa = %.3f rho w^2 R^2 "
      "(%.2e E); energy error %.3e\n",
      turns, omega, info.timeStep, s.maxMises, s.maxMises / centrifugal, s.maxMises / 210e9,
      s.energyError);
  EXPECT_TRUE(s.finite);
  EXPECT_LT(s.maxMises, 2.0 * centrifugal);
  EXPECT_LT(s.energyError, 1e-2);
}

// A free plate tumbling about a skew in-plane axis through its centre of mass (a principal
// axis of a square plate: the rigid rotation is a steady motion), three full turns, driven by
// the explicit loop's own pieces because the scene has no initial angular velocity: particle
// velocities ω × (X − c) and ω on every particle. The fibers turn with the body; stresses stay
// below 2 ρω²R² and KE + IE stays at KE0 to 1%.
TEST(Extremes, TumbleThreeTurnsAboutInPlaneAxis) {
  const double L = 1.0, h = 0.02;
  const ParticleModel model = makePlateModel(7, 7, L, L, h, elasticSteel());
  Scene sc;
  sc.path = "extreme-tumble";
  ShellModel shell(sc, model);
  const StableStep st = estimateStableStep(*shell.forces, shell.mass, model, shell.points,
                                           {.scaleRotationalInertia = true});
  scaleRotationalInertia(shell.mass, st.inertiaScale);
  const double dt = 0.9 * st.critical;
  const long steps = 30000;
  const double turns = 3.0;
  const double wmag = turns * 2.0 * kPi / (static_cast<double>(steps) * dt);
  const double axis[3] = {1.0 / std::sqrt(5.0), 2.0 / std::sqrt(5.0), 0.0};
  const double w[3] = {wmag * axis[0], wmag * axis[1], wmag * axis[2]};
  const double c[3] = {0.5 * L, 0.5 * L, 0.0};
  const std::size_t n = model.numParticles();
  ShellState state;
  state.initialise(model, shell.points.size(), 3);
  for (std::size_t i = 0; i < n; ++i) {
    const double r[3] = {model.x[i] - c[0], model.y[i] - c[1], model.z[i] - c[2]};
    state.v[3 * i] = w[1] * r[2] - w[2] * r[1];
    state.v[3 * i + 1] = w[2] * r[0] - w[0] * r[2];
    state.v[3 * i + 2] = w[0] * r[1] - w[1] * r[0];
    for (int d = 0; d < 3; ++d) state.omega[3 * i + d] = w[d];
  }
  std::vector<double> fint(3 * n, 0.0), mint(3 * n, 0.0), zero(3 * n, 0.0), acc, alpha;
  std::vector<double> vOld(3 * n), wOld(3 * n);
  const double ke0 = kineticEnergy(shell.mass, state.v, state.omega, state.v, state.omega);
  double ie = 0.0, worst = 0.0, maxStress = 0.0;
  for (long s = 0; s < steps; ++s) {
    vOld = state.v;
    wOld = state.omega;
    accelerations(shell.mass, zero, zero, fint, mint, acc, alpha);
    advanceVelocities(state, s == 0 ? 0.5 * dt : dt, acc, alpha);
    const double ke = kineticEnergy(shell.mass, vOld, wOld, state.v, state.omega);
    if (s > 0) worst = std::max(worst, std::fabs(ke + ie - ke0) / ke0);
    advanceConfiguration(state, dt, shell.forces->membershipParticle());
    ie += shell.forces->update(state, dt, fint, mint).internalWork;
    if (s % 100 == 0 || s == steps - 1)
      for (const auto& ms : state.material) maxStress = std::max(maxStress, misesStress(ms.stress));
  }
  // The body really turned three times: the fibers are back near +z (a fixed fraction of a
  // turn off would show as a large deviation), having swept the whole circle.
  double fiberDev = 0.0;
  for (std::size_t k = 0; k < n; ++k)
    fiberDev = std::max(fiberDev, std::fabs(state.fiber[3 * k + 2] - 1.0));
  const double R = std::sqrt(0.5) * L;
  const double centrifugal = elasticSteel().density * wmag * wmag * R * R;
  std::printf(
      "tumble %.1f turns, omega %.3f rad/s, dt %.3e s: max Mises %.4e Pa = %.3f rho w^2 "
      "R^2 (%.2e E); energy error %.3e; fiber z deviation %.3e\n",
      turns, wmag, dt, maxStress, maxStress / centrifugal, maxStress / 210e9, worst, fiberDev);
  ASSERT_TRUE(std::isfinite(worst));
  EXPECT_LT(maxStress, 2.0 * centrifugal);
  EXPECT_LT(worst, 1e-2);
  EXPECT_LT(fiberDev, 1e-3);
}

// --- strain rates up to 1e5 /s ----------------------------------------------------------------

// The return map alone: 2% of strain along ε = (ε11, ε22) ∝ (1, −½) (the flow ratio of
// uniaxial stress) at rates 1e1, 1e3, 1e5 /s with normal steel (C = 40.4 /s, p = 5) and steps
// of 1e-8 … 1e-6 s (at most 2e5 steps): every increment converges, |f|/κ² < 1e-10 after each
// plastic one, and the final Mises stress equals the dynamic yield stress κ(r, ṙ) to 1e-9.
TEST(Extremes, ReturnMapConvergesUpToStrainRate1e5) {
  const Material mat = normalSteel();
  for (double rate : {1e1, 1e3, 1e5})
    for (double dt : {1e-8, 1e-7, 1e-6}) {
      // 2% of strain along ε = (1, −½) (the plastic-flow ratio of uniaxial stress).
      const long steps = static_cast<long>(std::ceil(0.02 / (rate * dt)));
      if (steps > 200000) continue;
      MaterialState st;
      double worst = 0.0;
      long plasticSteps = 0;
      for (long k = 0; k < steps; ++k) {
        const double de = rate * dt;
        const double inc[5] = {de, -0.5 * de, 0, 0, 0};
        ReturnMapInfo ri;
        ASSERT_NO_THROW(ri = returnMap(mat, inc, dt, st)) << "rate " << rate << " dt " << dt;
        if (!ri.plastic) continue;
        ++plasticSteps;
        const double k2 = std::pow(flowStress(mat, st.plasticStrain, st.plasticStrainRate), 2);
        worst = std::max(worst, std::fabs(yieldFunction(mat, st)) / k2);
      }
      const double dyn = flowStress(mat, st.plasticStrain, st.plasticStrainRate);
      std::printf(
          "rate %.0e /s, dt %.0e s, %ld steps: r %.4f, r_dot %.4e /s, Mises %.4e Pa = "
          "%.4f x static, max |f|/k^2 %.2e\n",
          rate, dt, steps, st.plasticStrain, st.plasticStrainRate, misesStress(st.stress),
          misesStress(st.stress) / flowStress(mat, st.plasticStrain, 0.0), worst);
      EXPECT_GT(plasticSteps, 0) << "rate " << rate << " dt " << dt;
      EXPECT_LT(worst, 1e-10) << "rate " << rate << " dt " << dt;
      EXPECT_NEAR(misesStress(st.stress) / dyn, 1.0, 1e-9) << "rate " << rate << " dt " << dt;
    }
}

// A strip stretched at ε̇ = 1e5 /s: 20 mm × 4 mm × 1 mm, normal steel, both ends driven at
// ±ε̇L/2 and the interior started on the matching linear velocity field (a homogeneous stretch
// from t = 0, no wave from the ends), to 20% strain. It must run (every return map converged),
// and the Mises stress must stay within the dynamic yield stress: below (1 + (ṙ/C)^{1/p})(κ0 +
// Ep r) at ṙ = 1.1 ε̇ — the local plastic rate exceeds the nominal one by up to ~6% (measured
// from frame to frame: in the first plastic step, which also takes up the elastic strain, and
// near the driven ends, whose lateral contraction is held) — and, once plastic, above the
// rate-hardened value at half that rate (the true rate falls to ε̇/1.2 as the strip lengthens).
// No NaN; energy balance within 2% of the work put in.
TEST(Extremes, StripStretchedAtStrainRate1e5) {
  const double L = 0.02, b = 0.004, h = 0.001, rate = 1e5;
  const Material mat = normalSteel();
  const ParticleModel model = makePlateModel(21, 5, L, b, h, mat);
  Scene sc;
  sc.path = "extreme-rate";
  sc.solver.rotationalInertiaScaling = true;
  const double vEnd = 0.5 * rate * L;
  for (int side = 0; side < 2; ++side) {
    BoundarySpec bc;
    bc.type = "prescribed_velocity";
    bc.region.set = side == 0 ? "edge_x0" : "edge_x1";
    bc.velocity = {side == 0 ? -vEnd : vEnd, 0.0, 0.0};
    sc.boundaries.push_back(bc);
  }
  for (std::size_t i = 0; i < model.numParticles(); ++i) {
    InitialCondition ic;
    const double e = 1e-9;
    ic.region.box = std::array<double, 6>{model.x[i] - e, model.y[i] - e, -e,
                                          model.x[i] + e, model.y[i] + e, e};
    ic.velocity = {rate * (model.x[i] - 0.5 * L), 0.0, 0.0};
    sc.initial.push_back(ic);
  }
  const double endTime = 0.2 / rate;
  const double dt0 = 0.9 * checkStep(sc, model).critical;
  const long steps = std::max(20L, static_cast<long>(std::ceil(endTime / dt0)));
  sc.solver.timeStep = endTime / static_cast<double>(steps);
  sc.solver.endTime = endTime;
  sc.output.interval = endTime / 10.0;
  sc.output.historyInterval = endTime / static_cast<double>(steps);
  const std::string path = tempPath("extreme_rate.h5");
  std::filesystem::remove(path);
  const RunInfo info = runAnalysis(sc, model, quiet(path));
  EXPECT_EQ(info.status, "complete");
  const Scan s = scanResults(path);
  ASSERT_TRUE(s.exists);
  EXPECT_TRUE(s.finite);
  ResultsReader r(path);
  double worstOver = 0.0, worstUnder = 1e300;
  for (std::size_t i = 1; i < r.numFrames(); ++i) {
    const Frame f = r.frame(i);
    for (std::size_t p = 0; p < f.misesMax.size(); ++p) {
      const double upper = flowStress(mat, f.plasticStrainMax[p], 1.1 * rate);
      worstOver = std::max(worstOver, f.misesMax[p] / upper);
      if (f.plasticStrainMid[p] > 0.01)
        worstUnder = std::min(worstUnder,
                              f.misesMid[p] / flowStress(mat, f.plasticStrainMid[p], 0.5 * rate));
    }
  }
  std::printf(
      "strip at 1e5/s, %ld steps of %.3e s: max plastic strain %.4f, max Mises %.4e Pa; "
      "max Mises / dynamic yield(1.1e5) %.4f, min Mises / dynamic yield(5e4) %.4f; "
      "energy error %.3e\n",
      info.steps, info.timeStep, s.maxPlastic, s.maxMises, worstOver, worstUnder, s.energyError);
  EXPECT_GT(s.maxPlastic, 0.1);
  EXPECT_LT(worstOver, 1.0);
  EXPECT_GT(worstUnder, 1.0);
  EXPECT_LT(s.energyError, 2e-2);
}

// --- pressure far beyond collapse ------------------------------------------------------------

// A simply supported 1 m × 1 m × 10 mm normal-steel plate under a step pressure of 1000× its
// yield-line collapse pressure p_c = 24 M_p/a² (M_p = κ0 h²/4; p_c = 141 kPa, applied 141 MPa)
// for 1 ms. Either it runs to the end with |KE + IE − W| under 5% of the work and a results
// file without NaN, or it stops with a "run stopped" message that names what the deformed
// state shows (measured: it stops at 0.68 ms, step 382, centre deflection ~0.4 m, with an
// edge cell inverted) and leaves no results file.
TEST(Extremes, PressureThousandTimesCollapse) {
  const double a = 1.0, h = 0.01;
  const Material mat = normalSteel();
  const ParticleModel model = makePlateModel(9, 9, a, a, h, mat);
  Scene sc = supportedPlate();
  const double mp = mat.yieldStress * h * h / 4.0, pc = 24.0 * mp / (a * a);
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = 1000.0 * pc;
  sc.loads.push_back(p);
  sc.output.gauges.push_back({"centre", {0.5 * a, 0.5 * a, 0.0}});
  const double dt = 0.9 * checkStep(sc, model).critical;
  sc.solver.timeStep = dt;
  sc.solver.endTime = 1e-3;
  sc.output.interval = 1e-4;
  const std::string path = tempPath("extreme_pressure.h5");
  std::filesystem::remove(path);
  try {
    const RunInfo info = runAnalysis(sc, model, quiet(path));
    const Scan s = scanResults(path);
    std::printf(
        "1000 x p_c = %.4g Pa: ran %ld steps, max |u| %.4f m, max plastic strain %.3f, "
        "energy error %.3e\n",
        1000.0 * pc, info.steps, s.maxDisplacement, s.maxPlastic, s.energyError);
    EXPECT_TRUE(s.finite);
    EXPECT_LT(s.energyError, 5e-2);
    EXPECT_GT(s.maxPlastic, 0.0);
  } catch (const Error& e) {
    const std::string m = e.what();
    std::printf("1000 x p_c: stopped: %s\n", m.c_str());
    EXPECT_NE(m.find("run stopped"), std::string::npos) << m;
    // The report says what in the deformed state went wrong (an inverted or collapsed cell, an
    // absurd plastic strain), not only the generic list of causes.
    EXPECT_NE(m.find("the deformed state shows"), std::string::npos) << m;
    EXPECT_FALSE(std::filesystem::exists(path));
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

/// Smallest signed area ratio over the cells of a frame: the area of each cell's deformed
/// corner polygon (reference positions + physical displacements) along the mean of its
/// corners' current fibers, over its reference area (≤ 0: the cell folded over itself; a cell
/// that only turns keeps its ratio). The check analysis.cpp makes when it stops a run.
double minCellAreaRatio(const ParticleModel& m, const Frame& f) {
  double worst = 1e300;
  for (std::size_t c = 0; c < m.numCells(); ++c) {
    const int b = m.cellOffset[c], e = m.cellOffset[c + 1];
    double a[3] = {0, 0, 0}, a0[3] = {0, 0, 0}, y[3] = {0, 0, 0};
    for (int k = b; k < e; ++k) {
      const int i = m.cellNodes[k], j = m.cellNodes[k + 1 < e ? k + 1 : b];
      const double p[3] = {m.x[i] + f.displacement[3 * i], m.y[i] + f.displacement[3 * i + 1],
                           m.z[i] + f.displacement[3 * i + 2]};
      const double q[3] = {m.x[j] + f.displacement[3 * j], m.y[j] + f.displacement[3 * j + 1],
                           m.z[j] + f.displacement[3 * j + 2]};
      a[0] += p[1] * q[2] - p[2] * q[1];
      a[1] += p[2] * q[0] - p[0] * q[2];
      a[2] += p[0] * q[1] - p[1] * q[0];
      a0[0] += m.y[i] * m.z[j] - m.z[i] * m.y[j];
      a0[1] += m.z[i] * m.x[j] - m.x[i] * m.z[j];
      a0[2] += m.x[i] * m.y[j] - m.y[i] * m.x[j];
      const int mk = m.membership(static_cast<std::size_t>(i), m.cellComponent[c]);
      for (int d = 0; d < 3; ++d) y[d] += f.fiber[3 * mk + d];
    }
    const double ref = std::sqrt(a0[0] * a0[0] + a0[1] * a0[1] + a0[2] * a0[2]);
    const double yn = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
    worst = std::min(worst, (a[0] * y[0] + a[1] * y[1] + a[2] * y[2]) / (ref * yn));
  }
  return worst;
}

// Ten times the collapse pressure on the simply supported (in-plane free) 9×9 plate, h = 20
// mm, rate-independent normal steel (κ0 235 MPa, Ep 250 MPa), step pressure 10 × 24 M_p/a² =
// 5.64 MPa for 10.8 ms (3000 steps): the plate goes into a large plastic membrane deflection
// (~0.35 m) with its edges drawn in and must run to the end — energy error under 1% of the
// work, no NaN, the largest plastic strain below 1 (no runaway localisation), no cell folded
// over in any frame. Measured with the committed solver (elastic hourglass stiffness): runs,
// energy error 1.8e-6, r_max 0.40, smallest cell area ratio 0.94. A hourglass control that
// leaves yielded cells nearly without stiffness lets a cell next to a corner fold and the run
// stop (observed at 5.6 ms with the current-tangent scaling of the hourglass stiffness, and at
// 7.1 ms with Q = 0).
TEST(Extremes, PressureTenTimesCollapseSimplySupported) {
  const double a = 1.0, h = 0.02;
  Material mat = normalSteel();
  mat.cowperSymondsC = 0.0;
  const ParticleModel model = makePlateModel(9, 9, a, a, h, mat);
  Scene sc = supportedPlate();
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = 10.0 * 24.0 * mat.yieldStress * h * h / 4.0;
  sc.loads.push_back(p);
  sc.output.gauges.push_back({"centre", {0.5 * a, 0.5 * a, 0.0}});
  const Scan s = runSteps(sc, model, 3000, "extreme_pressure10");
  double minArea = 1e300;
  {
    ResultsReader r(tempPath("extreme_pressure10.h5"));
    for (std::size_t i = 0; i < r.numFrames(); ++i)
      minArea = std::min(minArea, minCellAreaRatio(model, r.frame(i)));
  }
  std::printf(
      "10 x p_c simply supported: energy error %.3e, max |u| %.4f m, max plastic strain "
      "%.4f, smallest cell area ratio %.3f\n",
      s.energyError, s.maxDisplacement, s.maxPlastic, minArea);
  EXPECT_TRUE(s.finite);
  EXPECT_LT(s.energyError, 1e-2);
  EXPECT_GT(s.maxPlastic, 0.0);
  EXPECT_LT(s.maxPlastic, 1.0);
  EXPECT_GT(minArea, 0.0);
}

// --- nearly incompressible ---------------------------------------------------------------------

// ν = 0.49: free vibration of a simply supported plate (energy error under 1% of KE0 over 5000
// steps) and a clamped plastic plate (rate-independent normal steel) under a step pressure of
// 10 × 24 M_p/a² for 3000 steps, into a large plastic membrane deflection (under 1% of the work).
// (A simply supported 9×9 plate at 10 p_c, ν = 0.3 or 0.49 alike, folds at its corners after
// 5.6 ms and stops with the inverted-cell report: see PressureThousandTimesCollapse.)
TEST(Extremes, PoissonRatio049) {
  const double a = 1.0, h = 0.02;
  {
    const ParticleModel model = makePlateModel(9, 9, a, a, h, elasticSteel(0.49));
    Scene sc = supportedPlate();
    centralPatchVelocity(sc, a, 1.0);
    const Scan s = runSteps(sc, model, 5000, "extreme_nu_elastic");
    std::printf("nu = 0.49 elastic, 5000 steps: energy error %.3e\n", s.energyError);
    EXPECT_TRUE(s.finite);
    EXPECT_LT(s.energyError, 1e-2);
  }
  {
    Material mat = normalSteel();
    mat.poissonRatio = 0.49;
    mat.cowperSymondsC = 0.0;
    const ParticleModel model = makePlateModel(9, 9, a, a, h, mat);
    Scene sc = supportedPlate("clamped");
    LoadSpec p;
    p.type = "pressure";
    p.params.numbers["magnitude"] = 10.0 * 24.0 * mat.yieldStress * h * h / 4.0;
    sc.loads.push_back(p);
    const Scan s = runSteps(sc, model, 3000, "extreme_nu_plastic");
    std::printf(
        "nu = 0.49 plastic, 3000 steps: energy error %.3e, max plastic strain %.4f, "
        "max |u| %.4f m\n",
        s.energyError, s.maxPlastic, s.maxDisplacement);
    EXPECT_TRUE(s.finite);
    EXPECT_LT(s.energyError, 1e-2);
    EXPECT_GT(s.maxPlastic, 0.0);
  }
}

// --- irregular particle clouds -----------------------------------------------------------------

// 30% jitter: every interior particle of an 11×11 grid moved by up to 0.3 Δ in x and y
// (makePlateModel, uniform, seed 21). Free vibration at 0.9 of the estimated step, 5000 steps:
// stable, |KE + IE − KE0| under 1% of KE0.
TEST(Extremes, JitteredCloud30Percent) {
  const double a = 1.0, h = 0.02;
  const ParticleModel model = makePlateModel(11, 11, a, a, h, elasticSteel(), 0.3, 21);
  Scene sc = supportedPlate();
  centralPatchVelocity(sc, a, 1.0);
  const Scan s = runSteps(sc, model, 5000, "extreme_jitter");
  std::printf("30%% jitter, 5000 steps: energy error %.3e, max |u| %.3e m\n", s.energyError,
              s.maxDisplacement);
  EXPECT_TRUE(s.finite);
  EXPECT_LT(s.energyError, 1e-2);
  EXPECT_GT(s.maxDisplacement, 0.0);
}

/// A tensor-product plate with the given grid lines (particles at every (xs[i], ys[j]), quad
/// cells between them), otherwise as makePlateModel builds it (areas a quarter of each adjacent
/// cell, the same particle sets, nominal spacing the largest gap).
ParticleModel makeTensorPlate(const std::vector<double>& xs, const std::vector<double>& ys,
                              double thickness, const Material& material) {
  const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
  const double lx = xs.back() - xs.front(), ly = ys.back() - ys.front();
  ParticleModel m = makePlateModel(nx, ny, lx, ly, thickness, material);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.x[j * nx + i] = xs[i] - xs.front();
      m.y[j * nx + i] = ys[j] - ys.front();
    }
  m.area.assign(m.numParticles(), 0.0);
  for (std::size_t cell = 0; cell < m.numCells(); ++cell) {
    Vec3 centroid, normal;
    double a = 0.0;
    m.cellGeometry(cell, centroid, a, normal);
    for (int k = m.cellOffset[cell]; k < m.cellOffset[cell + 1]; ++k)
      m.area[m.cellNodes[k]] += 0.25 * a;
  }
  double gap = 0.0;
  for (int i = 1; i < nx; ++i) gap = std::max(gap, xs[i] - xs[i - 1]);
  for (int j = 1; j < ny; ++j) gap = std::max(gap, ys[j] - ys[j - 1]);
  m.nominalSpacing = gap;
  // The centre set: the particle nearest the middle.
  int centre = 0;
  double best = 1e300;
  for (std::size_t p = 0; p < m.numParticles(); ++p) {
    const double d = std::hypot(m.x[p] - 0.5 * lx, m.y[p] - 0.5 * ly);
    if (d < best) best = d, centre = static_cast<int>(p);
  }
  m.particleSets["centre"] = {centre};
  return m;
}

// Graded spacing with ratio 4 between neighbouring gaps: grid lines every 0.2 m on [0, 0.4]
// and [0.6, 1], every 0.05 m on [0.4, 0.6], in x and in y (a fine cross through a coarse
// plate: fine 0.05 × 0.05 cells in the middle, 0.2 × 0.05 cells in the arms, 0.2 × 0.2 in the
// corners). Free vibration from a central patch, 5000 steps at 0.9 of the estimated step:
// stable, |KE + IE − KE0| under 1% of KE0.
TEST(Extremes, GradedCloudRatio4) {
  std::vector<double> lines = {0.0, 0.2, 0.4};
  for (int k = 1; k <= 4; ++k) lines.push_back(0.4 + 0.05 * k);
  lines.insert(lines.end(), {0.8, 1.0});
  const ParticleModel model = makeTensorPlate(lines, lines, 0.02, elasticSteel());
  double ratio = 0.0;
  for (std::size_t i = 2; i < lines.size(); ++i) {
    const double g0 = lines[i - 1] - lines[i - 2], g1 = lines[i] - lines[i - 1];
    ratio = std::max({ratio, g0 / g1, g1 / g0});
  }
  ASSERT_NEAR(ratio, 4.0, 1e-9);
  Scene sc = supportedPlate();
  centralPatchVelocity(sc, 1.0, 1.0);
  const Scan s = runSteps(sc, model, 5000, "extreme_graded");
  std::printf("graded ratio 4, 5000 steps: energy error %.3e, max |u| %.3e m\n", s.energyError,
              s.maxDisplacement);
  EXPECT_TRUE(s.finite);
  EXPECT_LT(s.energyError, 1e-2);
  EXPECT_GT(s.maxDisplacement, 0.0);
}

// --- the time step at 1.05 × the stable one, forced ------------------------------------------

// (5% under runs and 5% over is refused: test_dynamics.cpp StableStepRefusal.) Forced with
// allow_unstable_step at 1.05 × the estimate, the highest mode grows by ~1.9 per step: the run
// must stop with a message naming the step as the cause, and neither the results file nor its
// temporary may remain.
TEST(Extremes, ForcedStepFivePercentOverIsCaught) {
  const ParticleModel model = makePlateModel(7, 7, 1.0, 1.0, 0.02, elasticSteel(), 0.2, 9);
  Scene sc = supportedPlate();
  InitialCondition ic;
  ic.normalSpeed = 1.0;
  sc.initial.push_back(ic);
  const double stable = checkStep(sc, model).critical;
  sc.solver.timeStep = 1.05 * stable;
  sc.solver.allowUnstableStep = true;
  sc.solver.endTime = 5000 * stable;
  const std::string path = tempPath("extreme_forced.h5");
  std::filesystem::remove(path);
  std::string message;
  try {
    runAnalysis(sc, model, quiet(path));
  } catch (const Error& e) {
    message = e.what();
  }
  std::printf("forced 1.05 x stable: %s\n", message.c_str());
  ASSERT_FALSE(message.empty()) << "the run at 1.05 x the stable step was not stopped";
  EXPECT_NE(message.find("run stopped"), std::string::npos) << message;
  EXPECT_NE(message.find("above the estimated stable step"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

}  // namespace
}  // namespace shiprk
