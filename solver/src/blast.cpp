// Blast loads (seed Eq. 70; Zamyshlyaev & Yakovlev 1973; Cole 1948; Taylor 1941). Formulas and
// choices: docs/loads.md; Peng et al. (2019), Sections 4.5 and 4.6.
#include "blast.hpp"

#include <cstdio>
#include <numbers>

#include "shiprk/error.hpp"

namespace shiprk::blast {

namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string fmtPoint(double x, double y, double z) {
  // One snprintf: chained operator+ here trips GCC 12's false -Wrestrict at -O2.
  char b[96];
  std::snprintf(b, sizeof b, "(%.4g, %.4g, %.4g) m", x, y, z);
  return b;
}

double distance(const Vec3& a, double x, double y, double z) {
  return std::hypot(a[0] - x, a[1] - y, a[2] - z);
}

const char* kShockKey = "loads.underwater_shock.charge_position";
const char* kCabinKey = "loads.cabin_blast.charge_position";

Vec3 vec3Or(const ParamSet& p, const std::string& key, const Vec3& fallback) {
  const auto it = p.vectors.find(key);
  if (it == p.vectors.end()) return fallback;
  if (it->second.size() != 3)
    throw Error(
        p.file, p.lineOf(key), "loads." + p.type + "." + key,
        "expected a vector [x, y, z] in m, got " + std::to_string(it->second.size()) + " numbers");
  return {it->second[0], it->second[1], it->second[2]};
}

/// Nearest particle to c: index and distance (model.x may be empty: -1, +inf).
std::pair<long, double> nearestParticle(const ParticleModel& model, const Vec3& c) {
  long best = -1;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < model.numParticles(); ++i) {
    const double di = distance(c, model.x[i], model.y[i], model.z[i]);
    if (di < d) d = di, best = static_cast<long>(i);
  }
  return {best, d};
}

/// "R m = r R0" for messages.
std::string standoffText(double R, double R0) {
  return fmt(R) + " m = " + fmt(R / R0) + " charge radii (R0 = " + fmt(R0) + " m)";
}

std::string validRangeText(double R0) {
  return "expected " + fmt(kNearFieldMin) + " ≤ R/R0 ≤ " + fmt(kFarFieldMax) + ", i.e. " +
         fmt(kNearFieldMin * R0) + " m ≤ R ≤ " + fmt(kFarFieldMax * R0) + " m";
}

}  // namespace

double chargeRadius(double chargeMass, double density) {
  return std::cbrt(3.0 * chargeMass / (4.0 * std::numbers::pi * density));
}

// ----------------------------------------------------------------------------- cabin blast

CabinBlast CabinBlast::fromParams(const ParamSet& p) {
  CabinBlast b;
  b.charge = vec3Or(p, "charge_position", b.charge);
  b.chargeMass = p.number("charge_mass", b.chargeMass);
  b.peakPressure = p.number("peak_pressure", b.peakPressure);
  b.decayTime = p.number("decay_time", b.decayTime);
  b.exponent = p.number("exponent", b.exponent);
  b.file = p.file;
  b.line = p.lineOf("charge_position");
  return b;
}

double CabinBlast::pressure(const Vec3& x, double t) const {
  return pressureAtStandoff(distance(charge, x[0], x[1], x[2]), t);
}

void CabinBlast::checkCharge(const ParticleModel& model) const {
  const double R0 = chargeRadius(chargeMass);
  const auto [i, d] = nearestParticle(model, charge);
  if (i >= 0 && !(d >= R0))
    throw Error(file, line, kCabinKey,
                "the charge at " + fmtPoint(charge[0], charge[1], charge[2]) +
                    " is on the structure: particle " + std::to_string(i) + " at " +
                    fmtPoint(model.x[i], model.y[i], model.z[i]) + " is " + fmt(d) +
                    " m away, within the charge radius R0 = " + fmt(R0) + " m of " +
                    fmt(chargeMass) + " kg TNT; expected a charge off the plating (the seed's " +
                    "is 0.25 m off the broadside shell)");
}

// --------------------------------------------------------------------------- underwater laws

double zyPeakNear(double W, double R) { return 44.1e6 * std::pow(std::cbrt(W) / R, 1.5); }
double zyPeakFar(double W, double R) { return 52.27e6 * std::pow(std::cbrt(W) / R, 1.13); }
double zyDecay(double W, double R) {
  const double w = std::cbrt(W);
  return 0.084e-3 * w * std::pow(R / w, 0.23);
}
double colePeak(double W, double R) { return 52.16e6 * std::pow(std::cbrt(W) / R, 1.13); }
double coleDecay(double W, double R) {
  const double w = std::cbrt(W);
  return 0.0922e-3 * w * std::pow(w / R, -0.22);
}

const NearFieldLaw& nearFieldLaw(const std::string& name) {
  static const std::vector<NearFieldLaw> laws = {
      {"extend",
       "Zamyshlyaev & Yakovlev (1973) 6–12 R0 law continued inward (project choice; the seed "
       "uses Ming, Zhang, Xue, Wang 2016, Ocean Eng. 117:359, not recovered)",
       {{kNearFieldMin, kNearFieldMax, 44.1e6, 1.5, 0.084e-3, 0.23}},
       "the near-field law is the 6–12 R0 Zamyshlyaev–Yakovlev law continued inward, not the "
       "seed's (Ming et al. 2016, not recovered); peak and decay there are uncertain (the "
       "far-field fits are not calibrated below 6 R0)"},
  };
  for (const auto& l : laws)
    if (l.name == name) return l;
  std::string known;
  for (const auto& l : laws) known += (known.empty() ? "" : ", ") + l.name;
  throw Error("unknown near-field law '" + name + "', expected one of: " + known);
}

UnderwaterShock UnderwaterShock::fromParams(const ParamSet& p) {
  UnderwaterShock s;
  s.file = p.file;
  s.line = p.lineOf("charge_position");
  s.chargeMass = p.number("charge_mass");
  if (!(s.chargeMass > 0.0))
    throw Error(p.file, p.lineOf("charge_mass"), "loads.underwater_shock.charge_mass",
                "got " + fmt(s.chargeMass) + ", expected a positive TNT mass [kg]");
  const auto it = p.vectors.find("charge_position");
  if (it == p.vectors.end())
    throw Error(p.file, p.line, kShockKey, "missing, expected the charge position [x, y, z] m");
  s.charge = vec3Or(p, "charge_position", {});
  s.waterline = p.number("waterline", s.waterline);
  s.fsi = p.number("fsi", 0.0) != 0.0;
  s.cavitation = p.number("cavitation", 1.0) != 0.0;
  s.soundSpeed = p.number("sound_speed", s.soundSpeed);
  s.waterDensity = p.number("water_density", s.waterDensity);
  for (const auto& [key, value] : {std::pair<const char*, double>{"sound_speed", s.soundSpeed},
                                   {"water_density", s.waterDensity}})
    if (!(value > 0.0))
      throw Error(p.file, p.lineOf(key), std::string("loads.underwater_shock.") + key,
                  "got " + fmt(value) + ", expected a positive number");
  s.chargeDensity = p.number("charge_density", s.chargeDensity);
  s.nearField = p.string("near_field", s.nearField);
  try {
    nearFieldLaw(s.nearField);
  } catch (const Error& e) {
    throw Error(p.file, p.lineOf("near_field"), "loads.underwater_shock.near_field", e.what());
  }
  return s;
}

ShockPeak UnderwaterShock::peakAndDecay(double R) const {
  const double R0 = chargeRadius();
  const double r = R / R0;
  if (!(r >= kNearFieldMin && r <= kFarFieldMax))
    throw Error(file, line, kShockKey,
                "standoff " + standoffText(R, R0) + " is outside the range of the shock-wave " +
                    "laws; " + validRangeText(R0));
  if (r < kNearFieldMax) {
    for (const auto& b : nearFieldLaw(nearField).branches)
      if (r >= b.ratioMin && r <= b.ratioMax) {
        const double w = std::cbrt(chargeMass);
        return {b.peakCoefficient * std::pow(w / R, b.peakExponent),
                b.decayCoefficient * w * std::pow(R / w, b.decayExponent)};
      }
    throw Error(file, line, kShockKey,
                "near-field law '" + nearField + "' has no branch for R/R0 = " + fmt(r));
  }
  if (law == ShockLaw::kCole) return {colePeak(chargeMass, R), coleDecay(chargeMass, R)};
  return {r <= kZyBranchBreak ? zyPeakNear(chargeMass, R) : zyPeakFar(chargeMass, R),
          zyDecay(chargeMass, R)};
}

std::string UnderwaterShock::standoffWarning(double R) const {
  const double R0 = chargeRadius();
  if (!(R / R0 < kNearFieldMax)) return {};
  return Error::format(file, line, kShockKey,
                       "standoff " + standoffText(R, R0) + " is in the near field (" +
                           fmt(kNearFieldMin) + "–" + fmt(kNearFieldMax) +
                           " R0): " + nearFieldLaw(nearField).uncertainty);
}

double UnderwaterShock::pressure(double R, double t, double minStandoff) const {
  const ShockPeak pk = peakAndDecay(R);
  return shockPressure(t, pk.peak, pk.decay, (R - minStandoff) / soundSpeed);
}

// ----------------------------------------------------------------------- wetted, facing cells

ShockCells planUnderwaterShock(const UnderwaterShock& shock, const StressPoints& points,
                               const std::vector<char>& regionMask, const ParticleModel& model) {
  const Vec3& c = shock.charge;
  const double R0 = shock.chargeRadius();
  const std::string at = fmtPoint(c[0], c[1], c[2]);
  auto fail = [&](const std::string& what) {
    return Error(shock.file, shock.line, kShockKey, what);
  };

  if (!isWetted(c, shock.waterline))
    throw fail("the charge at " + at + " is not below the waterline z = " + fmt(shock.waterline) +
               " m; expected a charge in the water (z < waterline)");
  if (const auto [i, d] = nearestParticle(model, c); i >= 0 && !(d >= R0))
    throw fail("the charge at " + at + " is inside the structure or touches it: particle " +
               std::to_string(i) + " at " + fmtPoint(model.x[i], model.y[i], model.z[i]) + " is " +
               standoffText(d, R0) + " away; " + validRangeText(R0));

  const std::size_t n = points.size();
  const bool all = regionMask.empty();
  if (!all && regionMask.size() != n)
    throw Error("planUnderwaterShock: region mask has " + std::to_string(regionMask.size()) +
                " entries for " + std::to_string(n) + " stress points");

  // The nearest wet cell of the region must face the charge: otherwise the charge sits on the
  // dry (inboard) side of the plating, e.g. inside a closed hull.
  long nearest = -1;
  double nearestR = std::numeric_limits<double>::infinity();
  ShockCells out;
  for (std::size_t s = 0; s < n; ++s) {
    if (!all && !regionMask[s]) continue;
    const Vec3 x{points.x[s], points.y[s], points.z[s]};
    if (!isWetted(x, shock.waterline)) continue;
    const double R = distance(c, x[0], x[1], x[2]);
    if (R < nearestR) nearestR = R, nearest = static_cast<long>(s);
    const Vec3 nrm{points.e3[3 * s], points.e3[3 * s + 1], points.e3[3 * s + 2]};
    if (!facesCharge(x, nrm, c)) continue;
    out.cells.push_back(static_cast<int>(s));
    out.standoff.push_back(R);
  }
  if (nearest < 0)
    throw fail("no cell of the load's region is below the waterline z = " + fmt(shock.waterline) +
               " m; expected wetted plating to load");
  {
    const std::size_t s = static_cast<std::size_t>(nearest);
    const Vec3 x{points.x[s], points.y[s], points.z[s]};
    const Vec3 nrm{points.e3[3 * s], points.e3[3 * s + 1], points.e3[3 * s + 2]};
    if (!facesCharge(x, nrm, c))
      throw fail("the charge at " + at + " is on the dry side of the plating: the nearest " +
                 "wetted cell (stress point " + std::to_string(s) + " at " +
                 fmtPoint(x[0], x[1], x[2]) + ", " + fmt(nearestR) +
                 " m away) has its outward fiber pointing away from the charge; expected the " +
                 "charge outside the hull, in the water (hull fibers must point outward)");
  }

  out.minStandoff = std::numeric_limits<double>::infinity();
  out.maxStandoff = 0.0;
  std::size_t kMin = 0, kMax = 0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (out.standoff[k] < out.minStandoff) out.minStandoff = out.standoff[k], kMin = k;
    if (out.standoff[k] > out.maxStandoff) out.maxStandoff = out.standoff[k], kMax = k;
  }
  auto where = [&](std::size_t k) {
    const int s = out.cells[k];
    return "stress point " + std::to_string(s) + " at " +
           fmtPoint(points.x[s], points.y[s], points.z[s]);
  };
  if (out.minStandoff / R0 < kNearFieldMin)
    throw fail("the charge at " + at + " is too close: the nearest loaded cell (" + where(kMin) +
               ") is at standoff " + standoffText(out.minStandoff, R0) + ", below the " +
               fmt(kNearFieldMin) +
               " R0 limit of any shock-wave law here (contact and bubble loading are not " +
               "modelled); " + validRangeText(R0));
  if (out.maxStandoff / R0 > kFarFieldMax)
    throw fail("the farthest loaded cell (" + where(kMax) + ") is at standoff " +
               standoffText(out.maxStandoff, R0) + ", beyond the " + fmt(kFarFieldMax) +
               " R0 limit of the far-field law; " + validRangeText(R0) +
               " (restrict the load's region, e.g. with box:, to the plating within " +
               fmt(kFarFieldMax * R0) + " m of the charge)");

  out.peak.resize(out.size());
  out.decay.resize(out.size());
  out.arrival.resize(out.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const ShockPeak pk = shock.peakAndDecay(out.standoff[k]);
    out.peak[k] = pk.peak;
    out.decay[k] = pk.decay;
    out.arrival[k] = (out.standoff[k] - out.minStandoff) / shock.soundSpeed;
  }
  out.warning = shock.standoffWarning(out.minStandoff);
  return out;
}

}  // namespace shiprk::blast
