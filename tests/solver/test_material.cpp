// Tests of the shell J2 return mapping (solver/materials/j2.cpp, docs/material.md).
// Every tolerance is stated with the reason for its size.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "j2.hpp"
#include "shiprk/error.hpp"
#include "shiprk/scene.hpp"

namespace shiprk {
namespace {

Material steel(double ep = 0.0, double hk = 0.0, double c = 0.0, double p = 5.0) {
  Material m;
  m.name = "test_steel";
  m.youngsModulus = 210e9;
  m.poissonRatio = 0.3;
  m.density = 7800.0;
  m.yieldStress = 235e6;
  m.isotropicHardening = ep;
  m.kinematicHardening = hk;
  m.cowperSymondsC = c;
  m.cowperSymondsP = p;
  return m;
}

double yieldStrain(const Material& m) { return m.yieldStress / m.youngsModulus; }

double relF(const Material& m, const MaterialState& s) {
  const double k = flowStress(m, s.plasticStrain, s.plasticStrainRate);
  return yieldFunction(m, s) / (k * k);
}

// One uniaxial-stress step: finds Δε22 (all shears zero) so that σ22 = 0, by Newton on the
// consistent tangent. Returns the info of the accepted step; Δε22 is written to de22.
ReturnMapInfo uniaxialStep(const Material& m, double de11, double dt, MaterialState& state,
                           double* de22Out = nullptr) {
  double de[5] = {de11, -m.poissonRatio * de11, 0, 0, 0};
  for (int it = 0; it < 60; ++it) {
    MaterialState trial = state;
    ReturnMapInfo info = returnMap(m, de, dt, trial);
    // 1e-13 κ0: the return itself is solved to |f|/κ² ~ 1e-13, no point going below.
    if (std::fabs(trial.stress[1]) < 1e-13 * m.yieldStress) {
      state = trial;
      if (de22Out) *de22Out = de[1];
      return info;
    }
    double t[25];
    consistentTangent(m, de, dt, state, t);
    de[1] -= trial.stress[1] / t[6];
  }
  ADD_FAILURE() << "uniaxial driver did not make sigma22 vanish";
  return {};
}

double frobenius(const double a[25]) {
  double s = 0;
  for (int i = 0; i < 25; ++i) s += a[i] * a[i];
  return std::sqrt(s);
}

TEST(Material, MisesStressOfBasicStates) {
  // Exact arithmetic on small integers: tolerance is a few ulp.
  const double uni[5] = {3, 0, 0, 0, 0}, equi[5] = {2, 2, 0, 0, 0}, shear[5] = {0, 0, 1, 0, 0},
               trans[5] = {0, 0, 0, 0, 1}, mixed[5] = {1, -1, 0, 0, 0};
  EXPECT_NEAR(misesStress(uni), 3.0, 1e-15);
  EXPECT_NEAR(misesStress(equi), 2.0, 1e-15);
  EXPECT_NEAR(misesStress(shear), std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(misesStress(trans), std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(misesStress(mixed), std::sqrt(3.0), 1e-15);
}

TEST(Material, ElasticStepIsHookeWithShearCorrection) {
  const Material m = steel();
  const double e = m.youngsModulus, nu = m.poissonRatio, g = e / (2 * (1 + nu));
  const double de[5] = {1e-4, -2e-4, 3e-4, 1e-4, -2e-4};
  MaterialState s;
  const ReturnMapInfo info = returnMap(m, de, 1e-6, s);
  EXPECT_FALSE(info.plastic);
  EXPECT_EQ(info.plasticWork, 0.0);
  // Relative 1e-14: a handful of roundings of products.
  const double cn = e / (1 - nu * nu);
  EXPECT_NEAR(s.stress[0], cn * (de[0] + nu * de[1]), 1e-14 * e * 1e-4);
  EXPECT_NEAR(s.stress[1], cn * (nu * de[0] + de[1]), 1e-14 * e * 1e-4);
  EXPECT_NEAR(s.stress[2], g * de[2], 1e-14 * e * 1e-4);
  EXPECT_NEAR(s.stress[3], 5.0 / 6.0 * g * de[3], 1e-14 * e * 1e-4);
  EXPECT_NEAR(s.stress[4], 5.0 / 6.0 * g * de[4], 1e-14 * e * 1e-4);
  EXPECT_EQ(s.plasticStrain, 0.0);

  Material lin = m;
  lin.yieldStress = std::numeric_limits<double>::infinity();
  MaterialState big;
  const double huge[5] = {0.5, 0.1, 0.2, 0, 0};
  EXPECT_FALSE(returnMap(lin, huge, 1.0, big).plastic);
  EXPECT_NEAR(big.stress[0], cn * (0.5 + nu * 0.1), 1e-14 * cn);
}

TEST(Material, UniaxialYieldsAtKappa0AndHardensWithTangentModulus) {
  const double ep = 2.0e9;
  const Material m = steel(ep);
  const double e = m.youngsModulus, ey = yieldStrain(m);
  MaterialState s;
  // Just below yield: elastic, σ = E ε (relative 1e-12: uniaxial driver tolerance).
  EXPECT_FALSE(uniaxialStep(m, 0.999 * ey, 1.0, s).plastic);
  EXPECT_NEAR(s.stress[0], 0.999 * m.yieldStress, 1e-12 * m.yieldStress);
  // Crossing yield exactly at κ0: from ε = ey on, σ = κ0 + Et (ε − ey).
  EXPECT_FALSE(uniaxialStep(m, 0.0009 * ey, 1.0, s).plastic);
  const double et = e * ep / (e + ep);
  double eps = 0.9999 * ey;
  for (int k = 0; k < 50; ++k) {
    const double de = 0.2 * ey;
    ASSERT_TRUE(uniaxialStep(m, de, 1.0, s).plastic);
    eps += de;
    // Backward Euler is exact for linear hardening on a radial path: 1e-10 relative covers
    // the accumulated σ22 ≈ 0 driver residuals.
    EXPECT_NEAR(s.stress[0], m.yieldStress + et * (eps - ey), 1e-10 * m.yieldStress) << k;
    // Equivalent plastic strain equals the axial plastic strain.
    const double epsP = eps - s.stress[0] / e;
    EXPECT_NEAR(s.plasticStrain, epsP, 1e-10 * ey) << k;
    EXPECT_NEAR(std::fabs(relF(m, s)), 0.0, 1e-10);
  }
}

TEST(Material, LateralPlasticStrainIsIncompressible) {
  const Material m = steel(1e9);
  const double e = m.youngsModulus, nu = m.poissonRatio, ey = yieldStrain(m);
  MaterialState s;
  double e22 = 0, de22 = 0;
  for (int k = 0; k < 20; ++k) {
    uniaxialStep(m, 0.5 * ey, 1.0, s, &de22);
    e22 += de22;
  }
  const double e11 = 10 * ey;
  const double ep11 = e11 - s.stress[0] / e;
  const double ep22 = e22 + nu * s.stress[0] / e;
  // Δεᵖ = Δγ P ξ on a uniaxial ξ gives εᵖ22 = −εᵖ11/2 (volume-preserving with εᵖ33).
  EXPECT_NEAR(ep22, -0.5 * ep11, 1e-10 * ey);
}

TEST(Material, KinematicAndCombinedHardeningSlopes) {
  const double e = 210e9;
  for (const auto& [ep, hk] : {std::pair{0.0, 3e9}, std::pair{1e9, 2e9}}) {
    const Material m = steel(ep, hk);
    const double ey = yieldStrain(m), h = ep + hk, et = e * h / (e + h);
    MaterialState s;
    uniaxialStep(m, ey, 1.0, s);
    double eps = ey;
    for (int k = 0; k < 30; ++k) {
      uniaxialStep(m, 0.3 * ey, 1.0, s);
      eps += 0.3 * ey;
      EXPECT_NEAR(s.stress[0], m.yieldStress + et * (eps - ey), 1e-10 * m.yieldStress);
    }
    // The back stress of a uniaxial path is uniaxial (β22 = 0), Δβ11 = H′ εᵖ11.
    const double epsP = eps - s.stress[0] / e;
    EXPECT_NEAR(s.backStress[0], hk * epsP, 1e-10 * m.yieldStress);
    EXPECT_NEAR(s.backStress[1], 0.0, 1e-10 * m.yieldStress);
  }
}

TEST(Material, PureInPlaneShearYieldsAtKappa0OverSqrt3) {
  const Material m = steel();
  const double g = m.youngsModulus / (2 * (1 + m.poissonRatio));
  const double tauY = m.yieldStress / std::sqrt(3.0), gy = tauY / g;
  MaterialState s;
  double de[5] = {0, 0, 0.9999 * gy, 0, 0};
  EXPECT_FALSE(returnMap(m, de, 1.0, s).plastic);
  de[2] = 0.0002 * gy;
  EXPECT_TRUE(returnMap(m, de, 1.0, s).plastic);
  // Perfect plasticity: τ stays on κ0/√3 (1e-12: return-map tolerance on f is 1e-13).
  EXPECT_NEAR(s.stress[2], tauY, 1e-12 * tauY);
  for (int i : {0, 1, 3, 4}) EXPECT_EQ(s.stress[i], 0.0);
  de[2] = 5 * gy;
  returnMap(m, de, 1.0, s);
  EXPECT_NEAR(s.stress[2], tauY, 1e-12 * tauY);
  // r = γᵖ12/√3 (von Mises equivalent of engineering shear).
  const double gp = (0.9999 + 0.0002 + 5) * gy - s.stress[2] / g;
  EXPECT_NEAR(s.plasticStrain, gp / std::sqrt(3.0), 1e-10 * gy);
}

TEST(Material, TransverseShearYieldsAtKappa0OverSqrt3WithGs) {
  const Material m = steel();
  const double gs = m.shearCorrection * m.youngsModulus / (2 * (1 + m.poissonRatio));
  const double tauY = m.yieldStress / std::sqrt(3.0), gy = tauY / gs;
  for (int comp : {3, 4}) {
    MaterialState s;
    double de[5] = {0, 0, 0, 0, 0};
    de[comp] = 0.9999 * gy;
    EXPECT_FALSE(returnMap(m, de, 1.0, s).plastic);
    EXPECT_NEAR(s.stress[comp], 0.9999 * tauY, 1e-14 * tauY);
    de[comp] = 3.0 * gy;
    EXPECT_TRUE(returnMap(m, de, 1.0, s).plastic);
    EXPECT_NEAR(s.stress[comp], tauY, 1e-12 * tauY);
  }
}

// Checks the backward-Euler equations themselves, not just f = 0: σ = σtrial − C Δγ P ξ,
// β = βn + H′Δγ ξ, Δr = Δγ sqrt(ξᵀPξ), with ξ = σ − β.
void expectDiscreteEquations(const Material& m, const MaterialState& before, const double de[5],
                             const MaterialState& after, const ReturnMapInfo& info) {
  const double e = m.youngsModulus, nu = m.poissonRatio, cn = e / (1 - nu * nu);
  const double g = e / (2 * (1 + nu)), gs = m.shearCorrection * g;
  const double dg = info.deltaGamma;
  double xi[5];
  for (int i = 0; i < 5; ++i) xi[i] = after.stress[i] - after.backStress[i];
  const double pxi[5] = {xi[0] - 0.5 * xi[1], xi[1] - 0.5 * xi[0], 3 * xi[2], 3 * xi[3], 3 * xi[4]};
  double dep[5], ee[5];
  for (int i = 0; i < 5; ++i) {
    dep[i] = dg * pxi[i];
    ee[i] = de[i] - dep[i];
  }
  const double ds[5] = {cn * (ee[0] + nu * ee[1]), cn * (nu * ee[0] + ee[1]), g * ee[2], gs * ee[3],
                        gs * ee[4]};
  double scale = 0;
  for (int i = 0; i < 5; ++i) scale = std::max(scale, std::fabs(before.stress[i] + e * de[i]));
  for (int i = 0; i < 5; ++i) {
    // 1e-12 of the trial-stress scale: the residual carries the cancellation σtrial − CΔεᵖ.
    EXPECT_NEAR(after.stress[i], before.stress[i] + ds[i], 1e-12 * scale) << i;
    EXPECT_NEAR(after.backStress[i], before.backStress[i] + m.kinematicHardening * dg * xi[i],
                1e-12 * scale)
        << i;
  }
  const double dr = dg * misesStress(xi);
  // 1e-12 of Δr, plus the rounding of r itself (Δr can be far below r).
  EXPECT_NEAR(after.plasticStrain - before.plasticStrain, dr,
              1e-12 * dr + 4e-16 * after.plasticStrain);
}

TEST(Material, LargeIncrementsConvergeAndSatisfyTheDiscreteEquations) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Material mats[] = {steel(),
                           steel(2e9),
                           steel(1e9, 2e9),
                           steel(1e9, 1e9, 40.4, 5.0),
                           steel(0, 0, 40.4, 50.8),
                           steel(0, 5e8, 3200, 0.5)};
  for (const Material& m : mats) {
    for (double mult : {1.5, 10.0, 100.0, 1000.0, 1e4}) {
      for (int trial = 0; trial < 20; ++trial) {
        MaterialState before;
        // A prior plastic history so that β, r are not zero.
        const double pre[5] = {3 * yieldStrain(m) * u(rng), 3 * yieldStrain(m) * u(rng),
                               2 * yieldStrain(m) * u(rng), yieldStrain(m) * u(rng),
                               yieldStrain(m) * u(rng)};
        returnMap(m, pre, 1e-4, before);
        double de[5];
        for (double& x : de) x = mult * yieldStrain(m) * u(rng);
        MaterialState after = before;
        const ReturnMapInfo info = returnMap(m, de, 1e-5, after);
        // Below 10 εy a random direction may unload into the elastic range.
        if (mult < 10) {
          if (!info.plastic) continue;
        } else {
          ASSERT_TRUE(info.plastic) << m.cowperSymondsP << " " << mult;
        }
        EXPECT_LT(info.iterations, 100) << m.cowperSymondsP << " " << mult;
        // The tests' bound on f after return, relative to κ².
        EXPECT_LT(std::fabs(relF(m, after)), 1e-10) << m.cowperSymondsP << " " << mult;
        expectDiscreteEquations(m, before, de, after, info);
      }
    }
  }
}

TEST(Material, StiffRateTermConvergesForTinyOverstressAndTinySteps) {
  for (double p : {5.0, 50.8, 1.0, 0.5}) {
    const Material m = steel(250e6, 0.0, 40.4, p);
    for (double dt : {1e-9, 1e-7, 1e-3, 10.0}) {
      for (double over : {1e-9, 1e-5, 1e-2, 1.0, 100.0}) {
        MaterialState s;
        // Uniaxial-stress trial: Cn [1, −ν] = [E, 0], so q_trial = κ0 (1 + over).
        const double de[5] = {yieldStrain(m) * (1 + over),
                              -m.poissonRatio * yieldStrain(m) * (1 + over), 0, 0, 0};
        const ReturnMapInfo info = returnMap(m, de, dt, s);
        ASSERT_TRUE(info.plastic);
        EXPECT_LT(info.iterations, 100) << p << " " << dt << " " << over;
        // On the surface the rate factor equals the overstress, so ṙ = C over^p. Where that is
        // below the smallest double (p = 50.8, over = 1e-9: ṙ ~ 1e-455 1/s) no state can
        // represent the return; then the stress must stay the trial one, f/κ² = 2 over.
        if (m.cowperSymondsC * std::pow(over, p) < 1e-300) {
          EXPECT_NEAR(relF(m, s), over * (2 + over), 1e-12) << p << " " << dt << " " << over;
        } else {
          EXPECT_LT(std::fabs(relF(m, s)), 1e-10) << p << " " << dt << " " << over;
        }
      }
    }
  }
}

TEST(Material, RateFactorDoublesYieldStressAtRateC) {
  // Constant strain rate ε̇ = C, perfectly plastic: the steady state has ṙ = ε̇ and so
  // κ = (1 + 1) κ0 for every p. Backward Euler reproduces the steady state exactly; the
  // transient decays like exp(−t/τ), τ = κ0/(E p C) at the steady state (p ≥ 1) and 2εy/C for
  // p = ½: after 100 yield strains (50 τ at worst) it is below 1e-20.
  for (double p : {0.5, 1.0, 5.0, 50.8}) {
    const Material m = steel(0.0, 0.0, 40.4, p);
    const double ey = yieldStrain(m), c = m.cowperSymondsC;
    const double de = 0.05 * ey, dt = de / c;
    MaterialState s;
    for (int k = 0; k < 2000; ++k) uniaxialStep(m, de, dt, s);
    EXPECT_NEAR(s.stress[0], 2.0 * m.yieldStress, 1e-9 * m.yieldStress) << p;
    EXPECT_NEAR(s.plasticStrainRate, c, 1e-9 * c) << p;
  }
  // The seed's Table 1 steels (scene parser's builtinMaterial).
  for (const char* name : {"normal_steel", "low_alloy_steel"}) {
    Material m = *builtinMaterial(name);
    m.isotropicHardening = 0.0;  // the doubling is of κ0 + Ep r; keep r's share out of it
    const double ey = yieldStrain(m), c = m.cowperSymondsC;
    MaterialState s;
    for (int k = 0; k < 2000; ++k) uniaxialStep(m, 0.05 * ey, 0.05 * ey / c, s);
    EXPECT_NEAR(s.stress[0], 2.0 * m.yieldStress, 1e-9 * m.yieldStress) << name;
  }
}

TEST(Material, SeedTable1SteelsYieldAtTheirKappa0) {
  for (const char* name : {"normal_steel", "low_alloy_steel"}) {
    const Material m = *builtinMaterial(name);
    const double ey = yieldStrain(m);
    MaterialState s;
    EXPECT_FALSE(uniaxialStep(m, 0.9999 * ey, 1.0, s).plastic) << name;
    EXPECT_TRUE(uniaxialStep(m, 0.0002 * ey, 1.0, s).plastic) << name;
    EXPECT_LT(std::fabs(relF(m, s)), 1e-10);
  }
}

TEST(Material, UnloadingFromPlasticStateIsElastic) {
  const double ey = 235e6 / 210e9;
  // Rate independent: any reversal that stays inside the 2κ0-wide elastic range is elastic.
  // Rate dependent (no kinematic share, so the range is centred on 0): the rate-hardened stress
  // lies outside the static surface, so unloading must go below κ0 + Ep r to be elastic.
  struct Case {
    Material m;
    double unload;
  };
  const Case cases[] = {{steel(1e9, 1e9), -0.5 * ey}, {steel(1e9, 0, 40.4, 5.0), -1.5 * ey}};
  for (const Case& c : cases) {
    MaterialState s;
    for (int k = 0; k < 10; ++k) uniaxialStep(c.m, ey, 1e-3, s);
    const double s0 = s.stress[0], r0 = s.plasticStrain;
    ASSERT_GT(r0, 0.0);
    const ReturnMapInfo info = uniaxialStep(c.m, c.unload, 1e-3, s);
    EXPECT_FALSE(info.plastic);
    EXPECT_EQ(s.plasticStrain, r0);
    EXPECT_EQ(s.plasticStrainRate, 0.0);
    // Slope E to the driver's σ22 tolerance (1e-13 κ0 over a 0.5 κ0 step).
    EXPECT_NEAR((s.stress[0] - s0) / c.unload, c.m.youngsModulus, 1e-10 * c.m.youngsModulus);
  }
}

TEST(Material, BauschingerReverseYieldAtSigmaMaxMinusTwoKappa0) {
  const Material m = steel(0.0, 5e9);
  const double ey = yieldStrain(m), k0 = m.yieldStress;
  MaterialState s;
  for (int k = 0; k < 20; ++k) uniaxialStep(m, 0.5 * ey, 1.0, s);
  const double sMax = s.stress[0];
  ASSERT_GT(sMax, 1.2 * k0);
  const double delta = 1e-6;
  // Elastic range on reversal is exactly 2κ0 wide (pure kinematic hardening).
  EXPECT_FALSE(uniaxialStep(m, -2 * ey * (1 - delta), 1.0, s).plastic);
  EXPECT_NEAR(s.stress[0], sMax - 2 * k0 * (1 - delta), 1e-10 * k0);
  EXPECT_TRUE(uniaxialStep(m, -2 * ey * 2 * delta, 1.0, s).plastic);
  // Just past reverse yield the stress is σmax − 2κ0 up to the hardened share of 2δ ey.
  EXPECT_NEAR(s.stress[0], sMax - 2 * k0, 4 * delta * k0);
}

TEST(Material, ConsistentTangentMatchesCentralDifferences) {
  struct Case {
    Material m;
    double pre[5];
    double de[5];
    double dt;
    bool plastic;
  };
  const double ey = 235e6 / 210e9;
  const Case cases[] = {
      {steel(1e9), {0, 0, 0, 0, 0}, {0.3 * ey, 0.1 * ey, 0.2 * ey, 0.1 * ey, 0}, 1.0, false},
      {steel(1e9), {2 * ey, 0, 0, 0, 0}, {ey, 0.2 * ey, 0.3 * ey, 0.1 * ey, 0.2 * ey}, 1.0, true},
      {steel(0.0), {ey, ey, 0.5 * ey, 0, 0}, {3 * ey, -ey, 0.2 * ey, 0.4 * ey, -0.3 * ey}, 1, true},
      {steel(1e9, 3e9), {3 * ey, -ey, ey, 0, 0}, {-5 * ey, 2 * ey, -ey, ey, 0}, 1.0, true},
      {steel(1e9, 1e9, 40.4, 5.0),
       {2 * ey, 0.5 * ey, 0, 0.3 * ey, 0},
       {2 * ey, 0.1 * ey, 0.5 * ey, 0.2 * ey, 0.1 * ey},
       1e-4,
       true},
      {steel(0, 0, 3200, 50.8),
       {ey, 0, 0, 0, 0},
       {50 * ey, -20 * ey, 10 * ey, 0, 5 * ey},
       1e-6,
       true},
      {steel(2e9, 0, 3200, 0.5),
       {ey, 0, 0, 0, 0},
       {20 * ey, 3 * ey, -7 * ey, 2 * ey, 0},
       1e-5,
       true},
  };
  int n = 0;
  for (const Case& c : cases) {
    MaterialState before;
    returnMap(c.m, c.pre, c.dt, before);
    MaterialState probe = before;
    ASSERT_EQ(returnMap(c.m, c.de, c.dt, probe).plastic, c.plastic) << n;
    double t[25], fd[25], diff[25];
    consistentTangent(c.m, c.de, c.dt, before, t);
    const double h = 1e-8;  // strain step: truncation ~h²σ''' and roundoff ~1e-13κ/h both < 1e-9
    for (int j = 0; j < 5; ++j) {
      double dp[5], dm[5];
      for (int k = 0; k < 5; ++k) dp[k] = dm[k] = c.de[k];
      dp[j] += h;
      dm[j] -= h;
      MaterialState sp = before, sm = before;
      returnMap(c.m, dp, c.dt, sp);
      returnMap(c.m, dm, c.dt, sm);
      for (int i = 0; i < 5; ++i) fd[5 * i + j] = (sp.stress[i] - sm.stress[i]) / (2 * h);
    }
    for (int k = 0; k < 25; ++k) diff[k] = t[k] - fd[k];
    EXPECT_LT(frobenius(diff) / frobenius(t), 1e-6) << "case " << n;
    // Associative flow with the Prager-equivalent back stress gives a symmetric tangent.
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < i; ++j)
        EXPECT_NEAR(t[5 * i + j], t[5 * j + i], 1e-12 * frobenius(t)) << n;
    ++n;
  }
}

TEST(Material, PlasticWorkEqualsIntegralOfSigmaDEpsPInUniaxialCycle) {
  // Perfect plasticity, strain 0 → 5εy → −5εy → 5εy in steps of εy/100 (yield points fall on
  // step ends): ∫σ dεᵖ = κ0 (4 + 8 + 8) εy exactly.
  const Material m = steel();
  const double ey = yieldStrain(m), e = m.youngsModulus, k0 = m.yieldStress;
  MaterialState s;
  double work = 0, integral = 0, epPrev = 0, sPrev = 0;
  double eps = 0;
  auto leg = [&](double target) {
    const double de = (target > eps ? 1 : -1) * ey / 100;
    while (std::fabs(target - eps) > 0.5 * ey / 100) {
      work += uniaxialStep(m, de, 1.0, s).plasticWork;
      eps += de;
      const double ep = eps - s.stress[0] / e;
      integral += 0.5 * (sPrev + s.stress[0]) * (ep - epPrev);
      epPrev = ep;
      sPrev = s.stress[0];
    }
  };
  leg(5 * ey);
  leg(-5 * ey);
  leg(5 * ey);
  // 1e-9: the only error is σ22 ≈ 0 driver residual and the rounding of 1500 increments.
  EXPECT_NEAR(work, 20 * k0 * ey, 1e-9 * 20 * k0 * ey);
  EXPECT_NEAR(integral, 20 * k0 * ey, 1e-9 * 20 * k0 * ey);
}

TEST(Material, EnergyBalanceClosesPerStepOnMultiaxialPath) {
  // Trapezoidal strain work = Δ(elastic energy) + plasticWork, per step, for any path.
  const Material m = steel(1e9, 2e9, 40.4, 5.0);
  const double e = m.youngsModulus, nu = m.poissonRatio, g = e / (2 * (1 + nu));
  const double gs = m.shearCorrection * g, ey = yieldStrain(m);
  auto elasticEnergy = [&](const double s[5]) {
    const double ee0 = (s[0] - nu * s[1]) / e, ee1 = (s[1] - nu * s[0]) / e;
    return 0.5 * (s[0] * ee0 + s[1] * ee1 + s[2] * s[2] / g + (s[3] * s[3] + s[4] * s[4]) / gs);
  };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MaterialState s;
  double totalWork = 0, totalPlastic = 0;
  for (int k = 0; k < 200; ++k) {
    double de[5];
    for (double& x : de) x = 0.7 * ey * u(rng);
    const MaterialState before = s;
    const ReturnMapInfo info = returnMap(m, de, 1e-4, s);
    double w = 0;
    for (int i = 0; i < 5; ++i) w += 0.5 * (before.stress[i] + s.stress[i]) * de[i];
    const double balance = w - (elasticEnergy(s.stress) - elasticEnergy(before.stress));
    // Per-step identity up to rounding on the scale κ0 εy.
    EXPECT_NEAR(balance, info.plasticWork, 1e-10 * m.yieldStress * ey) << k;
    totalWork += w;
    totalPlastic += info.plasticWork;
  }
  EXPECT_GT(totalPlastic, 0.0);
  EXPECT_NEAR(totalWork - elasticEnergy(s.stress), totalPlastic, 1e-9 * std::fabs(totalPlastic));
}

TEST(Material, RateIndependentWhenCIsZero) {
  const Material m = steel(1e9, 1e9, 0.0, 5.0);
  const double ey = yieldStrain(m);
  MaterialState a, b;
  const double de[5] = {3 * ey, -ey, ey, 0.5 * ey, 0.2 * ey};
  for (int k = 0; k < 5; ++k) {
    returnMap(m, de, 1e-8, a);
    returnMap(m, de, 10.0, b);
  }
  // Same arithmetic path: bitwise equal (dt only enters ṙ).
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a.stress[i], b.stress[i]);
    EXPECT_EQ(a.backStress[i], b.backStress[i]);
  }
  EXPECT_EQ(a.plasticStrain, b.plasticStrain);
  EXPECT_GT(a.plasticStrainRate, b.plasticStrainRate);
  // And the rate-dependent material is stronger at the fast rate.
  const Material mr = steel(1e9, 1e9, 40.4, 5.0);
  MaterialState c;
  for (int k = 0; k < 5; ++k) returnMap(mr, de, 1e-8, c);
  EXPECT_GT(misesStress(c.stress), misesStress(a.stress));
}

TEST(Material, BadInputThrowsShiprkError) {
  const Material m = steel(1e9, 0, 40.4, 5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double de[5] = {1e-2, 0, 0, 0, 0};
  MaterialState s;
  EXPECT_THROW(returnMap(m, de, -1e-6, s), Error);
  EXPECT_THROW(returnMap(m, de, nan, s), Error);
  EXPECT_THROW(returnMap(m, de, std::numeric_limits<double>::infinity(), s), Error);
  const double bad[5] = {1e-3, nan, 0, 0, 0};
  EXPECT_THROW(returnMap(m, bad, 1e-6, s), Error);
  MaterialState sick;
  sick.stress[2] = nan;
  EXPECT_THROW(returnMap(m, de, 1e-6, sick), Error);
  // A plastic step of a rate-dependent material needs a positive dt; an elastic one does not.
  EXPECT_THROW(returnMap(m, de, 0.0, s), Error);
  const double small[5] = {1e-6, 0, 0, 0, 0};
  EXPECT_NO_THROW(returnMap(m, small, 0.0, s));
  Material wrong = m;
  wrong.youngsModulus = -1;
  EXPECT_THROW(returnMap(wrong, small, 1e-6, s), Error);
  wrong = m;
  wrong.poissonRatio = 0.5;
  EXPECT_THROW(returnMap(wrong, small, 1e-6, s), Error);
  wrong = m;
  wrong.cowperSymondsP = 0;
  EXPECT_THROW(returnMap(wrong, small, 1e-6, s), Error);
  wrong = m;
  wrong.isotropicHardening = -1e9;
  EXPECT_THROW(returnMap(wrong, small, 1e-6, s), Error);
  double t[25];
  EXPECT_THROW(consistentTangent(m, de, -1.0, MaterialState{}, t), Error);
  try {
    returnMap(m, de, -2.0, s);
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("dt"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace shiprk
