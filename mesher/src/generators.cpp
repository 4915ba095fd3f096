#include "generators.hpp"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include "gmsh_session.hpp"
#include "shiprk/error.hpp"
#include "vec_math.hpp"

namespace shiprk::mesher {

namespace {

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void fail(const ParamSet& p, const std::string& key, const std::string& what) {
  throw Error(p.file, p.lineOf(key), key, what);
}

double required(const ParamSet& p, const std::string& key) {
  auto it = p.numbers.find(key);
  if (it == p.numbers.end())
    fail(p, key, "missing: geometry type '" + p.type + "' needs a number here");
  return it->second;
}

double positive(const ParamSet& p, const std::string& key) {
  const double v = required(p, key);
  if (!(v > 0.0)) fail(p, key, "must be positive, got " + std::to_string(v));
  return v;
}

std::vector<double> vectorOf(const ParamSet& p, const std::string& key, std::size_t n,
                             bool mandatory, std::vector<double> fallback = {}) {
  auto it = p.vectors.find(key);
  if (it == p.vectors.end()) {
    if (mandatory)
      fail(p, key,
           "missing: geometry type '" + p.type + "' needs a list of " + std::to_string(n) +
               " numbers here");
    return fallback;
  }
  if (it->second.size() != n)
    fail(p, key,
         "expected " + std::to_string(n) + " numbers, got " + std::to_string(it->second.size()));
  return it->second;
}

Vec3 vec3Of(const ParamSet& p, const std::string& key, Vec3 fallback) {
  auto v = vectorOf(p, key, 3, false, {fallback[0], fallback[1], fallback[2]});
  return {v[0], v[1], v[2]};
}

int countOf(const ParamSet& p, const std::string& key, int fallback) {
  const double v = p.number(key, fallback);
  if (v < 0 || std::abs(v - std::round(v)) > 1e-9)
    fail(p, key, "expected a whole number ≥ 0, got " + std::to_string(v));
  return static_cast<int>(std::lround(v));
}

Vec3 axisVector(const ParamSet& p, const std::string& key, const std::string& fallback) {
  // The scene gives axes as vectors (docs/scene-format.md); the generators build along the
  // coordinate axes, so a vector must be one of them (either sense).
  if (p.vectors.count(key)) {
    const std::vector<double> v = p.vector(key, {});
    const double n = v.size() == 3 ? std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) : 0.0;
    for (int d = 0; d < 3 && n > 0.0; ++d)
      if (std::abs(std::abs(v[d]) / n - 1.0) < 1e-12) {
        Vec3 a{0, 0, 0};
        a[d] = 1.0;
        return a;
      }
    fail(p, key, "expected a coordinate axis such as [1, 0, 0], [0, 1, 0] or [0, 0, 1]");
  }
  const std::string a = p.string(key, fallback);
  if (a == "x") return {1, 0, 0};
  if (a == "y") return {0, 1, 0};
  if (a == "z") return {0, 0, 1};
  fail(p, key, "expected \"x\", \"y\" or \"z\", got \"" + a + "\"");
}

/// Thickness of a component made by an entry: thickness_of[key] overrides the entry's.
double thicknessFor(const GeometrySpec& g, const std::vector<std::string>& keys,
                    const std::string& component) {
  double t = g.thickness;
  for (const auto& k : keys) {
    auto it = g.thicknessOf.find(k);
    if (it != g.thicknessOf.end()) {
      t = it->second;
      break;
    }
  }
  if (!(t > 0.0))
    throw Error(g.params.file, g.params.lineOf("thickness"), "thickness",
                "component '" + component + "' has no positive thickness [m]; give thickness" +
                    (keys.empty() ? std::string() : " or thickness_of: {" + keys.front() + ": …}"));
  return t;
}

std::string materialFor(const GeometrySpec& g, const std::vector<std::string>& keys) {
  for (const auto& k : keys) {
    auto it = g.materialOf.find(k);
    if (it != g.materialOf.end()) return it->second;
  }
  return g.material;
}

PartComponent baseComponent(const GeometrySpec& g, const std::string& name, const std::string& kind,
                            const std::vector<std::string>& keys) {
  PartComponent c;
  c.name = name;
  c.kind = kind;
  c.thickness = thicknessFor(g, keys, name);
  c.material = materialFor(g, keys);
  c.line = g.params.line;
  c.file = g.params.file;
  return c;
}

DirectionField constantField(const Vec3& d) {
  return [d](const Vec3&) { return d; };
}

/// The user's normal_hint, if any, replaces a generator's default orientation.
DirectionField hintOr(const ParamSet& p, DirectionField fallback) {
  if (!p.vectors.count("normal_hint")) return fallback;
  Vec3 h = vec3Of(p, "normal_hint", {0, 0, 1});
  if (norm(h) == 0.0) fail(p, "normal_hint", "must be a non-zero vector");
  return constantField(normalized(h));
}

/// Planar quadrilateral through four corners (in order).
int addQuad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  namespace occ = gmsh::model::occ;
  const int p0 = occ::addPoint(a[0], a[1], a[2]);
  const int p1 = occ::addPoint(b[0], b[1], b[2]);
  const int p2 = occ::addPoint(c[0], c[1], c[2]);
  const int p3 = occ::addPoint(d[0], d[1], d[2]);
  const int l0 = occ::addLine(p0, p1), l1 = occ::addLine(p1, p2);
  const int l2 = occ::addLine(p2, p3), l3 = occ::addLine(p3, p0);
  const int loop = occ::addCurveLoop({l0, l1, l2, l3});
  return occ::addPlaneSurface({loop});
}

std::function<double(const Vec3&)> segmentDistance(const Vec3& a, const Vec3& b) {
  return [a, b](const Vec3& x) { return distanceToSegment(x, a, b); };
}

std::function<double(const Vec3&)> pointDistance(const Vec3& a) {
  return [a](const Vec3& x) { return norm(sub(x, a)); };
}

std::function<double(const Vec3&)> minDistance(std::vector<std::function<double(const Vec3&)>> fs) {
  return [fs](const Vec3& x) {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& f : fs) d = std::min(d, f(x));
    return d;
  };
}

/// Edge, corner and centre sets of a rectangle p0 p1 p2 p3 (p0→p1 along u).
void rectangleSets(Part& part, const std::string& prefix, int component, const Vec3& p0,
                   const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  const std::vector<int> comp{component};
  auto x0 = segmentDistance(p0, p3), x1 = segmentDistance(p1, p2);
  auto y0 = segmentDistance(p0, p1), y1 = segmentDistance(p3, p2);
  part.sets.push_back({prefix + ".edges", comp, minDistance({x0, x1, y0, y1}), false});
  part.sets.push_back({prefix + ".edge_x0", comp, x0, false});
  part.sets.push_back({prefix + ".edge_x1", comp, x1, false});
  part.sets.push_back({prefix + ".edge_y0", comp, y0, false});
  part.sets.push_back({prefix + ".edge_y1", comp, y1, false});
  part.sets.push_back(
      {prefix + ".corners", comp,
       minDistance({pointDistance(p0), pointDistance(p1), pointDistance(p2), pointDistance(p3)}),
       false});
  Vec3 c = scale(add(add(p0, p1), add(p2, p3)), 0.25);
  part.sets.push_back({prefix + ".centre", comp, pointDistance(c), true});
}

/// Explicit particle counts [nu, nv] → directional spacings.
void particleCounts(const ParamSet& p, double lu, double lv, PartComponent& c) {
  if (!p.vectors.count("particles")) return;
  auto n = vectorOf(p, "particles", 2, true);
  for (double v : n)
    if (v < 2 || std::abs(v - std::round(v)) > 1e-9)
      fail(p, "particles", "expected two whole numbers ≥ 2");
  c.spacingU = lu / (std::round(n[0]) - 1.0);
  c.spacingV = lv / (std::round(n[1]) - 1.0);
}

}  // namespace

Part makePlate(const GeometrySpec& g, const SourceContext&) {
  const ParamSet& p = g.params;
  auto size = vectorOf(p, "size", 2, true);
  if (!(size[0] > 0 && size[1] > 0)) fail(p, "size", "both lengths must be positive [m]");
  const Vec3 o = vec3Of(p, "origin", {0, 0, 0});
  const Vec3 n = axisVector(p, "normal", "z");
  Vec3 u, v;
  if (n[2] == 1.0) {
    u = {1, 0, 0};
    v = {0, 1, 0};
  } else if (n[0] == 1.0) {
    u = {0, 1, 0};
    v = {0, 0, 1};
  } else {
    u = {1, 0, 0};
    v = {0, 0, 1};
  }
  const Vec3 p0 = o, p1 = add(o, scale(u, size[0])), p3 = add(o, scale(v, size[1]));
  const Vec3 p2 = add(p1, scale(v, size[1]));
  Part part;
  PartComponent c = baseComponent(g, g.name, p.string("kind", "plate"), {});
  c.orientation = hintOr(p, constantField(n));
  c.structured = true;
  c.axisU = u;
  particleCounts(p, size[0], size[1], c);
  part.components.push_back(c);
  part.surfaces.push_back({addQuad(p0, p1, p2, p3), 0});
  rectangleSets(part, g.name, 0, p0, p1, p2, p3);
  return part;
}

namespace {

/// Frame (axis a, transverse e1, e2) and the affine map taking gmsh's xy-plane circles
/// (e1 = x, e2 = y, axis = z) to it.
struct AxisFrame {
  Vec3 a, e1, e2;
  std::vector<double> affine;  ///< 3×4 row-major, as occ::affineTransform wants
};

AxisFrame axisFrame(const ParamSet& p, const std::string& key, const std::string& fallback) {
  const Vec3 a = axisVector(p, key, fallback);
  AxisFrame f;
  f.a = a;
  if (a[0] == 1.0) {  // x → y, y → z, z → x
    f.e1 = {0, 1, 0};
    f.e2 = {0, 0, 1};
    f.affine = {0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0};
  } else if (a[1] == 1.0) {  // x → z, y → x, z → y
    f.e1 = {0, 0, 1};
    f.e2 = {1, 0, 0};
    f.affine = {0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0};
  } else {
    f.e1 = {1, 0, 0};
    f.e2 = {0, 1, 0};
    f.affine = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  }
  return f;
}

}  // namespace

Part makeCylindricalPanel(const GeometrySpec& g, const SourceContext&) {
  namespace occ = gmsh::model::occ;
  const ParamSet& p = g.params;
  const double r = positive(p, "radius"), len = positive(p, "length");
  // Scene key angle_deg (docs/scene-format.md); "angle" is the older spelling.
  const std::string angleKey = p.has("angle_deg") ? "angle_deg" : "angle";
  const double angleDeg = positive(p, angleKey);
  if (angleDeg > 360.0) fail(p, angleKey, "must be at most 360 degrees");
  const Vec3 o = vec3Of(p, "origin", {0, 0, 0});
  const AxisFrame f = axisFrame(p, "axis", "x");
  // The arc starts at start_angle (degrees from the frame's e1), or is centred on the crown
  // direction when one is given.
  double phi0 = p.number("start_angle", 0.0) * kPi / 180.0;
  if (p.vectors.count("crown")) {
    const std::vector<double> c = p.vector("crown", {});
    if (c.size() != 3) fail(p, "crown", "expected a direction [x, y, z]");
    const double c1 = c[0] * f.e1[0] + c[1] * f.e1[1] + c[2] * f.e1[2];
    const double c2 = c[0] * f.e2[0] + c[1] * f.e2[1] + c[2] * f.e2[2];
    if (std::hypot(c1, c2) < 1e-12) fail(p, "crown", "must not be parallel to the axis");
    phi0 = std::atan2(c2, c1) - 0.5 * angleDeg * kPi / 180.0;
  }
  const double phi1 = phi0 + angleDeg * kPi / 180.0;

  const int arc = occ::addCircle(0, 0, 0, r, -1, phi0, phi1);
  occ::affineTransform({{1, arc}}, f.affine);
  occ::translate({{1, arc}}, o[0], o[1], o[2]);
  gmsh::vectorpair out;
  occ::extrude({{1, arc}}, len * f.a[0], len * f.a[1], len * f.a[2], out);
  Part part;
  PartComponent c = baseComponent(g, g.name, p.string("kind", "shell"), {});
  const Vec3 axisPoint = o, axis = f.a;
  c.orientation = hintOr(p, [axisPoint, axis](const Vec3& x) {
    const Vec3 d = sub(x, axisPoint);
    return sub(d, scale(axis, dot(d, axis)));
  });
  c.structured = true;
  c.axisU = f.a;
  particleCounts(p, len, r * (phi1 - phi0), c);
  part.components.push_back(c);
  for (const auto& dt : out)
    if (dt.first == 2) part.surfaces.push_back({dt.second, 0});
  if (part.surfaces.empty())
    throw Error(p.file, p.line, "", "cylindrical_panel: extrusion made no surface");

  auto at = [&](double phi, double s) {
    return add(add(o, scale(f.a, s)),
               add(scale(f.e1, r * std::cos(phi)), scale(f.e2, r * std::sin(phi))));
  };
  const std::vector<int> comp{0};
  auto end0 = [o, axis](const Vec3& x) { return std::abs(dot(sub(x, o), axis)); };
  auto end1 = [o, axis, len](const Vec3& x) { return std::abs(dot(sub(x, o), axis) - len); };
  auto side0 = segmentDistance(at(phi0, 0), at(phi0, len));
  auto side1 = segmentDistance(at(phi1, 0), at(phi1, len));
  part.sets.push_back({g.name + ".end0", comp, end0, false});
  part.sets.push_back({g.name + ".end1", comp, end1, false});
  part.sets.push_back({g.name + ".side0", comp, side0, false});
  part.sets.push_back({g.name + ".side1", comp, side1, false});
  if (angleDeg < 360.0)
    part.sets.push_back({g.name + ".edges", comp, minDistance({end0, end1, side0, side1}), false});
  else
    part.sets.push_back({g.name + ".edges", comp, minDistance({end0, end1}), false});
  part.sets.push_back(
      {g.name + ".centre", comp, pointDistance(at(0.5 * (phi0 + phi1), 0.5 * len)), true});
  return part;
}

Part makeHemisphere(const GeometrySpec& g, const SourceContext&) {
  namespace occ = gmsh::model::occ;
  const ParamSet& p = g.params;
  const double r = positive(p, "radius");
  // Scene key hole_angle_deg (docs/scene-format.md); "hole_angle" is the older spelling.
  const std::string holeKey = p.has("hole_angle_deg") ? "hole_angle_deg" : "hole_angle";
  const double holeDeg = p.number(holeKey, 0.0);
  if (holeDeg < 0.0 || holeDeg >= 90.0)
    fail(p, holeKey, "expected a polar half-angle in [0, 90) degrees");
  // A sector of the azimuth, from +x towards +y (e.g. 90: the quarter x, y ≥ 0 that the
  // seed's §4.4 hemisphere is modelled with, with symmetry conditions on its two sides).
  const double sectorDeg = p.number("sector_deg", 360.0);
  if (!(sectorDeg > 0.0 && sectorDeg <= 360.0))
    fail(p, "sector_deg", "expected an azimuthal sector in (0, 360] degrees");
  const bool full = sectorDeg > 360.0 - 1e-9;
  const int patches = std::max(1, static_cast<int>(std::ceil(sectorDeg / 90.0 - 1e-9)));
  const double dpsi = sectorDeg * kPi / 180.0 / patches;
  const double alpha = holeDeg * kPi / 180.0;
  const Vec3 o = vec3Of(p, "origin", {0, 0, 0});
  Part part;
  PartComponent c = baseComponent(g, g.name, p.string("kind", "shell"), {});
  c.orientation = hintOr(p, [o](const Vec3& x) { return sub(x, o); });
  c.structured = false;
  part.components.push_back(c);

  const int centre = occ::addPoint(o[0], o[1], o[2]);
  for (int q = 0; q < patches; ++q) {
    const double psi = q * dpsi;
    const double cp = std::cos(psi), sp = std::sin(psi);
    const int top = occ::addPoint(o[0] + r * std::sin(alpha) * cp, o[1] + r * std::sin(alpha) * sp,
                                  o[2] + r * std::cos(alpha));
    const int eq = occ::addPoint(o[0] + r * cp, o[1] + r * sp, o[2]);
    const int meridian = occ::addCircleArc(top, centre, eq);
    gmsh::vectorpair out;
    occ::revolve({{1, meridian}}, o[0], o[1], o[2], 0, 0, 1, dpsi, out);
    for (const auto& dt : out)
      if (dt.first == 2) part.surfaces.push_back({dt.second, 0});
  }
  occ::remove({{0, centre}});

  const std::vector<int> comp{0};
  part.sets.push_back(
      {g.name + ".equator", comp, [o](const Vec3& x) { return std::abs(x[2] - o[2]); }, false});
  for (int q = 0; q < 4; ++q) {
    if (90.0 * q > sectorDeg + 1e-9) break;
    const double psi = q * 0.5 * kPi;
    const Vec3 e = {o[0] + r * std::cos(psi), o[1] + r * std::sin(psi), o[2]};
    part.sets.push_back(
        {g.name + ".equator_" + std::to_string(90 * q), comp, pointDistance(e), true});
  }
  if (!full) {
    // The two meridian sides of the sector (azimuth 0 and sector_deg), for symmetry conditions.
    auto side = [o, r](double psi) {
      const double cs = std::cos(psi), sn = std::sin(psi);
      return [o, r, cs, sn](const Vec3& x) {
        const double along = cs * (x[0] - o[0]) + sn * (x[1] - o[1]);
        if (along < -1e-9 * r) return std::numeric_limits<double>::infinity();
        return std::abs(-sn * (x[0] - o[0]) + cs * (x[1] - o[1]));
      };
    };
    part.sets.push_back({g.name + ".side0", comp, side(0.0), false});
    part.sets.push_back({g.name + ".side1", comp, side(sectorDeg * kPi / 180.0), false});
    part.sets.push_back(
        {g.name + ".sides", comp, minDistance({side(0.0), side(sectorDeg * kPi / 180.0)}), false});
  }
  if (alpha > 0.0) {
    const double zc = o[2] + r * std::cos(alpha), rc = r * std::sin(alpha);
    part.sets.push_back({g.name + ".hole_edge", comp,
                         [o, zc, rc](const Vec3& x) {
                           const double rr = std::hypot(x[0] - o[0], x[1] - o[1]);
                           return std::hypot(rr - rc, x[2] - zc);
                         },
                         false});
  }
  return part;
}

namespace {

/// A unit vector from a scene key (any direction), or the fallback when the key is absent.
Vec3 directionOf(const ParamSet& p, const std::string& key, const Vec3& fallback) {
  if (!p.vectors.count(key)) return fallback;
  const Vec3 d = vec3Of(p, key, fallback);
  if (!(norm(d) > 0.0)) fail(p, key, "must be a non-zero vector");
  return normalized(d);
}

/// Positions strictly inside (0, length) of `count` evenly spaced members, or of members every
/// `spacing` from 0 (keys countKey / spacingKey; at most one of them may be given).
std::vector<double> memberPositions(const ParamSet& p, const std::string& countKey,
                                    const std::string& spacingKey, double length) {
  std::vector<double> at;
  if (p.has(countKey) && p.has(spacingKey))
    fail(p, spacingKey, "give " + countKey + " or " + spacingKey + ", not both");
  if (p.has(countKey)) {
    const int n = countOf(p, countKey, 0);
    for (int k = 1; k <= n; ++k) at.push_back(length * k / (n + 1));
  } else if (p.has(spacingKey)) {
    const double s = positive(p, spacingKey);
    if (s >= length)
      fail(p, spacingKey,
           "spacing " + std::to_string(s) + " m leaves no member inside the " +
               std::to_string(length) + " m of the panel; expected less than the panel length");
    for (int k = 1; k * s < length - 0.25 * s; ++k) at.push_back(k * s);
  }
  return at;
}

}  // namespace

Part makeStiffenedPanel(const GeometrySpec& g, const SourceContext&) {
  const ParamSet& p = g.params;
  auto size = vectorOf(p, "size", 2, true);
  if (!(size[0] > 0 && size[1] > 0)) fail(p, "size", "both lengths must be positive [m]");
  const double lx = size[0], ly = size[1];
  const Vec3 o = vec3Of(p, "origin", {0, 0, 0});
  // Plate frame: normal n, in-plane axes u (x_axis, along size[0]) and v = n × u.
  const Vec3 n = directionOf(p, "normal", {0, 0, 1});
  const Vec3 uDefault = std::abs(n[0]) > 0.9 ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
  Vec3 u = directionOf(p, "x_axis", uDefault);
  u = sub(u, scale(n, dot(u, n)));
  if (norm(u) < 1e-9)
    fail(p, "x_axis", "must not be parallel to the normal; expected a direction in the plate");
  u = normalized(u);
  const Vec3 v = cross(n, u);

  // Stiffeners run along stiffener_direction (x: along u, placed across v); frames cross them.
  const std::string dir = p.string("stiffener_direction", "x");
  const bool alongU = dir == "x";
  if (dir != "x" && dir != "y")
    fail(p, "stiffener_direction", "expected \"x\" or \"y\", got \"" + dir + "\"");
  const double runLength = alongU ? lx : ly, crossLength = alongU ? ly : lx;
  const std::vector<double> stiffAt =
      memberPositions(p, "stiffener_count", "stiffener_spacing", crossLength);
  const std::vector<double> frameAt = memberPositions(p, "frame_count", "frame_spacing", runLength);
  const std::string sideKey = p.string("stiffener_side", "above");
  if (sideKey != "above" && sideKey != "below")
    fail(p, "stiffener_side", "expected \"above\" or \"below\", got \"" + sideKey + "\"");
  const Vec3 up = sideKey == "above" ? n : scale(n, -1.0);
  const std::string profile = p.string("profile", "flat");
  if (profile != "flat" && profile != "angle" && profile != "tee")
    fail(p, "profile", "expected \"flat\", \"angle\" or \"tee\", got \"" + profile + "\"");

  // Every key given must shape something: refuse those that would be ignored.
  auto unused = [&](const std::string& key, const std::string& why) {
    if (p.has(key)) fail(p, key, "has no effect: " + why);
  };
  const bool stiff = !stiffAt.empty(), frames = !frameAt.empty();
  if (!stiff) {
    for (const char* key : {"stiffener_direction", "flange_width"})
      unused(key, "the panel has no stiffeners; give stiffener_count or stiffener_spacing");
    if (!frames)
      for (const char* key : {"stiffener_side", "profile", "web_height"})
        unused(key,
               "the panel has no stiffeners or frames; give stiffener_count or "
               "stiffener_spacing, frame_count or frame_spacing");
  }
  if (!frames)
    for (const char* key : {"frame_web_height", "frame_flange_width"})
      unused(key, "the panel has no frames; give frame_count or frame_spacing");
  if (profile == "flat")
    for (const char* key : {"flange_width", "frame_flange_width"})
      if (p.number(key, 0.0) > 0.0)
        fail(p, key, "a flat bar has no flange; give profile: tee or angle, or leave it out");
  double hw = 0.0, bf = 0.0, hwFrame = 0.0, bfFrame = 0.0;
  if (stiff) {
    hw = positive(p, "web_height");
    if (profile != "flat") bf = positive(p, "flange_width");
  }
  if (frames) {
    if (!p.has("frame_web_height") && !p.has("web_height"))
      fail(p, "frame_web_height", "missing: frames need a web height [m] (or web_height)");
    hwFrame =
        p.has("frame_web_height") ? positive(p, "frame_web_height") : positive(p, "web_height");
    if (profile != "flat") {
      if (!p.has("frame_flange_width") && !p.has("flange_width"))
        fail(p, "frame_flange_width",
             "missing: " + profile + " frames need a flange width [m] (or flange_width)");
      bfFrame = p.has("frame_flange_width") ? positive(p, "frame_flange_width")
                                            : positive(p, "flange_width");
    }
  }
  // Part maps naming a part the panel does not make would be ignored as well.
  std::set<std::string> made = {"plate"};
  if (stiff) made.insert("web");
  if (stiff && profile != "flat") made.insert("flange");
  if (frames) made.insert("frame_web");
  if (frames && profile != "flat") made.insert("frame_flange");
  auto onlyMade = [&](const auto& byPart, const std::string& key) {
    for (const auto& entry : byPart) {
      if (made.count(entry.first)) continue;
      std::string list;
      for (const auto& m : made) list += (list.empty() ? "" : ", ") + m;
      throw Error(p.file, p.lineOf(key), key + "." + entry.first,
                  "has no effect: this panel makes no " + entry.first + " (it makes " + list +
                      "); remove it or add the members that use it");
    }
  };
  onlyMade(g.thicknessOf, "thickness");
  onlyMade(g.materialOf, "material");

  Part part;
  PartComponent plate = baseComponent(g, g.name + ".plate", "plate", {"plate"});
  plate.orientation = hintOr(p, constantField(n));
  plate.structured = true;
  plate.axisU = u;
  part.components.push_back(plate);
  const Vec3 p0 = o, p1 = add(o, scale(u, lx)), p2 = add(p1, scale(v, ly)),
             p3 = add(o, scale(v, ly));
  part.surfaces.push_back({addQuad(p0, p1, p2, p3), 0});
  rectangleSets(part, g.name, 0, p0, p1, p2, p3);

  // One member: web from a to b (on the plate) standing `h` off it on the stiffener side, and
  // for tee and angle profiles a flange of width `w` on top; `across` is the in-plane normal
  // of the web (its fiber). Components NAME.<web>_K and NAME.<flange>_K, K from 1.
  auto member = [&](const std::string& webPart, const std::string& flangePart, int k, const Vec3& a,
                    const Vec3& b, double h, double w, const Vec3& across) {
    const Vec3 rise = scale(up, h);
    PartComponent web =
        baseComponent(g, g.name + "." + webPart + "_" + std::to_string(k), "web", {webPart});
    web.orientation = constantField(across);
    web.structured = true;
    web.axisU = normalized(sub(b, a));
    web.narrowWidth = std::min(h, norm(sub(b, a)));
    part.components.push_back(web);
    part.surfaces.push_back(
        {addQuad(a, b, add(b, rise), add(a, rise)), static_cast<int>(part.components.size()) - 1});
    if (profile == "flat") return;
    PartComponent fl = baseComponent(g, g.name + "." + flangePart + "_" + std::to_string(k),
                                     "flange", {flangePart});
    fl.orientation = constantField(up);
    fl.structured = true;
    fl.axisU = web.axisU;
    fl.narrowWidth = std::min(w, norm(sub(b, a)));
    part.components.push_back(fl);
    const Vec3 lo = profile == "tee" ? scale(across, -0.5 * w) : Vec3{0, 0, 0};
    const Vec3 hi = profile == "tee" ? scale(across, 0.5 * w) : scale(across, w);
    const Vec3 at = add(a, rise), bt = add(b, rise);
    part.surfaces.push_back({addQuad(add(at, lo), add(bt, lo), add(bt, hi), add(at, hi)),
                             static_cast<int>(part.components.size()) - 1});
  };
  const Vec3 run = alongU ? u : v, cross = alongU ? v : u;
  int k = 0;
  for (double s : stiffAt) {
    const Vec3 a = add(o, scale(cross, s));
    member("web", "flange", ++k, a, add(a, scale(run, runLength)), hw, bf, cross);
  }
  k = 0;
  for (double s : frameAt) {
    const Vec3 a = add(o, scale(run, s));
    member("frame_web", "frame_flange", ++k, a, add(a, scale(cross, crossLength)), hwFrame, bfFrame,
           run);
  }
  return part;
}

Part makeBox(const GeometrySpec& g, const SourceContext&, bool cabin) {
  const ParamSet& p = g.params;
  auto size = vectorOf(p, "size", 3, true);
  if (!(size[0] > 0 && size[1] > 0 && size[2] > 0))
    fail(p, "size", "all three lengths [L, B, H] must be positive [m]");
  const double L = size[0], B = size[1], H = size[2];
  const Vec3 o = vec3Of(p, "origin", {0, 0, 0});
  const int nDecks = countOf(p, "decks", 0), nBulk = countOf(p, "bulkheads", 0);
  const bool ends = countOf(p, "ends", cabin ? 1 : 0) > 0;
  const int nStiff = countOf(p, "stiffeners", 0);
  const double hw = nStiff > 0 ? positive(p, "web_height") : 0.0;
  if (nStiff > 0 && hw >= H / (nDecks + 1))
    fail(p, "web_height", "stiffeners must be lower than the first deck");

  Part part;
  auto corner = [&](double x, double y, double z) { return add(o, {x * L, y * B, z * H}); };
  auto addPlate = [&](const std::string& suffix, const std::string& family, const std::string& kind,
                      const Vec3& hint, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                      double narrow) {
    PartComponent comp = baseComponent(g, g.name + "." + suffix, kind, {suffix, family});
    comp.orientation = constantField(hint);
    comp.structured = true;
    comp.narrowWidth = narrow;
    part.components.push_back(comp);
    part.surfaces.push_back({addQuad(a, b, c, d), static_cast<int>(part.components.size()) - 1});
  };
  addPlate("bottom", "shell", "shell", {0, 0, -1}, corner(0, 0, 0), corner(1, 0, 0),
           corner(1, 1, 0), corner(0, 1, 0), 0);
  addPlate("deck", "shell", "deck", {0, 0, 1}, corner(0, 0, 1), corner(1, 0, 1), corner(1, 1, 1),
           corner(0, 1, 1), 0);
  addPlate("side_0", "shell", "shell", {0, -1, 0}, corner(0, 0, 0), corner(1, 0, 0),
           corner(1, 0, 1), corner(0, 0, 1), 0);
  addPlate("side_1", "shell", "shell", {0, 1, 0}, corner(0, 1, 0), corner(1, 1, 0), corner(1, 1, 1),
           corner(0, 1, 1), 0);
  if (ends) {
    addPlate("end_0", "shell", "bulkhead", {-1, 0, 0}, corner(0, 0, 0), corner(0, 1, 0),
             corner(0, 1, 1), corner(0, 0, 1), 0);
    addPlate("end_1", "shell", "bulkhead", {1, 0, 0}, corner(1, 0, 0), corner(1, 1, 0),
             corner(1, 1, 1), corner(1, 0, 1), 0);
  }
  for (int i = 0; i < nDecks; ++i) {
    const double z = double(i + 1) / (nDecks + 1);
    addPlate("deck_" + std::to_string(i), "deck", "deck", {0, 0, 1}, corner(0, 0, z),
             corner(1, 0, z), corner(1, 1, z), corner(0, 1, z), 0);
  }
  for (int i = 0; i < nBulk; ++i) {
    const double x = double(i + 1) / (nBulk + 1);
    addPlate("bulkhead_" + std::to_string(i), "bulkhead", "bulkhead", {1, 0, 0}, corner(x, 0, 0),
             corner(x, 1, 0), corner(x, 1, 1), corner(x, 0, 1), 0);
  }
  for (int i = 0; i < nStiff; ++i) {
    const double y = double(i + 1) / (nStiff + 1);
    const Vec3 up{0, 0, hw};
    addPlate("web_" + std::to_string(i), "web", "web", {0, 1, 0}, corner(0, y, 0), corner(1, y, 0),
             add(corner(1, y, 0), up), add(corner(0, y, 0), up), std::min(hw, L));
  }
  const double x0 = o[0], x1 = o[0] + L;
  part.sets.push_back(
      {g.name + ".x0", {}, [x0](const Vec3& x) { return std::abs(x[0] - x0); }, false});
  part.sets.push_back(
      {g.name + ".x1", {}, [x1](const Vec3& x) { return std::abs(x[0] - x1); }, false});
  return part;
}

Part makePart(const GeometrySpec& g, const SourceContext& ctx) {
  const std::string& type = g.params.type;
  const std::string where =
      Error::format(g.params.file, g.params.line, "geometry", "'" + g.name + "' (" + type + ")");
  return gmshCall(where, [&]() -> Part {
    if (type == "plate") return makePlate(g, ctx);
    if (type == "cylindrical_panel") return makeCylindricalPanel(g, ctx);
    if (type == "hemisphere") return makeHemisphere(g, ctx);
    if (type == "stiffened_panel") return makeStiffenedPanel(g, ctx);
    if (type == "box_girder") return makeBox(g, ctx, false);
    if (type == "cabin")
      return g.params.vectors.count("size") ? makeBox(g, ctx, true) : makeCabin(g, ctx);
    if (type == "hull") return makeHull(g, ctx);
    if (type == "geo") return importGeo(g, ctx);
    if (type == "cad" || type == "step_file" || type == "iges_file" || type == "step" ||
        type == "iges" || type == "brep")
      return importCad(g, ctx);
    throw Error(g.params.file, g.params.line, "type",
                "unknown geometry type '" + type +
                    "'; expected plate, cylindrical_panel, hemisphere, stiffened_panel, "
                    "box_girder, cabin, hull, geo or cad");
  });
}

}  // namespace shiprk::mesher
