#include "mesh_assembly.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <unordered_map>

#include "shiprk/error.hpp"
#include "vec_math.hpp"

namespace shiprk::mesher {

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

std::uint64_t edgeKey(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

/// Uniform hash grid over points for neighbour queries within a fixed radius.
class PointGrid {
 public:
  PointGrid(double cell) : cell_(cell) {}
  std::uint64_t key(double x, double y, double z) const {
    auto q = [this](double v) {
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / cell_)) +
                                        (1 << 20)) &
             0x1FFFFF;
    };
    return (q(x) << 42) | (q(y) << 21) | q(z);
  }
  void insert(double x, double y, double z, int id) { cells_[key(x, y, z)].push_back(id); }
  /// Calls f(id) for every point in the 27 grid cells around (x, y, z).
  template <class F>
  void around(double x, double y, double z, F&& f) const {
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          auto it = cells_.find(key(x + i * cell_, y + j * cell_, z + k * cell_));
          if (it == cells_.end()) continue;
          for (int id : it->second) f(id);
        }
  }

 private:
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

std::string fmtPoint(const Vec3& p) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}

}  // namespace

std::size_t removeOverlappingCells(MeshData& mesh, const std::vector<char>& heal, double dist,
                                   double reach) {
  const std::size_t nCells = mesh.cellComponent.size();
  auto pos = [&](int p) { return Vec3{mesh.x[p], mesh.y[p], mesh.z[p]}; };
  std::vector<Vec3> centroid(nCells);
  PointGrid grid(reach);
  for (std::size_t m = 0; m < nCells; ++m) {
    if (!heal[mesh.cellComponent[m]]) continue;
    Vec3 c{0, 0, 0};
    const int b = mesh.cellOffset[m], e = mesh.cellOffset[m + 1];
    for (int q = b; q < e; ++q) c = add(c, pos(mesh.cellNodes[q]));
    centroid[m] = scale(c, 1.0 / (e - b));
    grid.insert(centroid[m][0], centroid[m][1], centroid[m][2], static_cast<int>(m));
  }
  // Distance from x to triangle abc if its projection falls inside, else infinity.
  auto overTriangle = [](const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 ab = sub(b, a), ac = sub(c, a), n = cross(ab, ac);
    const double nn = dot(n, n);
    if (!(nn > 0.0)) return std::numeric_limits<double>::infinity();
    const Vec3 ax = sub(x, a);
    const double u = dot(cross(ax, ac), n) / nn, v = dot(cross(ab, ax), n) / nn;
    if (u < 0.0 || v < 0.0 || u + v > 1.0) return std::numeric_limits<double>::infinity();
    return std::abs(dot(ax, n)) / std::sqrt(nn);
  };
  std::vector<char> drop(nCells, 0);
  std::size_t dropped = 0;
  for (std::size_t m = 0; m < nCells; ++m) {
    if (!heal[mesh.cellComponent[m]]) continue;
    bool covered = false;
    grid.around(centroid[m][0], centroid[m][1], centroid[m][2], [&](int o) {
      // The patch with the lower gmsh tag keeps the overlap.
      if (covered || drop[o] || mesh.cellSurface[o] >= mesh.cellSurface[m]) return;
      const int b = mesh.cellOffset[o], e = mesh.cellOffset[o + 1];
      for (int q = b + 1; q + 1 < e; ++q) {
        const double d = overTriangle(centroid[m], pos(mesh.cellNodes[b]), pos(mesh.cellNodes[q]),
                                      pos(mesh.cellNodes[q + 1]));
        if (d < dist) covered = true;
      }
    });
    if (covered) {
      drop[m] = 1;
      ++dropped;
    }
  }
  if (dropped == 0) return 0;
  MeshData out;
  out.componentCount = mesh.componentCount;
  out.x = mesh.x;
  out.y = mesh.y;
  out.z = mesh.z;
  for (std::size_t m = 0; m < nCells; ++m) {
    if (drop[m]) continue;
    for (int q = mesh.cellOffset[m]; q < mesh.cellOffset[m + 1]; ++q)
      out.cellNodes.push_back(mesh.cellNodes[q]);
    out.cellOffset.push_back(static_cast<int>(out.cellNodes.size()));
    out.cellComponent.push_back(mesh.cellComponent[m]);
    out.cellSurface.push_back(mesh.cellSurface[m]);
  }
  mesh = std::move(out);  // unused particles are dropped by mergeSeamParticles
  return dropped;
}

std::size_t mergeSeamParticles(MeshData& mesh, const std::vector<char>& heal, double tol) {
  const std::size_t nCells = mesh.cellComponent.size();
  const std::size_t n = mesh.x.size();
  std::unordered_map<std::uint64_t, int> edgeUse;
  for (std::size_t m = 0; m < nCells; ++m) {
    if (!heal[mesh.cellComponent[m]]) continue;
    const int b = mesh.cellOffset[m], e = mesh.cellOffset[m + 1];
    for (int q = b; q < e; ++q)
      ++edgeUse[edgeKey(mesh.cellNodes[q], mesh.cellNodes[q + 1 < e ? q + 1 : b])];
  }
  std::vector<char> onSeam(n, 0);
  for (const auto& [key, count] : edgeUse)
    if (count == 1) {
      onSeam[key >> 32] = 1;
      onSeam[key & 0xFFFFFFFFu] = 1;
    }
  // Particles of one cell are never merged: that would collapse the cell.
  std::unordered_map<std::uint64_t, char> sameCell;
  for (std::size_t m = 0; m < nCells; ++m) {
    const int b = mesh.cellOffset[m], e = mesh.cellOffset[m + 1];
    for (int q = b; q < e; ++q)
      for (int r = q + 1; r < e; ++r)
        if (onSeam[mesh.cellNodes[q]] || onSeam[mesh.cellNodes[r]])
          sameCell[edgeKey(mesh.cellNodes[q], mesh.cellNodes[r])] = 1;
  }
  // Each seam particle joins its nearest particle of another patch within tol: an exact
  // partner on a shared seam, or the nearest node where a seam meets another patch away from
  // its edge (a T-seam, or the cut left by overlap removal).
  std::vector<int> nodeSurface(n, -1);
  std::vector<char> healNode(n, 0);
  for (std::size_t m = 0; m < nCells; ++m) {
    if (!heal[mesh.cellComponent[m]]) continue;
    for (int q = mesh.cellOffset[m]; q < mesh.cellOffset[m + 1]; ++q) {
      nodeSurface[mesh.cellNodes[q]] = mesh.cellSurface[m];
      healNode[mesh.cellNodes[q]] = 1;
    }
  }
  PointGrid grid(tol);
  for (std::size_t i = 0; i < n; ++i)
    if (healNode[i]) grid.insert(mesh.x[i], mesh.y[i], mesh.z[i], static_cast<int>(i));
  UnionFind uf(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!onSeam[i]) continue;
    int best = -1;
    double bestD2 = tol * tol;
    grid.around(mesh.x[i], mesh.y[i], mesh.z[i], [&](int j) {
      if (j == static_cast<int>(i) || nodeSurface[j] == nodeSurface[i]) return;
      const double dx = mesh.x[j] - mesh.x[i], dy = mesh.y[j] - mesh.y[i],
                   dz = mesh.z[j] - mesh.z[i];
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 > bestD2) return;
      if (sameCell.count(edgeKey(static_cast<int>(i), j))) return;
      bestD2 = d2;
      best = j;
    });
    if (best >= 0) uf.unite(static_cast<int>(i), best);
  }
  // Renumber: representatives keep their position; collapsed cells are dropped.
  std::vector<int> newIndex(n, -1);
  MeshData out;
  out.componentCount = mesh.componentCount;
  for (std::size_t m = 0; m < nCells; ++m) {
    const int b = mesh.cellOffset[m], e = mesh.cellOffset[m + 1];
    int nodes[4], cnt = 0;
    for (int q = b; q < e; ++q) {
      const int r = uf.find(mesh.cellNodes[q]);
      bool dup = false;
      for (int t = 0; t < cnt; ++t) dup = dup || nodes[t] == r;
      if (!dup) nodes[cnt++] = r;
    }
    if (cnt < 3) continue;
    for (int t = 0; t < cnt; ++t) {
      int& ni = newIndex[nodes[t]];
      if (ni < 0) {
        ni = static_cast<int>(out.x.size());
        out.x.push_back(mesh.x[nodes[t]]);
        out.y.push_back(mesh.y[nodes[t]]);
        out.z.push_back(mesh.z[nodes[t]]);
      }
      out.cellNodes.push_back(ni);
    }
    out.cellOffset.push_back(static_cast<int>(out.cellNodes.size()));
    out.cellComponent.push_back(mesh.cellComponent[m]);
    out.cellSurface.push_back(mesh.cellSurface[m]);
  }
  const std::size_t merged = n - out.x.size();
  mesh = std::move(out);
  return merged;
}

void assembleModel(const MeshData& mesh, const std::vector<DirectionField>& orient,
                   const std::vector<char>& heal, double spacing, ParticleModel& model,
                   MeshReport& report) {
  const std::size_t n = mesh.x.size();
  const std::size_t nCells = mesh.cellComponent.size();
  const int nComp = mesh.componentCount;
  model.x = mesh.x;
  model.y = mesh.y;
  model.z = mesh.z;
  model.cellOffset = mesh.cellOffset;
  model.cellNodes = mesh.cellNodes;
  model.cellComponent = mesh.cellComponent;
  auto compName = [&](int c) { return model.components[c].name; };

  // Edges per component: at most two cells, else the component is non-manifold.
  struct EdgeCells {
    int cell[2] = {-1, -1};
    bool forward[2] = {false, false};
    int count = 0;
  };
  std::vector<std::unordered_map<std::uint64_t, EdgeCells>> edges(nComp);
  std::vector<std::size_t> nonManifold(nComp, 0);
  for (std::size_t m = 0; m < nCells; ++m) {
    const int c = model.cellComponent[m];
    const int b = model.cellOffset[m], e = model.cellOffset[m + 1];
    for (int q = b; q < e; ++q) {
      const int a = model.cellNodes[q], d = model.cellNodes[q + 1 < e ? q + 1 : b];
      EdgeCells& ec = edges[c][edgeKey(a, d)];
      if (ec.count >= 2 && heal[c]) {
        // Healed CAD patches may T-join another patch's interior: tolerated, reported.
        if (ec.count == 2) ++nonManifold[c];
        ec.count = 3;
        continue;
      }
      if (ec.count == 2) {
        const Vec3 mid = scale(add(model.position(a), model.position(d)), 0.5);
        throw Error("mesher: component '" + compName(c) + "' is non-manifold: the edge at " +
                    fmtPoint(mid) + " belongs to more than two of its cells (gmsh surface " +
                    std::to_string(mesh.cellSurface[m]) + ")");
      }
      ec.cell[ec.count] = static_cast<int>(m);
      ec.forward[ec.count] = a < d;
      ++ec.count;
    }
  }

  for (int c = 0; c < nComp; ++c)
    if (nonManifold[c] > 0)
      report.warnings.push_back(
          "component '" + compName(c) + "' has " + std::to_string(nonManifold[c]) +
          " non-manifold edges (more than two cells) where healed CAD patches "
          "join another patch away from its edge");

  // Consistent orientation per connected patch, by breadth-first search across edges.
  std::vector<char> flip(nCells, 0), seen(nCells, 0);
  std::vector<int> patch(nCells, -1);
  int nPatches = 0;
  bool warnedMoebius = false;
  std::vector<int> queue;
  for (std::size_t s = 0; s < nCells; ++s) {
    if (seen[s]) continue;
    const int c = model.cellComponent[s];
    queue.assign(1, static_cast<int>(s));
    seen[s] = 1;
    patch[s] = nPatches;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int m = queue[head];
      const int b = model.cellOffset[m], e = model.cellOffset[m + 1];
      for (int q = b; q < e; ++q) {
        const int a = model.cellNodes[q], d = model.cellNodes[q + 1 < e ? q + 1 : b];
        const EdgeCells& ec = edges[c].at(edgeKey(a, d));
        if (ec.count != 2) continue;
        const int slot = ec.cell[0] == m ? 0 : 1;
        const int other = ec.cell[1 - slot];
        // Consistently oriented neighbours traverse a shared edge in opposite directions.
        const char want = flip[m] ^ (ec.forward[0] == ec.forward[1] ? 1 : 0);
        if (!seen[other]) {
          seen[other] = 1;
          flip[other] = want;
          patch[other] = nPatches;
          queue.push_back(other);
        } else if (flip[other] != want && !warnedMoebius) {
          warnedMoebius = true;
          report.warnings.push_back("component '" + compName(c) +
                                    "' is not orientable (a Möbius-like fold); its fibers are "
                                    "only locally consistent");
        }
      }
    }
    ++nPatches;
  }
  auto reverseCell = [&](std::size_t m) {
    std::reverse(model.cellNodes.begin() + model.cellOffset[m] + 1,
                 model.cellNodes.begin() + model.cellOffset[m + 1]);
  };
  for (std::size_t m = 0; m < nCells; ++m)
    if (flip[m]) reverseCell(m);

  // Turn each patch to agree with its component's direction field (or point outward).
  std::vector<Vec3> centroid(nCells), normal(nCells);
  std::vector<double> cellArea(nCells);
  std::vector<Vec3> compCentroid(nComp, Vec3{0, 0, 0});
  std::vector<double> compArea(nComp, 0.0);
  const double minArea = 1e-10 * spacing * spacing;
  for (std::size_t m = 0; m < nCells; ++m) {
    model.cellGeometry(m, centroid[m], cellArea[m], normal[m]);
    const int c = model.cellComponent[m];
    if (!(cellArea[m] > minArea))
      throw Error("mesher: component '" + compName(c) + "' has a zero-area cell at " +
                  fmtPoint(centroid[m]) + " (gmsh surface " + std::to_string(mesh.cellSurface[m]) +
                  "); check the geometry for degenerate faces");
    compCentroid[c] = add(compCentroid[c], scale(centroid[m], cellArea[m]));
    compArea[c] += cellArea[m];
  }
  for (int c = 0; c < nComp; ++c)
    if (compArea[c] > 0.0) compCentroid[c] = scale(compCentroid[c], 1.0 / compArea[c]);
  std::vector<double> score(nPatches, 0.0), scoreZ(nPatches, 0.0);
  for (std::size_t m = 0; m < nCells; ++m) {
    const int c = model.cellComponent[m];
    const Vec3 hint = orient[c] ? orient[c](centroid[m]) : sub(centroid[m], compCentroid[c]);
    score[patch[m]] += cellArea[m] * dot(normal[m], hint);
    scoreZ[patch[m]] += cellArea[m] * (normal[m][2] + 1e-3 * normal[m][0] + 1e-6 * normal[m][1]);
  }
  for (std::size_t m = 0; m < nCells; ++m) {
    const int p = patch[m];
    // A flat patch without a hint has no outward side: fall back to +z (then +x, +y).
    const double s = std::abs(score[p]) > 1e-9 * spacing * spacing ? score[p] : scoreZ[p];
    if (s < 0.0) {
      reverseCell(m);
      normal[m] = scale(normal[m], -1.0);
    }
  }

  // Memberships: one per (particle, component) pair, CSR sorted by particle.
  std::vector<std::uint64_t> pairs;
  pairs.reserve(model.cellNodes.size());
  for (std::size_t m = 0; m < nCells; ++m)
    for (int q = model.cellOffset[m]; q < model.cellOffset[m + 1]; ++q)
      pairs.push_back(static_cast<std::uint64_t>(model.cellNodes[q]) * nComp +
                      model.cellComponent[m]);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  model.memberOffset.assign(n + 1, 0);
  model.memberComponent.resize(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    ++model.memberOffset[pairs[k] / nComp + 1];
    model.memberComponent[k] = static_cast<int>(pairs[k] % nComp);
  }
  for (std::size_t i = 0; i < n; ++i) model.memberOffset[i + 1] += model.memberOffset[i];

  model.area.assign(n, 0.0);
  model.fiber.assign(3 * pairs.size(), 0.0);
  for (std::size_t m = 0; m < nCells; ++m) {
    const int b = model.cellOffset[m], e = model.cellOffset[m + 1];
    const int c = model.cellComponent[m];
    for (int q = b; q < e; ++q) {
      const int p = model.cellNodes[q];
      model.area[p] += cellArea[m] / (e - b);
      const int k = model.membership(p, c);
      for (int d = 0; d < 3; ++d) model.fiber[3 * k + d] += cellArea[m] * normal[m][d];
    }
  }
  model.memberThickness.resize(pairs.size());
  for (std::size_t i = 0; i < n; ++i)
    for (int k = model.memberOffset[i]; k < model.memberOffset[i + 1]; ++k) {
      const int c = model.memberComponent[k];
      model.memberThickness[k] = model.components[c].thickness;
      Vec3 f{model.fiber[3 * k], model.fiber[3 * k + 1], model.fiber[3 * k + 2]};
      const double len = norm(f);
      if (!(len > 0.0))
        throw Error("mesher: the cells of component '" + compName(c) + "' around the particle at " +
                    fmtPoint(model.position(i)) +
                    " have normals that cancel (a fold back onto itself); no fiber can be defined");
      for (int d = 0; d < 3; ++d) model.fiber[3 * k + d] = f[d] / len;
    }

  // Particles and cells along a space-filling curve: neighbourhoods stay in cache.
  spaceFillingOrder(model);

  // Distinct particles that nearly coincide mean surfaces that should have been joined.
  const double close = 1e-3 * spacing;
  PointGrid grid(close);
  for (std::size_t i = 0; i < n; ++i)
    grid.insert(model.x[i], model.y[i], model.z[i], static_cast<int>(i));
  for (std::size_t i = 0; i < n; ++i)
    grid.around(model.x[i], model.y[i], model.z[i], [&](int j) {
      if (j <= static_cast<int>(i)) return;
      const Vec3 d = sub(model.position(j), model.position(i));
      if (norm(d) > close) return;
      const std::string ci = compName(model.memberComponent[model.memberOffset[i]]);
      const std::string cj = compName(model.memberComponent[model.memberOffset[j]]);
      throw Error("mesher: particles " + std::to_string(i) + " (component '" + ci + "') and " +
                  std::to_string(j) + " (component '" + cj + "') nearly coincide at " +
                  fmtPoint(model.position(i)) +
                  " but are not joined: surfaces that touch there do not share a junction");
    });
}

namespace {

/// Skilling's transform (AIP Conf. Proc. 707, 381, 2004): axes → transposed Hilbert index.
std::uint64_t hilbertKey(std::uint32_t X[3], int bits) {
  const std::uint32_t M = 1u << (bits - 1);
  for (std::uint32_t Q = M; Q > 1; Q >>= 1) {
    const std::uint32_t P = Q - 1;
    for (int i = 0; i < 3; ++i)
      if (X[i] & Q) {
        X[0] ^= P;
      } else {
        const std::uint32_t t = (X[0] ^ X[i]) & P;
        X[0] ^= t;
        X[i] ^= t;
      }
  }
  for (int i = 1; i < 3; ++i) X[i] ^= X[i - 1];
  std::uint32_t t = 0;
  for (std::uint32_t Q = M; Q > 1; Q >>= 1)
    if (X[2] & Q) t ^= Q - 1;
  for (int i = 0; i < 3; ++i) X[i] ^= t;
  std::uint64_t key = 0;
  for (int b = bits - 1; b >= 0; --b)
    for (int i = 0; i < 3; ++i) key = (key << 1) | ((X[i] >> b) & 1u);
  return key;
}

}  // namespace

namespace {

struct Cube {
  double lo[3] = {0, 0, 0};
  double side = 0.0;
};

Cube boundingCube(const std::vector<double>& x, const std::vector<double>& y,
                  const std::vector<double>& z) {
  Cube c;
  if (x.empty()) return c;
  const std::vector<double>* v[3] = {&x, &y, &z};
  for (int d = 0; d < 3; ++d) {
    const auto [mn, mx] = std::minmax_element(v[d]->begin(), v[d]->end());
    c.lo[d] = *mn;
    c.side = std::max(c.side, *mx - *mn);
  }
  return c;
}

/// Points sorted by their Hilbert key in the cube (ties by index).
std::vector<int> hilbertOrderIn(const Cube& cube, const std::vector<double>& x,
                                const std::vector<double>& y, const std::vector<double>& z) {
  const std::size_t n = x.size();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  constexpr int kBits = 21;
  const double cells = static_cast<double>((1u << kBits) - 1);
  const double scaleQ = cube.side > 0.0 ? cells / cube.side : 0.0;
  const std::vector<double>* v[3] = {&x, &y, &z};
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t X[3];
    for (int d = 0; d < 3; ++d)
      X[d] = static_cast<std::uint32_t>(
          std::clamp(std::floor(((*v[d])[i] - cube.lo[d]) * scaleQ), 0.0, cells));
    key[i] = hilbertKey(X, kBits);
  }
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return key[a] < key[b] || (key[a] == key[b] && a < b); });
  return order;
}

}  // namespace

std::vector<int> hilbertOrder(const std::vector<double>& x, const std::vector<double>& y,
                              const std::vector<double>& z) {
  return hilbertOrderIn(boundingCube(x, y, z), x, y, z);
}

void permuteModel(ParticleModel& model, const std::vector<int>& particleOrder,
                  const std::vector<int>& cellOrder) {
  const std::size_t n = model.numParticles(), nc = model.numCells();
  auto inverse = [](const std::vector<int>& order, std::size_t size, const char* what) {
    if (order.size() != size)
      throw Error(std::string("mesher: the ") + what + " order has " +
                  std::to_string(order.size()) + " entries, expected " + std::to_string(size));
    std::vector<int> inv(size, -1);
    for (std::size_t k = 0; k < size; ++k) {
      const int o = order[k];
      if (o < 0 || static_cast<std::size_t>(o) >= size || inv[o] >= 0)
        throw Error(std::string("mesher: the ") + what + " order is not a permutation (entry " +
                    std::to_string(k) + " = " + std::to_string(o) + ")");
      inv[o] = static_cast<int>(k);
    }
    return inv;
  };
  const std::vector<int> newOf = inverse(particleOrder, n, "particle");
  (void)inverse(cellOrder, nc, "cell");

  ParticleModel old;
  old.x.swap(model.x);
  old.y.swap(model.y);
  old.z.swap(model.z);
  old.area.swap(model.area);
  old.memberOffset.swap(model.memberOffset);
  old.memberComponent.swap(model.memberComponent);
  old.fiber.swap(model.fiber);
  old.memberThickness.swap(model.memberThickness);
  old.cellOffset.swap(model.cellOffset);
  old.cellNodes.swap(model.cellNodes);
  old.cellComponent.swap(model.cellComponent);

  model.x.resize(n);
  model.y.resize(n);
  model.z.resize(n);
  model.area.resize(old.area.size());
  model.memberOffset.assign(1, 0);
  model.memberOffset.reserve(n + 1);
  model.memberComponent.reserve(old.memberComponent.size());
  model.fiber.reserve(old.fiber.size());
  model.memberThickness.reserve(old.memberThickness.size());
  for (std::size_t i = 0; i < n; ++i) {
    const int o = particleOrder[i];
    model.x[i] = old.x[o];
    model.y[i] = old.y[o];
    model.z[i] = old.z[o];
    if (!old.area.empty()) model.area[i] = old.area[o];
    for (int k = old.memberOffset[o]; k < old.memberOffset[o + 1]; ++k) {
      model.memberComponent.push_back(old.memberComponent[k]);
      model.fiber.insert(model.fiber.end(), old.fiber.begin() + 3 * k,
                         old.fiber.begin() + 3 * k + 3);
      if (!old.memberThickness.empty()) model.memberThickness.push_back(old.memberThickness[k]);
    }
    model.memberOffset.push_back(static_cast<int>(model.memberComponent.size()));
  }
  model.cellOffset.assign(1, 0);
  model.cellOffset.reserve(nc + 1);
  model.cellNodes.reserve(old.cellNodes.size());
  model.cellComponent.resize(nc);
  for (std::size_t m = 0; m < nc; ++m) {
    const int o = cellOrder[m];
    for (int q = old.cellOffset[o]; q < old.cellOffset[o + 1]; ++q)
      model.cellNodes.push_back(newOf[old.cellNodes[q]]);
    model.cellOffset.push_back(static_cast<int>(model.cellNodes.size()));
    model.cellComponent[m] = old.cellComponent[o];
  }
  for (auto& [name, members] : model.particleSets) {
    for (int& p : members) p = newOf[p];
    std::sort(members.begin(), members.end());
  }
}

void spaceFillingOrder(ParticleModel& model) {
  // Cells on the same curve as the particles (the particles' cube): a cell lands beside its
  // nodes and neighbours, and a sweep over the cells sweeps the particle arrays once.
  const Cube cube = boundingCube(model.x, model.y, model.z);
  const std::vector<int> particles = hilbertOrderIn(cube, model.x, model.y, model.z);
  const std::size_t nc = model.numCells();
  std::vector<double> cx(nc), cy(nc), cz(nc);
  for (std::size_t m = 0; m < nc; ++m) {
    double s[3] = {0, 0, 0};
    const int b = model.cellOffset[m], e = model.cellOffset[m + 1];
    for (int q = b; q < e; ++q) {
      const int p = model.cellNodes[q];
      s[0] += model.x[p];
      s[1] += model.y[p];
      s[2] += model.z[p];
    }
    cx[m] = s[0] / (e - b);
    cy[m] = s[1] / (e - b);
    cz[m] = s[2] / (e - b);
  }
  permuteModel(model, particles, hilbertOrderIn(cube, cx, cy, cz));
}

int countPieces(const ParticleModel& model) {
  UnionFind uf(model.numParticles());
  for (std::size_t m = 0; m < model.numCells(); ++m)
    for (int q = model.cellOffset[m] + 1; q < model.cellOffset[m + 1]; ++q)
      uf.unite(model.cellNodes[model.cellOffset[m]], model.cellNodes[q]);
  int pieces = 0;
  for (std::size_t i = 0; i < model.numParticles(); ++i)
    pieces += uf.find(static_cast<int>(i)) == static_cast<int>(i);
  return pieces;
}

int countComponentPieces(const ParticleModel& model, int component) {
  UnionFind uf(model.numParticles());
  for (std::size_t m = 0; m < model.numCells(); ++m) {
    if (model.cellComponent[m] != component) continue;
    for (int q = model.cellOffset[m] + 1; q < model.cellOffset[m + 1]; ++q)
      uf.unite(model.cellNodes[model.cellOffset[m]], model.cellNodes[q]);
  }
  int pieces = 0;
  for (std::size_t i = 0; i < model.numParticles(); ++i)
    if (model.membership(i, component) >= 0)
      pieces += uf.find(static_cast<int>(i)) == static_cast<int>(i);
  return pieces;
}

void finishModel(const Scene& scene, double h, std::chrono::steady_clock::time_point start,
                 ParticleModel& model, MeshReport& rep) {
  model.sceneText = scene.text;
  model.sceneHash = scene.hash;
  model.nominalSpacing = h;
  model.validate();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace shiprk::mesher
