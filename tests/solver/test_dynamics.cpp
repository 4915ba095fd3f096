// Explicit dynamics and dynamic relaxation of the RKPM shell (solver/src/analysis.cpp and
// friends, docs/solver.md) against analytical solutions (docs/validation.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "integrator.hpp"
#include "shiprk/error.hpp"
#include "shiprk/results.hpp"
#include "shiprk/solver.hpp"
#include "solver/plate_frequency.hpp"
#include "solver/test_helpers.hpp"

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

Scene plateScene(const std::string& support = "simply_supported") {
  Scene sc;
  sc.path = "test-scene";
  sc.solver.thicknessPoints = 3;
  BoundarySpec b;
  b.type = support;
  b.region.set = "edges";
  sc.boundaries.push_back(b);
  sc.output.gauges.push_back({"centre", {0.5, 0.5, 0.0}});
  return sc;
}

std::string tempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

RunOptions quietOptions(const std::string& path = "", int threads = 1) {
  RunOptions o;
  o.resultsPath = path;
  o.threads = threads;
  o.quiet = true;
  return o;
}

double stableStep(Scene sc, const ParticleModel& m) {
  RunOptions o = quietOptions();
  o.checkOnly = true;
  sc.solver.endTime = 1.0;
  sc.solver.timeStep.reset();
  return runAnalysis(sc, m, o).stableTimeStep;
}

// Fundamental frequency of a simply supported square plate, a = 1 m, h = a/50, excited with
// its mode shape; period from the zero crossings of the physical centre deflection.
// Reference ω11 = 2π²/a² sqrt(D/(ρh)) (Kirchhoff); Mindlin shear and rotary inertia lower it
// by about 0.2% at h/a = 1/50. The 2% target of table A is not reached at unit-test sizes:
// measured −6.8% (9×9), −4.8% (11×11), −3.0% (15×15), −2.1% (21×21), converging slowly from
// below (docs/solver.md). This unit test runs 9×9 with an 8% regression bound; the 2% check
// is tests/validation/test_shell_validation.cpp.
TEST(ShellDynamics, SimplySupportedPlateFundamentalFrequency) {
  const double a = 1.0, h = 0.02;
  const ParticleModel model = makePlateModel(9, 9, a, a, h, steel());
  const auto f = testing::measurePlateFrequency(plateScene(), model, a, h);
  ASSERT_GE(f.crossings, 4u);
  const double measured = f.measured, omega = f.kirchhoff;
  std::printf("SS plate 9x9: omega11 measured %.2f rad/s, Kirchhoff %.2f, ratio %.4f\n", measured,
              omega, measured / omega);
  EXPECT_NEAR(measured / omega, 1.0, 0.08);
  EXPECT_LT(measured, omega);  // lumped mass and centroid integration: from below
}

// Free elastic vibration (simply supported plate, initial velocity on a central patch):
// KE + IE stays within 0.5% of the initial kinetic energy over 10 000 steps (table A).
TEST(ShellDynamics, EnergyDriftOfFreeVibration) {
  const ParticleModel model = makePlateModel(7, 7, 1.0, 1.0, 0.02, steel(), 0.2, 3);
  Scene sc = plateScene();
  InitialCondition ic;
  ic.region.box = std::array<double, 6>{0.25, 0.25, -1, 0.75, 0.75, 1};
  ic.normalSpeed = 1.0;
  sc.initial.push_back(ic);
  const double dt = 0.9 * stableStep(sc, model);
  sc.solver.timeStep = dt;
  sc.solver.endTime = 10000 * dt;
  sc.output.historyInterval = 20 * dt;
  const std::string path = tempPath("energy_drift.h5");
  const RunInfo info = runAnalysis(sc, model, quietOptions(path));
  EXPECT_EQ(info.steps, 10000);
  ResultsReader r(path);
  const History& hs = r.history();
  const double e0 = hs.kineticEnergy.front();
  ASSERT_GT(e0, 0.0);
  double drift = 0.0;
  for (std::size_t k = 0; k < hs.time.size(); ++k)
    drift = std::max(drift, std::fabs(hs.kineticEnergy[k] + hs.internalEnergy[k] - e0) / e0);
  std::printf("energy drift over 10000 steps: %.3e of the initial energy\n", drift);
  EXPECT_LT(drift, 5e-3);
  // The energy really moved between kinetic and internal.
  EXPECT_GT(*std::max_element(hs.internalEnergy.begin(), hs.internalEnergy.end()), 0.2 * e0);
  // The diagnostics: the hourglass control's share of the energy is positive and under the
  // usual 10% rule of thumb (measured 5.7% of the initial energy on this coarse, 20%-jittered
  // 7×7 plate, whose patch velocity excites short modes), and the fibers' kinetic energy is a
  // part of the kinetic energy.
  ASSERT_EQ(hs.hourglassEnergy.size(), hs.time.size());
  ASSERT_EQ(hs.rotationalKineticEnergy.size(), hs.time.size());
  double hgMax = 0.0;
  for (std::size_t k = 0; k < hs.time.size(); ++k) {
    EXPECT_GE(hs.hourglassEnergy[k], -1e-12 * e0) << "sample " << k;
    EXPECT_GE(hs.rotationalKineticEnergy[k], 0.0);
    EXPECT_LE(hs.rotationalKineticEnergy[k], hs.kineticEnergy[k]);
    hgMax = std::max(hgMax, hs.hourglassEnergy[k]);
  }
  std::printf("hourglass energy: max %.3e of the initial energy\n", hgMax / e0);
  EXPECT_GT(hgMax, 0.0);
  EXPECT_LT(hgMax, 0.10 * e0);
}

// 1 and 2 threads give bit-identical results after 200 steps (jittered plate, plastic,
// follower pressure): the gather assembly sums in a fixed order.
TEST(ShellDynamics, OneAndTwoThreadsBitIdentical) {
  Material mat = steel();
  mat.yieldStress = 235e6;
  mat.isotropicHardening = 250e6;
  const ParticleModel model = makePlateModel(9, 9, 1.0, 1.0, 0.01, mat, 0.25, 5);
  Scene sc = plateScene();
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = 5e7;
  sc.loads.push_back(p);
  const double dt = 0.9 * stableStep(sc, model);
  sc.solver.timeStep = dt;
  sc.solver.endTime = 200 * dt;
  sc.output.interval = 100 * dt;
  const std::string p1 = tempPath("threads1.h5"), p2 = tempPath("threads2.h5");
  runAnalysis(sc, model, quietOptions(p1, 1));
  runAnalysis(sc, model, quietOptions(p2, 2));
  ResultsReader r1(p1), r2(p2);
  ASSERT_EQ(r1.numFrames(), r2.numFrames());
  const Frame f1 = r1.frame(r1.numFrames() - 1), f2 = r2.frame(r2.numFrames() - 1);
  ASSERT_EQ(f1.displacement.size(), f2.displacement.size());
  double umax = 0.0;
  for (std::size_t i = 0; i < f1.displacement.size(); ++i) {
    EXPECT_EQ(f1.displacement[i], f2.displacement[i]) << "component " << i;
    umax = std::max(umax, std::fabs(f1.displacement[i]));
  }
  EXPECT_GT(umax, 0.0);
  EXPECT_EQ(f1.plasticStrainMax, f2.plasticStrainMax);
  EXPECT_GT(*std::max_element(f1.plasticStrainMax.begin(), f1.plasticStrainMax.end()), 0.0);
  EXPECT_EQ(r1.history().internalEnergy, r2.history().internalEnergy);
  EXPECT_EQ(r1.history().kineticEnergy, r2.history().kineticEnergy);
}

// Static centre deflection of a simply supported square plate under uniform pressure by
// dynamic relaxation, coarse (9×9) in the unit suite: w = 4.062e-3 q a⁴/D. Measured +6.9% at
// 9×9 (+4.1% 13×13, +3.3% 17×17, +2.8% 25×25: too flexible, converging slowly, docs/solver.md);
// 8% is a regression bound. The convergence study against the 2% target is
// tests/validation/test_shell_validation.cpp.
double staticPlateDeflection(int nx, double h, double q, double* ratio) {
  const double a = 1.0, E = 210e9, nu = 0.3;
  const ParticleModel model = makePlateModel(nx, nx, a, a, h, steel());
  Scene sc = plateScene();
  sc.solver.analysis = "quasi_static";
  sc.solver.loadSteps = 1;
  sc.solver.residualTolerance = 1e-5;
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = q;
  sc.loads.push_back(p);
  const std::string path = tempPath("static_plate.h5");
  runAnalysis(sc, model, quietOptions(path));
  ResultsReader r(path);
  // A positive pressure pushes against the fiber (into the surface): the plate deflects −z.
  const double w = -r.history().gaugeDisplacement[0].back();
  const double D = E * h * h * h / (12 * (1 - nu * nu));
  *ratio = w / (4.062e-3 * q * a * a * a * a / D);
  return w;
}

TEST(ShellStatics, SimplySupportedPlateUniformPressureCoarse) {
  double ratio = 0.0;
  const double w = staticPlateDeflection(9, 0.02, 1e3, &ratio);
  std::printf("SS plate 9x9 static: w = %.4e m, ratio to Timoshenko %.4f\n", w, ratio);
  EXPECT_GT(w, 0.0);  // deflection along −z: positive pressure pushes against the +z fiber
  EXPECT_NEAR(ratio, 1.0, 0.08);
}

// Cantilever strip (ν = 0, so beam theory is exact for the Mindlin strip), clamped at x = 0,
// tip force P shared by the tip particles: δ = PL³/(3EI) + PL/(kGA). Measured +0.11% at
// 21×5 particles; tolerance 3%.
TEST(ShellStatics, CantileverTipLoad) {
  const double L = 0.5, b = 0.1, h = 0.02, E = 210e9, P = 100.0;
  const ParticleModel model = makePlateModel(21, 5, L, b, h, steel(0.0));
  Scene sc;
  sc.path = "test-scene";
  sc.solver.analysis = "quasi_static";
  sc.solver.loadSteps = 1;
  sc.solver.residualTolerance = 1e-5;
  BoundarySpec cl;
  cl.type = "clamped";
  cl.region.set = "edge_x0";
  sc.boundaries.push_back(cl);
  const auto& tip = model.particleSets.at("edge_x1");
  for (int i : tip) {
    LoadSpec f;
    f.type = "point_force";
    f.params.vectors["position"] = {model.x[i], model.y[i], model.z[i]};
    f.params.vectors["force"] = {0.0, 0.0, P / static_cast<double>(tip.size())};
    sc.loads.push_back(f);
  }
  sc.output.gauges.push_back({"tip", {L, 0.5 * b, 0.0}});
  const std::string path = tempPath("cantilever.h5");
  runAnalysis(sc, model, quietOptions(path));
  ResultsReader r(path);
  const double w = r.history().gaugeDisplacement[0].back();
  const double I = b * h * h * h / 12.0, A = b * h, G = E / 2.0, k = 5.0 / 6.0;
  const double ref = P * L * L * L / (3 * E * I) + P * L / (k * G * A);
  std::printf("cantilever: tip %.5e m, beam theory %.5e m, ratio %.4f\n", w, ref, w / ref);
  EXPECT_NEAR(w / ref, 1.0, 0.03);
}

Scene vibratingScene() {
  Scene sc = plateScene();
  InitialCondition ic;
  ic.normalSpeed = 1.0;
  sc.initial.push_back(ic);
  return sc;
}

// A forced step 5% above the estimated stable step is refused with a message; 5% below runs
// (2000 steps, energy bounded).
// The hourglass energy check: silent for a sound run, a warning when the control has done
// negative work beyond 1% of the energy put in (the warship after 35 ms: −15 MJ of 734 MJ at
// 40 ms) or stored more than 10% of it.
TEST(ShellDynamics, HourglassEnergyWarning) {
  Energies e;
  e.external = 734e6;
  e.internal = 247e6;
  e.hourglass = 17.9e6;  // 2.4 %: fine
  EXPECT_TRUE(hourglassEnergyWarning(e, 0.02).empty());
  e.hourglass = -5e6;  // −0.7 %: within the round-off of a long run's books
  EXPECT_TRUE(hourglassEnergyWarning(e, 0.03).empty());
  e.hourglass = -15.3e6;
  const std::string neg = hourglassEnergyWarning(e, 0.04);
  EXPECT_NE(neg.find("negative work"), std::string::npos) << neg;
  EXPECT_NE(neg.find("0.04 s"), std::string::npos) << neg;
  e.hourglass = 80e6;  // 10.9 %
  EXPECT_NE(hourglassEnergyWarning(e, 0.05).find("more than 10 %"), std::string::npos);
  EXPECT_TRUE(hourglassEnergyWarning(Energies{}, 0.0).empty());  // nothing put in yet
}

// The time left from the steps' own rate: 11% done in 70 s of steps (after a set-up of any
// length) leaves 89/11 × 70 s; a restarted segment counts only its own share.
TEST(ShellDynamics, RemainingTimeCountsTheStepsOnly) {
  EXPECT_NEAR(remainingSeconds(0.11, 0.0, 70.0), 0.89 / 0.11 * 70.0, 1e-9);
  EXPECT_NEAR(remainingSeconds(0.60, 0.50, 10.0), 40.0, 1e-9);
  EXPECT_EQ(remainingSeconds(0.5, 0.5, 0.0), 0.0);  // no progress yet: no estimate
}

TEST(ShellDynamics, StableStepRefusal) {
  const ParticleModel model = makePlateModel(7, 7, 1.0, 1.0, 0.02, steel(), 0.2, 9);
  Scene sc = vibratingScene();
  const double stable = stableStep(sc, model);
  ASSERT_GT(stable, 0.0);
  sc.solver.timeStep = 1.05 * stable;
  sc.solver.endTime = 100 * stable;
  try {
    runAnalysis(sc, model, quietOptions());
    ADD_FAILURE() << "a step above the stable one was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stable step"), std::string::npos) << e.what();
  }
  sc.solver.timeStep = 0.95 * stable;
  sc.solver.endTime = 2000 * 0.95 * stable;
  const RunInfo info = runAnalysis(sc, model, quietOptions());
  EXPECT_EQ(info.status, "complete");
  EXPECT_EQ(info.steps, 2000);
  EXPECT_LT(info.energyImbalance, 0.05);
}

// A blow-up (forced step 1.5× the stable one, allowed) is caught with a message naming the
// particle, the time and the cause, and leaves no results file.
TEST(ShellDynamics, BlowUpIsCaught) {
  const ParticleModel model = makePlateModel(7, 7, 1.0, 1.0, 0.02, steel(), 0.2, 9);
  Scene sc = vibratingScene();
  const double stable = stableStep(sc, model);
  sc.solver.timeStep = 1.5 * stable;
  sc.solver.allowUnstableStep = true;
  sc.solver.endTime = 5000 * stable;
  const std::string path = tempPath("blowup.h5");
  std::filesystem::remove(path);
  try {
    runAnalysis(sc, model, quietOptions(path));
    ADD_FAILURE() << "the unstable run was not stopped";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("particle"), std::string::npos) << m;
    EXPECT_NE(m.find("t = "), std::string::npos) << m;
    EXPECT_NE(m.find("time step"), std::string::npos) << m;
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

// The seed's cabin pressure (docs/solver.md): 44.1 MPa × (0.2714/R)^1.51 at t = 0.
TEST(ShellLoads, CabinBlastPressure) {
  EXPECT_NEAR(cabinBlastPressure(0.0, 0.2714), 44.1e6, 1e-6);
  EXPECT_NEAR(cabinBlastPressure(2.84e-5, 0.2714), 44.1e6 / std::exp(1.0), 1e-6);
  EXPECT_NEAR(cabinBlastPressure(0.0, 0.25) / 1e6, 49.97,
              0.05);  // Peng et al. (2019), Section 4.5: ≈ 50 MPa
}

// Loads of an unknown type are refused with the list of known ones.
TEST(ShellLoads, UnknownTypeRefused) {
  const ParticleModel model = makePlateModel(5, 5, 1.0, 1.0, 0.02, steel());
  Scene sc = plateScene();
  LoadSpec p;
  p.type = "wind";
  sc.loads.push_back(p);
  sc.solver.endTime = 1e-3;
  RunOptions o = quietOptions();
  o.checkOnly = true;
  try {
    runAnalysis(sc, model, o);
    ADD_FAILURE() << "unknown load type accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cabin_blast"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace shiprk
