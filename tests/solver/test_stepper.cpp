// The explicit loop's shape (stepper.hpp, docs/solver.md "The time loop"): the stable-step
// estimate changes nothing it is given (the inertia scaling is applied by the caller), the
// stepper driven by runSteps with its hooks at the fixed point after each step gives the same
// bits as runAnalysis, and a hook that returns false stops the loop after that step.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "shiprk/results.hpp"
#include "solver/test_helpers.hpp"
#include "stepper.hpp"
#include "time_step.hpp"

namespace shiprk {
namespace {

/// A 7 × 7 simply supported steel plate under a step pressure, plastic.
Scene pressurePlate() {
  Scene sc;
  sc.path = "stepper-scene";
  BoundarySpec b;
  b.type = "simply_supported";
  b.region.set = "edges";
  sc.boundaries.push_back(b);
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = 5e6;
  sc.loads.push_back(p);
  sc.solver.endTime = 2e-4;
  sc.solver.rotationalInertiaScaling = true;
  return sc;
}

ParticleModel plasticPlate() {
  Material m = elasticSteel();
  m.yieldStress = 2.5e8;
  return makePlateModel(7, 7, 0.3, 0.3, 0.004, m, 0.2, 5);
}

/// Records the steps and times it sees; stops after `stopAt` (0: never).
struct Recorder : StepHook {
  explicit Recorder(long stop = 0) : stopAt(stop) {}
  void setup(const StepView& v) override { setups.push_back(v.step); }
  void begin(const StepView& v) override { begins.push_back(v.step); }
  bool endOfStep(const StepView& v) override {
    steps.push_back(v.step);
    times.push_back(v.time);
    lastSeen = v.last;
    return v.step != stopAt;
  }
  long stopAt;
  std::vector<long> setups, begins, steps;
  std::vector<double> times;
  bool lastSeen = false;
};

TEST(StableStepPolicy, EstimateLeavesTheMassAlone) {
  const Scene sc = pressurePlate();
  const ParticleModel model = plasticPlate();
  ShellModel shell(sc, model);
  const std::vector<double> before = shell.mass.inertia;
  const StableStepPolicy policy = stableStepPolicy(sc.solver, false);
  EXPECT_TRUE(policy.scaleRotationalInertia);
  EXPECT_EQ(policy.referenceOmega, 0.0);
  const StableStep a = estimateStableStep(*shell.forces, shell.mass, model, shell.points, policy);
  EXPECT_GT(a.inertiaScale, 1.0);
  EXPECT_EQ(shell.mass.inertiaScale, 1.0);
  EXPECT_EQ(shell.mass.inertia, before);
  // Applied by the caller; a second estimate on the scaled mass starts from the unscaled one
  // and finds the same.
  scaleRotationalInertia(shell.mass, a.inertiaScale);
  EXPECT_EQ(shell.mass.inertiaScale, a.inertiaScale);
  for (std::size_t i = 0; i < before.size(); ++i)
    EXPECT_EQ(shell.mass.inertia[i], before[i] * a.inertiaScale);
  const StableStep b = estimateStableStep(*shell.forces, shell.mass, model, shell.points, policy);
  EXPECT_NEAR(b.inertiaScale, a.inertiaScale, 1e-12 * a.inertiaScale);
  EXPECT_NEAR(b.critical, a.critical, 1e-12 * a.critical);
  // A forced step: its reference frequency; quasi-static runs always scale.
  Scene forced = sc;
  forced.solver.timeStep = 1e-7;
  EXPECT_EQ(stableStepPolicy(forced.solver, false).referenceOmega,
            2.0 * forced.solver.safetyFactor / 1e-7);
  EXPECT_EQ(stableStepPolicy(forced.solver, true).referenceOmega, 0.0);
  forced.solver.rotationalInertiaScaling = false;
  EXPECT_FALSE(stableStepPolicy(forced.solver, false).scaleRotationalInertia);
  EXPECT_TRUE(stableStepPolicy(forced.solver, true).scaleRotationalInertia);
}

// The stepper and runSteps by hand, in runAnalysis's order, against runAnalysis's last frame:
// the same bits; the hooks see every step once, in order, at the step's time.
TEST(Stepper, DrivenByHandEqualsRunAnalysis) {
  const Scene sc = pressurePlate();
  const ParticleModel model = plasticPlate();
  const std::string path = (std::filesystem::path(::testing::TempDir()) /
                            ("stepper_" + std::to_string(::getpid()) + ".h5"))
                               .string();
  RunOptions o;
  o.resultsPath = path;
  o.quiet = true;
  const RunInfo info = runAnalysis(sc, model, o);
  ASSERT_EQ(info.status, "complete");
  ResultsReader r(path);
  const Frame last = r.frame(r.numFrames() - 1);

  ShellModel shell(sc, model);
  const StableStep st = estimateStableStep(*shell.forces, shell.mass, model, shell.points,
                                           stableStepPolicy(sc.solver, false));
  scaleRotationalInertia(shell.mass, st.inertiaScale);
  shell.buildConstraints();
  const long nsteps = info.steps;
  const double dt = sc.solver.endTime / static_cast<double>(nsteps);
  EXPECT_EQ(dt, info.timeStep);
  ShellState state;
  state.initialise(model, shell.points.size(), sc.solver.thicknessPoints);
  CentralDifference stepper(shell, dt);
  Energies e;
  Recorder rec;
  stepper.start(state, e);
  rec.setup(StepView{0, nsteps, 0.0, dt, false, state, e, stepper});
  stepper.halfStep(state);
  EXPECT_EQ(runSteps(stepper, state, e, 1, nsteps, {&rec}), nsteps);
  ASSERT_EQ(rec.steps.size(), static_cast<std::size_t>(nsteps));
  for (long k = 0; k < nsteps; ++k) EXPECT_EQ(rec.steps[k], k + 1);
  EXPECT_EQ(rec.begins, std::vector<long>{0});
  EXPECT_TRUE(rec.lastSeen);
  EXPECT_EQ(rec.times.back(), state.time);
  for (std::size_t i = 0; i < model.numParticles(); ++i) {
    // The frame holds physical displacements: compare the fibers (written as they are).
    for (int d = 0; d < 3; ++d) EXPECT_EQ(last.fiber[3 * i + d], state.fiber[3 * i + d]) << i;
  }
  EXPECT_EQ(r.history().kineticEnergy.back(), e.kinetic);
  EXPECT_EQ(r.history().internalEnergy.back(), e.internal);
  EXPECT_EQ(r.history().externalWork.back(), e.external);
  std::filesystem::remove(path);
}

TEST(Stepper, AHookStopsTheLoopAfterItsStepAndLaterHooksDoNotRun) {
  const Scene sc = pressurePlate();
  const ParticleModel model = plasticPlate();
  ShellModel shell(sc, model);
  const StableStep st = estimateStableStep(*shell.forces, shell.mass, model, shell.points,
                                           stableStepPolicy(sc.solver, false));
  scaleRotationalInertia(shell.mass, st.inertiaScale);
  shell.buildConstraints();
  ShellState state;
  state.initialise(model, shell.points.size(), 3);
  const double dt = 0.9 * st.critical;
  CentralDifference stepper(shell, dt);
  Energies e;
  stepper.start(state, e);
  stepper.halfStep(state);
  Recorder first(5), second;
  EXPECT_EQ(runSteps(stepper, state, e, 1, 100, {&first, &second}), 5);
  EXPECT_EQ(first.steps.size(), 5u);
  EXPECT_EQ(second.steps.size(), 4u);  // not after the stopping hook at step 5
  EXPECT_NEAR(state.time, 5 * dt, 1e-15);
  // Continued from step 6: the hooks see 6 … 8, and begin() once more.
  Recorder more;
  EXPECT_EQ(runSteps(stepper, state, e, 6, 8, {&more}), 8);
  EXPECT_EQ(more.steps, (std::vector<long>{6, 7, 8}));
  EXPECT_EQ(more.begins, std::vector<long>{5});
}

}  // namespace
}  // namespace shiprk
