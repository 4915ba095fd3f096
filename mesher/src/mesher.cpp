// buildModel: sources → fragmented OCC surfaces → gmsh mesh → particle model.
#include "shiprk/mesher.hpp"

#include <gmsh.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <unordered_map>

#include "fe_deck.hpp"
#include "generators.hpp"
#include "gmsh_session.hpp"
#include "mesh_assembly.hpp"
#include "shiprk/error.hpp"
#include "shiprk/estimate.hpp"
#include "vec_math.hpp"

namespace shiprk {

using namespace mesher;

namespace {

/// Frontal-Delaunay triangles of edge h followed by "simple full-quad" recombination give
/// about 1.27 particles per h² (measured on a disk, gmsh 4.8.4); a square grid gives 1.
/// Unstructured faces therefore aim at edges of √1.27·Δ so that A_I ≈ Δ² everywhere.
constexpr double kUnstructuredSizeFactor = 1.127;

struct RefineInfo {
  const RefinementRegion* region;
  std::vector<int> components;  ///< for shape "component": matching global components
};

/// The component reference grammar of the scene (NAME, NAME.PART, PREFIX*), as regions use it.
bool nameMatches(const std::string& pattern, const std::string& name) {
  return componentNameMatches(pattern, name);
}

std::string fmtPoint(const Vec3& p) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}

/// Symmetric 3 × 3 eigenvalues (cyclic Jacobi), ascending.
std::array<double, 3> eigenvalues(std::array<std::array<double, 3>, 3> a) {
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-30 * diag || off == 0.0) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = 0.5 * (a[q][q] - a[p][p]) / a[p][q];
        const double t =
            (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1.0 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) {  // columns p, q
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // rows p, q
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
      }
  }
  std::array<double, 3> e{a[0][0], a[1][1], a[2][2]};
  std::sort(e.begin(), e.end());
  return e;
}

struct ThinPiece {
  double width = 0.0, edge = 0.0;  ///< estimated width, mean cell edge [m]
  Vec3 centre{0, 0, 0};
  std::size_t cells = 0;
  int thinPieces = 0;  ///< pieces with fewer than 5 particles across
};

/// The connected piece of component c (through its cells' shared particles) with the fewest
/// particles across its estimated narrowest dimension.
ThinPiece narrowestPiece(const ParticleModel& m, int c) {
  std::vector<int> parent(m.numParticles());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<std::size_t> cells;
  for (std::size_t k = 0; k < m.numCells(); ++k) {
    if (m.cellComponent[k] != c) continue;
    cells.push_back(k);
    for (int q = m.cellOffset[k] + 1; q < m.cellOffset[k + 1]; ++q)
      parent[find(m.cellNodes[q])] = find(m.cellNodes[m.cellOffset[k]]);
  }
  struct Moments {
    double area = 0.0, edges = 0.0;
    std::size_t nEdges = 0, cells = 0;
    Vec3 first{0, 0, 0};
    std::array<std::array<double, 3>, 3> second{};
  };
  std::unordered_map<int, Moments> pieces;
  for (std::size_t k : cells) {
    Moments& mo = pieces[find(m.cellNodes[m.cellOffset[k]])];
    ++mo.cells;
    const int b = m.cellOffset[k], e = m.cellOffset[k + 1];
    for (int q = b; q < e; ++q)
      mo.edges +=
          norm(sub(m.position(m.cellNodes[q + 1 < e ? q + 1 : b]), m.position(m.cellNodes[q])));
    mo.nEdges += static_cast<std::size_t>(e - b);
    // Fan triangles: ∫ x xᵀ dA = A (g gᵀ + (1/12) Σ (v − g)(v − g)ᵀ).
    const Vec3 v0 = m.position(m.cellNodes[b]);
    for (int q = b + 1; q + 1 < e; ++q) {
      const Vec3 v1 = m.position(m.cellNodes[q]), v2 = m.position(m.cellNodes[q + 1]);
      const double a = 0.5 * norm(cross(sub(v1, v0), sub(v2, v0)));
      const Vec3 g = scale(add(add(v0, v1), v2), 1.0 / 3.0);
      mo.area += a;
      mo.first = add(mo.first, scale(g, a));
      for (int r = 0; r < 3; ++r)
        for (int s = 0; s < 3; ++s) {
          double cov = 0.0;
          for (const Vec3* v : {&v0, &v1, &v2}) cov += ((*v)[r] - g[r]) * ((*v)[s] - g[s]);
          mo.second[r][s] += a * (g[r] * g[s] + cov / 12.0);
        }
    }
  }
  ThinPiece best;
  double bestRatio = 1e300;
  for (const auto& [root, mo] : pieces) {
    if (!(mo.area > 0.0) || mo.nEdges == 0) continue;
    const Vec3 mu = scale(mo.first, 1.0 / mo.area);
    std::array<std::array<double, 3>, 3> cov{};
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) cov[r][s] = mo.second[r][s] / mo.area - mu[r] * mu[s];
    const double width = std::sqrt(12.0 * std::max(eigenvalues(cov)[1], 0.0));
    const double edge = mo.edges / mo.nEdges;
    const double ratio = width / edge;
    if (std::lround(ratio) + 1 < 5) ++best.thinPieces;
    if (ratio < bestRatio) {
      bestRatio = ratio;
      best.width = width, best.edge = edge, best.centre = mu, best.cells = mo.cells;
    }
  }
  return best;
}

/// The parts of every geometry entry, in scene order. .geo files number their own entities,
/// so they go first, before generators take tags.
std::vector<Part> makeParts(const Scene& scene, const SourceContext& ctx) {
  const std::size_t nSources = scene.geometry.size();
  std::vector<Part> parts(nSources);
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < nSources; ++i) {
      const bool isGeo = scene.geometry[i].params.type == "geo";
      if ((pass == 0) == isGeo) parts[i] = makePart(scene.geometry[i], ctx);
    }
  return parts;
}

SourceContext contextOf(const Scene& scene) {
  SourceContext ctx;
  ctx.spacing = scene.resolution.spacing;
  ctx.sceneDir =
      scene.path.empty() ? std::string() : std::filesystem::path(scene.path).parent_path().string();
  return ctx;
}

/// Bytes gmsh and the model assembly hold per particle while meshing (nodes, elements, the
/// recombination's work, the assembled arrays): 0.7 KB measured on the cabin (structured
/// quads); unstructured faces need more, so 1.5 KB is taken.
constexpr double kMeshBytesPerParticle = 1500.0;
/// The process with its libraries loaded (as estimate.cpp's baseline).
constexpr double kMeshBaseline = 80e6;

/// The estimate of MeshEstimate over the parts' surfaces (made, not meshed).
MeshEstimate estimateParts(const Scene& scene, const std::vector<Part>& parts) {
  namespace occ = gmsh::model::occ;
  const Resolution& res = scene.resolution;
  const double h = res.spacing;
  const double grading = res.grading > 1.0 ? res.grading : 1.3;
  MeshEstimate est;
  std::vector<double> added(res.refine.size(), 0.0);
  for (const Part& part : parts) {
    auto surface = [&](int tag, int local, bool isOcc) {
      const PartComponent& c = part.components[local];
      double area = 0.0, b[6] = {0, 0, 0, 0, 0, 0};
      if (isOcc) {
        occ::getMass(2, tag, area);
        occ::getBoundingBox(2, tag, b[0], b[1], b[2], b[3], b[4], b[5]);
      } else {
        gmsh::model::getBoundingBox(2, tag, b[0], b[1], b[2], b[3], b[4], b[5]);
        double e[3] = {b[3] - b[0], b[4] - b[1], b[5] - b[2]};
        std::sort(e, e + 3);
        area = e[1] * e[2];
      }
      area = std::abs(area);
      // Local spacing: explicit particle counts, then component refinements, then Δ.
      double local2 = (c.spacingU > 0.0 ? c.spacingU : h) * (c.spacingV > 0.0 ? c.spacingV : h);
      for (const auto& r : res.refine)
        if (r.shape == "component" && r.spacing > 0.0 && nameMatches(r.component, c.name))
          local2 = std::min(local2, r.spacing * r.spacing);
      const double hl = std::sqrt(local2);
      double n = area / local2;
      // Box and sphere regions: their share of the surface (the overlap of the region with
      // the surface's bounding box, over its two largest extents) at their spacing, and the
      // band around it where the size grows from s back to the local spacing by the grading,
      // ∫ P dd / (s + (g − 1) d)² = P (1/s − 1/h) / (g − 1), plus its corners.
      for (std::size_t k = 0; k < res.refine.size(); ++k) {
        const RefinementRegion& r = res.refine[k];
        if (!(r.spacing > 0.0) || r.spacing >= hl || r.shape == "component") continue;
        double lo[3], hi[3];
        if (r.shape == "box" && r.box.size() == 6) {
          for (int d = 0; d < 3; ++d) lo[d] = r.box[d], hi[d] = r.box[d + 3];
        } else if (r.shape == "sphere") {
          for (int d = 0; d < 3; ++d)
            lo[d] = r.centre[d] - r.radius, hi[d] = r.centre[d] + r.radius;
        } else {
          continue;
        }
        int order[3] = {0, 1, 2};
        std::sort(order, order + 3,
                  [&](int a, int q) { return b[a + 3] - b[a] > b[q + 3] - b[q]; });
        double fraction = 1.0, perimeter = 0.0;
        bool inside = true;
        for (int q = 0; q < 3; ++q) {
          const int d = order[q];
          const double ext = b[d + 3] - b[d];
          const double o = std::min(b[d + 3], hi[d]) - std::max(b[d], lo[d]);
          if (o < -1e-9 * std::max(ext, h)) inside = false;
          if (q < 2) {
            fraction *= ext > 0.0 ? std::clamp(o / ext, 0.0, 1.0) : 1.0;
            perimeter += 2.0 * std::clamp(o, 0.0, ext);
          }
        }
        if (!inside || fraction <= 0.0) continue;
        if (r.shape == "sphere") fraction *= 3.14159265358979323846 / 4.0;
        const double s = r.spacing, inArea = fraction * area;
        const double band =
            perimeter * (1.0 / s - 1.0 / hl) / (grading - 1.0) +
            2.0 * 3.14159265358979323846 / ((grading - 1.0) * (grading - 1.0)) * std::log(hl / s);
        const double more = inArea / (s * s) - inArea / local2 + band;
        n += more;
        added[k] += more;
      }
      est.area += area;
      est.particles += n;
    };
    for (const auto& [tag, local] : part.surfaces) surface(tag, local, true);
    for (const auto& [tag, local] : part.builtinSurfaces) surface(tag, local, false);
  }
  for (std::size_t k = 0; k < added.size(); ++k)
    if (added[k] > est.refinementParticles) {
      est.refinementParticles = added[k];
      est.refinement = static_cast<int>(k);
    }
  est.meshMemory = static_cast<std::uint64_t>(
      std::min(kMeshBaseline + kMeshBytesPerParticle * est.particles, 1.8e19));
  est.runMemory = estimateRunOfSize(est.particles, scene).memoryBytes;
  return est;
}

std::string bytesText(double b) {
  const char* unit[] = {"B", "KB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (b >= 1000.0 && u < 6) b /= 1000.0, ++u;
  std::ostringstream s;
  s.precision(3);
  s << b << " " << unit[u];
  return s.str();
}

std::string numText(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

std::uint64_t physicalMemory() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0
             ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
             : 0;
}

/// Refuses (shiprk::Error) a mesh above the limits, with the estimate and the spacing that
/// would fit. Memory is linear in the particle count, so the count that fits is read off it.
void checkLimits(const Scene& scene, const MeshEstimate& e, const MeshLimits& limits) {
  const std::uint64_t memory = limits.memoryBytes > 0 ? limits.memoryBytes : physicalMemory();
  double fit = limits.maxParticles > 0 ? static_cast<double>(limits.maxParticles) : 1e300;
  const RunEstimate ofOne = estimateRunOfSize(1.0, scene),
                    ofMillion = estimateRunOfSize(1e6, scene);
  const double runPerParticle =
      static_cast<double>(ofMillion.memoryBytes - ofOne.memoryBytes) / (1e6 - 1.0);
  const double runFixed = static_cast<double>(ofOne.memoryBytes) - runPerParticle;
  if (memory > 0) {
    fit = std::min(fit, (static_cast<double>(memory) - kMeshBaseline) / kMeshBytesPerParticle);
    fit = std::min(fit, (static_cast<double>(memory) - runFixed) / runPerParticle);
  }
  fit = std::max(fit, 1.0);
  if (e.particles <= fit) return;
  std::ostringstream what;
  what << "the mesh would have about " << numText(e.particles) << " particles (" << numText(e.area)
       << " m² of surface at spacing " << numText(scene.resolution.spacing)
       << " m, refinements counted), needing about " << bytesText(double(e.meshMemory))
       << " of memory to mesh and " << bytesText(double(e.runMemory)) << " to run; ";
  if (limits.maxParticles > 0 && e.particles > double(limits.maxParticles))
    what << "that is above --max-particles " << limits.maxParticles;
  else
    what << "this machine has " << bytesText(double(memory));
  what << " (at most about " << numText(fit) << " particles fit)";
  // The largest refinement region is to blame when it adds most of the particles and the
  // rest fits; otherwise the global spacing.
  const double rest = e.particles - e.refinementParticles;
  if (e.refinement >= 0 && e.refinementParticles > 0.5 * e.particles && rest < 0.9 * fit) {
    const RefinementRegion& r = scene.resolution.refine[static_cast<std::size_t>(e.refinement)];
    const double f = std::sqrt(e.refinementParticles / (0.9 * fit - rest));
    what << ": use a spacing of at least " << numText(r.spacing * f)
         << " m in this refinement region (now " << numText(r.spacing) << " m)";
    throw Error(scene.path, 0, "resolution.refine[" + std::to_string(e.refinement) + "].spacing",
                what.str());
  }
  const double f = std::sqrt(e.particles / (0.9 * fit));
  what << ": use a spacing of at least " << numText(scene.resolution.spacing * f)
       << " m (refinement spacings scaled alike)";
  if (limits.maxParticles > 0) what << ", or raise --max-particles";
  throw Error(scene.path, 0, "resolution.spacing", what.str());
}

}  // namespace

MeshEstimate estimateMesh(const Scene& scene) {
  if (!(scene.resolution.spacing > 0.0))
    throw Error(
        scene.path, 0, "resolution.spacing",
        "must be a positive particle spacing [m], got " + std::to_string(scene.resolution.spacing));
  if (isFeScene(scene)) return estimateFeMesh(scene);
  const char* verboseEnv = std::getenv("SHIPRK_GMSH_VERBOSE");
  GmshSession session(verboseEnv && *verboseEnv && std::string(verboseEnv) != "0");
  const std::vector<Part> parts = makeParts(scene, contextOf(scene));
  return gmshCall("mesher: estimating the mesh", [&] { return estimateParts(scene, parts); });
}

ParticleModel buildModel(const Scene& scene, MeshReport* report, const MeshLimits& limits) {
  const auto start = std::chrono::steady_clock::now();
  MeshReport localReport;
  MeshReport& rep = report ? *report : localReport;
  rep = MeshReport{};

  const Resolution& res = scene.resolution;
  const double h = res.spacing;
  if (!(h > 0.0))
    throw Error(scene.path, 0, "resolution.spacing",
                "must be a positive particle spacing [m], got " + std::to_string(h));
  if (scene.geometry.empty()) throw Error(scene.path, 0, "geometry", "the scene has no geometry");
  // An FE deck is a mesh already: its cells are taken as they are, gmsh does not mesh it.
  if (isFeScene(scene)) {
    ParticleModel model = buildFeModel(scene, rep);
    if (limits.maxParticles > 0 && model.numParticles() > limits.maxParticles)
      throw Error(scene.path, 0, "geometry",
                  "the FE deck has " + std::to_string(model.numParticles()) +
                      " particles, above --max-particles " + std::to_string(limits.maxParticles));
    return model;
  }
  const double grading = res.grading > 1.0 ? res.grading : 1.3;

  const char* verboseEnv = std::getenv("SHIPRK_GMSH_VERBOSE");
  GmshSession session(verboseEnv && *verboseEnv && std::string(verboseEnv) != "0");
  namespace occ = gmsh::model::occ;

  const std::size_t nSources = scene.geometry.size();
  std::vector<Part> parts = makeParts(scene, contextOf(scene));
  // Before gmsh meshes anything: a spacing that would need more particles than the machine
  // can hold is refused now, not after minutes of meshing and an abort.
  const MeshEstimate estimate =
      gmshCall("mesher: estimating the mesh", [&] { return estimateParts(scene, parts); });
  rep.estimatedParticles = estimate.particles;
  checkLimits(scene, estimate, limits);

  // Global component list, in scene order.
  std::vector<PartComponent> comps;
  std::vector<int> compBase(nSources);
  gmsh::vectorpair inputs;
  std::vector<int> inputComp;
  std::vector<std::pair<int, int>> builtin;
  double fragmentTol = 0.0;
  for (std::size_t i = 0; i < nSources; ++i) {
    compBase[i] = static_cast<int>(comps.size());
    for (const auto& c : parts[i].components) {
      for (const auto& other : comps)
        if (other.name == c.name)
          throw Error(c.file, c.line, "name", "component name '" + c.name + "' is used twice");
      comps.push_back(c);
    }
    for (const auto& [tag, local] : parts[i].surfaces) {
      inputs.push_back({2, tag});
      inputComp.push_back(compBase[i] + local);
    }
    for (const auto& [tag, local] : parts[i].builtinSurfaces)
      builtin.push_back({tag, compBase[i] + local});
    fragmentTol = std::max(fragmentTol, parts[i].fragmentTolerance);
    rep.healed.insert(rep.healed.end(), parts[i].notes.begin(), parts[i].notes.end());
  }
  const int nComp = static_cast<int>(comps.size());

  // Conforming junctions: fragment everything together; the per-input map says which
  // component each output surface came from.
  std::map<int, int> surfaceComp;
  std::set<int> forcedUnstructured;  // surface tags, valid only when nothing was fragmented
  gmshCall("mesher: fragmenting the geometry so that junctions share particles", [&] {
    // Loose CAD patches are not fragmented against each other: where they overlap instead of
    // meeting at a seam, the boolean cuts them into slivers and non-manifold fans; they are
    // joined after meshing instead (overlap removal and seam merging below).
    bool onlyHeal = true;
    for (int c : inputComp) onlyHeal = onlyHeal && comps[c].heal;
    // Sources whose faces already share their junction curves need no boolean, unless another
    // source has to be joined to them.
    bool onlyBuilt = true;
    for (std::size_t i = 0; i < nSources; ++i)
      onlyBuilt = onlyBuilt && (parts[i].surfaces.empty() || parts[i].builtOnly);
    if (onlyBuilt)
      for (const auto& part : parts)
        forcedUnstructured.insert(part.unstructuredSurfaces.begin(),
                                  part.unstructuredSurfaces.end());
    if (onlyHeal || onlyBuilt) {
      for (std::size_t i = 0; i < inputs.size(); ++i) surfaceComp[inputs[i].second] = inputComp[i];
      if (onlyBuilt) {
        occ::synchronize();
        for (const auto& part : parts)
          for (const auto& [curve, surface] : part.embeddedCurves)
            gmsh::model::mesh::embed(1, {curve}, 2, surface);
      }
    } else if (inputs.size() > 1) {
      if (fragmentTol > 0.0) gmsh::option::setNumber("Geometry.ToleranceBoolean", fragmentTol);
      gmsh::vectorpair out;
      std::vector<gmsh::vectorpair> map;
      occ::fragment(inputs, {}, out, map);
      for (std::size_t i = 0; i < map.size() && i < inputs.size(); ++i)
        for (const auto& dt : map[i]) {
          if (dt.first != 2) continue;
          auto [it, inserted] = surfaceComp.emplace(dt.second, inputComp[i]);
          if (!inserted && it->second != inputComp[i])
            rep.warnings.push_back("components '" + comps[it->second].name + "' and '" +
                                   comps[inputComp[i]].name + "' overlap on a surface (" +
                                   "gmsh surface " + std::to_string(dt.second) +
                                   "); it is assigned to '" + comps[it->second].name + "'");
        }
    } else if (inputs.size() == 1) {
      surfaceComp[inputs[0].second] = inputComp[0];
    }
    occ::synchronize();
  });
  for (const auto& [tag, comp] : builtin) surfaceComp[tag] = comp;
  if (surfaceComp.empty()) throw Error(scene.path, 0, "geometry", "the geometry made no surfaces");

  // Refinement regions.
  std::vector<double> compSpacing(nComp, h);
  std::vector<RefineInfo> refine;
  for (const auto& r : res.refine) {
    if (!(r.spacing > 0.0))
      throw Error(scene.path, 0, "resolution.refine",
                  "a refinement region needs a positive spacing [m]");
    RefineInfo info{&r, {}};
    if (r.shape == "component") {
      for (int c = 0; c < nComp; ++c)
        if (nameMatches(r.component, comps[c].name)) {
          info.components.push_back(c);
          compSpacing[c] = std::min(compSpacing[c], r.spacing);
        }
      if (info.components.empty())
        throw Error(scene.path, 0, "resolution.refine",
                    "refinement names component '" + r.component + "', which no geometry makes");
    } else if (r.shape == "box") {
      if (r.box.size() != 6)
        throw Error(scene.path, 0, "resolution.refine",
                    "box refinement needs [xmin ymin zmin xmax ymax zmax]");
    } else if (r.shape == "sphere") {
      if (!(r.radius > 0.0))
        throw Error(scene.path, 0, "resolution.refine",
                    "sphere refinement needs a positive radius [m]");
    } else {
      throw Error(scene.path, 0, "resolution.refine",
                  "unknown refinement shape '" + r.shape + "'; expected box, sphere or component");
    }
    refine.push_back(info);
  }

  // Structured (transfinite) quads on four-sided faces of structured components outside
  // box/sphere refinement; the rest are recombined Frontal-Delaunay meshes.
  std::set<int> structuredSurfaces;
  std::map<int, int> curveNodes, curveClass;  // transfinite curve → particles, → class root
  gmshCall("mesher: choosing structured faces", [&] {
    auto inRegion = [&](int s) {
      double b[6];
      gmsh::model::getBoundingBox(2, s, b[0], b[1], b[2], b[3], b[4], b[5]);
      for (const auto& info : refine) {
        const RefinementRegion& r = *info.region;
        if (r.shape == "box") {
          bool overlap = true;
          for (int d = 0; d < 3; ++d)
            overlap = overlap && b[d] <= r.box[d + 3] && b[d + 3] >= r.box[d];
          if (overlap) return true;
        } else if (r.shape == "sphere") {
          double d2 = 0.0;
          for (int d = 0; d < 3; ++d) {
            const double q = std::clamp(r.centre[d], b[d], b[d + 3]) - r.centre[d];
            d2 += q * q;
          }
          if (d2 <= r.radius * r.radius) return true;
        }
      }
      return false;
    };
    std::map<int, std::vector<int>> faceCurves;  // candidate surface → its 4 curves in loop order
    std::map<int, double> curveSpacing;
    for (const auto& [s, c] : surfaceComp) {
      if (!comps[c].structured || forcedUnstructured.count(s) || inRegion(s)) continue;
      gmsh::vectorpair bnd;
      gmsh::model::getBoundary({{2, s}}, bnd, false, true, false);
      if (bnd.size() != 4) continue;
      std::vector<int> curves;
      for (const auto& dt : bnd) curves.push_back(std::abs(dt.second));
      faceCurves[s] = curves;
      for (int cv : curves) {
        gmsh::vectorpair ends;
        gmsh::model::getBoundary({{1, cv}}, ends, false, false, false);
        double hc = compSpacing[c];
        if (ends.size() == 2 && (comps[c].spacingU > 0.0 || comps[c].spacingV > 0.0)) {
          std::vector<double> a, b;
          gmsh::model::getValue(0, std::abs(ends[0].second), {}, a);
          gmsh::model::getValue(0, std::abs(ends[1].second), {}, b);
          const Vec3 chord = sub({b[0], b[1], b[2]}, {a[0], a[1], a[2]});
          const bool alongU = std::abs(dot(normalized(chord), comps[c].axisU)) > std::sqrt(0.5);
          const double sd = alongU ? comps[c].spacingU : comps[c].spacingV;
          if (sd > 0.0) hc = sd;
        }
        auto it = curveSpacing.find(cv);
        curveSpacing[cv] = it == curveSpacing.end() ? hc : std::min(it->second, hc);
      }
    }
    for (const auto& [cv, hc] : curveSpacing) {
      double len = 0.0;
      occ::getMass(1, cv, len);
      curveNodes[cv] = std::max(2, static_cast<int>(std::lround(len / hc)) + 1);
      curveClass[cv] = cv;
    }
    // Opposite sides of a structured face need equal counts: join them into classes (union-
    // find over curves) and give each class its largest count, so that no face is lost to a
    // mismatch and junction curves keep the finer side's particles.
    std::function<int(int)> find = [&](int c) {
      while (curveClass[c] != c) c = curveClass[c] = curveClass[curveClass[c]];
      return c;
    };
    for (const auto& [s, cv] : faceCurves) {
      structuredSurfaces.insert(s);
      for (int k = 0; k < 2; ++k) {
        const int a = find(cv[k]), b = find(cv[k + 2]);
        if (a != b) curveClass[std::max(a, b)] = std::min(a, b);
      }
    }
    std::map<int, int> classNodes;
    for (const auto& [cv, n] : curveNodes) classNodes[find(cv)] = std::max(classNodes[find(cv)], n);
    for (auto& [cv, n] : curveNodes) n = classNodes[find(cv)];
    for (const auto& [s, c] : surfaceComp) gmsh::model::mesh::setRecombine(2, s);
  });

  // gmsh 4.8.4's full-quad recombination throws, from inside an OpenMP region (so the
  // process dies), on faces with a periodic parametrisation. If an unstructured face lies on
  // such a surface, use Blossom (non-full-quad) recombination for the whole model instead.
  int recombination = 2;
  gmshCall("mesher: inspecting surface types", [&] {
    for (const auto& [s, c] : surfaceComp) {
      if (structuredSurfaces.count(s)) continue;
      std::string type;
      gmsh::model::getType(2, s, type);
      if (type == "Sphere" || type == "Cylinder" || type == "Cone" || type == "Torus" ||
          type == "SurfaceOfRevolution" || type == "Surface of Revolution")
        recombination = 1;
    }
  });
  // Full-quad recombination halves the 1-D mesh of the faces it recombines, so a structured
  // curve bordering an unstructured face needs an even number of segments ("1D mesh cannot be
  // divided by 2", thrown where it kills the process). Bump such classes by one particle.
  gmshCall("mesher: setting structured curves and faces", [&] {
    if (recombination == 2) {
      std::set<int> oddRoots;
      for (const auto& [s, c] : surfaceComp) {
        if (structuredSurfaces.count(s)) continue;
        gmsh::vectorpair bnd;
        gmsh::model::getBoundary({{2, s}}, bnd, false, false, false);
        for (const auto& dt : bnd) {
          auto it = curveNodes.find(std::abs(dt.second));
          if (it != curveNodes.end() && (it->second - 1) % 2 != 0) {
            int r = it->first;
            while (curveClass[r] != r) r = curveClass[r];
            oddRoots.insert(r);
          }
        }
      }
      for (auto& [cv, n] : curveNodes) {
        int r = cv;
        while (curveClass[r] != r) r = curveClass[r];
        if (oddRoots.count(r)) ++n;
      }
    }
    for (const auto& [cv, n] : curveNodes) gmsh::model::mesh::setTransfiniteCurve(cv, n);
    for (int s : structuredSurfaces) gmsh::model::mesh::setTransfiniteSurface(s);
  });
  // Measured particle densities of recombined Frontal-Delaunay meshes (disk, gmsh 4.8.4):
  // 1.27/h² with simple full-quad, 1.18/h² with Blossom; a square grid has 1/h².
  const double sizeFactor = recombination == 2 ? kUnstructuredSizeFactor : std::sqrt(1.18);
  gmshCall("mesher: setting up mesh sizes", [&] {
    const double f = sizeFactor;
    double sizeMin = h;
    for (const auto& r : res.refine) sizeMin = std::min(sizeMin, r.spacing);
    gmsh::option::setNumber("Mesh.Algorithm", 6);  // Frontal-Delaunay; 8 segfaults in 4.8.4
    gmsh::option::setNumber("Mesh.RecombinationAlgorithm", recombination);  // 2: simple full-quad
    gmsh::option::setNumber("Mesh.RecombineAll", 0);
    gmsh::option::setNumber("Mesh.ElementOrder", 1);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.MeshSizeMin", f * sizeMin);
    gmsh::option::setNumber("Mesh.MeshSizeMax", f * h);
    if (refine.empty()) return;
    namespace field = gmsh::model::mesh::field;
    std::vector<double> ids;
    for (const auto& info : refine) {
      const RefinementRegion& r = *info.region;
      const double thick = f * std::max(h - r.spacing, 0.0) / (grading - 1.0);
      if (r.shape == "box") {
        const int id = field::add("Box");
        field::setNumber(id, "VIn", f * r.spacing);
        field::setNumber(id, "VOut", f * h);
        field::setNumber(id, "XMin", r.box[0]);
        field::setNumber(id, "YMin", r.box[1]);
        field::setNumber(id, "ZMin", r.box[2]);
        field::setNumber(id, "XMax", r.box[3]);
        field::setNumber(id, "YMax", r.box[4]);
        field::setNumber(id, "ZMax", r.box[5]);
        field::setNumber(id, "Thickness", thick);
        ids.push_back(id);
      } else if (r.shape == "sphere") {
        const int id = field::add("Ball");
        field::setNumber(id, "VIn", f * r.spacing);
        field::setNumber(id, "VOut", f * h);
        field::setNumber(id, "XCenter", r.centre[0]);
        field::setNumber(id, "YCenter", r.centre[1]);
        field::setNumber(id, "ZCenter", r.centre[2]);
        field::setNumber(id, "Radius", r.radius);
        field::setNumber(id, "Thickness", thick);
        ids.push_back(id);
      } else {
        std::vector<double> surfs;
        for (const auto& [s, c] : surfaceComp)
          if (std::find(info.components.begin(), info.components.end(), c) != info.components.end())
            surfs.push_back(s);
        const int dist = field::add("Distance");
        field::setNumbers(dist, "SurfacesList", surfs);
        const int id = field::add("Threshold");
        field::setNumber(id, "InField", dist);
        field::setNumber(id, "SizeMin", f * r.spacing);
        field::setNumber(id, "SizeMax", f * h);
        field::setNumber(id, "DistMin", 0.0);
        field::setNumber(id, "DistMax", std::max(thick, 1e-12));
        ids.push_back(id);
      }
    }
    const int minField = field::add("Min");
    field::setNumbers(minField, "FieldsList", ids);
    field::setAsBackgroundMesh(minField);
  });

  gmshCall("mesher: meshing the surfaces", [&] {
    // Full-quad recombination halves (and later restores) the curve meshes of the faces it
    // works on, which breaks transfinite faces meshed after it: mesh the structured faces
    // first, with the others hidden, then the rest without touching what exists.
    gmsh::vectorpair unstructured;
    for (const auto& [s, c] : surfaceComp)
      if (!structuredSurfaces.count(s)) unstructured.push_back({2, s});
    if (!structuredSurfaces.empty() && !unstructured.empty()) {
      gmsh::model::setVisibility(unstructured, 0, false);
      gmsh::option::setNumber("Mesh.MeshOnlyVisible", 1);
      gmsh::model::mesh::generate(2);
      gmsh::model::setVisibility(unstructured, 1, false);
      gmsh::option::setNumber("Mesh.MeshOnlyVisible", 0);
      gmsh::option::setNumber("Mesh.MeshOnlyEmpty", 1);
    }
    gmsh::model::mesh::generate(2);
  });

  MeshData mesh;
  mesh.componentCount = nComp;
  gmshCall("mesher: reading the mesh", [&] {
    std::vector<std::size_t> nodeTags;
    std::vector<double> coord, param;
    gmsh::model::mesh::getNodes(nodeTags, coord, param, -1, -1, true, false);
    std::size_t maxTag = 0;
    for (auto t : nodeTags) maxTag = std::max(maxTag, t);
    std::vector<int> slot(maxTag + 1, -1);
    for (std::size_t k = 0; k < nodeTags.size(); ++k) slot[nodeTags[k]] = static_cast<int>(k);
    std::vector<int> particleOf(nodeTags.size(), -1);
    for (const auto& [s, c] : surfaceComp) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> elemTags, elemNodes;
      gmsh::model::mesh::getElements(types, elemTags, elemNodes, 2, s);
      std::size_t cellsHere = 0;
      for (std::size_t t = 0; t < types.size(); ++t) {
        const int nn = types[t] == 2 ? 3 : types[t] == 3 ? 4 : 0;
        if (nn == 0)
          throw Error("mesher: surface " + std::to_string(s) + " of component '" + comps[c].name +
                      "' has gmsh elements of type " + std::to_string(types[t]) +
                      "; expected linear triangles or quadrangles");
        const auto& en = elemNodes[t];
        for (std::size_t e = 0; e + nn <= en.size(); e += nn) {
          for (int q = 0; q < nn; ++q) {
            const std::size_t tag = en[e + q];
            const int k = tag < slot.size() ? slot[tag] : -1;
            if (k < 0)
              throw Error("mesher: gmsh element refers to unknown node " + std::to_string(tag));
            if (particleOf[k] < 0) {
              particleOf[k] = static_cast<int>(mesh.x.size());
              mesh.x.push_back(coord[3 * k]);
              mesh.y.push_back(coord[3 * k + 1]);
              mesh.z.push_back(coord[3 * k + 2]);
            }
            mesh.cellNodes.push_back(particleOf[k]);
          }
          mesh.cellOffset.push_back(static_cast<int>(mesh.cellNodes.size()));
          mesh.cellComponent.push_back(c);
          mesh.cellSurface.push_back(s);
          ++cellsHere;
        }
      }
      if (cellsHere == 0) {
        double b[6];
        gmsh::model::getBoundingBox(2, s, b[0], b[1], b[2], b[3], b[4], b[5]);
        throw Error(comps[c].file, comps[c].line, "geometry",
                    "surface " + std::to_string(s) + " of component '" + comps[c].name +
                        "' failed to mesh (bounding box " + fmtPoint({b[0], b[1], b[2]}) + " – " +
                        fmtPoint({b[3], b[4], b[5]}) + "); try a smaller spacing or check the CAD");
      }
    }
  });

  // Healing of loose CAD patches: merge coincident seam particles.
  std::vector<char> healComp(nComp, 0);
  bool anyHeal = false;
  for (int c = 0; c < nComp; ++c) anyHeal = anyHeal || (healComp[c] = comps[c].heal);
  if (anyHeal) {
    // Seam merging distance: merge_tolerance of the CAD entries (the largest), else Δ/2.
    double tol = 0.0;
    for (int c = 0; c < nComp; ++c)
      if (healComp[c])
        tol = std::max(tol, comps[c].mergeTolerance > 0.0 ? comps[c].mergeTolerance : 0.5 * h);
    const double overlap = 0.1 * h;
    const std::size_t removed = removeOverlappingCells(mesh, healComp, overlap, 2.0 * h);
    const std::size_t merged = mergeSeamParticles(mesh, healComp, tol);
    rep.mergedParticles = merged;
    std::ostringstream s;
    s << "removed " << removed << " cells where CAD patches overlap (within " << overlap
      << " m = 0.1 × spacing of another patch); merged " << merged
      << " seam particles into their nearest neighbour on another patch (within " << tol
      << " m = " << tol / h << " × spacing)";
    rep.healed.push_back(s.str());
  }

  ParticleModel model;
  for (const auto& c : comps) {
    Component comp;
    comp.name = c.name;
    comp.kind = c.kind;
    comp.thickness = c.thickness;
    if (c.material.empty())
      throw Error(c.file, c.line, "material", "component '" + c.name + "' has no material");
    auto it = scene.materials.find(c.material);
    if (it == scene.materials.end()) {
      std::string known;
      for (const auto& [name, m] : scene.materials) known += (known.empty() ? "" : ", ") + name;
      throw Error(c.file, c.line, "material",
                  "component '" + c.name + "' uses material '" + c.material +
                      "', which the scene does not define (known: " +
                      (known.empty() ? "none" : known) + ")");
    }
    int idx = -1;
    for (std::size_t m = 0; m < model.materials.size(); ++m)
      if (model.materials[m].name == c.material) idx = static_cast<int>(m);
    if (idx < 0) {
      model.materials.push_back(it->second);
      model.materials.back().name = c.material;
      idx = static_cast<int>(model.materials.size()) - 1;
    }
    comp.material = idx;
    model.components.push_back(comp);
  }

  std::vector<DirectionField> orient(nComp);
  for (int c = 0; c < nComp; ++c) orient[c] = comps[c].orientation;
  assembleModel(mesh, orient, healComp, h, model, rep);

  // Connectivity, reported (and warned about for healed CAD components left in pieces).
  rep.connectedPieces = countPieces(model);
  if (anyHeal) {
    rep.healed.push_back("the model has " + std::to_string(rep.connectedPieces) +
                         " connected piece(s) after healing");
    for (int c = 0; c < nComp; ++c)
      if (healComp[c]) {
        const int pieces = countComponentPieces(model, c);
        if (pieces > 1)
          rep.warnings.push_back("CAD component '" + comps[c].name + "' is in " +
                                 std::to_string(pieces) +
                                 " disconnected pieces after healing: its patches do not meet at "
                                 "shared seam particles");
      }
  }

  // Stiffener resolution rule of thumb (docs/solver.md).
  for (int c = 0; c < nComp; ++c) {
    if (!(comps[c].narrowWidth > 0.0)) continue;
    const double w = comps[c].narrowWidth;
    const int across = static_cast<int>(std::lround(w / compSpacing[c])) + 1;
    if (across < 5) {
      std::ostringstream s;
      s.precision(4);
      s << comps[c].kind << " '" << comps[c].name << "' has " << across
        << " particles across its narrowest dimension (" << w << " m at spacing " << compSpacing[c]
        << " m); at least 5 are needed for a converged answer: use a spacing of at most " << w / 4.0
        << " m (e.g. a component refinement)";
      rep.warnings.push_back(s.str());
    }
  }

  // The same rule for CAD/.geo components, whose web heights are unknown: each connected
  // piece's narrowest dimension is estimated as √(12 λ₂), λ₂ the middle eigenvalue of its
  // area's second-moment tensor (exact for a rectangle of width w: λ₂ = w²/12), and compared
  // with the piece's mean cell edge.
  for (int c = 0; c < nComp; ++c) {
    if (!comps[c].estimateWidth) continue;
    const ThinPiece thin = narrowestPiece(model, c);
    if (thin.cells == 0) continue;
    const int across = static_cast<int>(std::lround(thin.width / thin.edge)) + 1;
    if (across < 5) {
      std::ostringstream s;
      s.precision(4);
      s << "component '" << comps[c].name << "' (from a CAD or .geo file) has " << thin.thinPieces
        << " piece(s) with fewer than 5 particles across their narrowest dimension; the narrowest "
        << "(" << thin.cells << " cells, near " << fmtPoint(thin.centre) << ") is about "
        << thin.width << " m wide (estimated from its principal extents) with " << across
        << " particles across at a cell size of " << thin.edge
        << " m; at least 5 are needed for a converged answer: use a spacing of at most "
        << thin.width / 4.0 << " m there (e.g. a component or box refinement)";
      rep.warnings.push_back(s.str());
    }
  }

  // Named particle sets.
  const double setTol = 1e-3 * h;
  for (std::size_t i = 0; i < nSources; ++i)
    for (const auto& def : parts[i].sets) {
      std::vector<int> cs;
      for (int local : def.components) cs.push_back(compBase[i] + local);
      if (def.components.empty())
        for (std::size_t local = 0; local < parts[i].components.size(); ++local)
          cs.push_back(compBase[i] + static_cast<int>(local));
      std::vector<int> members;
      int best = -1;
      double bestD = std::numeric_limits<double>::infinity();
      for (std::size_t p = 0; p < model.numParticles(); ++p) {
        bool in = false;
        for (int c : cs) in = in || model.membership(p, c) >= 0;
        if (!in) continue;
        const double d = def.distance(model.position(p));
        if (def.nearestOnly) {
          if (d < bestD) bestD = d, best = static_cast<int>(p);
        } else if (d <= setTol) {
          members.push_back(static_cast<int>(p));
        }
      }
      if (def.nearestOnly && best >= 0) members.push_back(best);
      if (members.empty()) rep.warnings.push_back("particle set '" + def.name + "' is empty");
      model.particleSets[def.name] = std::move(members);
    }

  finishModel(scene, h, start, model, rep);
  return model;
}

}  // namespace shiprk
