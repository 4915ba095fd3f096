// The material registry (shiprk/material_model.hpp, solver/materials/): the tabulated steel and
// the failure criteria at single points against hand-computed numbers, and a test-only material
// registered from this file that a scene names and the solver runs (docs/material.md §7–§10).
// Every tolerance is stated with the reason for its size.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "erosion.hpp"
#include "j2.hpp"
#include "shiprk/error.hpp"
#include "shiprk/material_model.hpp"
#include "shiprk/results.hpp"
#include "shiprk/scene.hpp"
#include "shiprk/solver.hpp"
#include "solver/test_helpers.hpp"

namespace shiprk {

double rtclFactor(double T);                 // failure_rtcl.cpp
double shellTriaxiality(const double s[5]);  // failure_rtcl.cpp

namespace {

// One thickness point driven through its model's batch update.
struct Point {
  const Material& m;
  std::vector<double> state;
  bool plastic = false;
  double work = 0.0, phi = 0.0;
  explicit Point(const Material& mat) : m(mat), state(materialLayout({mat}).stride, 0.0) {}
  double stress(int i) const { return state[kStressSlot + i]; }
  double r() const { return state[kPlasticStrainSlot]; }
  void step(const double de[5], double dt) {
    MaterialBatch b;
    b.count = 1;
    b.stride = static_cast<int>(state.size());
    b.dt = dt;
    b.strain = de;
    b.state = state.data();
    b.plastic = &plastic;
    b.plasticWork = &work;
    b.tangentRatio = &phi;
    ASSERT_TRUE(materialModelOf(m).update(m, b)) << b.message;
  }
  // A uniaxial-stress step: Δε11 given, Δε22 found by the secant method so that σ22 = 0 (all
  // shears zero). 1e-12 of the yield stress: far below the differences the tests resolve.
  void uniaxial(double de11, double dt) {
    const std::vector<double> start = state;
    auto s22 = [&](double de22) {
      state = start;
      const double de[5] = {de11, de22, 0, 0, 0};
      step(de, dt);
      return stress(1);
    };
    double a = -m.poissonRatio * de11, b = -0.5 * de11;
    double fa = s22(a), fb = s22(b);
    for (int it = 0; it < 100 && std::fabs(fb) > 1e-12 * 200e6; ++it) {
      const double c = b - fb * (b - a) / (fb - fa);
      a = b, fa = fb;
      b = c, fb = s22(b);
    }
    EXPECT_LT(std::fabs(fb), 1e-12 * 200e6) << "uniaxial driver did not make sigma22 vanish";
  }
};

// E = 200 GPa; σ_y(r): 200 MPa at 0, 250 MPa at 0.01, 300 MPa at 0.05 (slopes 5 GPa, then
// 1.25 GPa, extrapolated beyond 0.05 with 1.25 GPa).
Material tableSteel() {
  Material m;
  m.name = "table_steel";
  m.type = "tabulated";
  m.youngsModulus = 200e9;
  m.poissonRatio = 0.3;
  m.density = 7850.0;
  m.parameters["flow_curve"] = {0.0, 200e6, 0.01, 250e6, 0.05, 300e6};
  return m;
}

// Uniaxial stress along the path: the stress is σ_y(εᵖ) and ε = σ/E + εᵖ. Points chosen by hand:
//   εᵖ = 0.005 (segment 1): σ = 200 + 5000 × 0.005 = 225 MPa,    ε = 0.001125 + 0.005
//   εᵖ = 0.03  (segment 2): σ = 250 + 1250 × 0.02 = 275 MPa,     ε = 0.001375 + 0.03
//   εᵖ = 0.1   (beyond):    σ = 300 + 1250 × 0.05 = 362.5 MPa,   ε = 0.0018125 + 0.1
TEST(MaterialModels, TabulatedSteelFollowsItsTableInUniaxialStress) {
  const Material m = tableSteel();
  struct Target {
    double strain, stress, plastic;
  };
  const Target targets[] = {{0.001125 + 0.005, 225e6, 0.005},
                            {0.001375 + 0.03, 275e6, 0.03},
                            {0.0018125 + 0.1, 362.5e6, 0.1}};
  // Small steps (many returns on each segment) and one step to each target from zero (the
  // return walks over the segments).
  Point walked(m);
  double eps = 0.0;
  for (const Target& t : targets) {
    const int n = 200;
    const double de = (t.strain - eps) / n;
    for (int i = 0; i < n; ++i) walked.uniaxial(de, 1e-6);
    eps = t.strain;
    // 1e-9 relative: the driver's σ22 residual (1e-12 κ0) and the return's |f|/κ² < 1e-13 (the
    // small lateral strain error changes ε11 − εᵖ11 by far less).
    EXPECT_NEAR(walked.stress(0), t.stress, 1e-9 * t.stress) << t.plastic;
    EXPECT_NEAR(walked.r(), t.plastic, 1e-9) << t.plastic;
    EXPECT_NEAR(misesStress(&walked.state[kStressSlot]),
                materialModelOf(m).flowStress(m, walked.r(), 0.0), 1e-9 * t.stress);
    Point once(m);
    once.uniaxial(t.strain, 1e-6);
    EXPECT_TRUE(once.plastic);
    EXPECT_NEAR(once.stress(0), t.stress, 1e-9 * t.stress) << t.plastic;
    EXPECT_NEAR(once.r(), t.plastic, 1e-9) << t.plastic;
  }
  // Below the first point: elastic, σ = E ε.
  Point e(m);
  e.uniaxial(0.999 * 200e6 / 200e9, 1e-6);
  EXPECT_FALSE(e.plastic);
  EXPECT_EQ(e.phi, 1.0);
  EXPECT_NEAR(e.stress(0), 0.999 * 200e6, 1e-9 * 200e6);
  // The tangent ratio of the last (extrapolated) segment: E_t/E = H/(E + H), H = 1.25 GPa.
  EXPECT_TRUE(walked.plastic);
  EXPECT_DOUBLE_EQ(walked.phi, 1.25e9 / (200e9 + 1.25e9));
}

// With Cowper–Symonds the whole curve scales: after a plastic step the von Mises stress equals
// (1 + (Δr/(dt C))^{1/p}) σ_y(r) (backward Euler, ṙ = Δr/dt), on every segment.
TEST(MaterialModels, TabulatedSteelScalesItsCurveWithCowperSymonds) {
  Material m = tableSteel();
  m.cowperSymondsC = 40.4;
  m.cowperSymondsP = 5.0;
  Point p(m);
  const double dt = 1e-5, de = 2e-4;  // ṙ ≈ 20 /s: a rate factor of about 1.87
  double rPrev = 0.0;
  for (int i = 0; i < 600; ++i) {
    p.uniaxial(de, dt);
    if (!p.plastic) continue;
    const double rate = p.state[kHistorySlot];  // the history holds ṙ = Δr/dt
    // Δr/dt against the difference of the stored strains: rounding of r (1e-12 relative).
    EXPECT_NEAR(rate, (p.r() - rPrev) / dt, 1e-12 * p.r() / dt);
    const double expected = (1.0 + std::pow(rate / m.cowperSymondsC, 1.0 / m.cowperSymondsP)) *
                            materialModelOf(m).flowStress(m, p.r(), 0.0);
    // 1e-9 relative: the return's tolerance and the driver's residual, as above.
    ASSERT_NEAR(misesStress(&p.state[kStressSlot]), expected, 1e-9 * expected) << i;
    rPrev = p.r();
  }
  EXPECT_GT(p.r(), 0.1);  // the path crossed both segments and the extrapolation
}

TEST(MaterialModels, TabulatedSteelRejectsBadCurves) {
  Material m = tableSteel();
  EXPECT_NO_THROW(validateMaterialModel(m));
  m.parameters["flow_curve"] = {0.01, 200e6, 0.05, 300e6};  // does not start at r = 0
  EXPECT_THROW(validateMaterialModel(m), Error);
  m.parameters["flow_curve"] = {0.0, 200e6, 0.05, 190e6};  // softening
  EXPECT_THROW(validateMaterialModel(m), Error);
  m.parameters.erase("flow_curve");
  EXPECT_THROW(validateMaterialModel(m), Error);
}

// --- failure criteria --------------------------------------------------------------------------

MaterialStates pointsAt(const Material& m, std::initializer_list<double> r) {
  MaterialStates s;
  s.assign(r.size(), materialLayout({m}).stride);
  std::size_t i = 0;
  for (double x : r) s[i++].plasticStrain = x;
  return s;
}

TEST(MaterialModels, PlasticStrainFailureIsTheFailureStrainKey) {
  Material m = elasticSteel();
  m.failure = "plastic_strain";
  m.failureStrain = 0.2;
  EXPECT_FALSE(isEroded(m, pointsAt(m, {0.2, 0.25, 0.1999}), 0, 3));
  EXPECT_TRUE(isEroded(m, pointsAt(m, {0.2, 0.25, 0.2}), 0, 3));
  EXPECT_EQ(failureCriterionOf(m)->threshold(m), 0.2);
}

// GL: ε_f = 0.056 + 0.54 t/l_e. t = 10 mm, l_e = 50 mm: 0.056 + 0.54 × 0.2 = 0.164; l_e = 100 mm:
// 0.056 + 0.054 = 0.110.
TEST(MaterialModels, GlFailureStrainFollowsThicknessOverElementLength) {
  Material m = elasticSteel();
  m.failure = "gl";
  m.failureParameters = {{"uniform_strain", 0.056}, {"necking_strain", 0.54}};
  EXPECT_NO_THROW(validateMaterialModel(m));
  const double t = 0.01;
  EXPECT_FALSE(isEroded(m, pointsAt(m, {0.1639, 0.1639}), 0, 2, t, 0.05));
  EXPECT_TRUE(isEroded(m, pointsAt(m, {0.1640, 0.1641}), 0, 2, t, 0.05));
  EXPECT_FALSE(isEroded(m, pointsAt(m, {0.1099, 0.2}), 0, 2, t, 0.1));
  EXPECT_TRUE(isEroded(m, pointsAt(m, {0.1100, 0.2}), 0, 2, t, 0.1));
  EXPECT_EQ(failureCriterionOf(m)->threshold(m), 0.056);  // ε_f ≥ ε_g for any mesh
  // markFailed raises r to the point's ε_f.
  MaterialStates s = pointsAt(m, {0.01});
  const FailureCriterion& c = *failureCriterionOf(m);
  const std::vector<double> par = failureParameterValues(m, c);
  FailurePoint fp;
  fp.thickness = t;
  fp.length = 0.05;
  fp.parameters = par.data();
  c.markFailed(m, fp, s[0].plasticStrain, s[0].history);
  EXPECT_DOUBLE_EQ(s[0].plasticStrain, 0.056 + 0.54 * 0.2);
}

// RTCL f(T): Cockcroft–Latham below T = 1/3, Rice–Tracey above (Törnqvist 2003).
//   f(−1/3) = 0;  f(0) = 2/sqrt(12) = 1/sqrt(3);  f(1/3) = 2(1 + 1)/(1 + 3) = 1;
//   f(2/3) = e/1.65 (equibiaxial tension).
TEST(MaterialModels, RtclFactorAndDamageAtSinglePoints) {
  EXPECT_EQ(rtclFactor(-0.5), 0.0);
  EXPECT_NEAR(rtclFactor(-1.0 / 3.0), 0.0, 1e-15);
  EXPECT_NEAR(rtclFactor(0.0), 1.0 / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(rtclFactor(1.0 / 3.0), 1.0, 1e-14);
  EXPECT_NEAR(rtclFactor(2.0 / 3.0), std::exp(1.0) / 1.65, 1e-15);
  const double uni[5] = {300e6, 0, 0, 0, 0}, equi[5] = {300e6, 300e6, 0, 0, 0};
  const double shear[5] = {0, 0, 100e6, 0, 0}, comp[5] = {-300e6, 0, 0, 0, 0};
  EXPECT_NEAR(shellTriaxiality(uni), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(shellTriaxiality(equi), 2.0 / 3.0, 1e-15);
  EXPECT_EQ(shellTriaxiality(shear), 0.0);
  EXPECT_NEAR(shellTriaxiality(comp), -1.0 / 3.0, 1e-15);

  Material m = elasticSteel();
  m.failure = "rtcl";
  m.failureParameters = {{"critical_strain", 0.3}};
  EXPECT_NO_THROW(validateMaterialModel(m));
  const FailureCriterion& c = *failureCriterionOf(m);
  ASSERT_EQ(c.historySize(), 1);
  const std::vector<double> par = failureParameterValues(m, c);
  // Equibiaxial tension, Δr = 0.1 in 10 steps: D = 0.1 e/1.65 / 0.3 = 0.54915…
  MaterialStates s;
  s.assign(1, materialLayout({m}).stride);
  auto accumulate = [&](const double st[5], double dr, int steps) {
    for (int i = 0; i < steps; ++i) {
      for (int k = 0; k < 5; ++k) s[0].stress[k] = st[k];
      s[0].plasticStrain += dr / steps;
      FailurePoint fp;
      fp.stress = s[0].stress;
      fp.plasticStrain = s[0].plasticStrain;
      fp.plasticStrainIncrement = dr / steps;
      fp.parameters = par.data();
      c.update(m, fp, s[0].history + materialModelOf(m).historySize());
    }
  };
  const double* damage = s[0].history + materialModelOf(m).historySize();
  accumulate(equi, 0.1, 10);
  EXPECT_NEAR(*damage, 0.1 * std::exp(1.0) / 1.65 / 0.3, 1e-14);
  EXPECT_FALSE(isEroded(m, s, 0, 1));
  // Compression adds nothing; in-plane shear adds 0.1/sqrt(3)/0.3 = 0.19245… per 0.1.
  accumulate(comp, 0.5, 5);
  EXPECT_NEAR(*damage, 0.1 * std::exp(1.0) / 1.65 / 0.3, 1e-14);
  accumulate(shear, 0.1, 4);
  const double d = 0.1 * std::exp(1.0) / 1.65 / 0.3 + 0.1 / std::sqrt(3.0) / 0.3;
  EXPECT_NEAR(*damage, d, 1e-14);
  EXPECT_FALSE(isEroded(m, s, 0, 1));
  // The rest in uniaxial tension: D = 1 after a further (1 − d) 0.3 of plastic strain (f = 1
  // from the Cockcroft–Latham side; T = 1/3 to rounding, either branch within 8e-4).
  accumulate(uni, (1.0 - d) * 0.3 * 1.001, 1);
  EXPECT_TRUE(isEroded(m, s, 0, 1));
  // Threshold: with T ≤ 2/3 a failed point has r ≥ 1.65 ε_cr / e.
  EXPECT_NEAR(c.threshold(m), 1.65 * 0.3 / std::exp(1.0), 1e-15);
  EXPECT_GE(s[0].plasticStrain, c.threshold(m));
}

// --- a material registered from here ----------------------------------------------------------

// Plane-stress elasticity written out again (the j2 model's elastic law with a stiffness
// factor), counting its steps in its one history variable.
class CountingElastic final : public MaterialModel {
 public:
  std::string type() const override { return "test_counting_elastic"; }
  std::string summary() const override { return "elastic, counts its steps (tests only)"; }
  std::vector<MaterialKey> keys() const override {
    MaterialKey k{"stiffness_factor", MaterialKeyKind::kPositive, "", "scales E"};
    k.defaultValue = 1.0;
    return {k};
  }
  std::vector<StateField> history() const override { return {{"steps", "1"}}; }
  void validate(const Material& m) const override {
    if (!(m.parameter("stiffness_factor", 1.0) > 0.0)) throw Error("bad stiffness_factor");
  }
  double flowStress(const Material&, double, double) const override {
    return std::numeric_limits<double>::infinity();
  }
  bool update(const Material& m, MaterialBatch& b) const override {
    const double f = m.parameter("stiffness_factor", 1.0);
    const double e = f * m.youngsModulus, nu = m.poissonRatio;
    const double cn = e / (1.0 - nu * nu), g = e / (2.0 * (1.0 + nu));
    for (int i = 0; i < b.count; ++i) {
      double* p = b.state + static_cast<std::size_t>(i) * b.stride;
      const double* de = &b.strain[5 * i];
      p[0] += cn * (de[0] + nu * de[1]);
      p[1] += cn * (nu * de[0] + de[1]);
      p[2] += g * de[2];
      p[3] += m.shearCorrection * g * de[3];
      p[4] += m.shearCorrection * g * de[4];
      p[kHistorySlot] += 1.0;
      b.plastic[i] = false;
      b.plasticWork[i] = 0.0;
      b.tangentRatio[i] = 1.0;
    }
    return true;
  }
};

void registerCountingElastic() {
  if (!findMaterialModel("test_counting_elastic"))
    registerMaterialModel(std::make_unique<CountingElastic>());
}

// The scene parser reads the registered model's keys (and rejects keys it does not have).
TEST(MaterialModels, SceneNamesARegisteredMaterialAndItsKeys) {
  registerCountingElastic();
  const Scene s = parseSceneText(R"(
materials:
  soft: {type: test_counting_elastic, E: 210e9, nu: 0.3, density: 7800, stiffness_factor: 0.5}
geometry:
  - {type: plate, name: p, size: [1, 1], thickness: 0.01, material: soft}
resolution: {spacing: 0.25}
solver: {end_time: 1e-3}
)",
                                 "registry.yaml");
  const Material& m = s.materials.at("soft");
  EXPECT_EQ(m.type, "test_counting_elastic");
  EXPECT_EQ(m.parameter("stiffness_factor"), 0.5);
  try {
    parseSceneText(R"(
materials:
  soft: {type: test_counting_elastic, E: 210e9, nu: 0.3, density: 7800, hardening: 1e9}
geometry:
  - {type: plate, name: p, size: [1, 1], thickness: 0.01, material: soft}
resolution: {spacing: 0.25}
solver: {end_time: 1e-3}
)",
                   "registry.yaml");
    ADD_FAILURE() << "a j2 key on the test material was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("materials.soft.hardening"), std::string::npos)
        << e.what();
  }
}

// A 0.3 m clamped steel plate, 5 mm, 7 × 7 particles, under a step pressure of 2 kPa for 3 ms
// (about one and a half periods of its first mode): the largest centre deflection over the
// frames (every 20 µs) and the last frame.
struct PlateRun {
  RunInfo info;
  Frame last;
  History history;
  double peak = 0.0;  ///< largest |u_z| of the centre particle over the frames [m]
};

PlateRun runPlate(const Material& mat, const std::string& name, double pressure = 2e3,
                  int threads = 1, double endTime = 3e-3) {
  const ParticleModel model = makePlateModel(7, 7, 0.3, 0.3, 0.005, mat);
  Scene sc;
  sc.path = name;
  BoundarySpec b;
  b.type = "clamped";
  b.region.set = "edges";
  sc.boundaries.push_back(b);
  LoadSpec l;
  l.type = "pressure";
  l.params.type = "pressure";
  l.params.numbers["magnitude"] = pressure;
  sc.loads.push_back(l);
  sc.solver.endTime = endTime;
  // The hourglass stiffness follows E (not a model's own stiffness): off, so that the scaling
  // law below holds for the material alone.
  sc.solver.hourglassCoefficient = 0.0;
  sc.output.interval = 2e-5;
  sc.output.historyInterval = 1e-5;
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / (name + std::to_string(::getpid()) + ".h5"))
          .string();
  std::filesystem::remove(path);
  RunOptions o;
  o.resultsPath = path;
  o.threads = threads;
  o.quiet = true;
  PlateRun p;
  p.info = runAnalysis(sc, model, o);
  ResultsReader r(path);
  const int centre = model.particleSets.at("centre").at(0);
  for (std::size_t f = 0; f < r.numFrames(); ++f)
    p.peak = std::max(p.peak, std::fabs(r.frame(f).displacement[3 * centre + 2]));
  p.last = r.frame(r.numFrames() - 1);
  p.history = r.history();
  return p;
}

// A test-only material registered from this file runs a small clamped plate through the
// solver: with the elastic law written out again it gives the j2 model's elastic results bit for
// bit (the same operations in the same order). With half the stiffness a linear plate deflects
// as u(t) = 2 u_E(t/√2): the peak of the step response doubles (measured 2.0003). 1 %: the peak
// sampled every 20 µs of a ~2.8 ms period (< 0.1 %), the membrane stiffening at w/h ~ 0.004 and
// the time step, which the solver takes from E for both (both far below).
TEST(MaterialModels, RegisteredTestMaterialRunsAPlateThroughTheSolver) {
  registerCountingElastic();
  Material j2 = elasticSteel();  // j2 with an infinite yield stress: linear elastic
  Material counting = j2;
  counting.type = "test_counting_elastic";
  counting.parameters["stiffness_factor"] = {1.0};
  const PlateRun a = runPlate(j2, "registry_j2");
  const PlateRun b = runPlate(counting, "registry_counting");
  EXPECT_EQ(a.info.status, "complete");
  EXPECT_EQ(b.info.status, "complete");
  EXPECT_EQ(a.info.steps, b.info.steps);
  ASSERT_EQ(a.last.displacement.size(), b.last.displacement.size());
  for (std::size_t i = 0; i < a.last.displacement.size(); ++i)
    EXPECT_EQ(a.last.displacement[i], b.last.displacement[i]) << i;  // bitwise
  EXPECT_EQ(a.history.internalEnergy, b.history.internalEnergy);
  EXPECT_GT(a.peak, 0.0);
  EXPECT_EQ(a.peak, b.peak);
  counting.parameters["stiffness_factor"] = {0.5};
  const PlateRun c = runPlate(counting, "registry_soft");
  EXPECT_EQ(c.info.status, "complete");
  std::printf("peak centre deflection: E %.6e m, E/2 %.6e m, ratio %.5f\n", a.peak, c.peak,
              c.peak / a.peak);
  EXPECT_NEAR(c.peak / a.peak, 2.0, 0.02);
}

// The tabulated steel with the GL rule tears a clamped plate under 3 MPa: points erode, each with
// every thickness point at ε_f = 0.056 + 0.54 t/l_e or beyond (the plate's l_e = 50 mm, t = 5 mm:
// 0.11), and 1 and 2 threads give the same bits (the registry's calls keep the fixed order).
TEST(MaterialModels, TabulatedSteelWithGlFailureTearsThePlateTheSameOnTwoThreads) {
  Material m = elasticSteel();
  m.name = "ah36";
  m.type = "tabulated";
  m.parameters["flow_curve"] = {0.0, 355e6, 0.02, 400e6, 0.2, 520e6};
  m.cowperSymondsC = 40.4;
  m.cowperSymondsP = 5.0;
  m.failure = "gl";
  m.failureParameters = {{"uniform_strain", 0.056}, {"necking_strain", 0.54}};
  m.failureStrain = 0.056;
  const PlateRun one = runPlate(m, "gl_one", 2e7, 1, 1e-3);
  const PlateRun two = runPlate(m, "gl_two", 2e7, 2, 1e-3);
  EXPECT_EQ(one.info.status, "complete");
  ASSERT_EQ(one.last.displacement.size(), two.last.displacement.size());
  for (std::size_t i = 0; i < one.last.displacement.size(); ++i)
    ASSERT_EQ(one.last.displacement[i], two.last.displacement[i]) << i;
  EXPECT_EQ(one.history.internalEnergy, two.history.internalEnergy);
  const double ef = 0.056 + 0.54 * 0.005 / 0.05;
  std::size_t eroded = 0;
  for (std::size_t s = 0; s < one.last.misesMax.size(); ++s)
    if (one.last.misesMax[s] == 0.0 && one.last.plasticStrainMax[s] > 0.0) {
      ++eroded;
      // Rounding of ε_f in the solver (t/l_e from the cell area): 1e-12.
      EXPECT_GE(one.last.plasticStrainMid[s], ef - 1e-12) << s;
    }
  std::printf("%zu of %zu stress points eroded, energy imbalance %.2e\n", eroded,
              one.last.misesMax.size(), one.info.energyImbalance);
  EXPECT_GT(eroded, 0u);
}

}  // namespace
}  // namespace shiprk
