// The distributed pieces under mpirun (ctest -L mpi, 1–4 ranks; SHIPRK_MPI=ON): the
// communicator, the chunked sums against the serial sums to the bit (contiguous ownership by
// cost and a deliberately bad random one), the solver's kinetic energy summed across ranks, and
// the ghost exchange of a partitioned plate. Every rank builds the same data from fixed seeds,
// so each can check the global answer itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "parallel/chunked_sum.hpp"
#include "parallel/communicator.hpp"
#include "parallel/distributed_forces.hpp"
#include "parallel/distributed_step.hpp"
#include "parallel/partition.hpp"
#include "shiprk/error.hpp"
#include "shiprk/results.hpp"
#include "solver/test_helpers.hpp"
#include "stepper.hpp"
#include "time_step.hpp"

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

// --- the distributed explicit step ----------------------------------------------------------

struct Stepped {
  ShellState state;
  Energies energies;
  std::size_t eroded = 0;  ///< eroded stress points among those checked
  bool ownBits = true;     ///< (distributed) the own particles before the gather: see below
};

/// `steps` explicit steps of the scene at 0.9 of the stable step, as runAnalysis sets them up;
/// with `own`, distributed over the communicator's ranks (owned + ghost state,
/// parallel/distributed_step.hpp), the state then gathered. `eroded` counts the points of
/// [s0, s1). With `reference` (the serial run), ownBits says whether the own particles' state
/// equalled it before the gather (so the ghost path, not the gather, made it).
Stepped stepScene(const Scene& sc, const ParticleModel& model, long steps, const Ownership* own,
                  const Communicator& comm, std::size_t s0, std::size_t s1,
                  const Stepped* reference = nullptr) {
  ShellModel shell(sc, model);
  const StableStep st = estimateStableStep(*shell.forces, shell.mass, model, shell.points,
                                           stableStepPolicy(sc.solver, false));
  scaleRotationalInertia(shell.mass, st.inertiaScale);
  shell.buildConstraints();
  Stepped out;
  out.state.initialise(model, shell.points.size(), sc.solver.thicknessPoints);
  std::unique_ptr<DistributedForces> distributed;
  std::unique_ptr<DistributedStep> step;
  if (own) {
    distributed = std::make_unique<DistributedForces>(comm, *shell.forces, shell.stressTable, *own);
    step = std::make_unique<DistributedStep>(comm, shell, *own, *distributed);
  }
  CentralDifference stepper(shell, 0.9 * st.critical, distributed.get(), step.get());
  stepper.start(out.state, out.energies);
  stepper.halfStep(out.state);
  runSteps(stepper, out.state, out.energies, 1, steps, {});
  if (step && reference) {
    const std::size_t p0 = step->particleBegin(), p1 = step->particleEnd();
    const std::size_t k0 = step->memberBegin(), k1 = step->memberEnd();
    auto same = [](const std::vector<double>& a, const std::vector<double>& b, std::size_t i0,
                   std::size_t i1) {
      return std::memcmp(a.data() + 3 * i0, b.data() + 3 * i0, 3 * (i1 - i0) * sizeof(double)) == 0;
    };
    const ShellState& r = reference->state;
    out.ownBits = same(out.state.x, r.x, p0, p1) && same(out.state.v, r.v, p0, p1) &&
                  same(out.state.omega, r.omega, p0, p1) && same(out.state.fiber, r.fiber, k0, k1);
  }
  stepper.gatherState(out.state);
  for (std::size_t s = s0; s < s1; ++s) out.eroded += shell.forces->isEroded(out.state, s);
  return out;
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// The distributed run against the serial one (each rank runs both): every particle's state,
/// the energies, and the material state of the rank's own stress points, to the bit.
void expectSerialBits(const Scene& sc, const ParticleModel& model, long steps, const Ownership& own,
                      const char* what) {
  const Communicator c = Communicator::world();
  const std::size_t r = static_cast<std::size_t>(c.rank());
  const std::size_t s0 = own.pointStart[r], s1 = own.pointStart[r + 1];
  const Stepped serial = stepScene(sc, model, steps, nullptr, c, s0, s1);
  const Stepped dist = stepScene(sc, model, steps, &own, c, s0, s1, &serial);
  EXPECT_TRUE(dist.ownBits) << what << ": the own particles before the gather";
  EXPECT_TRUE(sameBits(dist.state.x, serial.state.x)) << what;
  EXPECT_TRUE(sameBits(dist.state.v, serial.state.v)) << what;
  EXPECT_TRUE(sameBits(dist.state.omega, serial.state.omega)) << what;
  EXPECT_TRUE(sameBits(dist.state.fiber, serial.state.fiber)) << what;
  EXPECT_EQ(dist.energies.kinetic, serial.energies.kinetic) << what;
  EXPECT_EQ(dist.energies.internal, serial.energies.internal) << what;
  EXPECT_EQ(dist.energies.plastic, serial.energies.plastic) << what;
  EXPECT_EQ(dist.energies.external, serial.energies.external) << what;
  EXPECT_EQ(dist.energies.hourglass, serial.energies.hourglass) << what;
  EXPECT_EQ(dist.energies.rotationalKinetic, serial.energies.rotationalKinetic) << what;
  const int nz = sc.solver.thicknessPoints, stride = serial.state.material.stride();
  std::size_t differ = 0;
  for (std::size_t s = s0; s < s1; ++s)
    differ += std::memcmp(dist.state.material.point(s * nz), serial.state.material.point(s * nz),
                          sizeof(double) * static_cast<std::size_t>(nz * stride)) != 0;
  EXPECT_EQ(differ, 0u) << what;
  EXPECT_EQ(dist.eroded, serial.eroded) << what;
  const std::int64_t eroded = c.sum(static_cast<std::int64_t>(dist.eroded));
  if (c.rank() == 0)
    std::printf("%s, %d ranks: %ld steps, KE %.6e J, plastic %.6e J, %lld points eroded\n", what,
                c.size(), steps, dist.energies.kinetic, dist.energies.plastic,
                static_cast<long long>(eroded));
}

/// Random cuts of both ranges (the same on every rank): a deliberately bad partition.
Ownership randomCuts(std::size_t points, std::size_t particles, int ranks, unsigned seed) {
  std::mt19937 rng(seed);
  Ownership bad;
  for (const std::size_t total : {points, particles}) {
    std::uniform_int_distribution<std::size_t> cut(0, total);
    std::vector<std::size_t> start{0, total};
    for (int k = 1; k < ranks; ++k) start.push_back(cut(rng));
    std::sort(start.begin(), start.end());
    (total == points ? bad.pointStart : bad.particleStart) = start;
  }
  return bad;
}

/// A scene and its model (the fixtures below).
struct Case {
  ParticleModel model;
  Scene scene;
};

/// A jittered plastic plate (15 × 13 particles), simply supported, under a pressure of 3 MPa
/// (a follower load if `follower`) that yields it; end time 1 s.
Case plasticPlate(const std::string& name, bool follower) {
  Material m = elasticSteel();
  m.yieldStress = 2.5e8;
  Case k{makePlateModel(15, 13, 0.6, 0.5, 0.004, m, 0.25, 7), Scene()};
  Scene& sc = k.scene;
  sc.path = name;
  BoundarySpec b;
  b.type = "simply_supported";
  b.region.set = "edges";
  sc.boundaries.push_back(b);
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = 3e6;
  if (follower) p.params.numbers["follower"] = 1.0;
  sc.loads.push_back(p);
  sc.solver.rotationalInertiaScaling = true;
  sc.solver.endTime = 1.0;
  return k;
}

/// A strip (41 × 9 particles) pulled at 5 m/s on both ends (prescribed velocities) that yields
/// and reaches its failure strain in the middle; end time 1 s.
Case pulledStrip(const std::string& name) {
  Material mat = elasticSteel();
  mat.yieldStress = 3.0e8;
  mat.failureStrain = 0.04;
  Case k{makePlateModel(41, 9, 0.2, 0.04, 0.002, mat), Scene()};
  Scene& sc = k.scene;
  sc.path = name;
  for (const auto& [set, vx] :
       {std::pair<std::string, double>{"edge_x0", -5.0}, {"edge_x1", 5.0}}) {
    BoundarySpec b;
    b.type = "prescribed_velocity";
    b.region.set = set;
    b.velocity = {vx, 0.0, 0.0};
    sc.boundaries.push_back(b);
  }
  sc.solver.rotationalInertiaScaling = true;
  sc.solver.endTime = 1.0;
  return k;
}

/// A jittered plastic plate, simply supported, under a follower pressure that yields it.
TEST(MpiStep, PlasticPlateWithFollowerPressureIsTheSerialBits) {
  const Communicator c = Communicator::world();
  const Case k = plasticPlate("mpi-plate", true);
  const ParticleModel& model = k.model;
  const Scene& sc = k.scene;
  ShellModel shell(sc, model);
  const Ownership own =
      partitionModel(model, shell.points, shell.stressTable, sc.solver.thicknessPoints, c.size());
  expectSerialBits(sc, model, 400, own, "plastic plate, ownership by cost");
  // A deliberately bad partition: random cuts of both ranges (the same on every rank).
  expectSerialBits(sc, model, 150,
                   randomCuts(shell.points.size(), model.numParticles(), c.size(), 29),
                   "plastic plate, random cuts");
}

/// The pulled strip of Erosion.PulledStripTearsAndStopsCarryingLoad, shorter: prescribed
/// velocities on both ends, a failure strain reached in the middle, the tear across the ranks'
/// cuts (rows of the grid).
TEST(MpiStep, ErodingStripPulledByPrescribedVelocitiesIsTheSerialBits) {
  const Communicator c = Communicator::world();
  const Case k = pulledStrip("mpi-strip");
  const ParticleModel& model = k.model;
  const Scene& sc = k.scene;
  ShellModel shell(sc, model);
  const Ownership own =
      partitionModel(model, shell.points, shell.stressTable, sc.solver.thicknessPoints, c.size());
  expectSerialBits(sc, model, 1200, own, "eroding strip");
}

/// Erosion under a pressure load: the loads skip torn cells, wherever the cell's owner is.
TEST(MpiStep, PlateTearingUnderPressureIsTheSerialBits) {
  const Communicator c = Communicator::world();
  Material m = elasticSteel();
  m.yieldStress = 2.0e8;
  m.failureStrain = 0.02;
  const ParticleModel model = makePlateModel(13, 13, 0.3, 0.3, 0.002, m, 0.2, 3);
  Scene sc;
  sc.path = "mpi-tearing-plate";
  BoundarySpec b;
  b.type = "clamped";
  b.region.set = "edges";
  sc.boundaries.push_back(b);
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = 4e6;
  sc.loads.push_back(p);
  sc.solver.rotationalInertiaScaling = true;
  sc.solver.endTime = 1.0;
  ShellModel shell(sc, model);
  const Ownership own =
      partitionModel(model, shell.points, shell.stressTable, sc.solver.thicknessPoints, c.size());
  expectSerialBits(sc, model, 500, own, "tearing plate under pressure");
}

/// Every kind of load at once, interleaved (a cell load, particle loads, a velocity-dependent
/// cell load): a pressure on half the plate, gravity, two point forces, and an underwater shock
/// with the Taylor term on all of it; clamped on one edge (constraint rows at the cuts), the
/// others free. The owner adds each load's contributions in scene order.
TEST(MpiStep, EveryLoadKindWithAClampedEdgeIsTheSerialBits) {
  const Communicator c = Communicator::world();
  Material m = elasticSteel();
  m.yieldStress = 2.5e8;
  const ParticleModel model = makePlateModel(17, 11, 0.4, 0.25, 0.004, m, 0.2, 11);
  Scene sc;
  sc.path = "mpi-loads";
  BoundarySpec b;
  b.type = "clamped";
  b.region.set = "edge_x0";
  sc.boundaries.push_back(b);
  LoadSpec p;
  p.type = "pressure";
  p.params.numbers["magnitude"] = 2e5;
  p.params.strings["expression"] = "1 + 4 * x * y";
  p.params.file = "mpi-loads";
  sc.loads.push_back(p);
  LoadSpec g;
  g.type = "gravity";
  g.params.vectors["acceleration"] = {0.0, 3.0, -9.81e3};
  sc.loads.push_back(g);
  for (const double y : {0.05, 0.2}) {
    LoadSpec f;
    f.type = "point_force";
    f.params.vectors["position"] = {0.4, y, 0.0};
    f.params.vectors["force"] = {0.0, 0.0, 400.0};
    sc.loads.push_back(f);
  }
  LoadSpec w;
  w.type = "underwater_shock";
  w.params.type = "underwater_shock";
  w.params.file = "mpi-loads";
  w.params.numbers["charge_mass"] = 1.0;
  w.params.vectors["charge_position"] = {0.2, 0.12, 0.6};
  w.params.numbers["fsi"] = 1.0;
  w.params.strings["near_field"] = "extend";
  sc.loads.push_back(w);
  sc.solver.rotationalInertiaScaling = true;
  sc.solver.endTime = 1.0;
  ShellModel shell(sc, model);
  const Ownership own =
      partitionModel(model, shell.points, shell.stressTable, sc.solver.thicknessPoints, c.size());
  expectSerialBits(sc, model, 300, own, "every load kind, ownership by cost");
  expectSerialBits(sc, model, 120,
                   randomCuts(shell.points.size(), model.numParticles(), c.size(), 41),
                   "every load kind, random cuts");
}

/// The strip tearing across a rank cut under a bad partition: the cut of the stress points sits
/// in the middle, where the strip tears, the particles' cut elsewhere.
TEST(MpiStep, StripTearingAtARankCutIsTheSerialBits) {
  const Communicator c = Communicator::world();
  const Case k = pulledStrip("mpi-strip-cut");
  const ParticleModel& model = k.model;
  const Scene& sc = k.scene;
  ShellModel shell(sc, model);
  const Ownership byCost =
      partitionModel(model, shell.points, shell.stressTable, sc.solver.thicknessPoints, c.size());
  Ownership cut = randomCuts(shell.points.size(), model.numParticles(), c.size(), 5);
  if (c.size() > 1) {
    // Rank 0 owns the stress points up to the middle of the strip, the others share the rest.
    cut.pointStart = byCost.pointStart;
    cut.pointStart[1] = shell.points.size() / 2;
    for (std::size_t r = 2; r < cut.pointStart.size() - 1; ++r)
      cut.pointStart[r] = std::max(cut.pointStart[r], cut.pointStart[r - 1]);
  }
  expectSerialBits(sc, model, 1200, cut, "eroding strip, stress points cut at the tear");
}

// --- runAnalysis over the ranks ---------------------------------------------------------------

/// Every frame and history of two results files, to the bit ("" if equal, else what differs).
std::string resultsDifference(const std::string& a, const std::string& b) {
  ResultsReader ra(a), rb(b);
  if (ra.numFrames() != rb.numFrames()) return "frame counts";
  for (std::size_t k = 0; k < ra.numFrames(); ++k) {
    const Frame fa = ra.frame(k), fb = rb.frame(k);
    const std::string at = " of frame " + std::to_string(k);
    if (fa.time != fb.time) return "time" + at;
    if (!sameBits(fa.displacement, fb.displacement)) return "displacement" + at;
    if (!sameBits(fa.velocity, fb.velocity)) return "velocity" + at;
    if (!sameBits(fa.fiber, fb.fiber)) return "fiber" + at;
    if (!sameBits(fa.plasticStrainMid, fb.plasticStrainMid)) return "plasticStrainMid" + at;
    if (!sameBits(fa.plasticStrainMax, fb.plasticStrainMax)) return "plasticStrainMax" + at;
    if (!sameBits(fa.misesMid, fb.misesMid)) return "misesMid" + at;
    if (!sameBits(fa.misesMax, fb.misesMax)) return "misesMax" + at;
    if (!sameBits(fa.thicknessStrain, fb.thicknessStrain)) return "thicknessStrain" + at;
    if (!sameBits(fa.particlePlasticStrainMax, fb.particlePlasticStrainMax))
      return "particlePlasticStrainMax" + at;
  }
  const History& ha = ra.history();
  const History& hb = rb.history();
  const std::pair<const char*, std::pair<const std::vector<double>*, const std::vector<double>*>>
      series[] = {{"time", {&ha.time, &hb.time}},
                  {"kinetic", {&ha.kineticEnergy, &hb.kineticEnergy}},
                  {"internal", {&ha.internalEnergy, &hb.internalEnergy}},
                  {"plastic", {&ha.plasticDissipation, &hb.plasticDissipation}},
                  {"external", {&ha.externalWork, &hb.externalWork}},
                  {"time step", {&ha.timeStep, &hb.timeStep}},
                  {"hourglass", {&ha.hourglassEnergy, &hb.hourglassEnergy}},
                  {"rotational", {&ha.rotationalKineticEnergy, &hb.rotationalKineticEnergy}}};
  for (const auto& [name, v] : series)
    if (!sameBits(*v.first, *v.second)) return std::string("history ") + name;
  if (ha.gaugeDisplacement.size() != hb.gaugeDisplacement.size()) return "gauges";
  for (std::size_t g = 0; g < ha.gaugeDisplacement.size(); ++g)
    if (!sameBits(ha.gaugeDisplacement[g], hb.gaugeDisplacement[g]) ||
        !sameBits(ha.gaugeVelocity[g], hb.gaugeVelocity[g]))
      return "gauge " + ha.gaugeNames[g];
  return "";
}

/// runAnalysis of the scene serially on rank 0 (the serial communicator), then over all ranks;
/// rank 0 compares the two results files.
void expectSerialResults(const Scene& sc, const ParticleModel& model, const std::string& name) {
  const Communicator c = Communicator::world();
  const std::string base = (std::filesystem::temp_directory_path() /
                            ("shiprk_mpi_" + name + "_np" + std::to_string(c.size())))
                               .string();
  RunOptions o;
  o.quiet = true;
  RunInfo serial;
  if (c.rank() == 0) {
    std::filesystem::remove(base + "_serial.h5");
    o.resultsPath = base + "_serial.h5";
    serial = runAnalysis(sc, model, o, Communicator());
  }
  c.barrier();
  if (c.rank() == 0) std::filesystem::remove(base + "_ranks.h5");
  o.resultsPath = base + "_ranks.h5";
  const RunInfo ranks = runAnalysis(sc, model, o, c);
  EXPECT_EQ(ranks.status, "complete");
  if (c.rank() != 0) return;
  EXPECT_EQ(ranks.steps, serial.steps);
  EXPECT_EQ(ranks.energyImbalance, serial.energyImbalance);
  EXPECT_EQ(resultsDifference(base + "_serial.h5", base + "_ranks.h5"), "") << name;
  std::printf("%s: %ld steps, results file identical at %d ranks\n", name.c_str(), ranks.steps,
              c.size());
  std::filesystem::remove(base + "_serial.h5");
  std::filesystem::remove(base + "_ranks.h5");
}

/// The plate of MpiRun: 4e-4 s, four frames, samples every 1e-5 s, a gauge at the centre.
Case runPlate(const std::string& name) {
  Case k = plasticPlate(name, false);
  k.scene.solver.endTime = 4e-4;
  k.scene.output.interval = 1e-4;
  k.scene.output.historyInterval = 1e-5;
  k.scene.output.gauges.push_back({"centre", {0.3, 0.25, 0.0}});
  return k;
}

TEST(MpiRun, PlasticPlateResultsFileIsTheSerialOne) {
  const Case k = runPlate("mpi-run-plate");
  expectSerialResults(k.scene, k.model, "plate");
}

TEST(MpiRun, ErodingStripResultsFileIsTheSerialOne) {
  Case k = pulledStrip("mpi-run-strip");
  k.scene.solver.endTime = 1.2e-3;
  k.scene.output.interval = 3e-4;
  k.scene.output.historyInterval = 2e-5;
  expectSerialResults(k.scene, k.model, "strip");
}

/// "" if the two checkpoints hold the same state, loads, histories and counts to the bit (the
/// loop's reals hold the wall time, which differs), else the first dataset that differs.
std::string checkpointDifference(const std::string& a, const std::string& b, std::size_t gauges) {
  const RecordReader ra(a), rb(b);
  if (ra.integers("loop_int") != rb.integers("loop_int")) return "loop_int";
  std::vector<std::string> names{"x",
                                 "v",
                                 "omega",
                                 "fiber",
                                 "fiber_prev",
                                 "material",
                                 "hourglass",
                                 "fext",
                                 "mext",
                                 "history_time",
                                 "history_kinetic_energy",
                                 "history_internal_energy",
                                 "history_plastic_dissipation",
                                 "history_external_work",
                                 "history_time_step",
                                 "history_hourglass_energy",
                                 "history_rotational_kinetic_energy"};
  for (std::size_t g = 0; g < gauges; ++g)
    for (const char* kind : {"gauge_displacement_", "gauge_velocity_"})
      names.push_back(kind + std::to_string(g));
  for (const std::string& n : names)
    if (!sameBits(ra.doubles(n), rb.doubles(n))) return n;
  return "";
}

/// A checkpoint and its spooled frames copied into `dir` (a restart consumes them).
void copyCheckpoint(const std::filesystem::path& from, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(from, dir / from.filename());
  const std::string frames = from.stem().string() + "-frames";
  fs::copy(from.parent_path() / frames, dir / frames, fs::copy_options::recursive);
}

/// The test: a checkpoint written at 2 ranks (1 in a one-rank world) holds the serial
/// checkpoint of that step, and continued at 1, 3 and all ranks (those the world has), each
/// stopped once more by a checkpoint at that count and finished at 1 rank (at 2 after 1), gives
/// the results file of the uninterrupted serial run, to the bit. The run at fewer ranks than the
/// world runs on the first ranks (Communicator::firstRanks); the others wait.
TEST(MpiRun, CheckpointAtTwoRanksRestartsAtAnyRankCount) {
  namespace fs = std::filesystem;
  const Communicator c = Communicator::world();
  const Case k = runPlate("mpi-run-restart");
  const fs::path dir =
      fs::temp_directory_path() / ("shiprk_mpi_restart_np" + std::to_string(c.size()));
  RunOptions o;
  o.quiet = true;
  std::int64_t stopAt = 0;
  RunInfo serial;
  // No ASSERT on one rank: the others would wait for it.
  if (c.rank() == 0) {
    fs::remove_all(dir);
    fs::create_directories(dir / "serial");
    o.resultsPath = (dir / "serial" / "results.h5").string();
    serial = runAnalysis(k.scene, k.model, o, Communicator());
    EXPECT_EQ(serial.status, "complete");
    stopAt = serial.steps / 2 + 1;  // past the middle, between frames
    EXPECT_LT(stopAt, serial.steps);
    // The serial checkpoint of that step, to hold the distributed one against.
    fs::create_directories(dir / "serial-cp");
    o.resultsPath = (dir / "serial-cp" / "results.h5").string();
    o.checkpointPath = (dir / "serial-cp" / "checkpoint.h5").string();
    o.stopAfterStep = stopAt;
    const RunInfo stopped = runAnalysis(k.scene, k.model, o, Communicator());
    EXPECT_EQ(stopped.steps, stopAt);
    fs::create_directories(dir / "write");
  }
  stopAt = c.allGather(std::vector<std::int64_t>{stopAt})[0];  // rank 0's
  const int writers = std::min(2, c.size());
  const Communicator w = c.firstRanks(writers);
  if (c.rank() < writers) {
    o.resultsPath = (dir / "write" / "results.h5").string();
    o.checkpointPath = (dir / "write" / "checkpoint.h5").string();
    o.stopAfterStep = stopAt;
    const RunInfo stopped = runAnalysis(k.scene, k.model, o, w);
    EXPECT_EQ(stopped.signal, SIGTERM);
    EXPECT_EQ(stopped.steps, stopAt);
  }
  c.barrier();
  const bool written = c.rank() != 0 || fs::exists(dir / "write" / "checkpoint.h5");
  EXPECT_TRUE(written);
  if (c.rank() == 0 && written) {
    EXPECT_EQ(checkpointDifference((dir / "serial-cp" / "checkpoint.h5").string(),
                                   (dir / "write" / "checkpoint.h5").string(), 1),
              "")
        << "the checkpoint of " << writers << " ranks against the serial one";
  }
  std::vector<int> counts{1, std::min(3, c.size()), c.size()};
  counts.erase(std::unique(counts.begin(), counts.end()), counts.end());
  // Each continued at n ranks to a second stop 13 steps on (a checkpoint written at n ranks),
  // then at m ranks to the end.
  const std::int64_t stopAgain = stopAt + 13;
  for (const int n : counts) {
    const int m = n == 1 ? writers : 1;
    const fs::path at = dir / ("restart-np" + std::to_string(n));
    if (c.rank() == 0) copyCheckpoint(dir / "write" / "checkpoint.h5", at);
    for (const auto& [ranks, stop] : {std::pair<int, std::int64_t>{n, stopAgain}, {m, 0}}) {
      c.barrier();
      const Communicator r = c.firstRanks(ranks);
      if (c.rank() >= ranks) continue;
      o.resultsPath = (at / "results.h5").string();
      o.checkpointPath = (at / "checkpoint.h5").string();
      o.stopAfterStep = stop;
      o.restart = true;
      const RunInfo done = runAnalysis(k.scene, k.model, o, r);
      EXPECT_EQ(done.restartedFrom, stop ? stopAt : stopAgain);
      if (stop) {
        EXPECT_EQ(done.signal, SIGTERM);
        EXPECT_EQ(done.steps, stopAgain);
      } else {
        EXPECT_EQ(done.status, "complete");
        if (c.rank() == 0) {
          EXPECT_EQ(done.energyImbalance, serial.energyImbalance);
        }
      }
    }
    c.barrier();
    if (c.rank() == 0) {
      EXPECT_EQ(
          resultsDifference((dir / "serial" / "results.h5").string(), (at / "results.h5").string()),
          "")
          << "written at " << writers << " ranks, continued at " << n << ", then at " << m;
      EXPECT_FALSE(fs::exists(at / "checkpoint.h5"));  // the finished run removes it
      std::printf(
          "checkpoint at step %lld of %d ranks, continued at %d to step %lld (checkpoint), then "
          "at %d: the serial results\n",
          static_cast<long long>(stopAt), writers, n, static_cast<long long>(stopAgain), m);
    }
  }
  if (c.rank() == 0) fs::remove_all(dir);
}

TEST(MpiRun, QuasiStaticIsRefusedOverSeveralRanks) {
  const Communicator c = Communicator::world();
  if (c.size() == 1) GTEST_SKIP() << "one rank: nothing is refused";
  const ParticleModel model = makePlateModel(7, 7, 0.3, 0.3, 0.004, elasticSteel());
  Scene sc;
  sc.path = "mpi-refused";
  sc.solver.analysis = "quasi_static";
  RunOptions o;
  o.quiet = true;
  EXPECT_THROW(runAnalysis(sc, model, o, c), Error);
}

}  // namespace
}  // namespace shiprk
