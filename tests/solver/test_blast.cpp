// Blast-load laws (solver/src/blast.hpp, docs/loads.md). Reference numbers are hand-computed
// from the printed formulas with W^{1/3} and R0 worked out separately;
// relative tolerance 1e-6 unless stated (the hand values carry 7 significant digits).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "blast.hpp"
#include "shiprk/error.hpp"

namespace shiprk::blast {
namespace {

constexpr double kRel = 1e-6;

// 100 kg TNT: W^{1/3} = 4.641589 m·kg^{-1/3}·kg^{1/3}, R0 = (300/(4π·1600))^{1/3} = 0.2461863 m.
constexpr double kW = 100.0;
constexpr double kR0 = 0.2461863;

UnderwaterShock shock100(const Vec3& at) {
  UnderwaterShock s;
  s.chargeMass = kW;
  s.charge = at;
  return s;
}

void expectRel(double actual, double expected, double rel = kRel) {
  EXPECT_NEAR(actual, expected, rel * std::abs(expected)) << "expected " << expected;
}

std::string errorOf(const auto& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

TEST(Blast, ChargeRadius) {
  expectRel(chargeRadius(kW), kR0);
  // The notes' shorthand R0 = 0.0530 W^{1/3}: (3/(4π·1600))^{1/3} = 0.05303922.
  expectRel(chargeRadius(1.0), 0.05303922);
}

TEST(Blast, ZamyshlyaevFarBranchAt10m) {
  // R/R0 = 40.62: 52.27e6 (4.641589/10)^1.13 = 21.95765 MPa; θ = 0.084e-3·4.641589·2.154435^0.23.
  const auto s = shock100({0, 0, 0});
  const ShockPeak p = s.peakAndDecay(10.0);
  expectRel(p.peak, 2.195765e7);
  expectRel(p.decay, 4.651710e-4);
}

TEST(Blast, ZamyshlyaevAt3mIsJustInTheFarBranch) {
  // 3 m is 12.19 R0 for 100 kg, just past the break at 12 R0 = 2.954 m: far branch.
  const auto s = shock100({0, 0, 0});
  expectRel(s.peakAndDecay(3.0).peak, 8.559311e7);
  expectRel(s.peakAndDecay(3.0).decay, 3.526554e-4);
}

TEST(Blast, ZamyshlyaevNearBranchAt2_5m) {
  // 2.5 m is 10.15 R0: 44.1e6 (4.641589/2.5)^1.5 = 111.5652 MPa.
  const auto s = shock100({0, 0, 0});
  expectRel(s.peakAndDecay(2.5).peak, 1.115652e8);
  expectRel(s.peakAndDecay(2.5).decay, 3.381729e-4);
}

TEST(Blast, JumpAtTwelveChargeRadiiIsDocumented) {
  // The two ZY fits do not meet exactly: at R = 12 R0, far/near = 1.002794 (a 0.28% step up),
  // docs/loads.md. The decay law is one formula and is continuous.
  const auto s = shock100({0, 0, 0});
  const double R12 = 12.0 * s.chargeRadius();
  const ShockPeak below = s.peakAndDecay(R12);  // 12 R0 belongs to the 6–12 branch
  const ShockPeak above = s.peakAndDecay(R12 * (1.0 + 1e-12));
  expectRel(below.peak, 8.685024e7);
  expectRel(above.peak / below.peak, 1.002794, 1e-6);
  expectRel(above.decay, below.decay, 1e-10);
}

TEST(Blast, ColeFarField) {
  // 52.16e6 (0.4641589)^1.13 = 21.91144 MPa; θ = 0.0922e-3·4.641589·(0.4641589)^−0.22.
  expectRel(colePeak(kW, 10.0), 2.191144e7);
  expectRel(coleDecay(kW, 10.0), 5.066767e-4);
  auto s = shock100({0, 0, 0});
  s.law = ShockLaw::kCole;
  expectRel(s.peakAndDecay(10.0).peak, 2.191144e7);
  // Cole and ZY far branch differ only in the coefficient (52.16 vs 52.27): 0.21%.
  expectRel(zyPeakFar(kW, 10.0) / colePeak(kW, 10.0), 52.27 / 52.16, 1e-12);
}

TEST(Blast, DecayConstant) {
  // p falls by e over θ and by e² over 2θ after arrival, and is 0 before.
  const auto s = shock100({0, 0, 0});
  const ShockPeak pk = s.peakAndDecay(10.0);
  const double ta = 1e-3;
  EXPECT_EQ(shockPressure(ta - 1e-9, pk.peak, pk.decay, ta), 0.0);
  expectRel(shockPressure(ta, pk.peak, pk.decay, ta), pk.peak, 1e-14);
  expectRel(shockPressure(ta + pk.decay, pk.peak, pk.decay, ta), pk.peak / std::exp(1.0), 1e-12);
  expectRel(shockPressure(ta + 2 * pk.decay, pk.peak, pk.decay, ta), pk.peak / std::exp(2.0),
            1e-12);
  // θ grows as R^0.23: doubling the standoff multiplies it by 2^0.23 = 1.172835.
  expectRel(zyDecay(kW, 20.0) / zyDecay(kW, 10.0), 1.172835, 1e-6);
}

TEST(Blast, NearFieldExtendsTheSixToTwelveLawAndWarns) {
  const auto s = shock100({0, 0, 0});
  // 1 m = 4.06 R0: 44.1e6 (4.641589)^1.5 = 441.0 MPa (W^{1/3}/R)^1.5 with R = 1 → 44.1e6·10.0.
  const double R = 1.0;
  expectRel(s.peakAndDecay(R).peak, 44.1e6 * std::pow(std::cbrt(kW), 1.5));
  expectRel(s.peakAndDecay(R).peak, 4.41e8, 1e-6);
  expectRel(s.peakAndDecay(R).decay, 2.739130e-4);
  const std::string w = s.standoffWarning(R);
  EXPECT_NE(w.find("near field"), std::string::npos) << w;
  EXPECT_NE(w.find("Ming"), std::string::npos) << w;
  EXPECT_NE(w.find("4.062 charge radii"), std::string::npos) << w;
  EXPECT_TRUE(s.standoffWarning(1.5).empty());  // 6.09 R0: far-field laws apply
  EXPECT_THROW(nearFieldLaw("ming2016"), Error);
}

TEST(Blast, StandoffOutsideTheLawsIsAnError) {
  const auto s = shock100({0, 0, 0});
  const std::string close = errorOf([&] { s.peakAndDecay(0.4); });
  EXPECT_NE(close.find("0.4 m = 1.625 charge radii"), std::string::npos) << close;
  EXPECT_NE(close.find("2 ≤ R/R0 ≤ 240"), std::string::npos) << close;
  const std::string far = errorOf([&] { s.peakAndDecay(60.0); });
  EXPECT_NE(far.find("243.7 charge radii"), std::string::npos) << far;
  EXPECT_NO_THROW(s.peakAndDecay(2.0 * s.chargeRadius() * (1 + 1e-9)));
  EXPECT_NO_THROW(s.peakAndDecay(240.0 * s.chargeRadius() * (1 - 1e-9)));
  EXPECT_THROW(s.peakAndDecay(240.0 * s.chargeRadius() * (1 + 1e-9)), Error);
  EXPECT_THROW(s.peakAndDecay(2.0 * s.chargeRadius() * (1 - 1e-9)), Error);
}

TEST(Blast, CabinPeakOnNearestShellPoint) {
  // Peng et al. (2019), Section 4.5: 44.1e6 (0.2714/0.25)^1.51 ≈ 50 MPa at the shell point 0.25 m
  // from x_c. With W^{1/3} = 0.02^{1/3} = 0.2714418 exactly: 49.93453 MPa.
  const CabinBlast b;
  const Vec3 nearest{0.7, 0.0, 0.75};
  expectRel(b.pressure(nearest, 0.0), 4.993453e7);
  EXPECT_NEAR(b.pressure(nearest, 0.0), 50e6, 0.2e6);
  expectRel(b.pressure(nearest, b.decayTime), 4.993453e7 / std::exp(1.0));
  EXPECT_EQ(b.pressure(nearest, -1e-9), 0.0);
  // Falls as R^−1.51: at twice the standoff, 2^−1.51 = 0.3511112 of the peak.
  expectRel(b.pressureAtStandoff(0.5, 0.0) / b.pressureAtStandoff(0.25, 0.0), 0.3511112);
}

TEST(Blast, CabinFromSceneParams) {
  ParamSet p;
  p.type = "cabin_blast";
  p.vectors["charge_position"] = {1.0, 2.0, 3.0};
  p.numbers["exponent"] = 1.5;
  const CabinBlast b = CabinBlast::fromParams(p);
  EXPECT_EQ(b.charge[1], 2.0);
  EXPECT_EQ(b.exponent, 1.5);
  EXPECT_EQ(b.peakPressure, 44.1e6);  // default
  EXPECT_EQ(b.chargeMass, 0.02);
}

TEST(Blast, CabinChargeOnThePlatingIsAnError) {
  ParticleModel m;
  m.x = {0.7, 0.0};
  m.y = {0.01, 0.0};
  m.z = {0.75, 0.0};
  CabinBlast b;
  b.charge = {0.7, 0.0, 0.75};  // 1 cm from particle 0; R0 of 20 g is 1.44 cm
  const std::string e = errorOf([&] { b.checkCharge(m); });
  EXPECT_NE(e.find("particle 0"), std::string::npos) << e;
  EXPECT_NE(e.find("R0 = 0.0144 m"), std::string::npos) << e;
  b.charge = {0.7, 0.25, 0.75};
  EXPECT_NO_THROW(b.checkCharge(m));
}

// --- box hull --------------------------------------------------------------------------------

/// A closed box hull [0, 10] × [0, 4] × [0, 3] m, unit cells on each face, stress points at the
/// cell centres with OUTWARD normals (the hull fiber convention); particles at the cell corners.
struct BoxHull {
  StressPoints points;
  ParticleModel model;
  std::vector<std::string> face;  ///< per stress point: "bottom", "deck", "x0", "x1", "y0", "y1"
};

BoxHull makeBoxHull() {
  BoxHull h;
  const double L[3] = {10, 4, 3};
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const std::string name = axis == 2 ? (side ? "deck" : "bottom")
                                         : std::string(axis ? "y" : "x") + (side ? "1" : "0");
      for (int i = 0; i < static_cast<int>(L[a]); ++i)
        for (int j = 0; j < static_cast<int>(L[b]); ++j) {
          double x[3], n[3] = {0, 0, 0};
          x[axis] = side * L[axis];
          x[a] = i + 0.5;
          x[b] = j + 0.5;
          n[axis] = side ? 1.0 : -1.0;
          h.points.x.push_back(x[0]);
          h.points.y.push_back(x[1]);
          h.points.z.push_back(x[2]);
          h.points.weight.push_back(1.0);
          for (int d = 0; d < 3; ++d) h.points.e3.push_back(n[d]);
          h.face.push_back(name);
          for (double di : {-0.5, 0.5})
            for (double dj : {-0.5, 0.5}) {
              double p[3] = {x[0], x[1], x[2]};
              p[a] += di;
              p[b] += dj;
              h.model.x.push_back(p[0]);
              h.model.y.push_back(p[1]);
              h.model.z.push_back(p[2]);
            }
        }
    }
  return h;
}

TEST(BlastMask, ChargeBelowLoadsOnlyTheBottom) {
  const BoxHull h = makeBoxHull();
  auto s = shock100({5.0, 2.0, -3.0});
  s.waterline = 2.0;
  const ShockCells c = planUnderwaterShock(s, h.points, {}, h.model);
  ASSERT_EQ(c.size(), 40u);  // the 10 × 4 bottom cells, nothing else
  for (const int k : c.cells) EXPECT_EQ(h.face[k], "bottom");
  // Nearest bottom cell centres are (4.5|5.5, 1.5|2.5, 0): R = sqrt(0.5 + 9).
  expectRel(c.minStandoff, std::sqrt(9.5), 1e-14);
  EXPECT_TRUE(c.warning.empty()) << c.warning;
}

TEST(BlastMask, ChargeAbeamLoadsTheWetSideOnly) {
  const BoxHull h = makeBoxHull();
  auto s = shock100({5.0, -3.0, 1.0});  // off the y = 0 side, between keel and waterline
  s.waterline = 2.0;
  const ShockCells c = planUnderwaterShock(s, h.points, {}, h.model);
  int side = 0, bottom = 0;
  for (const int k : c.cells) {
    EXPECT_LT(h.points.z[k], 2.0) << "dry cell loaded: " << h.face[k];
    if (h.face[k] == "y0")
      ++side;
    else if (h.face[k] == "bottom")
      ++bottom;
    else
      ADD_FAILURE() << "cell on face " << h.face[k] << " does not face the charge";
  }
  // y0 side: 10 × 2 of its 10 × 3 cells lie below z = 2. The bottom's normal −z faces a charge
  // at z = 1 > 0 not at all (n·(c − x) = −1 < 0).
  EXPECT_EQ(side, 20);
  EXPECT_EQ(bottom, 0);
  // loadsCell by hand: the y0 cell at z = 2.5 faces the charge but is dry.
  EXPECT_FALSE(loadsCell({5.5, 0, 2.5}, {0, -1, 0}, s.charge, s.waterline));
  EXPECT_TRUE(loadsCell({5.5, 0, 1.5}, {0, -1, 0}, s.charge, s.waterline));
  EXPECT_FALSE(loadsCell({5.5, 4, 1.5}, {0, 1, 0}, s.charge, s.waterline));  // far side
}

TEST(BlastMask, RegionMaskRestricts) {
  const BoxHull h = makeBoxHull();
  auto s = shock100({5.0, 2.0, -3.0});
  std::vector<char> region(h.points.size(), 0);
  for (std::size_t k = 0; k < region.size(); ++k)
    region[k] = h.face[k] == "bottom" && h.points.x[k] < 5.0;
  const ShockCells c = planUnderwaterShock(s, h.points, region, h.model);
  EXPECT_EQ(c.size(), 20u);
}

TEST(BlastMask, ArrivalTimesAlongALine) {
  // A line of bottom cells y = 2.5 is not quite under the charge (y = 2): R² = (x−5)² + 0.25 + 9.
  const BoxHull h = makeBoxHull();
  auto s = shock100({5.0, 2.0, -3.0});
  const ShockCells c = planUnderwaterShock(s, h.points, {}, h.model);
  const double rmin = std::sqrt(9.5);
  int checked = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const int p = c.cells[k];
    if (h.points.y[p] != 2.5) continue;
    const double dx = h.points.x[p] - 5.0;
    const double R = std::sqrt(dx * dx + 0.25 + 9.0);
    expectRel(c.standoff[k], R, 1e-14);
    EXPECT_NEAR(c.arrival[k], (R - rmin) / 1500.0, 1e-15);
    EXPECT_EQ(c.pressure(k, c.arrival[k] - 1e-9), 0.0);
    expectRel(c.pressure(k, c.arrival[k]), s.peakAndDecay(R).peak, 1e-12);
    ++checked;
  }
  EXPECT_EQ(checked, 10);
  // The first loaded cell is loaded at t = 0.
  double first = 1.0;
  for (double ta : c.arrival) first = std::min(first, ta);
  EXPECT_EQ(first, 0.0);
}

TEST(BlastMask, ChargeInsideTheHullIsAnError) {
  const BoxHull h = makeBoxHull();
  auto s = shock100({5.0, 2.0, 1.0});  // in the box, below the waterline
  s.waterline = 2.0;
  const std::string e = errorOf([&] { planUnderwaterShock(s, h.points, {}, h.model); });
  EXPECT_NE(e.find("dry side"), std::string::npos) << e;
}

TEST(BlastMask, ChargeTouchingTheHullIsAnError) {
  const BoxHull h = makeBoxHull();
  auto s = shock100({5.0, 2.0, -0.1});  // 0.1 m below the bottom particle at (5, 2, 0)
  const std::string e = errorOf([&] { planUnderwaterShock(s, h.points, {}, h.model); });
  EXPECT_NE(e.find("inside the structure or touches it"), std::string::npos) << e;
  EXPECT_NE(e.find("0.1 m = 0.4062 charge radii"), std::string::npos) << e;
}

TEST(BlastMask, ChargeTooCloseIsAnError) {
  const BoxHull h = makeBoxHull();
  // 0.4 m under the cell centre (4.5, 1.5, 0): the nearest particles (the cell's corners) are
  // 0.81 m off, outside R0, but the cell is at 0.4 m = 1.625 R0 < 2 R0.
  auto s = shock100({4.5, 1.5, -0.4});
  const std::string e = errorOf([&] { planUnderwaterShock(s, h.points, {}, h.model); });
  EXPECT_NE(e.find("too close"), std::string::npos) << e;
  EXPECT_NE(e.find("1.625 charge radii"), std::string::npos) << e;
}

TEST(BlastMask, NearFieldStandoffWarns) {
  const BoxHull h = makeBoxHull();
  auto s = shock100({4.5, 1.5, -1.0});  // 1 m = 4.06 R0 under a cell centre
  const ShockCells c = planUnderwaterShock(s, h.points, {}, h.model);
  EXPECT_NE(c.warning.find("near field"), std::string::npos) << c.warning;
}

TEST(BlastMask, ChargeTooFarIsAnError) {
  const BoxHull h = makeBoxHull();
  auto s = shock100({5.0, 2.0, -100.0});
  const std::string e = errorOf([&] { planUnderwaterShock(s, h.points, {}, h.model); });
  EXPECT_NE(e.find("beyond the 240 R0"), std::string::npos) << e;
  EXPECT_NE(e.find("box:"), std::string::npos) << e;
}

TEST(BlastMask, ChargeAboveTheWaterlineIsAnError) {
  const BoxHull h = makeBoxHull();
  auto s = shock100({5.0, -3.0, 2.5});
  s.waterline = 2.0;
  const std::string e = errorOf([&] { planUnderwaterShock(s, h.points, {}, h.model); });
  EXPECT_NE(e.find("not below the waterline"), std::string::npos) << e;
}

TEST(Blast, UnderwaterFromSceneParams) {
  ParamSet p;
  p.type = "underwater_shock";
  p.file = "ship.yaml";
  p.line = 7;
  p.numbers["charge_mass"] = 100;
  p.vectors["charge_position"] = {71, 0, -10};
  p.lines["charge_position"] = 9;
  p.numbers["waterline"] = 4.5;
  p.strings["near_field"] = "extend";
  const UnderwaterShock s = UnderwaterShock::fromParams(p);
  EXPECT_EQ(s.waterline, 4.5);
  EXPECT_EQ(s.soundSpeed, 1500.0);
  EXPECT_EQ(s.chargeDensity, 1600.0);
  EXPECT_FALSE(s.fsi);
  const std::string e = errorOf([&] { s.peakAndDecay(0.1); });
  EXPECT_EQ(e.rfind("ship.yaml:9: loads.underwater_shock.charge_position:", 0), 0u) << e;
  p.strings["near_field"] = "ming";
  p.lines["near_field"] = 12;
  const std::string bad = errorOf([&] { UnderwaterShock::fromParams(p); });
  EXPECT_EQ(bad.rfind("ship.yaml:12: loads.underwater_shock.near_field:", 0), 0u) << bad;
}

TEST(Blast, TaylorPlaneWaveLimits) {
  const double pinc = 2.0e7;
  // Rigid wall: the wave doubles.
  EXPECT_EQ(taylorPressure(pinc, 0.0), 2.0 * pinc);
  // A plate moving with the incident wave's particle velocity p/(ρc) feels only p_inc.
  expectRel(taylorPressure(pinc, pinc / (kWaterDensity * kWaterSoundSpeed)), pinc, 1e-14);
  // Faster than 2 p/(ρc): tension, which water at depth cannot carry below its vapour pressure.
  const double v = 3.0 * pinc / (kWaterDensity * kWaterSoundSpeed);
  EXPECT_LT(taylorPressure(pinc, v), 0.0);
  const double floor = cavitationOverpressure(10.0);
  // p_v − (p_atm + ρ g d) = 2340 − (101325 + 1025·9.81·10) = −199537.5 Pa.
  expectRel(floor, -199537.5, 1e-12);
  EXPECT_EQ(cavitationCut(taylorPressure(pinc, v), floor), floor);
  EXPECT_EQ(cavitationCut(1.0e5, floor), 1.0e5);
  EXPECT_EQ(cavitationCut(-5.0, 0.0), 0.0);  // the conservative no-tension cut
}

}  // namespace
}  // namespace shiprk::blast
