// Damage maps: connected regions of plastically strained particles, their size and direction.
//
// A region is a connected set of particles above the threshold, connected through shared
// cells. Its principal directions come from the area-weighted second moments of the particle
// positions projected onto the region's mean tangent plane (so that a single row of particles,
// whose in-plane width is zero, still gets an in-plane minor axis). Extents are the spread of
// the projections plus one particle spacing: each particle stands for a patch one spacing
// wide, so a single particle or a single row has the width of one spacing. Where particle
// values come from cells (no particle field in the frame) the region's particles are the
// corners of the damaged cells, which already bound the damaged area: no spacing is added.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk {

namespace post {

std::vector<double> particlePlasticStrain(const ParticleModel& model, const Frame& frame) {
  const std::size_t n = model.numParticles(), m = model.numCells();
  if (frame.particlePlasticStrainMax.size() == n && n > 0) return frame.particlePlasticStrainMax;
  if (frame.plasticStrainMax.size() != m || m == 0)
    throw Error("frame at t = " + std::to_string(frame.time) +
                " s has no plastic strain (particlePlasticStrainMax with " + std::to_string(n) +
                " values or plasticStrainMax with " + std::to_string(m) + " values expected)");
  std::vector<double> eps(n, 0.0);
  for (std::size_t c = 0; c < m; ++c)
    for (int q = model.cellOffset[c]; q < model.cellOffset[c + 1]; ++q) {
      double& e = eps[model.cellNodes[q]];
      e = std::max(e, frame.plasticStrainMax[c]);
    }
  return eps;
}

std::vector<double> particleDamageThreshold(const ParticleModel& model, double threshold) {
  const std::size_t n = model.numParticles();
  if (threshold > 0.0) return std::vector<double>(n, threshold);
  if (threshold < 0.0 || std::isnan(threshold))
    throw Error("damage threshold is " + std::to_string(threshold) +
                ", expected a positive equivalent plastic strain or 0 (material failure strain)");
  std::vector<double> t(n, kDefaultDamageThreshold);
  for (std::size_t i = 0; i < n; ++i) {
    double smallest = std::numeric_limits<double>::infinity();
    for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k) {
      const int mat = model.components.at(model.memberComponent[k]).material;
      if (mat >= 0 && mat < static_cast<int>(model.materials.size()) &&
          model.materials[mat].failureStrain > 0.0)
        smallest = std::min(smallest, model.materials[mat].failureStrain);
    }
    if (smallest < std::numeric_limits<double>::infinity()) t[i] = smallest;
  }
  return t;
}

namespace {

int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving keeps the trees flat
    i = parent[i];
  }
  return i;
}

std::string joined(const std::vector<std::string>& names, char sep) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? std::string(1, sep) : "") + names[i];
  return s;
}

/// Sign convention for axes: the largest component positive, so outputs are reproducible.
Eigen::Vector3d canonical(Eigen::Vector3d v) {
  Eigen::Index imax = 0;
  v.cwiseAbs().maxCoeff(&imax);
  return v[imax] < 0.0 ? Eigen::Vector3d(-v) : v;
}

// `plane`: the region's surface normal where the caller knows it better than the particles'
// fibers do (a hole's cells; a junction particle also carries the other members' fibers).
DamageRegion describe(const ParticleModel& model, const std::vector<int>& members,
                      const std::vector<double>& eps, bool fromCells,
                      const Eigen::Vector3d* plane = nullptr) {
  DamageRegion r;
  r.particles = static_cast<int>(members.size());
  const bool hasArea = model.area.size() == model.numParticles();
  Eigen::Vector3d c = Eigen::Vector3d::Zero(), nrm = Eigen::Vector3d::Zero();
  double wsum = 0.0;
  std::set<std::string> comps;
  for (int i : members) {
    const double a = hasArea ? model.area[i] : 1.0;
    const Eigen::Vector3d p(model.x[i], model.y[i], model.z[i]);
    r.area += hasArea ? model.area[i] : 0.0;
    c += a * p;
    wsum += a;
    r.peakPlasticStrain = std::max(r.peakPlasticStrain, eps[i]);
    for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k) {
      comps.insert(model.components.at(model.memberComponent[k]).name);
      nrm +=
          a * Eigen::Vector3d(model.fiber[3 * k], model.fiber[3 * k + 1], model.fiber[3 * k + 2]);
    }
  }
  if (!(wsum > 0.0)) wsum = 1.0;
  c /= wsum;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : members) {
    const double a = hasArea ? model.area[i] : 1.0;
    const Eigen::Vector3d d = Eigen::Vector3d(model.x[i], model.y[i], model.z[i]) - c;
    cov += a * d * d.transpose();
  }
  cov /= wsum;
  // Tangent plane: mean fiber; where fibers cancel (a region folding over a junction) the
  // direction of least spread of the positions stands in.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig3(cov);
  if (plane) nrm = *plane;
  if (nrm.norm() < 1e-6 * wsum) nrm = eig3.eigenvectors().col(0);
  nrm.normalize();
  Eigen::Vector3d t1 = nrm.unitOrthogonal(), t2 = nrm.cross(t1);
  Eigen::Matrix2d cov2;
  cov2 << t1.dot(cov * t1), t1.dot(cov * t2), t2.dot(cov * t1), t2.dot(cov * t2);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig2(cov2);
  // Eigenvalues ascending: the last is the major axis. A single particle gives a zero matrix
  // and the solver's identity basis, i.e. the tangent basis t1, t2: arbitrary but in-plane.
  const Eigen::Vector2d e = eig2.eigenvectors().col(1);
  const Eigen::Vector3d major = canonical((e[0] * t1 + e[1] * t2).normalized());
  const Eigen::Vector3d minor = canonical(nrm.cross(major).normalized());

  double spacing = model.nominalSpacing;
  if (!(spacing > 0.0)) spacing = hasArea ? std::sqrt(r.area / r.particles) : 0.0;
  double lo1 = std::numeric_limits<double>::infinity(), hi1 = -lo1, lo2 = lo1, hi2 = -lo1;
  for (int i : members) {
    const Eigen::Vector3d d = Eigen::Vector3d(model.x[i], model.y[i], model.z[i]) - c;
    const double s1 = d.dot(major), s2 = d.dot(minor);
    lo1 = std::min(lo1, s1);
    hi1 = std::max(hi1, s1);
    lo2 = std::min(lo2, s2);
    hi2 = std::max(hi2, s2);
  }
  const double pad = fromCells ? 0.0 : spacing;
  r.extentMajor = hi1 - lo1 + pad;
  r.extentMinor = hi2 - lo2 + pad;
  for (int d = 0; d < 3; ++d) {
    r.centroid[d] = c[d];
    r.majorAxis[d] = major[d];
    r.minorAxis[d] = minor[d];
  }
  r.components.assign(comps.begin(), comps.end());
  return r;
}

}  // namespace

void writeDamageCsv(const std::vector<DamageRegion>& regions, const std::string& path) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << std::setprecision(10);
    out << "id,particles,area_m2,extent_major_m,extent_minor_m,centroid_x_m,centroid_y_m,"
           "centroid_z_m,major_x,major_y,major_z,minor_x,minor_y,minor_z,peak_plastic_strain,"
           "components\n";
    for (const DamageRegion& r : regions) {
      out << r.id << ',' << r.particles << ',' << r.area << ',' << r.extentMajor << ','
          << r.extentMinor;
      for (double v : r.centroid) out << ',' << v;
      for (double v : r.majorAxis) out << ',' << v;
      for (double v : r.minorAxis) out << ',' << v;
      out << ',' << r.peakPlasticStrain << ',' << joined(r.components, ';') << '\n';
    }
  });
}

nlohmann::json damageJson(const std::vector<DamageRegion>& regions) {
  nlohmann::json a = nlohmann::json::array();
  for (const DamageRegion& r : regions)
    a.push_back({{"id", r.id},
                 {"particles", r.particles},
                 {"area_m2", r.area},
                 {"extent_major_m", r.extentMajor},
                 {"extent_minor_m", r.extentMinor},
                 {"centroid_m", r.centroid},
                 {"major_axis", r.majorAxis},
                 {"minor_axis", r.minorAxis},
                 {"peak_plastic_strain", r.peakPlasticStrain},
                 {"components", r.components}});
  return a;
}

}  // namespace post

std::vector<DamageRegion> findDamageRegions(const ParticleModel& model, const Frame& frame,
                                            double threshold) {
  const std::size_t n = model.numParticles(), m = model.numCells();
  if (model.memberOffset.size() != n + 1 || model.cellOffset.size() != m + 1)
    throw Error("particle model: membership or cell offsets do not match the particle count");
  const std::vector<double> eps = post::particlePlasticStrain(model, frame);
  const std::vector<double> limit = post::particleDamageThreshold(model, threshold);
  std::vector<char> damaged(n);
  for (std::size_t i = 0; i < n; ++i) damaged[i] = eps[i] > limit[i];

  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t c = 0; c < m; ++c) {
    int first = -1;
    for (int q = model.cellOffset[c]; q < model.cellOffset[c + 1]; ++q) {
      const int i = model.cellNodes[q];
      if (!damaged[i]) continue;
      if (first < 0) {
        first = i;
        continue;
      }
      const int a = post::findRoot(parent, first), b = post::findRoot(parent, i);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::map<int, std::vector<int>> groups;
  for (std::size_t i = 0; i < n; ++i)
    if (damaged[i])
      groups[post::findRoot(parent, static_cast<int>(i))].push_back(static_cast<int>(i));

  std::vector<DamageRegion> regions;
  regions.reserve(groups.size());
  const bool fromCells = frame.particlePlasticStrainMax.size() != n;
  for (const auto& [root, members] : groups)
    regions.push_back(post::describe(model, members, eps, fromCells));
  std::stable_sort(regions.begin(), regions.end(),
                   [](const DamageRegion& a, const DamageRegion& b) { return a.area > b.area; });
  for (std::size_t r = 0; r < regions.size(); ++r) regions[r].id = static_cast<int>(r) + 1;
  return regions;
}

std::vector<DamageRegion> findHoles(const ParticleModel& model, const Frame& frame) {
  if (model.cellOffset.size() != model.numCells() + 1)
    throw Error("particle model: cellOffset must have one entry per cell plus one");
  const std::vector<char> torn = post::erodedCells(model, frame);
  if (torn.empty()) return {};
  const std::size_t n = model.numParticles(), m = model.numCells();
  std::vector<Eigen::Vector3d> normal(m, Eigen::Vector3d::Zero()), centre(m);
  std::vector<double> area(m, 0.0);
  for (std::size_t c = 0; c < m; ++c) {
    if (!torn[c]) continue;
    Vec3 centroid, nrm;
    model.cellGeometry(c, centroid, area[c], nrm);
    normal[c] = Eigen::Vector3d(nrm[0], nrm[1], nrm[2]);
    centre[c] = Eigen::Vector3d(centroid[0], centroid[1], centroid[2]);
  }
  // Two torn cells sharing a particle belong to one hole when they lie in one surface (normals
  // within 45°, either sense): a tear running through the bottom plating and on up a girder
  // standing on it is two holes, one in each plate, as a surveyor would measure them.
  const double kSameSurface = std::cos(M_PI / 4.0);
  std::vector<int> parent(m);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<int>> cellsAt(n);
  for (std::size_t c = 0; c < m; ++c)
    if (torn[c])
      for (int q = model.cellOffset[c]; q < model.cellOffset[c + 1]; ++q)
        cellsAt[model.cellNodes[q]].push_back(static_cast<int>(c));
  for (const std::vector<int>& around : cellsAt)
    for (std::size_t a = 0; a < around.size(); ++a)
      for (std::size_t b = a + 1; b < around.size(); ++b)
        if (std::fabs(normal[around[a]].dot(normal[around[b]])) >= kSameSurface) {
          const int ra = post::findRoot(parent, around[a]), rb = post::findRoot(parent, around[b]);
          if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
        }
  std::map<int, std::vector<int>> groups;
  for (std::size_t c = 0; c < m; ++c)
    if (torn[c]) groups[post::findRoot(parent, static_cast<int>(c))].push_back(static_cast<int>(c));

  const std::vector<double> eps = post::particlePlasticStrain(model, frame);
  std::vector<DamageRegion> holes;
  holes.reserve(groups.size());
  for (const auto& [root, cells] : groups) {
    std::vector<int> corners;
    double a = 0.0;
    Eigen::Vector3d plane = Eigen::Vector3d::Zero(), mid = Eigen::Vector3d::Zero();
    for (int c : cells) {
      a += area[c];
      mid += area[c] * centre[c];
      plane += (normal[c].dot(normal[cells[0]]) < 0.0 ? -area[c] : area[c]) * normal[c];
      for (int q = model.cellOffset[c]; q < model.cellOffset[c + 1]; ++q)
        corners.push_back(model.cellNodes[q]);
    }
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    // The corners bound the torn cells: extents without the one-spacing pad of particle regions.
    DamageRegion r = post::describe(model, corners, eps, true, &plane);
    r.area = a;
    if (a > 0.0)
      for (int d = 0; d < 3; ++d) r.centroid[d] = mid[d] / a;  // of the cells, not the corners
    holes.push_back(std::move(r));
  }
  std::stable_sort(holes.begin(), holes.end(),
                   [](const DamageRegion& a, const DamageRegion& b) { return a.area > b.area; });
  for (std::size_t r = 0; r < holes.size(); ++r) holes[r].id = static_cast<int>(r) + 1;
  return holes;
}

std::string formatDamageTable(const std::vector<DamageRegion>& regions) {
  std::ostringstream s;
  if (regions.empty()) return "no damage regions\n";
  char line[256];
  std::snprintf(line, sizeof line, "%4s %9s %10s %10s %10s %10s %10s %10s %9s  %s\n", "id",
                "particles", "area[m2]", "major[m]", "minor[m]", "x[m]", "y[m]", "z[m]", "peak_eps",
                "components");
  s << line;
  for (const DamageRegion& r : regions) {
    std::snprintf(line, sizeof line, "%4d %9d %10.4g %10.4g %10.4g %10.4g %10.4g %10.4g %9.4g  ",
                  r.id, r.particles, r.area, r.extentMajor, r.extentMinor, r.centroid[0],
                  r.centroid[1], r.centroid[2], r.peakPlasticStrain);
    s << line << post::joined(r.components, ',') << '\n';
  }
  return s.str();
}

}  // namespace shiprk
