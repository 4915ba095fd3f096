// `hull` generator: a clean, watertight ship hull rebuilt from stations, with decks, transverse
// bulkheads and longitudinal girders fragmented into it so that junctions are conforming.
//
// Why rebuild: the hull files in ship-geometry/ are loose, overlapping B-spline patches (DTMB
// 5415: the bow patch lies over the main patch for about 4 m); OpenCASCADE's fragment fails on
// them, so CAD hulls could not be joined to decks or bulkheads. Instead the patches are only
// sampled (meshed in a scratch gmsh model and sliced at stations x = const), each station's
// half-section becomes one interpolating spline from the keel (y = 0) to the deck (z = D), and
// consecutive stations are joined by ruled surfaces. The hull is one connected surface by
// construction: neighbouring faces share station curves, the mirrored half shares the keel and
// stem lines, a flat transom closes a finite aft section and ruled faces to a stem line close the
// bow.
#include <gmsh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "generators.hpp"
#include "shiprk/error.hpp"
#include "vec_math.hpp"

namespace shiprk::mesher {

namespace {

namespace fs = std::filesystem;
namespace occ = gmsh::model::occ;
constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void fail(const ParamSet& p, const std::string& key, const std::string& what) {
  throw Error(p.file, p.lineOf(key), key, what);
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(5);
  s << v;
  return s.str();
}

/// Thickness and material of a part: the part's own entry, else the entry's default.
PartComponent component(const GeometrySpec& g, const std::string& name, const std::string& kind,
                        const std::string& partKey) {
  PartComponent c;
  c.name = name;
  c.kind = kind;
  auto t = g.thicknessOf.find(partKey);
  c.thickness = t != g.thicknessOf.end() ? t->second : g.thickness;
  if (!(c.thickness > 0.0))
    throw Error(g.params.file, g.params.lineOf("thickness"), "thickness",
                "component '" + name + "' has no positive thickness [m]; give thickness: or " +
                    "thickness: {" + partKey + ": …}");
  auto m = g.materialOf.find(partKey);
  c.material = m != g.materialOf.end() ? m->second : g.material;
  c.line = g.params.line;
  c.file = g.params.file;
  return c;
}

DirectionField constantField(const Vec3& d) {
  return [d](const Vec3&) { return d; };
}

/// NAME.PART for one, NAME.PART_K (K = 1, 2, ...) for several (docs/scene-format.md).
std::string partName(const std::string& base, const std::string& part, std::size_t k,
                     std::size_t n) {
  return n == 1 ? base + "." + part : base + "." + part + "_" + std::to_string(k + 1);
}

int addQuad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const int p0 = occ::addPoint(a[0], a[1], a[2]), p1 = occ::addPoint(b[0], b[1], b[2]);
  const int p2 = occ::addPoint(c[0], c[1], c[2]), p3 = occ::addPoint(d[0], d[1], d[2]);
  const int loop = occ::addCurveLoop(
      {occ::addLine(p0, p1), occ::addLine(p1, p2), occ::addLine(p2, p3), occ::addLine(p3, p0)});
  return occ::addPlaneSurface({loop});
}

// --- hull lines --------------------------------------------------------------------------------

/// One station's half-section in ship coordinates [m]: from the keel/stem point on the centre
/// plane (y = 0) up to the deck edge (z = depth).
struct Section {
  double x = 0.0;
  std::vector<double> y, z;
};

struct HullLines {
  std::vector<Section> sections;  ///< x increasing, aft to forward
  bool bowPoint = false;          ///< the forward end is a point (stem meets the deck)
  double bowX = 0.0;
  double depth = 0.0;  ///< z of the deck edge [m]
  double maxHalfBreadth = 0.0, minZ = 0.0;
  std::vector<std::string> notes;  ///< what was rebuilt, for MeshReport::healed
};

/// Wigley hull, AP at x = 0, keel at z = 0: y = B/2 (1 − (2ξ/L)²)(1 − ((T − z)/T)²) with
/// ξ = x − L/2 for z ≤ T, wall-sided above the waterline up to the depth.
HullLines wigleyLines(double L, double B, double T, double D, int nStations,
                      const std::vector<double>& extraStations) {
  HullLines h;
  h.depth = D;
  h.maxHalfBreadth = 0.5 * B;
  h.minZ = 0.0;
  std::vector<double> xs;
  for (int i = 0; i <= nStations; ++i) xs.push_back(L * i / nStations);
  for (double x : extraStations)  // like the other lines: none beyond the ends
    if (x > 1e-6 * L && x < L * (1.0 - 1e-6)) xs.push_back(x);
  std::sort(xs.begin(), xs.end());
  const int nz = 24;
  double last = -1e300;
  for (double x : xs) {
    if (x - last < 1e-6 * L) continue;
    last = x;
    Section s;
    s.x = x;
    const double xi = 2.0 * (x - 0.5 * L) / L;
    const double fx = std::max(0.0, 1.0 - xi * xi);
    for (int k = 0; k <= nz; ++k) {
      // Points closer together near the keel, where the section curves most.
      const double t = double(k) / nz;
      const double z = D * (1.0 - std::cos(0.5 * kPi * t));
      const double zz = std::min(z, T);
      const double q = (T - zz) / T;
      s.y.push_back(0.5 * B * fx * (1.0 - q * q));
      s.z.push_back(z);
    }
    h.sections.push_back(s);
  }
  std::ostringstream n;
  n << "hull: analytic Wigley form L = " << L << " m, B = " << B << " m, T = " << T << " m, depth "
    << D << " m, rebuilt from " << h.sections.size() << " exact stations joined by ruled faces";
  h.notes.push_back(n.str());
  return h;
}

/// Triangles of a sampled hull surface in ship coordinates (9 numbers each).
struct Triangles {
  std::vector<double> v;
  std::size_t size() const { return v.size() / 9; }
};

/// Half-section of the sampled surface at x: rays from the deck centre (0, D) downwards at
/// angles θ ∈ (0, π/2) from the horizontal; the farthest crossing of each ray is the outer skin.
/// Overlapping patches give nearly the same crossings, so overlaps do no harm. The keel point
/// is the lowest crossing on the centre plane. Returns false when the section is incomplete
/// (no deck crossing or no keel point): the station lies beyond the hull's ends.
bool sliceSection(const Triangles& tri, double x, double D, double yTol, int nRays, Section& s) {
  std::vector<double> seg;  // y0 z0 y1 z1
  for (std::size_t t = 0; t < tri.size(); ++t) {
    const double* p = &tri.v[9 * t];
    double pts[4];
    int n = 0;
    for (int e = 0; e < 3 && n < 4; ++e) {
      const double* a = p + 3 * e;
      const double* b = p + 3 * ((e + 1) % 3);
      const double da = a[0] - x, db = b[0] - x;
      if ((da < 0.0) == (db < 0.0) || da == db) continue;
      const double w = da / (da - db);
      pts[n++] = a[1] + w * (b[1] - a[1]);
      pts[n++] = a[2] + w * (b[2] - a[2]);
    }
    if (n == 4 && std::max(pts[0], pts[2]) >= -yTol) seg.insert(seg.end(), pts, pts + 4);
  }
  if (seg.empty()) return false;
  // Keel point: lowest crossing on the centre plane.
  double zKeel = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < seg.size(); k += 2)
    if (std::abs(seg[k]) <= yTol && seg[k + 1] < D) zKeel = std::min(zKeel, seg[k + 1]);
  if (!std::isfinite(zKeel)) return false;
  s = Section{};
  s.x = x;
  s.y.push_back(0.0);
  s.z.push_back(zKeel);
  for (int r = nRays - 1; r >= 0; --r) {
    const double th = 0.5 * kPi * r / nRays;  // r = 0: horizontal ray along the deck
    const double dy = std::cos(th), dz = -std::sin(th);
    double best = -1.0;
    for (std::size_t k = 0; k < seg.size(); k += 4) {
      const double ay = seg[k], az = seg[k + 1] - D, ey = seg[k + 2] - ay,
                   ez = seg[k + 3] - seg[k + 1];
      const double det = dy * (-ez) - dz * (-ey);
      if (std::abs(det) < 1e-300) continue;
      const double tt = (ay * (-ez) - az * (-ey)) / det;  // along the ray
      const double u = (dy * az - dz * ay) / det;         // along the segment
      if (u < 0.0 || u > 1.0 || tt <= 0.0) continue;
      best = std::max(best, tt);
    }
    if (best < 0.0) {
      if (r == 0) return false;  // no deck crossing: the hull does not reach the deck here
      continue;
    }
    const double yy = best * dy, zz = D + best * dz;
    if (zz <= zKeel + 1e-9 * D) continue;  // below the keel point: the ray hit the keel itself
    s.y.push_back(yy);
    s.z.push_back(r == 0 ? D : zz);
  }
  // Drop near-duplicates (a coarse sampling mesh gives the same crossing to close rays).
  Section c;
  c.x = x;
  for (std::size_t k = 0; k < s.y.size(); ++k) {
    if (!c.y.empty() && std::hypot(s.y[k] - c.y.back(), s.z[k] - c.z.back()) < 1e-4 * D) continue;
    c.y.push_back(s.y[k]);
    c.z.push_back(s.z[k]);
  }
  if (c.y.size() < 3) return false;
  s = c;
  return true;
}

struct KnownForm {
  const char* form;
  const char* relPath;    ///< below ship-geometry/
  double scale;           ///< model → ship
  double appFileMm;       ///< aft perpendicular in file x [mm]; x_ship = (AP − x_file)·s
  double depth, draught;  ///< default deck height and design draught above the keel [m]
};

const KnownForm kForms[] = {
    // DTMB 5415: model 1:24.83 (LPP 5.7189 m), FP at file x = 0, x growing aft, keel at z = 0.
    // The lowest sheer in the file is 10.1 m (full scale, aft quarter): the default main deck
    // at 10.0 m keeps every station complete.
    {"dtmb5415", "dtmb5415/ship_5415.igs", 24.83, 5718.9, 10.0, 6.15},
};

/// A hull file the project ships under ship-models/geometry/: looked up beside the scene (a
/// folder ship-models/geometry/ or geometry/ in the scene's folder or one of its parents, so a
/// copied ship-models/ tree keeps working), then in the source tree this binary was built from.
std::string findShipGeometry(const std::string& sceneDir, const std::string& rel) {
  std::vector<fs::path> roots;
  std::error_code ec;
  fs::path dir = sceneDir.empty() ? fs::current_path(ec) : fs::absolute(sceneDir, ec);
  for (int up = 0; up < 8 && !dir.empty(); ++up) {
    roots.push_back(dir / "ship-models" / "geometry");
    roots.push_back(dir / "geometry");
    if (dir == dir.parent_path()) break;
    dir = dir.parent_path();
  }
  roots.push_back(fs::path(SHIPRK_GEOMETRY_DIR));
  for (const auto& r : roots) {
    const fs::path p = r / rel;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return {};
}

/// Meshes the CAD patches in a scratch gmsh model (the builder's model is left as it is) and
/// returns the triangles in ship coordinates.
Triangles sampleCad(const std::string& path, double factor, bool flipX, double apMm) {
  std::string current;
  gmsh::model::getCurrent(current);
  Triangles tri;
  gmsh::model::add("shiprk_hull_sampling");
  try {
    gmsh::vectorpair imported;
    // The IGES reader prints its entity count even with General.Terminal = 0.
    double verbosity = 5.0;
    gmsh::option::getNumber("General.Verbosity", verbosity);
    gmsh::option::setNumber("General.Verbosity", 0);
    occ::importShapes(path, imported, true, "");
    gmsh::option::setNumber("General.Verbosity", verbosity);
    occ::synchronize();
    // Fine enough that the chord error at the bilge stays around a centimetre at ship scale,
    // coarse enough to take about a second: 1/300 of the file's length.
    double b[6];
    gmsh::model::getBoundingBox(-1, -1, b[0], b[1], b[2], b[3], b[4], b[5]);
    const double sizeMm = (b[3] - b[0]) / 300.0;
    gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * sizeMm);
    gmsh::option::setNumber("Mesh.MeshSizeMax", sizeMm);
    gmsh::option::setNumber("Mesh.Algorithm", 6);
    gmsh::option::setNumber("Mesh.RecombineAll", 0);
    gmsh::model::mesh::generate(2);
    std::vector<std::size_t> tags;
    std::vector<double> xyz, par;
    gmsh::model::mesh::getNodes(tags, xyz, par, -1, -1, true, false);
    std::map<std::size_t, std::size_t> slot;
    for (std::size_t k = 0; k < tags.size(); ++k) slot[tags[k]] = k;
    std::vector<std::size_t> elTags, elNodes;
    gmsh::model::mesh::getElementsByType(2, elTags, elNodes);
    tri.v.reserve(elNodes.size() * 3);
    for (std::size_t n : elNodes) {
      const std::size_t k = slot.at(n);
      const double x = flipX ? (apMm - xyz[3 * k]) : xyz[3 * k];
      tri.v.push_back(x * factor);
      tri.v.push_back(xyz[3 * k + 1] * factor);
      tri.v.push_back(xyz[3 * k + 2] * factor);
    }
  } catch (...) {
    gmsh::model::remove();
    gmsh::model::setCurrent(current);
    throw;
  }
  gmsh::model::remove();
  gmsh::model::setCurrent(current);
  return tri;
}

HullLines cadLines(const Triangles& tri, double D, double spacing, int nStations,
                   const std::vector<double>& extraStations, const std::string& what) {
  HullLines h;
  h.depth = D;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t k = 0; k < tri.v.size(); k += 3)
    for (int d = 0; d < 3; ++d)
      lo[d] = std::min(lo[d], tri.v[k + d]), hi[d] = std::max(hi[d], tri.v[k + d]);
  const double len = hi[0] - lo[0], yTol = 2e-3 * std::max(hi[1], 1e-9);
  const int nRays = 48;
  // Ends: the first and last complete stations, found on a fine scan from each end.
  const double step = std::min(0.25 * spacing, len / 400.0);
  Section probe;
  double xa = lo[0], xf = hi[0];
  while (xa < hi[0] && !sliceSection(tri, xa, D, yTol, nRays, probe)) xa += step;
  while (xf > xa && !sliceSection(tri, xf, D, yTol, nRays, probe)) xf -= step;
  // A raked transom: aft sections cut it, and their keel point climbs the transom steeply.
  // The flat transom goes where the keel profile is flatter than 45° (the transom knuckle).
  {
    Section next;
    while (xa + step < xf && sliceSection(tri, xa, D, yTol, nRays, probe) &&
           sliceSection(tri, xa + step, D, yTol, nRays, next) &&
           probe.z.front() - next.z.front() > step)
      xa += step;
  }
  // Forward of the last station, sections shrink to the stem point at the deck; stop where the
  // section is still a few spacings long, so the bow face is not a sliver.
  const double xFirstComplete = xf;
  auto girth = [](const Section& s) {
    double g = 0.0;
    for (std::size_t k = 1; k < s.y.size(); ++k)
      g += std::hypot(s.y[k] - s.y[k - 1], s.z[k] - s.z[k - 1]);
    return g;
  };
  while (xf > xa && (!sliceSection(tri, xf, D, yTol, nRays, probe) || girth(probe) < 3.0 * spacing))
    xf -= step;
  if (!(xf - xa > 0.1 * len))
    throw Error(what +
                ": the hull surface has no complete sections from the keel to the deck "
                "at z = " +
                fmt(D) + " m; is the depth above the sheer?");
  // The stem meets the deck at the bow tip: the foremost surface point near z = D on the
  // centre plane (the last complete station stops short of it, where sections vanish).
  double tip = xFirstComplete;
  for (std::size_t t = 0; t < tri.size(); ++t)
    for (int e = 0; e < 3; ++e) {
      const double* a = &tri.v[9 * t + 3 * e];
      const double* b = &tri.v[9 * t + 3 * ((e + 1) % 3)];
      if ((a[2] < D) == (b[2] < D) || a[2] == b[2]) continue;
      const double w = (D - a[2]) / (b[2] - a[2]);
      const double y = a[1] + w * (b[1] - a[1]);
      if (std::abs(y) < 4.0 * yTol + 0.02 * (hi[1] - lo[1]))
        tip = std::max(tip, a[0] + w * (b[0] - a[0]));
    }
  // Stop the last station where the section is still a few spacings long.
  const double dx = (xf - xa) / nStations;
  std::vector<double> xs;
  for (int i = 0; i <= nStations; ++i) xs.push_back(xa + dx * i);
  for (double x : extraStations)
    if (x > xa + 1e-6 && x < xf - 1e-6) xs.push_back(x);
  std::sort(xs.begin(), xs.end());
  // Uniform stations too close to an inserted one would make slivers: drop them.
  std::vector<double> keep;
  for (double x : xs) {
    bool extra = std::find(extraStations.begin(), extraStations.end(), x) != extraStations.end();
    bool close = false;
    if (!extra)
      for (double e : extraStations) close = close || std::abs(e - x) < 0.3 * dx;
    if (close && x != xa && x != xf) continue;
    if (!keep.empty() && x - keep.back() < 1e-6 * len) continue;
    keep.push_back(x);
  }
  h.maxHalfBreadth = 0.0;
  h.minZ = 1e300;
  for (double x : keep) {
    Section s;
    if (!sliceSection(tri, x, D, yTol, nRays, s))
      throw Error(what + ": station x = " + fmt(x) +
                  " m has no complete section from the keel "
                  "to the deck at z = " +
                  fmt(D) +
                  " m (a gap between CAD patches, or the sheer "
                  "below the deck there)");
    for (std::size_t k = 0; k < s.y.size(); ++k) {
      h.maxHalfBreadth = std::max(h.maxHalfBreadth, s.y[k]);
      h.minZ = std::min(h.minZ, s.z[k]);
    }
    h.sections.push_back(std::move(s));
  }
  h.bowPoint = tip > xf + 1e-3 * len;
  h.bowX = tip;
  std::ostringstream n;
  n << "hull: rebuilt from " << tri.size() << " sampling triangles of the CAD patches as "
    << h.sections.size() << " stations (x = " << fmt(xa) << " … " << fmt(xf)
    << " m, 1 keel point + up to " << nRays << " ray crossings each) joined by ruled faces; "
    << "patch overlaps and seams are gone (each station takes the outer skin)";
  h.notes.push_back(n.str());
  if (h.bowPoint)
    h.notes.push_back("hull: bow closed by ruled faces from the last station (x = " + fmt(xf) +
                      " m) to a straight stem line up to the deck (x = " + fmt(tip) + " m)");
  if (lo[0] < xa - 1e-6 * len)
    h.notes.push_back("hull: aft end closed by a flat transom at x = " + fmt(xa) +
                      " m (the CAD "
                      "reaches x = " +
                      fmt(lo[0]) + " m above the deck or with a raked transom)");
  if (hi[2] > D + 1e-6 * D)
    h.notes.push_back("hull: CAD surface above the deck at z = " + fmt(D) + " m (up to " +
                      fmt(hi[2]) + " m) is cut off");
  return h;
}

// --- offsets table ---------------------------------------------------------------------------

/// An offsets table (docs/mesher.md, "Offsets tables"): half-breadths y(x_i, z_k) [m], NaN where
/// the station has no hull at that waterline.
struct OffsetsTable {
  std::vector<double> x, z;            ///< stations (ascending), waterlines (ascending) [m]
  std::vector<std::vector<double>> y;  ///< y[i][k]
  std::string path;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

OffsetsTable readOffsets(const std::string& path, double scale, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw Error(what + ": offsets table '" + path + "' cannot be read");
  OffsetsTable t;
  t.path = path;
  std::string text;
  int lineNo = 0;
  bool header = false;
  auto bad = [&](const std::string& m) -> Error {
    return Error(path + ":" + std::to_string(lineNo) + ": offsets table: " + m);
  };
  auto number = [&](const std::string& cell, const char* what2) {
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    if (cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(v))
      throw bad(std::string("expected a number for ") + what2 + ", got '" + cell + "'");
    return v;
  };
  while (std::getline(in, text)) {
    ++lineNo;
    const std::string s = trim(text);
    if (s.empty() || s[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(s);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(trim(cell));
    if (!s.empty() && s.back() == ',') cells.push_back("");
    if (!header) {
      // Header: a label, then the waterline heights z_k [m above the baseline].
      if (cells.size() < 3) throw bad("the header needs a label and at least two waterlines");
      for (std::size_t k = 1; k < cells.size(); ++k) {
        const double z = number(cells[k], "a waterline height") * scale;
        if (!t.z.empty() && !(z > t.z.back()))
          throw bad("waterline heights must increase from left to right");
        t.z.push_back(z);
      }
      header = true;
      continue;
    }
    if (cells.size() > t.z.size() + 1)
      throw bad("row has " + std::to_string(cells.size() - 1) + " half-breadths for " +
                std::to_string(t.z.size()) + " waterlines");
    const double x = number(cells[0], "the station position") * scale;
    if (!t.x.empty() && !(x > t.x.back())) throw bad("station positions must increase");
    std::vector<double> row(t.z.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 1; k < cells.size(); ++k) {
      if (cells[k].empty() || cells[k] == "-") continue;
      const double y = number(cells[k], "a half-breadth") * scale;
      if (y < 0.0) throw bad("half-breadths must be ≥ 0 (the table is the y ≥ 0 half)");
      row[k - 1] = y;
    }
    // A station's waterlines form one run from its keel up: no gap inside.
    std::size_t first = row.size(), last = 0;
    for (std::size_t k = 0; k < row.size(); ++k)
      if (!std::isnan(row[k])) first = std::min(first, k), last = k;
    for (std::size_t k = first; k < last; ++k)
      if (std::isnan(row[k]))
        throw bad("station x = " + fmt(x) + " has a gap at waterline z = " + fmt(t.z[k]) +
                  " m (give the half-breadths from its keel up without gaps)");
    t.x.push_back(x);
    t.y.push_back(std::move(row));
  }
  if (!header) throw Error(what + ": offsets table '" + path + "' has no header row");
  if (t.x.size() < 2)
    throw Error(what + ": offsets table '" + path + "' needs at least 2 stations");
  return t;
}

/// Hull lines from an offsets table: stations interpolated in x (Catmull–Rom over the table's
/// stations where four neighbours carry the waterline, linear otherwise); each section runs
/// from its keel (the lowest waterline it carries, on the centre plane), through the flat of
/// bottom (the half-breadth at that waterline) and the higher waterlines, to the deck z = D.
HullLines offsetLines(const OffsetsTable& t, double D, double spacing,
                      const std::vector<double>& extraStations, const std::string& what) {
  if (D > t.z.back() + 1e-9)
    throw Error(what + ": the deck at z = " + fmt(D) + " m is above the highest waterline of '" +
                t.path + "' (" + fmt(t.z.back()) + " m)");
  const std::size_t nx = t.x.size(), nz = t.z.size();
  const double x0 = t.x.front(), x1 = t.x.back(), L = x1 - x0;
  auto value = [&](double x, std::size_t k) {
    std::size_t i = 0;
    while (i + 2 < nx && t.x[i + 1] <= x) ++i;
    const double a = t.y[i][k], b = t.y[i + 1][k];
    if (std::isnan(a) || std::isnan(b)) return std::numeric_limits<double>::quiet_NaN();
    const double u = std::clamp((x - t.x[i]) / (t.x[i + 1] - t.x[i]), 0.0, 1.0);
    if (i == 0 || i + 2 >= nx || std::isnan(t.y[i - 1][k]) || std::isnan(t.y[i + 2][k]))
      return a + u * (b - a);
    // Catmull–Rom on a non-uniform grid (tangents by centred differences).
    const double h0 = t.x[i] - t.x[i - 1], h1 = t.x[i + 1] - t.x[i], h2 = t.x[i + 2] - t.x[i + 1];
    const double m0 = (b - t.y[i - 1][k]) / (h0 + h1) * h1;
    const double m1 = (t.y[i + 2][k] - a) / (h1 + h2) * h1;
    const double u2 = u * u, u3 = u2 * u;
    const double v = (2 * u3 - 3 * u2 + 1) * a + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * b +
                     (u3 - u2) * m1;
    return std::max(v, 0.0);
  };
  const int nStations = std::clamp(static_cast<int>(std::ceil(L / (6.0 * spacing))), 40, 120);
  const double dx = L / nStations;
  std::vector<double> xs;
  for (int i = 0; i <= nStations; ++i) xs.push_back(x0 + dx * i);
  for (double x : extraStations)
    if (x > x0 + 1e-6 * L && x < x1 - 1e-6 * L) xs.push_back(x);
  std::sort(xs.begin(), xs.end());
  std::vector<double> keep;
  for (double x : xs) {
    const bool extra =
        std::find(extraStations.begin(), extraStations.end(), x) != extraStations.end();
    bool close = false;
    if (!extra)
      for (double e : extraStations) close = close || std::abs(e - x) < 0.3 * dx;
    if (close && x != x0 && x != x1) continue;
    if (!keep.empty() && x - keep.back() < 1e-6 * L) continue;
    keep.push_back(x);
  }
  HullLines h;
  h.depth = D;
  h.minZ = 1e300;
  for (double x : keep) {
    Section s;
    s.x = x;
    std::vector<double> hy, hz;
    for (std::size_t k = 0; k < nz; ++k) {
      const double y = value(x, k);
      if (std::isnan(y)) continue;
      if (t.z[k] < D - 1e-9) {
        hy.push_back(y), hz.push_back(t.z[k]);
      } else {  // the deck edge: interpolated between the waterlines round it
        double yd = y;
        if (t.z[k] > D + 1e-9 && !hz.empty())
          yd = hy.back() + (D - hz.back()) / (t.z[k] - hz.back()) * (y - hy.back());
        hy.push_back(yd), hz.push_back(D);
        break;
      }
    }
    if (hz.size() < 2 || hz.back() < D - 1e-9)
      throw Error(what + ": station x = " + fmt(x) + " m of '" + t.path +
                  "' has no section from its keel to the deck at z = " + fmt(D) +
                  " m (fewer than two waterlines there, or none reaching the deck)");
    s.y.push_back(0.0), s.z.push_back(hz.front());
    for (std::size_t k = 0; k < hy.size(); ++k) {
      if (std::hypot(hy[k] - s.y.back(), hz[k] - s.z.back()) < 1e-6 * (1.0 + D)) continue;
      s.y.push_back(hy[k]), s.z.push_back(hz[k]);
    }
    if (s.y.size() < 2) throw Error(what + ": station x = " + fmt(x) + " m has an empty section");
    if (s.y.size() == 2) {  // a vertical stem line: give it a midpoint like the others
      s.y.insert(s.y.begin() + 1, 0.5 * (s.y[0] + s.y[1]));
      s.z.insert(s.z.begin() + 1, 0.5 * (s.z[0] + s.z[1]));
    }
    for (std::size_t k = 0; k < s.y.size(); ++k) {
      h.maxHalfBreadth = std::max(h.maxHalfBreadth, s.y[k]);
      h.minZ = std::min(h.minZ, s.z[k]);
    }
    h.sections.push_back(std::move(s));
  }
  std::ostringstream n;
  n << "hull: rebuilt from the offsets table " << fs::path(t.path).filename().string() << " (" << nx
    << " stations × " << nz << " waterlines) as " << h.sections.size()
    << " stations (x = " << fmt(x0) << " … " << fmt(x1) << " m) joined by ruled faces";
  h.notes.push_back(n.str());
  return h;
}

}  // namespace

Part makeHull(const GeometrySpec& g, const SourceContext& ctx) {
  const ParamSet& p = g.params;
  const std::string form = p.string("form", "");
  const std::string file = p.string("file", "");
  const std::string offsets = p.string("offsets", "");
  const Vec3 o = [&] {
    auto v = p.vector("origin", {0, 0, 0});
    if (v.size() != 3) fail(p, "origin", "expected 3 numbers [m]");
    return Vec3{v[0], v[1], v[2]};
  }();
  const std::string mirror = p.string("mirror", "y");
  if (mirror != "y" && mirror != "none")
    fail(p, "mirror",
         "the hull generator builds a half hull (y ≥ 0) and mirrors it in y = 0: "
         "expected \"y\" (default) or \"none\", got \"" +
             mirror + "\"");
  auto list = [&](const std::string& key) {
    auto v = p.vector(key, {});
    std::sort(v.begin(), v.end());
    return v;
  };
  const std::vector<double> decks = list("deck_heights"), bulkheads = list("bulkhead_positions"),
                            girders = list("girder_positions");
  for (std::size_t k = 1; k < bulkheads.size(); ++k)
    if (bulkheads[k] - bulkheads[k - 1] < 1e-6)
      fail(p, "bulkhead_positions", "positions must differ, got " + fmt(bulkheads[k]) + " twice");
  const std::string what = Error::format(p.file, p.line, "geometry", "'" + g.name + "' (hull)");
  // A block of the hull (x_range: [x_aft, x_fwd], hull coordinates like the bulkheads): only the
  // stations between the two cuts are built, the cuts become stations, and the members inside
  // are kept. The cut ends stay open (a bulkhead closes one where it stands there); the sets
  // NAME.aft_cut and NAME.fwd_cut hold their particles for a boundary condition.
  const bool block = p.has("x_range");
  double blockX0 = -1e300, blockX1 = 1e300;
  if (block) {
    const auto r = p.vector("x_range", {});
    if (r.size() != 2 || !(r[0] < r[1]))
      fail(p, "x_range", "expected [x_aft, x_fwd] with x_aft < x_fwd [m, hull coordinates]");
    blockX0 = r[0], blockX1 = r[1];
    if (blockX1 - blockX0 < 2.0 * ctx.spacing)
      fail(p, "x_range",
           "the block is " + fmt(blockX1 - blockX0) + " m long, less than two spacings (" +
               fmt(2.0 * ctx.spacing) + " m)");
  }
  // Stiffening: flat-bar frames (rings in x = const) and longitudinals at given positions.
  if (p.has("heal"))
    fail(p, "heal", "the hull generator rebuilds the hull and needs no healing; remove this key");
  for (const char* key : {"stiffener_count", "stiffener_spacing"})
    if (p.has(key))
      fail(p, key,
           "the hull places its longitudinal stiffeners at given positions: "
           "longitudinal_positions [|y| of bottom longitudinals, m] and stringer_heights [z of "
           "side stringers, m], with web_height");
  if (p.has("frame_count"))
    fail(p, "frame_count",
         "hull frames are placed by frame_spacing (x = k · spacing from the aft perpendicular) "
         "or frame_positions [x, m]");
  for (const char* key : {"flange_width", "frame_flange_width"})
    if (p.has(key) && p.number(key, 0.0) != 0.0)
      fail(p, key, "the hull generator makes flat-bar stiffeners and frames only (no flanges)");
  if (p.has("profile") && p.string("profile", "flat") != "flat")
    fail(p, "profile", "the hull generator makes flat-bar stiffeners and frames only");
  const std::vector<double> longis = [&] {
    std::vector<double> v;
    for (double y : list("longitudinal_positions")) v.push_back(std::abs(y));
    std::sort(v.begin(), v.end());
    return v;
  }();
  const std::vector<double> stringerZ = list("stringer_heights");
  const double hw = p.number("web_height", 0.0), hf = p.number("frame_web_height", 0.0);
  if ((!longis.empty() || !stringerZ.empty()) && !(hw > 0.0))
    fail(p, "web_height", "longitudinal stiffeners need web_height [m]");
  std::vector<double> frameX = list("frame_positions");
  const double frameSpacing = p.number("frame_spacing", 0.0);
  if (p.has("frame_spacing") && !frameX.empty())
    fail(p, "frame_spacing", "give frame_spacing or frame_positions, not both");
  if ((p.has("frame_spacing") || !frameX.empty()) && !(hf > 0.0))
    fail(p, "frame_web_height", "frames need frame_web_height [m]");
  const double h = ctx.spacing;
  for (std::size_t k = 0; k < longis.size(); ++k) {
    if (longis[k] < 0.5 * h)
      fail(p, "longitudinal_positions",
           "a longitudinal at |y| = " + fmt(longis[k]) +
               " m is on the centre plane; use girder_positions: [0] for a centre member");
    if (k > 0 && longis[k] - longis[k - 1] < 0.5 * h)
      fail(p, "longitudinal_positions", "positions closer than half a spacing");
    for (double y : girders)
      if (std::abs(std::abs(y) - longis[k]) < 0.5 * h)
        fail(p, "longitudinal_positions",
             "longitudinal at |y| = " + fmt(longis[k]) + " m is within half a spacing of the " +
                 "girder at " + fmt(y) + " m");
  }
  for (std::size_t k = 0; k < stringerZ.size(); ++k) {
    if (k > 0 && stringerZ[k] - stringerZ[k - 1] < 0.5 * h)
      fail(p, "stringer_heights", "heights closer than half a spacing");
    for (double z : decks)
      if (std::abs(z - stringerZ[k]) < 0.5 * h)
        fail(p, "stringer_heights",
             "stringer at z = " + fmt(stringerZ[k]) + " m is within half a spacing of the deck " +
                 "at " + fmt(z) + " m");
  }
  // Frame candidates: every k · frame_spacing (k ≥ 1) up to xMax; those off the rebuilt hull's
  // stations are dropped later. A frame within one spacing of a bulkhead is the bulkhead.
  std::vector<double> framesAtBulkheads;
  auto frameStations = [&](double xMax) {
    std::vector<double> xs = frameX;
    if (frameSpacing > 0.0)
      for (int k = 1; k * frameSpacing < xMax; ++k) xs.push_back(k * frameSpacing);
    std::vector<double> keep;
    for (double x : xs) {
      bool nearBulkhead = false;
      for (double b : bulkheads) nearBulkhead = nearBulkhead || std::abs(x - b) < h;
      if (nearBulkhead)
        framesAtBulkheads.push_back(x);
      else if (keep.empty() || x - keep.back() > 0.5 * h)
        keep.push_back(x);
    }
    return keep;
  };
  auto withFrames = [&](const std::vector<double>& frames) {
    std::vector<double> xs = bulkheads;
    xs.insert(xs.end(), frames.begin(), frames.end());
    if (block) {  // the cuts are stations (the lines ignore one beyond the hull's ends)
      for (double x : {blockX0, blockX1})
        if (std::find(xs.begin(), xs.end(), x) == xs.end()) xs.push_back(x);
    }
    std::sort(xs.begin(), xs.end());
    return xs;
  };

  // Hull coordinates are the generator's own (AP at x = 0, keel at z = 0); origin shifts the
  // whole structure, so bulkhead/girder/deck positions are given relative to it.
  HullLines lines;
  std::vector<double> frames;
  const int sources = (form.empty() ? 0 : 1) + (file.empty() ? 0 : 1) + (offsets.empty() ? 0 : 1);
  if (form == "wigley") {
    if (sources > 1) fail(p, "file", "form wigley is analytic: give no file or offsets");
    const double L = p.number("length", 100.0), B = p.number("breadth", 10.0);
    const double T = p.number("draught", 6.25);
    const double D = p.number("depth", decks.empty() ? T : decks.back());
    if (!(L > 0 && B > 0 && T > 0 && D > 0)) fail(p, "length", "dimensions must be positive [m]");
    if (D < T) fail(p, "depth", "the Wigley hull needs depth ≥ draught (" + fmt(T) + " m)");
    frames = frameStations(L);
    lines = wigleyLines(L, B, T, D, std::max(40, static_cast<int>(std::ceil(L / (6.0 * h)))),
                        withFrames(frames));
  } else if (!offsets.empty()) {
    if (sources > 1) fail(p, "offsets", "give one of form, file or offsets");
    const double scale = p.number("scale", 1.0);
    if (!(scale > 0.0)) fail(p, "scale", "must be positive");
    const OffsetsTable table = readOffsets(offsets, scale, what);
    const double D = p.number("depth", !decks.empty() ? decks.back() : table.z.back());
    frames = frameStations(table.x.back());
    lines = offsetLines(table, D, h, withFrames(frames), what);
  } else if (!form.empty() || !file.empty()) {
    const KnownForm* known = nullptr;
    for (const auto& k : kForms)
      if (form == k.form) known = &k;
    if (!form.empty() && !known && file.empty())
      fail(p, "form",
           "form '" + form + "' has no built-in lines: give its CAD file as file: " +
               "(known forms: wigley, dtmb5415) or an offsets table as offsets:");
    std::string path = file;
    if (path.empty()) {
      path = findShipGeometry(ctx.sceneDir, known->relPath);
      if (path.empty())
        fail(p, "form",
             std::string("form ") + known->form + " needs ship-models/geometry/" + known->relPath +
                 "; not found above the scene nor in " + SHIPRK_GEOMETRY_DIR +
                 ": give its CAD file as file:");
    } else if (!fs::is_regular_file(path)) {
      fail(p, "file", "hull file '" + path + "' does not exist");
    }
    const double scale = p.number("scale", known ? known->scale : 1.0);
    if (!(scale > 0.0)) fail(p, "scale", "must be positive");
    // OpenCASCADE delivers IGES/STEP in mm, and the FreeCAD BREPs are in mm.
    const double factor = 1e-3 * scale;
    const double D = p.number("depth", !decks.empty() ? decks.back() : known ? known->depth : 0.0);
    if (!(D > 0.0)) fail(p, "depth", "give the deck height above the keel [m]");
    const Triangles tri = sampleCad(path, factor, known != nullptr, known ? known->appFileMm : 0.0);
    double lo = 1e300, hi = -1e300;
    for (std::size_t k = 0; k < tri.v.size(); k += 3)
      lo = std::min(lo, tri.v[k]), hi = std::max(hi, tri.v[k]);
    const double lenGuess = hi - lo;
    const int nStations = std::max(40, static_cast<int>(std::ceil(lenGuess / (6.0 * h))));
    frames = frameStations(hi);
    lines = cadLines(tri, D, h, std::min(nStations, 120), withFrames(frames), what);
  } else {
    fail(p, "form", "missing: give form: (wigley, dtmb5415), file: or offsets:");
  }
  const double D = lines.depth;
  for (double z : decks)
    if (!(z > lines.minZ && z <= D + 1e-9))
      fail(p, "deck_heights",
           "deck at z = " + fmt(z) + " m is outside the hull (keel " + fmt(lines.minZ) +
               " m, deck edge " + fmt(D) + " m)");
  const double xAft = lines.sections.front().x;
  const double xFwd = lines.bowPoint ? lines.bowX : lines.sections.back().x;
  for (double x : bulkheads)
    if (!(x > xAft && x < xFwd))
      fail(p, "bulkhead_positions",
           "bulkhead at x = " + fmt(x) + " m is outside the hull (" + fmt(xAft) + " … " +
               fmt(xFwd) + " m)");
  for (double y : girders)
    if (!(std::abs(y) < lines.maxHalfBreadth))
      fail(p, "girder_positions",
           "girder at y = " + fmt(y) + " m is outside the hull (|y| < " +
               fmt(lines.maxHalfBreadth) + " m)");
  for (double y : longis)
    if (!(y < lines.maxHalfBreadth))
      fail(p, "longitudinal_positions",
           "longitudinal at |y| = " + fmt(y) + " m is outside the hull (|y| < " +
               fmt(lines.maxHalfBreadth) + " m)");
  for (double z : stringerZ)
    if (!(z > lines.minZ && z < D))
      fail(p, "stringer_heights",
           "stringer at z = " + fmt(z) + " m is outside the hull (keel " + fmt(lines.minZ) +
               " m, deck edge " + fmt(D) + " m)");
  for (double x : frameX)
    if (!(x > xAft && x < xFwd))
      fail(p, "frame_positions",
           "frame at x = " + fmt(x) + " m is outside the hull (" + fmt(xAft) + " … " + fmt(xFwd) +
               " m)");

  // --- the block: stations, bulkheads and frames between the cuts ----------------------------
  const double xTol = 1e-5 * (xFwd - xAft);
  bool cutAft = false, cutFwd = false;
  std::vector<double> bulkheadX;        // the bulkheads built
  std::vector<std::size_t> bulkheadNo;  // their places in bulkhead_positions (for the names)
  for (std::size_t k = 0; k < bulkheads.size(); ++k)
    if (bulkheads[k] > blockX0 - xTol && bulkheads[k] < blockX1 + xTol)
      bulkheadX.push_back(bulkheads[k]), bulkheadNo.push_back(k);
  struct Cut {
    double x;
    const char* set;
    int closing = -1;  ///< index into bulkheadX of the bulkhead standing at the cut, or -1
  };
  std::vector<Cut> blockCuts;
  if (block) {
    const double xLast = lines.sections.back().x;
    if (!(blockX0 < xLast - h && blockX1 > xAft + h))
      fail(p, "x_range",
           "the block " + fmt(blockX0) + " … " + fmt(blockX1) + " m misses the hull's stations (" +
               fmt(xAft) + " … " + fmt(xLast) + " m)");
    cutAft = blockX0 > xAft + xTol;
    cutFwd = blockX1 < xFwd - xTol;
    if (cutAft) blockCuts.push_back({blockX0, ".aft_cut"});
    if (cutFwd) blockCuts.push_back({blockX1, ".fwd_cut"});
    for (Cut& c : blockCuts)
      for (std::size_t k = 0; k < bulkheadX.size(); ++k)
        if (std::abs(bulkheadX[k] - c.x) < xTol) c.closing = static_cast<int>(k);
    if (cutFwd && blockX1 > xLast + xTol)
      fail(p, "x_range",
           "x_fwd = " + fmt(blockX1) + " m lies in the bow closure (" + fmt(xLast) + " … " +
               fmt(xFwd) + " m, ruled to the stem): cut at or aft of " + fmt(xLast) +
               " m, or give at least " + fmt(xFwd) + " m to keep the bow");
    const std::size_t all = lines.sections.size();
    std::vector<Section> kept;
    for (auto& sec : lines.sections)
      if (sec.x > blockX0 - xTol && sec.x < blockX1 + xTol) kept.push_back(std::move(sec));
    if ((cutAft && std::abs(kept.front().x - blockX0) > xTol) ||
        (cutFwd && std::abs(kept.back().x - blockX1) > xTol))
      throw Error(what + ": internal: a cut of x_range is not a station");
    lines.sections = std::move(kept);
    if (cutFwd) lines.bowPoint = false;
    std::ostringstream n;
    n << "hull: block x = " << fmt(lines.sections.front().x) << " … "
      << fmt(cutFwd ? lines.sections.back().x : xFwd) << " m of the hull's " << fmt(xAft) << " … "
      << fmt(xFwd) << " m (" << lines.sections.size() << " of " << all << " stations, "
      << bulkheadX.size() << " of " << bulkheads.size() << " bulkheads)";
    for (const Cut& c : blockCuts)
      n << "; cut at x = " << fmt(c.x) << " m "
        << (c.closing >= 0 ? "closed by its bulkhead" : "open") << ", its edge particles in set "
        << g.name << c.set;
    lines.notes.push_back(n.str());
    std::vector<double> inside;
    for (double x : frames)
      if (x > blockX0 + xTol && x < blockX1 - xTol) inside.push_back(x);
    frames = std::move(inside);
    std::erase_if(framesAtBulkheads,
                  [&](double x) { return x < blockX0 - xTol || x > blockX1 + xTol; });
    std::erase_if(lines.notes, [&](const std::string& s) {
      return (cutFwd && s.starts_with("hull: bow closed")) ||
             (cutAft && s.starts_with("hull: aft end closed"));
    });
  }

  // --- topology by construction ------------------------------------------------------------
  // Every face is built from shared points and curves, so junctions conform without a boolean
  // (OpenCASCADE's fragment took 17 s on 80 ruled hull faces and is not needed). Each station
  // section is split at breakpoints: keel; members standing on the bottom (girders and
  // longitudinals, y = const) in order of y; members meeting the side (lower decks and
  // stringers, z = const) in order of z; deck edge (z = D). Consecutive stations' sub-curves
  // bound one shell face; lines joining equal breakpoints lie in the member planes, so girders,
  // longitudinals, decks and stringers are plane faces on them. A breakpoint the section does
  // not reach (a girder beyond the bilge, a deck below a rising keel) only splits the curve; no
  // member is attached there.
  const double mainDeckTol = 1e-9 * (1.0 + D);
  std::vector<double> lower;  // lower decks, ascending
  bool mainDeck = false;
  for (double z : decks) {
    if (z > D - mainDeckTol)
      mainDeck = true;
    else
      lower.push_back(z);
  }
  std::vector<double>
      gy;  // girder feet at y > 0 (each mirrored); a girder at y = 0 stands on the keel
  bool centreGirder = false;
  for (double y : girders) {
    if (std::abs(y) < 1e-9)
      centreGirder = true;
    else
      gy.push_back(std::abs(y));
  }
  std::sort(gy.begin(), gy.end());
  gy.erase(std::unique(gy.begin(), gy.end()), gy.end());
  const int nG = static_cast<int>(gy.size()), nL = static_cast<int>(lower.size());
  const int nLo = static_cast<int>(longis.size()), nSt = static_cast<int>(stringerZ.size());
  enum class Bp { Keel, Girder, Longitudinal, Deck, Stringer, Top };
  struct BpDef {
    Bp type;
    double level;  ///< y (girder, longitudinal) or z (deck, stringer) [m]
    int member;    ///< index among its kind
  };
  std::vector<BpDef> bps{{Bp::Keel, 0.0, -1}};
  {
    std::vector<BpDef> ys, zs;
    for (int k = 0; k < nG; ++k) ys.push_back({Bp::Girder, gy[k], k});
    for (int k = 0; k < nLo; ++k) ys.push_back({Bp::Longitudinal, longis[k], k});
    for (int k = 0; k < nL; ++k) zs.push_back({Bp::Deck, lower[k], k});
    for (int k = 0; k < nSt; ++k) zs.push_back({Bp::Stringer, stringerZ[k], k});
    auto byLevel = [](const BpDef& a, const BpDef& b) { return a.level < b.level; };
    std::stable_sort(ys.begin(), ys.end(), byLevel);
    std::stable_sort(zs.begin(), zs.end(), byLevel);
    bps.insert(bps.end(), ys.begin(), ys.end());
    bps.insert(bps.end(), zs.begin(), zs.end());
    bps.push_back({Bp::Top, D, -1});
  }
  const int nb = static_cast<int>(bps.size());
  const int top = nb - 1;
  std::vector<int> girderBp(nG), longBp(nLo), deckBp(nL), stringerBp(nSt);
  for (int j = 0; j < nb; ++j) {
    const BpDef& b = bps[j];
    if (b.type == Bp::Girder) girderBp[b.member] = j;
    if (b.type == Bp::Longitudinal) longBp[b.member] = j;
    if (b.type == Bp::Deck) deckBp[b.member] = j;
    if (b.type == Bp::Stringer) stringerBp[b.member] = j;
  }
  auto isY = [&](int j) { return bps[j].type == Bp::Girder || bps[j].type == Bp::Longitudinal; };
  auto isZ = [&](int j) { return bps[j].type == Bp::Deck || bps[j].type == Bp::Stringer; };
  const double zGirder = nL > 0 ? lower.front() : D;
  const int girderLevel = nL > 0 ? deckBp[0] : top;  // breakpoint index of the girders' top deck

  struct Station {
    double x = 0.0;
    std::vector<double> y, z, s;  // polyline with arc length
    std::vector<double> bs;       // breakpoint arc positions
    std::vector<double> by, bz;   // breakpoint coordinates
    std::vector<char> valid;
    std::vector<char> attach;  // a member is joined to the shell at this breakpoint
    std::vector<char> girder;  // side girder k is built at this station
    bool degenerate = false;
  };
  std::vector<Station> st;
  for (const auto& sec : lines.sections) {
    Station t;
    t.x = sec.x;
    t.y = sec.y;
    t.z = sec.z;
    t.s.push_back(0.0);
    for (std::size_t k = 1; k < t.y.size(); ++k)
      t.s.push_back(t.s.back() + std::hypot(t.y[k] - t.y[k - 1], t.z[k] - t.z[k - 1]));
    t.degenerate = *std::max_element(t.y.begin(), t.y.end()) < 1e-9 * (1.0 + lines.maxHalfBreadth);
    const double S = t.s.back();
    t.bs.assign(nb, -1.0);
    t.valid.assign(nb, 0);
    t.bs[0] = 0.0, t.valid[0] = 1;
    t.bs[top] = S, t.valid[top] = 1;
    auto firstCrossing = [&](const std::vector<double>& v, double level) {
      for (std::size_t k = 1; k < v.size(); ++k)
        if ((v[k - 1] - level) * (v[k] - level) <= 0.0 && v[k] != v[k - 1]) {
          const double w = (level - v[k - 1]) / (v[k] - v[k - 1]);
          return t.s[k - 1] + w * (t.s[k] - t.s[k - 1]);
        }
      return -1.0;
    };
    const double gap = 1e-3 * S + 1e-9;
    for (int j = 1; j < top; ++j) {
      if (!isZ(j)) continue;
      const double level = bps[j].level;
      const double sd =
          t.degenerate || t.z.front() >= level - gap ? -1.0 : firstCrossing(t.z, level);
      if (sd > gap && sd < S - gap) t.bs[j] = sd, t.valid[j] = 1;
    }
    const double sTopG = t.valid[girderLevel] ? t.bs[girderLevel] : -1.0;
    for (int j = 1; j < top; ++j) {
      if (!isY(j)) continue;
      const double sg = t.degenerate ? -1.0 : firstCrossing(t.y, bps[j].level);
      if (sg > gap && sTopG > 0.0 && sg < sTopG - gap) t.bs[j] = sg, t.valid[j] = 1;
    }
    // Strictly increasing: a valid breakpoint behind an earlier one is dropped; the rest are
    // placed evenly between their valid neighbours.
    double last = 0.0;
    for (int j = 1; j < top; ++j)
      if (t.valid[j] && t.bs[j] <= last + gap)
        t.valid[j] = 0;
      else if (t.valid[j])
        last = t.bs[j];
    if (t.valid[top - 1] && t.bs[top - 1] >= S - gap) t.valid[top - 1] = 0;
    for (int j = 1; j < top; ++j) {
      if (t.valid[j]) continue;
      int a = j - 1, b = j + 1;
      while (!t.valid[b]) ++b;
      t.bs[j] = t.bs[a] + (t.bs[b] - t.bs[a]) / (b - a);
    }
    std::vector<double> slopeY(nb, 0.0), slopeZ(nb, 0.0);  // unit tangent at the breakpoint
    for (int j = 0; j < nb; ++j) {
      const double sj = t.bs[j];
      std::size_t k = 1;
      while (k + 1 < t.s.size() && t.s[k] < sj) ++k;
      const double w = t.s[k] > t.s[k - 1]
                           ? std::clamp((sj - t.s[k - 1]) / (t.s[k] - t.s[k - 1]), 0.0, 1.0)
                           : 0.0;
      t.by.push_back(j == 0 || t.degenerate ? 0.0 : t.y[k - 1] + w * (t.y[k] - t.y[k - 1]));
      t.bz.push_back(j == top ? D : j == 0 ? t.z.front() : t.z[k - 1] + w * (t.z[k] - t.z[k - 1]));
      if (t.valid[j] && isZ(j)) t.bz[j] = bps[j].level;  // exactly in the deck or stringer
      if (t.valid[j] && isY(j)) t.by[j] = bps[j].level;  // exactly in the girder/longitudinal
      const double seg = std::max(t.s[k] - t.s[k - 1], 1e-300);
      slopeY[j] = (t.y[k] - t.y[k - 1]) / seg;
      slopeZ[j] = (t.z[k] - t.z[k - 1]) / seg;
    }
    // Members joined here. Longitudinals: on a bottom flatter than 45°, below the girders'
    // deck; stringers: on a side steeper than 45°, clear of the girders.
    t.attach.assign(nb, 0);
    t.attach[0] = t.attach[top] = 1;
    // A side girder is built where it is at least half a spacing tall and stands at least half
    // a spacing inboard of the shell at its deck: where the bilge rises into the deck, the
    // sliver strips of a shorter girder (and of the deck outboard of it) would set the stable
    // step (measured on the warship: 3.0e-6 s, limited at a 3.6 m deck end of a 7 m girder).
    t.girder.assign(nG, 0);
    for (int k = 0; k < nG; ++k)
      t.girder[k] = t.valid[girderBp[k]] && t.valid[girderLevel] &&
                    zGirder - t.bz[girderBp[k]] >= 0.5 * h && t.by[girderLevel] - gy[k] >= 0.5 * h;
    double outerGirder = 0.0;
    for (int k = 0; k < nG; ++k)
      if (t.girder[k]) outerGirder = std::max(outerGirder, gy[k]);
    for (int j = 1; j < top; ++j) {
      if (!t.valid[j]) continue;
      switch (bps[j].type) {
        case Bp::Girder:
          t.attach[j] = t.girder[bps[j].member];
          break;
        case Bp::Deck:
          t.attach[j] = 1;
          break;
        case Bp::Longitudinal:
          t.attach[j] = t.valid[girderLevel] && t.bz[j] + hw < zGirder - 0.25 * h &&
                        std::abs(slopeZ[j]) < std::abs(slopeY[j]);
          break;
        case Bp::Stringer:
          t.attach[j] = std::abs(slopeY[j]) < std::abs(slopeZ[j]) &&
                        t.by[j] - hw > (t.bz[j] < zGirder ? outerGirder : 0.0) + 0.25 * h;
          break;
        default:
          break;
      }
    }
    // A longitudinal's web must not run into a stringer's.
    for (int a = 0; a < nLo; ++a)
      for (int b = 0; b < nSt; ++b) {
        const int ja = longBp[a], jb = stringerBp[b];
        if (t.attach[ja] && t.attach[jb] && t.by[jb] - hw < t.by[ja] + 0.25 * h &&
            t.bz[ja] + hw > t.bz[jb] - 0.25 * h)
          t.attach[ja] = 0;
      }
    st.push_back(std::move(t));
  }
  const int nS = static_cast<int>(st.size());

  // --- frames: flat-bar rings of depth hf in the planes of their stations ---------------------
  // The ring's inner edge is the section offset inwards by hf. It is split where members meet
  // the shell: a radial line from the shell to the inner edge runs in the member's plane
  // (girder, longitudinal: y = const; deck, stringer: z = const; keel: y = 0; deck edge: z = D),
  // so the frame shares those lines with the members.
  struct Frame {
    int station = -1;
    std::vector<int> js;         ///< breakpoints where pieces meet (attached members)
    std::vector<double> oy, oz;  ///< inner end of each radial line
    std::vector<double> ou;      ///< its parameter on the offset polyline
    std::vector<double> qy, qz;  ///< offset polyline (with one extension at each end)
  };
  std::vector<Frame> frameList;
  std::vector<int> frameAt(nS, -1);
  std::vector<std::string> skipped;
  for (double fx : frames) {
    int at = -1;
    for (int i = 1; i + 1 < nS; ++i)
      if (std::abs(st[i].x - fx) < 1e-5 * (xFwd - xAft)) at = i;
    if (at < 0) continue;  // beyond the stations of the rebuilt hull
    const Station& t = st[at];
    if (t.degenerate) continue;
    Frame f;
    f.station = at;
    const std::size_t n = t.y.size();
    // Vertex normals (inwards: the tangent turned by +90° in the (y, z) plane) with miters.
    std::vector<double> ny(n), nz(n);
    auto segNormal = [&](std::size_t k, double& a, double& b) {
      const double dy = t.y[k + 1] - t.y[k], dz = t.z[k + 1] - t.z[k];
      const double l = std::max(std::hypot(dy, dz), 1e-300);
      a = -dz / l, b = dy / l;
    };
    for (std::size_t k = 0; k < n; ++k) {
      double a0, b0, a1, b1;
      segNormal(k == 0 ? 0 : k - 1, a0, b0);
      segNormal(k + 1 < n ? k : n - 2, a1, b1);
      double my = a0 + a1, mz = b0 + b1;
      const double l = std::hypot(my, mz);
      if (l < 1e-9)
        my = a1, mz = b1;
      else
        my /= l, mz /= l;
      const double c = std::max(my * a0 + mz * b0, 1.0 / 3.0);
      ny[k] = my / c, nz[k] = mz / c;
    }
    auto tangent = [&](std::size_t k, double& a, double& b) {
      const double dy = t.y[k + 1] - t.y[k], dz = t.z[k + 1] - t.z[k];
      const double l = std::max(std::hypot(dy, dz), 1e-300);
      a = dy / l, b = dz / l;
    };
    double ta, tb;
    tangent(0, ta, tb);
    f.qy.push_back(t.y[0] + hf * ny[0] - 2.0 * hf * ta);
    f.qz.push_back(t.z[0] + hf * nz[0] - 2.0 * hf * tb);
    for (std::size_t k = 0; k < n; ++k) {
      f.qy.push_back(t.y[k] + hf * ny[k]);
      f.qz.push_back(t.z[k] + hf * nz[k]);
    }
    tangent(n - 2, ta, tb);
    f.qy.push_back(t.y[n - 1] + hf * ny[n - 1] + 2.0 * hf * ta);
    f.qz.push_back(t.z[n - 1] + hf * nz[n - 1] + 2.0 * hf * tb);
    // Parameter u of polyline vertex m is m − 1 (the section's vertex index).
    std::string why;
    auto sectionParam = [&](double sj) {
      std::size_t k = 1;
      while (k + 1 < t.s.size() && t.s[k] < sj) ++k;
      const double w = t.s[k] > t.s[k - 1] ? (sj - t.s[k - 1]) / (t.s[k] - t.s[k - 1]) : 0.0;
      return double(k - 1) + std::clamp(w, 0.0, 1.0);
    };
    for (int j = 0; j < nb && why.empty(); ++j) {
      if (!t.attach[j]) continue;
      const bool alongY = j == 0 || isY(j);  // the member plane is y = c, else z = c
      const double c = j == 0 ? 0.0 : j == top ? D : bps[j].level;
      const double target = sectionParam(t.bs[j]);
      double bestU = 0.0, bestY = 0.0, bestZ = 0.0, bestD = 1e300;
      for (std::size_t m = 0; m + 1 < f.qy.size(); ++m) {
        const double a = alongY ? f.qy[m] : f.qz[m], b = alongY ? f.qy[m + 1] : f.qz[m + 1];
        if ((a - c) * (b - c) > 0.0 || a == b) continue;
        const double w = (c - a) / (b - a);
        const double u = double(m) - 1.0 + w;
        if (std::abs(u - target) < bestD) {
          bestD = std::abs(u - target), bestU = u;
          bestY = f.qy[m] + w * (f.qy[m + 1] - f.qy[m]);
          bestZ = f.qz[m] + w * (f.qz[m + 1] - f.qz[m]);
        }
      }
      if (bestD > 1e299) {
        why = "its inner edge does not reach the plane of a member";
        break;
      }
      if (alongY)
        bestY = c;
      else
        bestZ = c;
      if (!f.ou.empty() && bestU <= f.ou.back() + 1e-6) {
        why =
            "its inner edge crosses the members out of order (the section is too narrow or "
            "curved for a web of " +
            fmt(hf) + " m)";
        break;
      }
      // The radial line must end inside the member it runs along.
      const BpDef& b = bps[j];
      const bool bad =
          (b.type == Bp::Girder && !(bestZ < zGirder - 0.25 * h)) ||
          (j == 0 && centreGirder && t.valid[girderLevel] && !(bestZ < zGirder - 0.25 * h)) ||
          (b.type == Bp::Longitudinal && !(bestZ > t.bz[j] + hw + 0.25 * h)) ||
          (b.type == Bp::Stringer && !(bestY < t.by[j] - hw - 0.25 * h)) ||
          ((b.type == Bp::Deck || b.type == Bp::Top) && !(bestY < t.by[j] - 0.25 * h)) ||
          (j == girderLevel && [&] {
            for (int k = 0; k < nG; ++k)
              if (t.attach[girderBp[k]] && !(bestY > gy[k] + 0.25 * h)) return true;
            return false;
          }());
      if (bad) {
        why = "its web of " + fmt(hf) + " m does not fit between the members there";
        break;
      }
      f.js.push_back(j);
      f.oy.push_back(bestY);
      f.oz.push_back(bestZ);
      f.ou.push_back(bestU);
    }
    // The inner edge between the keel and the deck edge: off the centre plane, not crossing
    // itself.
    if (why.empty()) {
      std::vector<double> py{f.oy.front()}, pz{f.oz.front()};
      for (std::size_t m = 0; m < f.qy.size(); ++m) {
        const double u = double(m) - 1.0;
        if (u > f.ou.front() + 1e-3 && u < f.ou.back() - 1e-3)
          py.push_back(f.qy[m]), pz.push_back(f.qz[m]);
      }
      py.push_back(f.oy.back());
      pz.push_back(f.oz.back());
      for (std::size_t k = 1; k + 1 < py.size() && why.empty(); ++k)
        if (py[k] < -1e-6 * (1.0 + D)) why = "its inner edge crosses the centre plane";
      auto cross = [](double ax, double ay, double bx, double by, double cx, double cy) {
        return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
      };
      for (std::size_t a = 0; a + 1 < py.size() && why.empty(); ++a)
        for (std::size_t b = a + 2; b + 1 < py.size() && why.empty(); ++b) {
          const double d1 = cross(py[a], pz[a], py[a + 1], pz[a + 1], py[b], pz[b]);
          const double d2 = cross(py[a], pz[a], py[a + 1], pz[a + 1], py[b + 1], pz[b + 1]);
          const double d3 = cross(py[b], pz[b], py[b + 1], pz[b + 1], py[a], pz[a]);
          const double d4 = cross(py[b], pz[b], py[b + 1], pz[b + 1], py[a + 1], pz[a + 1]);
          if (d1 * d2 < 0.0 && d3 * d4 < 0.0) why = "its inner edge crosses itself";
        }
    }
    if (!why.empty()) {
      skipped.push_back(fmt(t.x) + " m (" + why + ")");
      continue;
    }
    frameAt[at] = static_cast<int>(frameList.size());
    frameList.push_back(std::move(f));
  }

  Part part;
  part.notes = lines.notes;
  // The shell is two components, starboard (y > 0) and port, so that the keel and stem lines
  // are junctions: the solver cuts supports at junctions, and at a fine bow the two sides lie
  // closer than a support radius with opposite normals (a stress point on one side must not
  // take the other side's particles). `NAME.shell` still names both (component references).
  const double zMid = 0.5 * (lines.minZ + D);
  const int sides[2] = {1, -1};
  const int nSides = mirror == "y" ? 2 : 1;
  std::vector<int> shellComp;
  for (int si = 0; si < nSides; ++si) {
    PartComponent shell =
        component(g, g.name + (si == 0 ? ".shell.starboard" : ".shell.port"), "shell", "shell");
    shell.orientation = [o, zMid](const Vec3& x) {
      return Vec3{0.0, x[1] - o[1], x[2] - o[2] - zMid};
    };
    shell.structured = true;
    shellComp.push_back(static_cast<int>(part.components.size()));
    part.components.push_back(std::move(shell));
  }
  // Bulkheads and girders are meshed unstructured: as transfinite faces they would chain the
  // counts of girder heights and section arcs across all stations (up to 5 particles per
  // spacing² on the outer girders of the warship).
  auto addComponent = [&](PartComponent c, const Vec3& n) {
    c.orientation = constantField(n);
    c.structured = c.kind == "deck";
    part.components.push_back(std::move(c));
    return static_cast<int>(part.components.size()) - 1;
  };
  std::vector<int> deckComp(nL, -1), girderComp, bulkComp, longComp, stringerComp, frameComp;
  int mainComp = -1;
  const std::size_t nDecks = lower.size() + (mainDeck ? 1 : 0);
  for (int k = 0; k < nL; ++k)
    deckComp[k] =
        addComponent(component(g, partName(g.name, "deck", k, nDecks), "deck", "deck"), {0, 0, 1});
  if (mainDeck)
    mainComp =
        addComponent(component(g, partName(g.name, "deck", nL, nDecks), "deck", "deck"), {0, 0, 1});
  for (std::size_t k : bulkheadNo)
    bulkComp.push_back(addComponent(
        component(g, partName(g.name, "bulkhead", k, bulkheads.size()), "bulkhead", "bulkhead"),
        {1, 0, 0}));
  // Girder components: centre girder first, then each |y| as one component (both sides).
  const std::size_t nGirderComps = (centreGirder ? 1 : 0) + gy.size();
  int centreGirderComp = -1;
  if (centreGirder)
    centreGirderComp = addComponent(
        component(g, partName(g.name, "girder", 0, nGirderComps), "girder", "girder"), {0, 1, 0});
  for (int k = 0; k < nG; ++k)
    girderComp.push_back(addComponent(
        component(g, partName(g.name, "girder", k + (centreGirder ? 1 : 0), nGirderComps), "girder",
                  "girder"),
        {0, 1, 0}));
  // Stiffeners: each longitudinal |y| and each stringer z one component (both sides), each
  // frame one component; flat bars, web height as the narrowest dimension. Structured: their
  // strips are four-sided (frames: the pieces between members, where four-sided), and as
  // unstructured faces a strip narrower than the spacing is meshed at its own width (measured
  // on the reduced warship: 24 particles per spacing² on 0.5 m webs at 1.5 m).
  for (int k = 0; k < nLo; ++k) {
    PartComponent c =
        component(g, partName(g.name, "longitudinal", k, longis.size()), "web", "longitudinal");
    c.narrowWidth = hw;
    longComp.push_back(addComponent(std::move(c), {0, 1, 0}));
    part.components.back().structured = true;
  }
  for (int k = 0; k < nSt; ++k) {
    PartComponent c =
        component(g, partName(g.name, "stringer", k, stringerZ.size()), "web", "stringer");
    c.narrowWidth = hw;
    stringerComp.push_back(addComponent(std::move(c), {0, 0, 1}));
    part.components.back().structured = true;
  }
  for (std::size_t k = 0; k < frameList.size(); ++k) {
    PartComponent c = component(g, partName(g.name, "frame", k, frameList.size()), "web", "frame");
    c.narrowWidth = hf;
    frameComp.push_back(addComponent(std::move(c), {1, 0, 0}));
    part.components.back().structured = true;
  }
  if (frameSpacing > 0.0 || !frameX.empty()) {
    std::ostringstream n;
    n << "hull: " << frameList.size() << " frames (flat bars " << fmt(hf) << " m deep)";
    if (!framesAtBulkheads.empty()) {
      n << "; left out within a spacing of a bulkhead (the bulkhead is the frame) at x = ";
      for (std::size_t k = 0; k < framesAtBulkheads.size(); ++k)
        n << (k ? ", " : "") << fmt(framesAtBulkheads[k]);
      n << " m";
    }
    if (!skipped.empty()) {
      n << "; not built (the station stays) at x = ";
      for (std::size_t k = 0; k < skipped.size(); ++k) n << (k ? ", " : "") << skipped[k];
    }
    part.notes.push_back(n.str());
  }

  // Shared entities.
  std::map<std::array<double, 3>, int> pointTag;
  auto point = [&](double x, double y, double z) {
    const std::array<double, 3> key{x, y == 0.0 ? 0.0 : y, z};
    auto it = pointTag.find(key);
    if (it != pointTag.end()) return it->second;
    // Placed at origin + hull coordinates: shifting the finished faces instead (occ::translate)
    // would renumber their curves, which Part::embeddedCurves names.
    const int t = occ::addPoint(o[0] + x, o[1] + y, o[2] + z);
    pointTag[key] = t;
    return t;
  };
  std::map<std::pair<int, int>, int> lineTag;
  // Degree-1 B-splines, not lines: the shell faces are B-spline fillings of their boundary.
  auto line = [&](int a, int b) {
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    auto it = lineTag.find(key);
    if (it != lineTag.end()) return it->second;
    const int t = occ::addBSpline({a, b}, -1, 1);
    lineTag[key] = t;
    return t;
  };
  auto bp = [&](int i, int j, int side) { return point(st[i].x, side * st[i].by[j], st[i].bz[j]); };
  /// Free end of a longitudinal's (top) or stringer's (inboard edge) web at station i.
  auto memberEnd = [&](int i, int j, int side) {
    return bps[j].type == Bp::Longitudinal ? point(st[i].x, side * st[i].by[j], st[i].bz[j] + hw)
                                           : point(st[i].x, side * (st[i].by[j] - hw), st[i].bz[j]);
  };
  /// Inner end of frame f's radial line at its k-th breakpoint.
  auto frameInner = [&](int i, std::size_t k, int side) {
    const Frame& f = frameList[frameAt[i]];
    return point(st[i].x, side * f.oy[k], f.oz[k]);
  };
  auto frameIndex = [&](int i, int j) {  // position of breakpoint j in frame i's list, or -1
    if (frameAt[i] < 0) return -1;
    const auto& js = frameList[frameAt[i]].js;
    auto it = std::find(js.begin(), js.end(), j);
    return it == js.end() ? -1 : static_cast<int>(it - js.begin());
  };
  std::map<std::array<int, 3>, int> arcTag;  // (station, sub-curve, side) → curve
  auto sub = [&](int i, int j, int side) {
    const Station& t = st[i];
    if (t.degenerate) side = 1;
    const std::array<int, 3> key{i, j, t.degenerate ? 0 : side};
    auto it = arcTag.find(key);
    if (it != arcTag.end()) return it->second;
    std::vector<int> pts{bp(i, j, side)};
    for (std::size_t k = 0; k < t.s.size(); ++k)
      if (t.s[k] > t.bs[j] + 1e-9 * (1.0 + t.s.back()) &&
          t.s[k] < t.bs[j + 1] - 1e-9 * (1.0 + t.s.back()))
        pts.push_back(point(t.x, side * t.y[k], t.z[k]));
    pts.push_back(bp(i, j + 1, side));
    const int c =
        (pts.size() == 2 || t.degenerate) ? line(pts.front(), pts.back()) : occ::addSpline(pts);
    arcTag[key] = c;
    return c;
  };
  auto arc = [&](int i, int j0, int j1, int side) {
    std::vector<int> cs;
    for (int j = j0; j < j1; ++j) cs.push_back(sub(i, j, side));
    return cs;
  };
  auto planeFace = [&](const std::vector<int>& curves, int comp) {
    const int loop = occ::addCurveLoop(curves);
    part.surfaces.push_back({occ::addPlaneSurface({loop}), comp});
    return part.surfaces.back().first;
  };
  /// Closed polygon of points (consecutive duplicates dropped) as curves.
  auto polygon = [&](std::vector<int> pts) {
    std::vector<int> q;
    for (int pt : pts)
      if (q.empty() || q.back() != pt) q.push_back(pt);
    while (q.size() > 1 && q.front() == q.back()) q.pop_back();
    std::vector<int> cs;
    for (std::size_t k = 0; k < q.size(); ++k) cs.push_back(line(q[k], q[(k + 1) % q.size()]));
    return cs;
  };
  auto girderValid = [&](int i, int k) { return st[i].girder[k] != 0; };
  /// Transverse line at breakpoint level j of station i, side s, from the centre plane to the
  /// shell, through the tops of the girders standing at station i when j is their top deck and
  /// through the inner edge of a frame there.
  auto chain = [&](int i, int j, int side) {
    std::vector<std::pair<double, int>> c{{0.0, point(st[i].x, 0.0, st[i].bz[j])}};
    if (j == girderLevel)
      for (int k = 0; k < nG; ++k)
        if (girderValid(i, k)) c.push_back({gy[k], point(st[i].x, side * gy[k], zGirder)});
    const int fk = frameIndex(i, j);
    if (fk >= 0) c.push_back({frameList[frameAt[i]].oy[fk], frameInner(i, fk, side)});
    c.push_back({st[i].by[j], bp(i, j, side)});
    return c;
  };
  auto chainPoints = [](const std::vector<std::pair<double, int>>& c, double ya, double yb) {
    std::vector<int> out;
    for (const auto& [y, t] : c)
      if (y >= ya - 1e-12 && y <= yb + 1e-12) out.push_back(t);
    return out;
  };

  // Faces of intervals much narrower than the widest one are meshed unstructured (see
  // Part::unstructuredSurfaces): at the ends of the ship the girth shrinks, and shared
  // transfinite counts would crowd particles there (measured on the warship: 165 655 particles
  // instead of about 125 000 at 0.4 m).
  constexpr double kNarrow = 0.8;
  double maxGirth = 0.0;
  for (const auto& t : st) maxGirth = std::max(maxGirth, t.s.back());
  auto narrowInterval = [&](int i) {
    return std::min(st[i].s.back(), st[i + 1].s.back()) < kNarrow * maxGirth;
  };
  // Shell faces between stations: a B-spline filling (linear Coons, "Stretch") of two
  // sub-curves and the two straight lines joining their ends is the ruled surface.
  for (int i = 0; i + 1 < nS; ++i)
    for (int si = 0; si < nSides; ++si)
      for (int j = 0; j < top; ++j) {
        const int s = sides[si];
        const int a0 = bp(i, j, s), a1 = bp(i, j + 1, s), b0 = bp(i + 1, j, s),
                  b1 = bp(i + 1, j + 1, s);
        std::vector<int> cs{sub(i, j, s), line(a1, b1), sub(i + 1, j, s), line(b0, a0)};
        const int loop = occ::addCurveLoop(cs);
        part.surfaces.push_back({occ::addBSplineFilling(loop, -1, "Stretch"), shellComp[si]});
        if (narrowInterval(i)) part.unstructuredSurfaces.push_back(part.surfaces.back().first);
      }
  // Bow: ruled faces from the last station's sub-arcs to a straight stem line on the centre
  // plane, from the station's keel point to the stem at the deck (breakpoint j of the station
  // goes to the stem point at the same girth fraction). One filling face over the whole bow
  // folded through the centre plane on the DTMB 5415 (cells of the port side facing inboard,
  // docs/ship-models.md); a ruled face between a curve and a segment both rising in z cannot
  // fold. The stem points are shared by both sides, so the stem is a junction of the two.
  if (lines.bowPoint) {
    const int i = nS - 1;
    const Station& t = st[i];
    const double girth = t.s.back(), zKeel = t.bz[0];
    auto stem = [&](int j) {
      if (j == 0) return point(t.x, 0.0, zKeel);
      if (j == top) return point(lines.bowX, 0.0, D);
      const double f = t.bs[j] / girth;
      return point(t.x + f * (lines.bowX - t.x), 0.0, zKeel + f * (D - zKeel));
    };
    for (int si = 0; si < nSides; ++si)
      for (int j = 0; j < top; ++j) {
        const int s = sides[si];
        if (t.bs[j + 1] - t.bs[j] <= 1e-9 * (1.0 + girth)) continue;
        std::vector<int> cs{sub(i, j, s), line(bp(i, j + 1, s), stem(j + 1))};
        if (j > 0) {
          cs.push_back(line(stem(j + 1), stem(j)));
          cs.push_back(line(stem(j), bp(i, j, s)));
        } else {
          cs.push_back(line(stem(j + 1), bp(i, 0, s)));
        }
        const int loop = occ::addCurveLoop(cs);
        part.surfaces.push_back({occ::addBSplineFilling(loop, -1, "Stretch"), shellComp[si]});
        part.unstructuredSurfaces.push_back(part.surfaces.back().first);
      }
  }
  // The webs of longitudinals and stringers joined at station i with breakpoints in (ja, jb)
  // cross a transverse face there: their edges are embedded in it (Part::embeddedCurves).
  auto embedStiffeners = [&](int face, int i, int ja, int jb, int side) {
    bool any = false;
    for (int j = ja + 1; j < jb; ++j)
      if ((bps[j].type == Bp::Longitudinal || bps[j].type == Bp::Stringer) && st[i].attach[j] &&
          ((i > 0 && st[i - 1].attach[j]) || (i + 1 < nS && st[i + 1].attach[j]))) {
        part.embeddedCurves.push_back({line(bp(i, j, side), memberEnd(i, j, side)), face});
        any = true;
      }
    if (any) part.unstructuredSurfaces.push_back(face);
  };
  // Transverse closure of station i (bulkhead or transom) in component comp: pieces between
  // the valid deck levels; below the girders' deck, pieces between the girders.
  auto closure = [&](int i, int comp) {
    if (st[i].degenerate) return;
    std::vector<int> levels{0};
    for (int k = 0; k < nL; ++k)
      if (st[i].valid[deckBp[k]]) levels.push_back(deckBp[k]);
    levels.push_back(top);
    for (int si = 0; si < nSides; ++si) {
      const int s = sides[si];
      for (std::size_t l = 0; l + 1 < levels.size(); ++l) {
        const int j0 = levels[l], j1 = levels[l + 1];
        const double z0 = st[i].bz[j0], z1 = st[i].bz[j1];
        const int c0 = point(st[i].x, 0.0, z0), c1 = point(st[i].x, 0.0, z1);
        if (j0 == 0 && j1 == girderLevel) {
          // Bottom pieces split by the girders standing here.
          std::vector<int> feet{0};
          for (int k = 0; k < nG; ++k)
            if (girderValid(i, k)) feet.push_back(girderBp[k]);
          feet.push_back(j1);
          const auto topChain = chain(i, j1, s);
          for (std::size_t f = 0; f + 1 < feet.size(); ++f) {
            const int fa = feet[f], fb = feet[f + 1];
            const double ya = fa == 0 ? 0.0 : st[i].by[fa], yb = st[i].by[fb];
            std::vector<int> cs = arc(i, fa, fb, s);
            const int footA = bp(i, fa, s), footB = bp(i, fb, s);
            std::vector<int> up = chainPoints(topChain, ya, yb);  // from y_a to y_b at the top
            if (fb != j1) cs.push_back(line(footB, up.back()));
            for (std::size_t k = up.size() - 1; k > 0; --k) cs.push_back(line(up[k], up[k - 1]));
            if (up.front() != footA) cs.push_back(line(up.front(), footA));
            embedStiffeners(planeFace(cs, comp), i, fa, fb, s);
          }
          continue;
        }
        std::vector<int> cs = arc(i, j0, j1, s);
        const auto upper = chain(i, j1, s);
        for (std::size_t k = upper.size() - 1; k > 0; --k)
          cs.push_back(line(upper[k].second, upper[k - 1].second));
        if (c1 != c0) cs.push_back(line(c1, c0));
        if (j0 != 0) {
          const auto lowerChain = chain(i, j0, s);
          for (std::size_t k = 0; k + 1 < lowerChain.size(); ++k)
            cs.push_back(line(lowerChain[k].second, lowerChain[k + 1].second));
        }
        embedStiffeners(planeFace(cs, comp), i, j0, j1, s);
      }
    }
  };
  const bool transom = !cutAft && !st.front().degenerate &&
                       *std::max_element(st.front().y.begin(), st.front().y.end()) >
                           1e-6 * (1.0 + lines.maxHalfBreadth);
  // The transom is its own component: it meets the sides at a right angle, and one component
  // round a crease would let a side's stress points take the transom's particles.
  if (transom) {
    PartComponent c = component(g, g.name + ".shell.transom", "shell", "shell");
    c.orientation = constantField({-1, 0, 0});
    shellComp.push_back(static_cast<int>(part.components.size()));
    part.components.push_back(std::move(c));
    closure(0, shellComp.back());
  }
  for (std::size_t k = 0; k < bulkheadX.size(); ++k) {
    int at = -1;
    for (int i = 0; i < nS; ++i)
      if (std::abs(st[i].x - bulkheadX[k]) < xTol) at = i;
    if (at < 0)
      throw Error(what + ": internal: bulkhead at x = " + fmt(bulkheadX[k]) +
                  " m is not a station");
    closure(at, bulkComp[k]);
  }
  // Decks: strips between consecutive stations, split at the girder tops.
  auto deckLevel = [&](int j, int comp) {
    double widest = 0.0;
    for (const auto& t : st)
      if (t.valid[j]) widest = std::max(widest, t.by[j]);
    for (int i = 0; i + 1 < nS; ++i) {
      if (!st[i].valid[j] || !st[i + 1].valid[j]) continue;
      const bool narrow = std::min(st[i].by[j], st[i + 1].by[j]) < kNarrow * widest;
      for (int si = 0; si < nSides; ++si) {
        const int s = sides[si];
        const auto ca = chain(i, j, s), cb = chain(i + 1, j, s);
        std::vector<double> cuts{0.0};
        if (j == girderLevel)
          for (int k = 0; k < nG; ++k)
            if (girderValid(i, k) && girderValid(i + 1, k)) cuts.push_back(gy[k]);
        cuts.push_back(1e300);
        for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
          std::vector<int> pa = chainPoints(ca, cuts[c], cuts[c + 1]);
          std::vector<int> pb = chainPoints(cb, cuts[c], cuts[c + 1]);
          std::vector<int> poly = pa;
          poly.insert(poly.end(), pb.rbegin(), pb.rend());
          planeFace(polygon(poly), comp);
          if (narrow) part.unstructuredSurfaces.push_back(part.surfaces.back().first);
        }
      }
    }
    if (lines.bowPoint && j == top)
      for (int si = 0; si < nSides; ++si) {
        const auto ca = chain(nS - 1, j, sides[si]);
        std::vector<int> poly;
        for (const auto& [y, t] : ca) poly.push_back(t);
        poly.push_back(point(lines.bowX, 0.0, D));
        planeFace(polygon(poly), comp);
      }
  };
  for (int k = 0; k < nL; ++k) deckLevel(deckBp[k], deckComp[k]);
  if (mainDeck) deckLevel(top, mainComp);
  // Girders: plane quads between stations where both feet stand below the girders' deck,
  // through the inner edges of the frames at either station.
  auto withFrame = [&](std::vector<int> poly, int i, int j, int side, std::size_t pos) {
    const int fk = frameIndex(i, j);
    if (fk >= 0) poly.insert(poly.begin() + pos, frameInner(i, fk, side));
    return poly;
  };
  for (int i = 0; i + 1 < nS; ++i) {
    if (centreGirder && st[i].valid[girderLevel] && st[i + 1].valid[girderLevel] &&
        !(st[i].degenerate && st[i + 1].degenerate)) {
      const int k0 = bp(i, 0, 1), k1 = bp(i + 1, 0, 1);
      const int t0 = point(st[i].x, 0.0, zGirder), t1 = point(st[i + 1].x, 0.0, zGirder);
      std::vector<int> poly{k0, k1, t1, t0};
      poly = withFrame(poly, i, 0, 1, 4);      // k0 ← O ← t0 at station i
      poly = withFrame(poly, i + 1, 0, 1, 2);  // k1 → O → t1 at station i + 1
      planeFace(polygon(poly), centreGirderComp);
    }
    for (int k = 0; k < nG; ++k) {
      if (!girderValid(i, k) || !girderValid(i + 1, k)) continue;
      const int j = girderBp[k];
      for (int si = 0; si < nSides; ++si) {
        const int s = sides[si];
        const int f0 = bp(i, j, s), f1 = bp(i + 1, j, s);
        const int t0 = point(st[i].x, s * gy[k], zGirder),
                  t1 = point(st[i + 1].x, s * gy[k], zGirder);
        std::vector<int> poly{f0, f1, t1, t0};
        poly = withFrame(poly, i, j, s, 4);
        poly = withFrame(poly, i + 1, j, s, 2);
        planeFace(polygon(poly), girderComp[k]);
      }
    }
  }
  // Longitudinals and stringers: flat-bar strips between stations where both join the shell.
  for (int i = 0; i + 1 < nS; ++i)
    for (int j = 1; j < top; ++j) {
      const bool lon = bps[j].type == Bp::Longitudinal;
      if (!(lon || bps[j].type == Bp::Stringer) || !st[i].attach[j] || !st[i + 1].attach[j])
        continue;
      const int comp = lon ? longComp[bps[j].member] : stringerComp[bps[j].member];
      for (int si = 0; si < nSides; ++si) {
        const int s = sides[si];
        planeFace(
            polygon({bp(i, j, s), bp(i + 1, j, s), memberEnd(i + 1, j, s), memberEnd(i, j, s)}),
            comp);
      }
    }
  // Frames: ring pieces between consecutive joined members, bounded by the shell arc, the
  // radial lines (through a stiffener's free end where one is joined) and the inner edge.
  for (const Frame& f : frameList) {
    const int i = f.station;
    const int comp = frameComp[frameAt[i]];
    for (int si = 0; si < nSides; ++si) {
      const int s = sides[si];
      auto radial = [&](std::size_t k) {  // points from the shell to the inner edge
        const int j = f.js[k];
        std::vector<int> r{bp(i, j, s)};
        if (bps[j].type == Bp::Longitudinal || bps[j].type == Bp::Stringer)
          r.push_back(memberEnd(i, j, s));
        r.push_back(frameInner(i, k, s));
        return r;
      };
      for (std::size_t k = 0; k + 1 < f.js.size(); ++k) {
        std::vector<int> cs = arc(i, f.js[k], f.js[k + 1], s);
        const std::vector<int> rb = radial(k + 1), ra = radial(k);
        for (std::size_t q = 0; q + 1 < rb.size(); ++q) cs.push_back(line(rb[q], rb[q + 1]));
        std::vector<int> inner{rb.back()};
        for (std::size_t m = f.qy.size(); m-- > 0;) {
          const double u = double(m) - 1.0;
          if (u > f.ou[k] + 1e-3 && u < f.ou[k + 1] - 1e-3)
            inner.push_back(point(st[i].x, s * f.qy[m], f.qz[m]));
        }
        inner.push_back(ra.back());
        cs.push_back(inner.size() == 2 ? line(inner.front(), inner.back()) : occ::addSpline(inner));
        for (std::size_t q = ra.size() - 1; q > 0; --q) cs.push_back(line(ra[q], ra[q - 1]));
        planeFace(cs, comp);
      }
    }
  }
  for (std::size_t c = 0; c < part.components.size(); ++c) {
    bool any = false;
    for (const auto& [s, comp] : part.surfaces) any = any || comp == static_cast<int>(c);
    if (!any)
      throw Error(what + ": component '" + part.components[c].name +
                  "' has no face: no two neighbouring stations carry it (a deck above the keel "
                  "everywhere, a girder beyond the bilge, a longitudinal on a bottom steeper than "
                  "45°, a stringer on a side flatter than 45°?)");
  }
  part.builtOnly = true;
  // Sets: the keel line and the deck edge (sheer line) of the shell.
  part.sets.push_back({g.name + ".deck_edge", shellComp,
                       [o, D](const Vec3& x) { return std::abs(x[2] - o[2] - D); }, false});
  part.sets.push_back({g.name + ".centre_plane", shellComp,
                       [o](const Vec3& x) { return std::abs(x[1] - o[1]); }, false});
  // The cuts of a block: every member's particles in the cut plane except those of a bulkhead
  // standing there (its edge, shared with the shell, decks and girders, is in).
  for (const Cut& cut : blockCuts) {
    const int skip = cut.closing >= 0 ? bulkComp[cut.closing] : -1;
    std::vector<int> comps;
    for (int c = 0; c < static_cast<int>(part.components.size()); ++c)
      if (c != skip) comps.push_back(c);
    const double xc = o[0] + cut.x;
    part.sets.push_back(
        {g.name + cut.set, comps, [xc](const Vec3& q) { return std::abs(q[0] - xc); }, false});
  }
  return part;
}

// --- cabin (seed §4.5) ---------------------------------------------------------------------------

Part makeCabin(const GeometrySpec& g, const SourceContext&) {
  const ParamSet& p = g.params;
  auto need = [&](const std::string& k) {
    auto it = p.numbers.find(k);
    if (it == p.numbers.end()) fail(p, k, "missing: the cabin needs " + k + " [m]");
    if (!(it->second > 0.0)) fail(p, k, "must be positive [m]");
    return it->second;
  };
  const double L = need("length"), B = need("breadth"), H = need("height");
  auto ov = p.vector("origin", {0, 0, 0});
  if (ov.size() != 3) fail(p, "origin", "expected 3 numbers [m]");
  const Vec3 o{ov[0], ov[1], ov[2]};
  const double d2 = p.number("watertight_bulkhead_offset", B);
  const double d1 = p.number("defensive_bulkhead_offset", 0.5 * d2);
  if (!(d1 > 0.0 && d1 < d2))
    fail(p, "defensive_bulkhead_offset",
         "the defensive bulkhead must lie between the shell (y = 0) and the water-resistant "
         "bulkhead (" +
             fmt(d2) + " m inboard), got " + fmt(d1) + " m");
  if (d2 > B + 1e-12)
    fail(p, "watertight_bulkhead_offset",
         "must be at most the breadth (" + fmt(B) + " m), got " + fmt(d2) + " m");
  const double zDeck = p.number("deck_height", H);
  if (!(zDeck > 0.0 && zDeck <= H)) fail(p, "deck_height", "must lie in (0, height]");
  const std::string profile = p.string("profile", "flat");
  if (profile != "flat") fail(p, "profile", "the cabin generator makes flat-bar stiffeners only");
  // Longitudinal flat bars (along x) at heights z_k, vertical frames at x_j; both on the
  // shell and the two longitudinal bulkheads.
  std::vector<double> zs, xs;
  if (p.numbers.count("stiffener_count") || p.numbers.count("stiffener_spacing")) {
    if (p.numbers.count("stiffener_count")) {
      const int n = static_cast<int>(std::lround(p.number("stiffener_count", 0)));
      for (int k = 1; k <= n; ++k) zs.push_back(zDeck * k / (n + 1));
    } else {
      const double s = p.number("stiffener_spacing", 0);
      for (double z = s; z < zDeck - 0.25 * s; z += s) zs.push_back(z);
    }
  }
  if (p.numbers.count("frame_count") || p.numbers.count("frame_spacing")) {
    if (p.numbers.count("frame_count")) {
      const int n = static_cast<int>(std::lround(p.number("frame_count", 0)));
      for (int k = 1; k <= n; ++k) xs.push_back(L * k / (n + 1));
    } else {
      const double s = p.number("frame_spacing", 0);
      for (double x = s; x < L - 0.25 * s; x += s) xs.push_back(x);
    }
  }
  double hw = 0.0, hf = 0.0;
  if (!zs.empty()) {
    hw = p.number("web_height", 0.0);
    if (!(hw > 0.0)) fail(p, "web_height", "stiffeners need a web height [m]");
  }
  if (!xs.empty()) {
    hf = p.number("frame_web_height", p.number("web_height", 0.0));
    if (!(hf > 0.0)) fail(p, "frame_web_height", "frames need a web height [m]");
  }
  // The stiffeners of the defensive and water-resistant bulkheads face each other.
  if (!zs.empty() && 2.0 * std::max(hw, hf) >= d2 - d1)
    fail(p, "web_height",
         "stiffeners of the two bulkheads would touch in the " + fmt(d2 - d1) + " m between them");
  if (!zs.empty() && std::max(hw, hf) >= d1)
    fail(p, "web_height", "shell stiffeners would reach the defensive bulkhead");

  Part part;
  auto at = [&](double x, double y, double z) { return add(o, {x, y, z}); };
  auto plate = [&](const std::string& suffix, const std::string& key, const std::string& kind,
                   const Vec3& n, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                   double narrow) {
    PartComponent comp = component(g, g.name + "." + suffix, kind, key);
    comp.orientation = constantField(n);
    comp.structured = true;
    comp.narrowWidth = narrow;
    part.components.push_back(comp);
    part.surfaces.push_back({addQuad(a, b, c, d), static_cast<int>(part.components.size()) - 1});
  };
  // Fibers: shell outward (+y, towards the charge), bulkheads +y, deck +z, bottom −z, ends out.
  plate("shell", "shell", "shell", {0, 1, 0}, at(0, 0, 0), at(L, 0, 0), at(L, 0, H), at(0, 0, H),
        0);
  plate("defensive_bulkhead", "defensive_bulkhead", "bulkhead", {0, 1, 0}, at(0, -d1, 0),
        at(L, -d1, 0), at(L, -d1, zDeck), at(0, -d1, zDeck), 0);
  plate("watertight_bulkhead", "watertight_bulkhead", "bulkhead", {0, 1, 0}, at(0, -d2, 0),
        at(L, -d2, 0), at(L, -d2, zDeck), at(0, -d2, zDeck), 0);
  plate("deck", "deck", "deck", {0, 0, 1}, at(0, -B, zDeck), at(L, -B, zDeck), at(L, 0, zDeck),
        at(0, 0, zDeck), 0);
  plate("bottom", "bottom", "bottom", {0, 0, -1}, at(0, -B, 0), at(L, -B, 0), at(L, 0, 0),
        at(0, 0, 0), 0);
  plate("end_bulkhead_1", "end_bulkhead", "bulkhead", {-1, 0, 0}, at(0, -B, 0), at(0, 0, 0),
        at(0, 0, zDeck), at(0, -B, zDeck), 0);
  plate("end_bulkhead_2", "end_bulkhead", "bulkhead", {1, 0, 0}, at(L, -B, 0), at(L, 0, 0),
        at(L, 0, zDeck), at(L, -B, zDeck), 0);
  // Stiffened plates: (y of the plate, side the webs stand on).
  const std::vector<std::pair<double, double>> stiffened = {{0.0, -1.0}, {-d1, -1.0}, {-d2, 1.0}};
  int web = 0, frame = 0;
  for (const auto& [y, side] : stiffened) {
    for (double z : zs) {
      const double y1 = y + side * hw;
      plate("web_" + std::to_string(++web), "web", "web", {0, 0, 1}, at(0, y, z), at(L, y, z),
            at(L, y1, z), at(0, y1, z), std::min(hw, L));
    }
    for (double x : xs) {
      const double y1 = y + side * hf;
      plate("frame_" + std::to_string(++frame), "frame", "web", {1, 0, 0}, at(x, y, 0),
            at(x, y1, 0), at(x, y1, zDeck), at(x, y, zDeck), std::min(hf, zDeck));
    }
  }
  const double x0 = o[0], x1 = o[0] + L;
  part.sets.push_back(
      {g.name + ".x0", {}, [x0](const Vec3& x) { return std::abs(x[0] - x0); }, false});
  part.sets.push_back(
      {g.name + ".x1", {}, [x1](const Vec3& x) { return std::abs(x[0] - x1); }, false});
  return part;
}

}  // namespace shiprk::mesher
