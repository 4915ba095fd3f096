// The serial side of the distributed pieces (solver/src/parallel, docs/parallel.md): the chunk
// grids, the ownership by cost, the halo from the shape-function tables, and the chunked sum
// on the serial communicator against the solver's own OpenMP sum (kineticEnergy). The same
// pieces under mpirun at 1–4 ranks: tests/parallel (SHIPRK_MPI=ON, ctest -L mpi).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "analysis.hpp"
#include "parallel/chunked_sum.hpp"
#include "parallel/communicator.hpp"
#include "parallel/partition.hpp"
#include "solver/test_helpers.hpp"

namespace shiprk {
namespace {

using namespace parallel;

TEST(ChunkGrid, BoundsOfBothKinds) {
  const ChunkGrid f = ChunkGrid::fixedSize(10, 4);
  ASSERT_EQ(f.chunks(), 3u);
  EXPECT_EQ(f.begin(2), 8u);
  EXPECT_EQ(f.end(2), 10u);
  EXPECT_EQ(ChunkGrid::fixedSize(0, 4).chunks(), 0u);
  const ChunkGrid e = ChunkGrid::evenSplit(5, 8);  // more chunks than indices: some empty
  ASSERT_EQ(e.chunks(), 8u);
  EXPECT_EQ(e.extent(), 5u);
  std::size_t total = 0;
  for (std::size_t c = 0; c < e.chunks(); ++c) total += e.end(c) - e.begin(c);
  EXPECT_EQ(total, 5u);
  EXPECT_THROW(ChunkGrid::fixedSize(3, 0), std::invalid_argument);
}

TEST(IndexOwnership, OwnerAndCoverage) {
  const IndexOwnership own({{{0, 3}, {7, 9}}, {{3, 7}}, {}});
  EXPECT_EQ(own.extent(), 9u);
  EXPECT_EQ(own.owner(0), 0);
  EXPECT_EQ(own.owner(3), 1);
  EXPECT_EQ(own.owner(6), 1);
  EXPECT_EQ(own.owner(8), 0);
  EXPECT_THROW(own.owner(9), std::out_of_range);
  EXPECT_THROW(IndexOwnership({{{0, 3}}, {{4, 6}}}), std::invalid_argument);  // a gap
  EXPECT_THROW(IndexOwnership({{{0, 3}}, {{2, 6}}}), std::invalid_argument);  // an overlap
}

TEST(PartitionByCost, ContiguousAndBalanced) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.5, 3.0);
  std::vector<double> cost(1000);
  for (double& c : cost) c = u(rng);
  double total = 0.0, largest = 0.0;
  for (const double c : cost) total += c, largest = std::max(largest, c);
  for (int parts : {1, 2, 3, 4, 7, 16}) {
    const std::vector<std::size_t> s = partitionByCost(cost, parts);
    ASSERT_EQ(s.size(), static_cast<std::size_t>(parts) + 1);
    EXPECT_EQ(s.front(), 0u);
    EXPECT_EQ(s.back(), cost.size());
    for (int r = 0; r < parts; ++r) {
      EXPECT_LE(s[r], s[r + 1]);
      double load = 0.0;
      for (std::size_t i = s[r]; i < s[r + 1]; ++i) load += cost[i];
      EXPECT_LE(load, total / parts + largest + 1e-9) << parts << " parts, part " << r;
    }
  }
  // More parts than items: the last parts are empty, none is negative.
  const std::vector<std::size_t> s = partitionByCost({1.0, 1.0}, 4);
  EXPECT_EQ(s.back(), 2u);
  EXPECT_THROW(partitionByCost({1.0, -1.0}, 2), std::invalid_argument);
}

struct PlateTables {
  ParticleModel model = makePlateModel(23, 17, 1.1, 0.8, 0.01, elasticSteel(), 0.2, 9);
  StressPoints points = makeStressPoints(model);
  ShapeFunctionTable stress = stressPointShapeFunctions(model, points, 2.0);
  ShapeFunctionTable particle = particleShapeFunctions(model, 2.0);
};

// Every stencil entry of a rank's stress points and particles is owned or a ghost; ghosts are
// not owned; what r receives from q is what q sends to r; one rank has no ghosts.
TEST(Halo, GhostsCoverTheStencilsAndPeersAgree) {
  const PlateTables t;
  const std::size_t n = t.model.numParticles();
  for (int parts : {1, 2, 3, 4, 5}) {
    const Ownership own = partitionModel(t.model, t.points, t.stress, 3, parts);
    ASSERT_EQ(own.pointStart.back(), t.points.size());
    ASSERT_EQ(own.particleStart.back(), n);
    std::vector<Halo> halos;
    for (int r = 0; r < parts; ++r) halos.push_back(buildHalo(own, r, t.stress, t.particle));
    for (int r = 0; r < parts; ++r) {
      const Halo& h = halos[r];
      const std::set<int> ghosts(h.ghosts.begin(), h.ghosts.end());
      auto held = [&](int p) {
        return own.particleOwner(static_cast<std::size_t>(p)) == r || ghosts.count(p) > 0;
      };
      for (const int g : h.ghosts) EXPECT_NE(own.particleOwner(static_cast<std::size_t>(g)), r);
      for (std::size_t s = own.pointStart[r]; s < own.pointStart[r + 1]; ++s)
        for (int j = t.stress.offset[s]; j < t.stress.offset[s + 1]; ++j)
          EXPECT_TRUE(held(t.stress.particle[j]));
      for (std::size_t p = own.particleStart[r]; p < own.particleStart[r + 1]; ++p)
        for (int j = t.particle.offset[p]; j < t.particle.offset[p + 1]; ++j)
          EXPECT_TRUE(held(t.particle.particle[j]));
      std::size_t received = 0;
      for (std::size_t k = 0; k < h.peers.size(); ++k) {
        received += h.recvFrom[k].size();
        const Halo& q = halos[h.peers[k]];
        const auto it = std::find(q.peers.begin(), q.peers.end(), r);
        ASSERT_NE(it, q.peers.end());
        const std::size_t kq = static_cast<std::size_t>(it - q.peers.begin());
        EXPECT_EQ(h.recvFrom[k], q.sendTo[kq]);
        EXPECT_EQ(h.sendTo[k], q.recvFrom[kq]);
      }
      EXPECT_EQ(received, h.ghosts.size());
      if (parts == 1) {
        EXPECT_TRUE(h.ghosts.empty());
      }
    }
    if (parts == 4) {
      std::printf("4 ranks: stress points");
      for (int r = 0; r < 4; ++r) std::printf(" %zu", own.pointStart[r + 1] - own.pointStart[r]);
      std::printf(", particles");
      for (int r = 0; r < 4; ++r)
        std::printf(" %zu", own.particleStart[r + 1] - own.particleStart[r]);
      std::printf(", ghosts");
      for (int r = 0; r < 4; ++r) std::printf(" %zu", halos[r].ghosts.size());
      std::printf(" (of %zu particles)\n", n);
    }
  }
}

// The chunked sum on the serial communicator is kineticEnergy's sum to the bit (the same grid;
// another grid, printed, gives other bits on these values of twelve decades).
TEST(ChunkedSum, SerialCommunicatorGivesTheSolversKineticEnergyBits) {
  const PlateTables t;
  const LumpedMass mass = lumpedMass(t.model, t.points, t.stress);
  const std::size_t n = t.model.numParticles();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> va(3 * n), wa(3 * n), vb(3 * n), wb(3 * n);
  for (std::size_t i = 0; i < 3 * n; ++i) {
    const double scale = std::pow(10.0, 6.0 * u(rng));  // 12 decades: the order shows
    va[i] = scale * u(rng), vb[i] = scale * u(rng), wa[i] = u(rng), wb[i] = u(rng);
  }
  double rot = 0.0;
  const double ke = kineticEnergy(mass, va, wa, vb, wb, &rot);
  const Communicator serial;
  const ChunkGrid grid = ChunkGrid::evenSplit(n, kKineticEnergyChunks);
  const IndexOwnership own = IndexOwnership::contiguous({0, n});
  const ChunkedSum sum(serial, grid, own, 2);
  auto terms = [&](std::size_t i, double* out) {
    kineticEnergyTerms(mass, va, wa, vb, wb, i, out);
  };
  const std::vector<double> s = sum.sum(terms);
  EXPECT_EQ(s[0], ke);
  EXPECT_EQ(s[1], rot);
  std::vector<double> partial(2 * grid.chunks());
  chunkPartials(grid, 2, terms, partial.data());
  double viaPartials[2];
  addInChunkOrder(grid.chunks(), 2, partial.data(), viaPartials);
  EXPECT_EQ(viaPartials[0], ke);
  const ChunkedSum other(serial, ChunkGrid::fixedSize(n, 7), own, 2);
  std::printf("kinetic energy %.17g; over chunks of 7: %.17g\n", ke, other.sum(terms)[0]);
  EXPECT_EQ(sum.cutChunks(), 0u);
  EXPECT_FALSE(serial.distributed());
}

}  // namespace
}  // namespace shiprk
