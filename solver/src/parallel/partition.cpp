// Ownership by cost-weighted contiguous ranges, and the halo from the shape-function tables.
#include "parallel/partition.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace shiprk::parallel {

std::vector<std::size_t> partitionByCost(const std::vector<double>& cost, int parts) {
  if (parts < 1) throw std::invalid_argument("partitionByCost: at least one part");
  const std::size_t n = cost.size();
  double total = 0.0;
  for (const double c : cost) {
    if (!(c >= 0.0)) throw std::invalid_argument("partitionByCost: a cost is negative or NaN");
    total += c;
  }
  std::vector<std::size_t> start(static_cast<std::size_t>(parts) + 1, n);
  start[0] = 0;
  double prefix = 0.0;
  std::size_t i = 0;
  for (int r = 1; r < parts; ++r) {
    const double target = total * static_cast<double>(r) / static_cast<double>(parts);
    while (i < n && prefix < target) prefix += cost[i++];
    start[static_cast<std::size_t>(r)] = i;
  }
  return start;
}

std::vector<double> stressPointCosts(const ParticleModel& model, const StressPoints& points,
                                     const ShapeFunctionTable& stressTable, int thicknessPoints) {
  std::vector<double> cost(points.size());
  for (std::size_t s = 0; s < points.size(); ++s) {
    const Material& mat = model.materials[model.components[points.component[s]].material];
    const double perPoint = mat.isElastic() ? kElasticPointCost : kPlasticPointCost;
    const double slots = stressTable.offset[s + 1] - stressTable.offset[s];
    cost[s] = thicknessPoints * perPoint + kSlotCost * slots;
  }
  return cost;
}

namespace {

int ownerIn(const std::vector<std::size_t>& start, std::size_t i) {
  const auto it = std::upper_bound(start.begin(), start.end(), i);
  if (it == start.begin() || i >= start.back())
    throw std::out_of_range("Ownership: index outside the model");
  return static_cast<int>(it - start.begin()) - 1;
}

}  // namespace

int Ownership::pointOwner(std::size_t s) const { return ownerIn(pointStart, s); }
int Ownership::particleOwner(std::size_t p) const { return ownerIn(particleStart, p); }

Ownership partitionModel(const ParticleModel& model, const StressPoints& points,
                         const ShapeFunctionTable& stressTable, int thicknessPoints, int parts) {
  Ownership own;
  own.pointStart =
      partitionByCost(stressPointCosts(model, points, stressTable, thicknessPoints), parts);
  // First cell of each particle (its first stress point); a particle in no cell takes the first
  // stress point whose stencil names it.
  const std::size_t n = model.numParticles(), ns = points.size();
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> first(n, kNone);
  for (std::size_t c = 0; c < model.numCells(); ++c)
    for (int k = model.cellOffset[c]; k < model.cellOffset[c + 1]; ++k) {
      std::size_t& f = first[static_cast<std::size_t>(model.cellNodes[k])];
      f = std::min(f, static_cast<std::size_t>(points.firstPoint(c)));
    }
  for (std::size_t s = 0; s < ns; ++s)
    for (int j = stressTable.offset[s]; j < stressTable.offset[s + 1]; ++j) {
      std::size_t& f = first[static_cast<std::size_t>(stressTable.particle[j])];
      if (f == kNone) f = s;
    }
  // Rank r owns as many particles as have their first cell in its range.
  std::vector<std::size_t> count(static_cast<std::size_t>(parts), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t f = first[i] == kNone ? (ns > 0 ? ns - 1 : 0) : first[i];
    ++count[static_cast<std::size_t>(ns > 0 ? ownerIn(own.pointStart, f) : 0)];
  }
  own.particleStart.assign(static_cast<std::size_t>(parts) + 1, 0);
  for (int r = 0; r < parts; ++r)
    own.particleStart[static_cast<std::size_t>(r) + 1] =
        own.particleStart[static_cast<std::size_t>(r)] + count[static_cast<std::size_t>(r)];
  return own;
}

std::vector<int> ghostParticles(const Ownership& own, int rank,
                                const ShapeFunctionTable& stressTable,
                                const ShapeFunctionTable& particleTable) {
  const std::size_t r = static_cast<std::size_t>(rank);
  const std::size_t p0 = own.particleStart[r], p1 = own.particleStart[r + 1];
  std::vector<int> g;
  auto add = [&](const ShapeFunctionTable& t, std::size_t a, std::size_t b) {
    for (int j = t.offset[a]; j < t.offset[b]; ++j) {
      const std::size_t p = static_cast<std::size_t>(t.particle[j]);
      if (p < p0 || p >= p1) g.push_back(t.particle[j]);
    }
  };
  add(stressTable, own.pointStart[r], own.pointStart[r + 1]);
  add(particleTable, p0, p1);
  std::sort(g.begin(), g.end());
  g.erase(std::unique(g.begin(), g.end()), g.end());
  return g;
}

Halo buildHalo(const Ownership& own, int rank, const ShapeFunctionTable& stressTable,
               const ShapeFunctionTable& particleTable) {
  Halo h;
  h.rank = rank;
  h.ghosts = ghostParticles(own, rank, stressTable, particleTable);
  const int nr = own.ranks();
  std::vector<std::vector<int>> from(static_cast<std::size_t>(nr)), to(from.size());
  for (const int g : h.ghosts)
    from[static_cast<std::size_t>(own.particleOwner(static_cast<std::size_t>(g)))].push_back(g);
  for (int q = 0; q < nr; ++q) {
    if (q == rank) continue;
    for (const int g : ghostParticles(own, q, stressTable, particleTable))
      if (own.particleOwner(static_cast<std::size_t>(g)) == rank)
        to[static_cast<std::size_t>(q)].push_back(g);
  }
  for (int q = 0; q < nr; ++q) {
    const std::size_t k = static_cast<std::size_t>(q);
    if (from[k].empty() && to[k].empty()) continue;
    h.peers.push_back(q);
    h.recvFrom.push_back(std::move(from[k]));
    h.sendTo.push_back(std::move(to[k]));
  }
  return h;
}

}  // namespace shiprk::parallel
