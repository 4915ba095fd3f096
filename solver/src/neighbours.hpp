// Fixed-radius neighbour search over the particles with support-domain cutting (docs/solver.md):
// a query made for component c only returns particles that are members of c, which includes
// the junction-line particles c shares with other components.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "shiprk/model.hpp"

namespace shiprk {

/// CSR neighbour lists: query q has particles particle[offset[q] .. offset[q+1]), ascending.
struct NeighbourLists {
  std::vector<int> offset;    ///< size Q+1
  std::vector<int> particle;  ///< particle indices
  std::size_t numQueries() const { return offset.empty() ? 0 : offset.size() - 1; }
};

/// A kd-tree (CGAL) over a model's particle reference positions. Built once; queries are
/// const and run in parallel (OpenMP). The model must outlive the search.
class ParticleSearch {
 public:
  explicit ParticleSearch(const ParticleModel& model);
  ~ParticleSearch();
  ParticleSearch(const ParticleSearch&) = delete;
  ParticleSearch& operator=(const ParticleSearch&) = delete;

  /// For each query point q (coordinates qx[q], qy[q], qz[q] [m]) the particles strictly
  /// within radius[q] [m] (Euclidean distance in 3-D) that are members of component[q]
  /// (component[q] < 0: any component). Output order is deterministic (ascending particle
  /// index per query), independent of the thread count.
  NeighbourLists query(std::span<const double> qx, std::span<const double> qy,
                       std::span<const double> qz, std::span<const double> radius,
                       std::span<const int> component) const;

 private:
  struct Impl;
  const ParticleModel& model_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shiprk
