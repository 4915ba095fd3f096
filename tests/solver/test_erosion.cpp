// Erosion (solver/src/erosion.hpp): a stress point whose every thickness point reached the
// material's failure strain carries no force. A steel strip pulled apart at both ends tears:
// the force through it, and with it the external work rate, falls to zero once a section of
// stress points has eroded; without a failure strain the same strip keeps carrying its load.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "analysis.hpp"
#include "erosion.hpp"
#include "j2.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"

namespace shiprk {
namespace {

TEST(Erosion, PredicateNeedsEveryThicknessPointAtTheFailureStrain) {
  Material m = elasticSteel();
  m.failureStrain = 0.2;
  MaterialStates st;
  st.assign(6, materialLayout({m}).stride);  // two stress points × 3 thickness points
  st[0].plasticStrain = 0.25, st[1].plasticStrain = 0.25, st[2].plasticStrain = 0.19;
  EXPECT_FALSE(isEroded(m, st, 0, 3));  // the outer fibre alone (bending) does not tear
  st[2].plasticStrain = 0.2;
  EXPECT_TRUE(isEroded(m, st, 0, 3));
  EXPECT_FALSE(isEroded(m, st, 1, 3));
  m.failureStrain = 0.0;  // no failure strain: nothing ever erodes
  EXPECT_FALSE(isEroded(m, st, 0, 3));
}

struct Pull {
  RunInfo info;
  std::size_t eroded = 0;
  double earlyRate = 0.0, lateRate = 0.0;  ///< external work rate [W], first / last fifth
  double maxPlastic = 0.0;
  bool finite = true;
};

/// A 0.2 m × 0.04 m, 2 mm steel strip (41 × 9 particles), its short edges pulled apart at
/// 5 m/s each (a mean strain rate of 50 /s) for 3 ms: a mean strain of 0.15.
Pull pullStrip(double failureStrain, const std::string& name) {
  Material mat = *builtinMaterial("normal_steel");
  mat.cowperSymondsC = 0.0;  // rate independent: the test is about the tearing
  mat.failureStrain = failureStrain;
  const ParticleModel model = makePlateModel(41, 9, 0.2, 0.04, 0.002, mat);
  Scene sc;
  sc.path = "erosion-scene";
  for (const auto& [set, vx] :
       {std::pair<std::string, double>{"edge_x0", -5.0}, {"edge_x1", 5.0}}) {
    BoundarySpec b;
    b.type = "prescribed_velocity";
    b.region.set = set;
    b.velocity = {vx, 0.0, 0.0};
    sc.boundaries.push_back(b);
  }
  sc.solver.endTime = 3e-3;
  sc.solver.rotationalInertiaScaling = true;  // the 2 mm plate's fiber step is 0.1 µs
  sc.output.interval = 1e-3;
  sc.output.historyInterval = 1e-5;
  const std::string path = (std::filesystem::path(::testing::TempDir()) /
                            (name + "_" + std::to_string(::getpid()) + ".h5"))
                               .string();
  std::filesystem::remove(path);
  RunOptions o;
  o.resultsPath = path;
  o.threads = 1;
  o.quiet = true;
  Pull p;
  p.info = runAnalysis(sc, model, o);
  ResultsReader r(path);
  const Frame last = r.frame(r.numFrames() - 1);
  for (std::size_t s = 0; s < last.plasticStrainMid.size(); ++s) {
    p.maxPlastic = std::max(p.maxPlastic, last.plasticStrainMax[s]);
    p.finite = p.finite && std::isfinite(last.misesMax[s]);
  }
  // Eroded points are the ones whose stress output is zero while plastic beyond the failure
  // strain (the results carry no flag of their own).
  for (std::size_t s = 0; s < last.misesMax.size(); ++s)
    p.eroded +=
        failureStrain > 0.0 && last.misesMax[s] == 0.0 && last.plasticStrainMid[s] >= failureStrain;
  const History& h = r.history();
  const std::size_t nh = h.time.size(), fifth = nh / 5;
  auto rate = [&](std::size_t a, std::size_t b) {
    return (h.externalWork[b] - h.externalWork[a]) / (h.time[b] - h.time[a]);
  };
  p.earlyRate = rate(fifth, 2 * fifth);
  p.lateRate = rate(nh - 1 - fifth, nh - 1);
  std::printf(
      "  %s: failure strain %.2f: %zu eroded, max plastic %.3f, work rate %.3e W then "
      "%.3e W, energy imbalance %.2e, %ld steps\n",
      name.c_str(), failureStrain, p.eroded, p.maxPlastic, p.earlyRate, p.lateRate,
      p.info.energyImbalance, p.info.steps);
  return p;
}

TEST(Erosion, PulledStripTearsAndStopsCarryingLoad) {
  const Pull intact = pullStrip(0.0, "strip_intact");
  const Pull torn = pullStrip(0.08, "strip_torn");
  EXPECT_EQ(intact.info.status, "complete");
  EXPECT_EQ(torn.info.status, "complete");
  EXPECT_TRUE(intact.finite && torn.finite);
  EXPECT_EQ(intact.eroded, 0u);
  EXPECT_GT(torn.eroded, 0u);
  // Before tearing both strips carry the same load; after it the torn one carries (almost)
  // none while the intact one still does.
  EXPECT_NEAR(torn.earlyRate, intact.earlyRate, 0.05 * intact.earlyRate);
  EXPECT_GT(intact.lateRate, 0.5 * intact.earlyRate);
  EXPECT_LT(std::abs(torn.lateRate), 0.05 * intact.lateRate);
  // The energy balance holds through the tearing (the eroded points' work stays counted).
  EXPECT_LT(torn.info.energyImbalance, 0.01);
}

}  // namespace
}  // namespace shiprk
