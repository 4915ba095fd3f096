// The distributed pieces under mpirun (ctest -L mpi, 1–4 ranks; SHIPRK_MPI=ON): the
// communicator, the chunked sums against the serial sums to the bit (contiguous ownership by
// cost and a deliberately bad random one), the solver's kinetic energy summed across ranks, and
// the ghost exchange of a partitioned plate. Every rank builds the same data from fixed seeds,
// so each can check the global answer itself.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "analysis.hpp"
#include "parallel/chunked_sum.hpp"
#include "parallel/communicator.hpp"
#include "parallel/partition.hpp"
#include "solver/test_helpers.hpp"

namespace shiprk {
namespace {

using namespace parallel;

TEST(Mpi, CommunicatorIsTheWorld) {
  const Communicator c = Communicator::world();
  EXPECT_TRUE(haveMpi());
  ASSERT_GE(c.size(), 1);
  EXPECT_LT(c.rank(), c.size());
  // allGather: rank r sends r + 1 values r·10 + k, concatenated in rank order.
  std::vector<double> mine;
  for (int k = 0; k <= c.rank(); ++k) mine.push_back(c.rank() * 10.0 + k);
  const std::vector<double> all = c.allGather(mine);
  std::size_t at = 0;
  for (int r = 0; r < c.size(); ++r)
    for (int k = 0; k <= r; ++k) EXPECT_EQ(all[at++], r * 10.0 + k);
  EXPECT_EQ(at, all.size());
  EXPECT_EQ(c.max(static_cast<double>(c.rank())), c.size() - 1.0);
  EXPECT_EQ(c.min(static_cast<double>(c.rank())), 0.0);
  EXPECT_EQ(c.sum(c.rank() + 1), static_cast<std::int64_t>(c.size()) * (c.size() + 1) / 2);
  // A ring exchange.
  const int next = (c.rank() + 1) % c.size(), prev = (c.rank() + c.size() - 1) % c.size();
  std::vector<std::vector<double>> recv(1, std::vector<double>(3));
  c.exchange({next}, {{1.0 * c.rank(), 2.0, 3.0}}, {prev}, recv, 11);
  EXPECT_EQ(recv[0][0], 1.0 * prev);
}

/// Values of twelve decades: any other order of the additions changes the bits.
std::vector<double> wideValues(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(n);
  for (double& x : v) x = std::pow(10.0, 6.0 * u(rng)) * u(rng);
  return v;
}

/// A random ownership of [0, n) over `ranks`: intervals of random lengths dealt to random
/// ranks (a rank may get none, or many, not adjacent).
IndexOwnership randomOwnership(std::size_t n, int ranks, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> len(1, 700);
  std::uniform_int_distribution<int> who(0, ranks - 1);
  std::vector<std::vector<Interval>> per(static_cast<std::size_t>(ranks));
  for (std::size_t at = 0; at < n;) {
    const std::size_t e = std::min(n, at + len(rng));
    per[static_cast<std::size_t>(who(rng))].push_back({at, e});
    at = e;
  }
  return IndexOwnership(std::move(per));
}

double serialSum(const ChunkGrid& grid, const std::vector<double>& v) {
  std::vector<double> partial(grid.chunks());
  chunkPartials(
      grid, 1, [&](std::size_t i, double* out) { out[0] = v[i]; }, partial.data());
  double s = 0.0;
  addInChunkOrder(grid.chunks(), 1, partial.data(), &s);
  return s;
}

TEST(Mpi, ChunkedSumsAreTheSerialBitsForAnyOwnership) {
  const Communicator c = Communicator::world();
  const std::size_t n = 20011;
  const std::vector<double> v = wideValues(n, 5);
  std::vector<double> cost(n);
  for (std::size_t i = 0; i < n; ++i) cost[i] = 1.0 + (i % 17);
  const IndexOwnership byCost = IndexOwnership::contiguous(partitionByCost(cost, c.size()));
  const IndexOwnership bad = randomOwnership(n, c.size(), 17);
  for (const ChunkGrid& grid :
       {ChunkGrid::fixedSize(n, kLanczosChunk), ChunkGrid::evenSplit(n, kKineticEnergyChunks),
        ChunkGrid::fixedSize(n, 7), ChunkGrid::evenSplit(n, 3)}) {
    const double serial = serialSum(grid, v);
    for (const IndexOwnership* own : {&byCost, &bad}) {
      const ChunkedSum sum(c, grid, *own, 1);
      const double s = sum.sum([&](std::size_t i, double* out) {
        EXPECT_EQ(own->owner(i), c.rank());  // only own indices are asked for
        out[0] = v[i];
      })[0];
      EXPECT_EQ(s, serial) << grid.chunks() << " chunks, " << sum.cutChunks() << " cut";
      EXPECT_EQ(c.max(s), c.min(s));  // every rank has the same bits
    }
  }
  // The plain left-to-right sum is other bits: the order matters on these values.
  double plain = 0.0;
  for (const double x : v) plain += x;
  if (c.rank() == 0)
    std::printf("%d ranks: chunked %.17g, left to right %.17g\n", c.size(),
                serialSum(ChunkGrid::fixedSize(n, kLanczosChunk), v), plain);
}

TEST(Mpi, KineticEnergyAcrossRanksIsTheSolversBits) {
  const Communicator c = Communicator::world();
  const ParticleModel model = makePlateModel(31, 19, 1.5, 0.9, 0.01, elasticSteel(), 0.2, 4);
  const StressPoints points = makeStressPoints(model);
  const ShapeFunctionTable table = stressPointShapeFunctions(model, points, 2.0);
  const LumpedMass mass = lumpedMass(model, points, table);
  const std::size_t n = model.numParticles();
  const std::vector<double> va = wideValues(3 * n, 1), vb = wideValues(3 * n, 2),
                            wa = wideValues(3 * n, 3), wb = wideValues(3 * n, 4);
  double rot = 0.0;
  const double ke = kineticEnergy(mass, va, wa, vb, wb, &rot);
  const Ownership own = partitionModel(model, points, table, 3, c.size());
  const ChunkedSum sum(c, ChunkGrid::evenSplit(n, kKineticEnergyChunks),
                       IndexOwnership::contiguous(own.particleStart), 2);
  const std::vector<double> s = sum.sum(
      [&](std::size_t i, double* out) { kineticEnergyTerms(mass, va, wa, vb, wb, i, out); });
  EXPECT_EQ(s[0], ke);
  EXPECT_EQ(s[1], rot);
}

// Positions of the owned particles out to the ghosts (the per-step exchange's first half):
// every ghost gets its owner's value, for the partition of a plate at this rank count.
TEST(Mpi, GhostExchangeOfAPartitionedPlate) {
  const Communicator c = Communicator::world();
  const ParticleModel model = makePlateModel(25, 21, 1.2, 1.0, 0.01, elasticSteel(), 0.2, 8);
  const StressPoints points = makeStressPoints(model);
  const ShapeFunctionTable stress = stressPointShapeFunctions(model, points, 2.0);
  const ShapeFunctionTable particle = particleShapeFunctions(model, 2.0);
  const Ownership own = partitionModel(model, points, stress, 3, c.size());
  const Halo h = buildHalo(own, c.rank(), stress, particle);
  auto value = [](int p, int d) { return 1.5 * p + 0.25 * d; };
  std::vector<std::vector<double>> send(h.peers.size()), recv(h.peers.size());
  for (std::size_t k = 0; k < h.peers.size(); ++k) {
    for (const int p : h.sendTo[k]) {
      EXPECT_EQ(own.particleOwner(static_cast<std::size_t>(p)), c.rank());
      for (int d = 0; d < 3; ++d) send[k].push_back(value(p, d));
    }
    recv[k].resize(3 * h.recvFrom[k].size());
  }
  c.exchange(h.peers, send, recv, 21);
  std::size_t got = 0;
  for (std::size_t k = 0; k < h.peers.size(); ++k)
    for (std::size_t j = 0; j < h.recvFrom[k].size(); ++j, ++got)
      for (int d = 0; d < 3; ++d) EXPECT_EQ(recv[k][3 * j + d], value(h.recvFrom[k][j], d));
  EXPECT_EQ(got, h.ghosts.size());
  const std::int64_t owned =
      static_cast<std::int64_t>(own.particleStart[c.rank() + 1] - own.particleStart[c.rank()]);
  EXPECT_EQ(c.sum(owned), static_cast<std::int64_t>(model.numParticles()));
  std::printf("rank %d of %d: %zu stress points, %lld particles, %zu ghosts, %zu peers\n", c.rank(),
              c.size(), own.pointStart[c.rank() + 1] - own.pointStart[c.rank()],
              static_cast<long long>(owned), h.ghosts.size(), h.peers.size());
  if (c.size() == 1) {
    EXPECT_TRUE(h.ghosts.empty());
  }
}

}  // namespace
}  // namespace shiprk
