// Blast loads of the seed's ship examples, as pure functions: the cabin impact pressure (seed
// Eq. 70) and the underwater shock wave of Zamyshlyaev & Yakovlev (1973)
// with Cole's (1948) far-field law as an alternative, the
// wetted-and-facing surface test, and Taylor's plane-wave fluid–structure term. Formulas, units,
// validity ranges and every choice made here are in docs/loads.md.
//
// Sign convention (docs/loads.md §1): every pressure returned here is a positive overpressure
// [Pa] acting on the face of the plating that looks at the charge, so the force it makes on a
// cell of area a points away from the charge: f = −p n a with n the unit normal that faces the
// charge (for the hull, the outward fiber). In loads.cpp's convention (f = p_signed n a along
// the fiber) that is p_signed = −p on an outward-fibered hull.
//
// Nothing here allocates after set-up: planUnderwaterShock() precomputes per loaded cell the
// peak, decay and arrival time, and ShockCells::pressure() is one exp() per cell and step.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "shiprk/model.hpp"
#include "shiprk/scene.hpp"
#include "stress_points.hpp"

namespace shiprk::blast {

constexpr double kTntDensity = 1600.0;       ///< ρ_TNT [kg/m³], cast TNT
constexpr double kWaterDensity = 1025.0;     ///< ρ_w [kg/m³], sea water
constexpr double kWaterSoundSpeed = 1500.0;  ///< c_w [m/s]
constexpr double kAtmosphere = 101325.0;     ///< [Pa]
constexpr double kVapourPressure = 2.34e3;   ///< of water at 20 °C [Pa]

/// Validity limits of the underwater laws in charge radii R/R0.
constexpr double kNearFieldMin = 2.0;    ///< below: contact/bubble regime, no law here
constexpr double kNearFieldMax = 6.0;    ///< [2, 6): near field (replaceable law)
constexpr double kZyBranchBreak = 12.0;  ///< ZY: 1.5 power up to here, 1.13 power beyond
constexpr double kFarFieldMax = 240.0;   ///< beyond: no law here

/// Radius [m] of a sphere of W [kg] of explosive of density rho [kg/m³]: (3W/(4πρ))^{1/3}.
double chargeRadius(double chargeMass, double density = kTntDensity);

// ---------------------------------------------------------------------------------------------
// Cabin impact pressure (seed Eq. 70 as read in the notes)
// ---------------------------------------------------------------------------------------------

/// p(x, t) = P exp(−t/θ) (W^{1/3}/|x − x_c|)^α for t ≥ 0, 0 before; no arrival delay (the seed
/// applies it at once everywhere). Defaults are the seed's; α = 1.51 kept as printed (probably
/// Zamyshlyaev's 1.5). The field names follow the scene keys of `cabin_blast`.
struct CabinBlast {
  Vec3 charge{0.7, 0.25, 0.75};  ///< charge_position x_c [m]
  double chargeMass = 0.02;      ///< charge_mass W [kg TNT]
  double peakPressure = 44.1e6;  ///< peak_pressure P [Pa]
  double decayTime = 2.84e-5;    ///< decay_time θ [s]
  double exponent = 1.51;        ///< exponent α [-]
  std::string file;              ///< scene file, for messages
  int line = 0;                  ///< line of charge_position, for messages

  /// Reads the resolved `cabin_blast` keys (scene defaults where a key is absent).
  static CabinBlast fromParams(const ParamSet& params);
  /// Overpressure [Pa] at standoff R > 0 [m] and time t [s].
  double pressureAtStandoff(double standoff, double t) const {
    if (t < 0.0) return 0.0;
    return peakPressure * std::exp(-t / decayTime) *
           std::pow(std::cbrt(chargeMass) / standoff, exponent);
  }
  /// Overpressure [Pa] at point x [m] and time t [s].
  double pressure(const Vec3& x, double t) const;
  /// Throws shiprk::Error if a particle lies within one charge radius (TNT density) of the
  /// charge: the formula is singular there and a charge on the plating is an input error.
  void checkCharge(const ParticleModel& model) const;
};

// ---------------------------------------------------------------------------------------------
// Underwater shock wave
// ---------------------------------------------------------------------------------------------

/// Pure laws, W [kg TNT], R [m]; no range checks (UnderwaterShock does those).
/// Zamyshlyaev–Yakovlev peak [Pa], 6 ≤ R/R0 ≤ 12: 44.1e6 (W^{1/3}/R)^1.5.
double zyPeakNear(double chargeMass, double standoff);
/// Zamyshlyaev–Yakovlev peak [Pa], 12 < R/R0 ≤ 240: 52.27e6 (W^{1/3}/R)^1.13.
double zyPeakFar(double chargeMass, double standoff);
/// Zamyshlyaev–Yakovlev decay constant [s]: 0.084e-3 W^{1/3} (R/W^{1/3})^0.23.
double zyDecay(double chargeMass, double standoff);
/// Cole (1948) peak [Pa]: 52.16e6 (W^{1/3}/R)^1.13.
double colePeak(double chargeMass, double standoff);
/// Cole (1948) decay constant [s]: 0.0922e-3 W^{1/3} (W^{1/3}/R)^−0.22.
double coleDecay(double chargeMass, double standoff);

/// One power-law branch, for ratioMin ≤ R/R0 ≤ ratioMax:
///   Pm = peakCoefficient (W^{1/3}/R)^peakExponent [Pa],
///   θ  = decayCoefficient W^{1/3} (R/W^{1/3})^decayExponent [s].
struct ShockBranch {
  double ratioMin, ratioMax;
  double peakCoefficient, peakExponent;
  double decayCoefficient, decayExponent;
};

/// A replaceable law for the near field 2 ≤ R/R0 < 6 (the seed's Ming et al. 2016 formula could
/// not be recovered): branches in increasing R/R0 covering [2, 6), a name (the scene's
/// `near_field` value) and the warning to give when it is used.
struct NearFieldLaw {
  std::string name;
  std::string source;
  std::vector<ShockBranch> branches;
  std::string uncertainty;  ///< why the numbers are uncertain, worded for the user
};

/// The built-in near-field laws by `near_field` name: "extend" (the 6–12 R0 ZY law continued
/// inward to 2 R0, peak and decay). Throws shiprk::Error for an unknown name.
const NearFieldLaw& nearFieldLaw(const std::string& name);

enum class ShockLaw { kZamyshlyaevYakovlev, kCole };

/// Peak pressure and decay constant at one standoff.
struct ShockPeak {
  double peak = 0.0;   ///< Pm [Pa]
  double decay = 0.0;  ///< θ [s]
};

/// Incident pressure history [Pa]: Pm exp(−(t − t_a)/θ) for t ≥ t_a, 0 before.
inline double shockPressure(double t, double peak, double decay, double arrival) {
  return t < arrival ? 0.0 : peak * std::exp(-(t - arrival) / decay);
}

/// An underwater charge: what `underwater_shock` in a scene says. Far field (R/R0 ≥ 6) by the
/// chosen law, near field [2, 6) by the named NearFieldLaw; outside [2, 240] R0 an error.
struct UnderwaterShock {
  double chargeMass = 0.0;  ///< charge_mass W [kg TNT]
  Vec3 charge{};            ///< charge_position x_c [m]
  /// waterline: z of the free surface [m]; cells above it are dry. Absent = fully submerged.
  double waterline = std::numeric_limits<double>::infinity();
  double soundSpeed = kWaterSoundSpeed;           ///< sound_speed c_w [m/s]
  double chargeDensity = kTntDensity;             ///< charge_density ρ_TNT [kg/m³]
  std::string nearField = "extend";               ///< near_field law name
  ShockLaw law = ShockLaw::kZamyshlyaevYakovlev;  ///< no scene key: set in code
  bool fsi = false;                               ///< fsi: Taylor plane-wave term (taylorPressure)
  /// cavitation: with fsi, the total pressure is cut at cavitationOverpressure(depth below the
  /// waterline; 0 where there is none): water cannot pull the plating back harder than that.
  bool cavitation = true;
  double waterDensity = kWaterDensity;  ///< water_density ρ_w [kg/m³], for fsi
  std::string file;                     ///< scene file, for messages
  int line = 0;                         ///< line of charge_position, for messages

  /// Reads the resolved `underwater_shock` keys; throws shiprk::Error (file:line) for an
  /// unknown near_field law.
  static UnderwaterShock fromParams(const ParamSet& params);
  /// R0 [m].
  double chargeRadius() const { return blast::chargeRadius(chargeMass, chargeDensity); }
  /// Peak and decay at standoff R [m]; throws shiprk::Error outside 2 ≤ R/R0 ≤ 240, naming R in
  /// m and in charge radii and the valid range.
  ShockPeak peakAndDecay(double standoff) const;
  /// The near-field warning for standoff R (empty for R/R0 ≥ 6).
  std::string standoffWarning(double standoff) const;
  /// Incident pressure [Pa] at standoff R, time t, with the first loaded point at minStandoff.
  double pressure(double standoff, double t, double minStandoff) const;
};

// ---------------------------------------------------------------------------------------------
// Wetted, facing surface
// ---------------------------------------------------------------------------------------------

/// Below the waterline (strictly): z < waterline.
inline bool isWetted(const Vec3& x, double waterline) { return x[2] < waterline; }
/// The normal n at x faces the charge c: n·(c − x) > 0 (grazing cells, = 0, are not loaded).
inline bool facesCharge(const Vec3& x, const Vec3& normal, const Vec3& charge) {
  return normal[0] * (charge[0] - x[0]) + normal[1] * (charge[1] - x[1]) +
             normal[2] * (charge[2] - x[2]) >
         0.0;
}
/// A cell with centroid x and OUTWARD normal n (the hull's fiber) is loaded by an underwater
/// charge at c iff it is wet and faces the charge.
inline bool loadsCell(const Vec3& centroid, const Vec3& outwardNormal, const Vec3& charge,
                      double waterline) {
  return isWetted(centroid, waterline) && facesCharge(centroid, outwardNormal, charge);
}

/// The stress points (reference centroids, e3 = fiber normal) that an underwater charge loads,
/// with each one's standoff, peak, decay and arrival time precomputed (reference configuration).
struct ShockCells {
  std::vector<int> cells;                       ///< loaded stress points, increasing
  std::vector<double> standoff;                 ///< R [m], per loaded cell
  std::vector<double> peak, decay, arrival;     ///< Pm [Pa], θ [s], t_a [s]
  double minStandoff = 0.0, maxStandoff = 0.0;  ///< over the loaded cells [m]
  std::string warning;                          ///< near-field warning, or empty
  /// Incident pressure [Pa] on loaded cell k (index into cells) at time t [s].
  double pressure(std::size_t k, double t) const {
    return shockPressure(t, peak[k], decay[k], arrival[k]);
  }
  std::size_t size() const { return cells.size(); }
};

/// Selects the cells with regionMask[s] != 0 (empty mask = all) that are wet and whose fiber e3
/// faces the charge, and precomputes their loading. Throws shiprk::Error (at the charge's scene
/// line) if the charge is at or above the waterline, within R0 of a particle, on the dry side of
/// the plating (the nearest wet region cell does not face it), if no cell is loaded, or if a
/// loaded standoff is outside 2 ≤ R/R0 ≤ 240.
ShockCells planUnderwaterShock(const UnderwaterShock& shock, const StressPoints& points,
                               const std::vector<char>& regionMask, const ParticleModel& model);

// ---------------------------------------------------------------------------------------------
// Taylor plane-wave fluid–structure interaction (off by default)
// ---------------------------------------------------------------------------------------------

/// Pressure [Pa] on a plate hit by a plane wave of incident pressure pIncident [Pa] at normal
/// incidence, the plate moving at normalVelocity [m/s] in the direction the wave travels (into
/// the structure, away from the charge): p = 2 p_inc − ρ_w c_w v_n. Rigid wall (v_n = 0): 2 p_inc;
/// a plate moving with the fluid's particle velocity p_inc/(ρ c): p_inc. Acoustic, plane wave,
/// early time; no cavitation unless cut with cavitationCut() (the load does so by default).
inline double taylorPressure(double pIncident, double normalVelocity,
                             double waterDensity = kWaterDensity,
                             double soundSpeed = kWaterSoundSpeed) {
  return 2.0 * pIncident - waterDensity * soundSpeed * normalVelocity;
}
/// The overpressure [Pa] at which water at depth d [m] below the free surface cavitates:
/// p_v − (p_atm + ρ g d) (negative: water takes that much tension relative to ambient).
inline double cavitationOverpressure(double depth, double waterDensity = kWaterDensity,
                                     double gravity = 9.81, double atmosphere = kAtmosphere,
                                     double vapour = kVapourPressure) {
  return vapour - (atmosphere + waterDensity * gravity * depth);
}
/// Bulk-cavitation cut-off: the overpressure p cannot fall below floor (from
/// cavitationOverpressure(), or 0 for the conservative "no tension" cut).
inline double cavitationCut(double overpressure, double floor) {
  return overpressure < floor ? floor : overpressure;
}

}  // namespace shiprk::blast
