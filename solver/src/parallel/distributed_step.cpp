// The owned + ghost explicit step: ghost exchange, the loads by slots, the sums on chunk grids,
// the constraint right-hand side gathered in entry order.
#include "parallel/distributed_step.hpp"

#include <omp.h>

#include <algorithm>

#include "shiprk/error.hpp"

namespace shiprk::parallel {

namespace {
constexpr int kGhostTag = 4301;
/// Per ghost particle: x, v, ω (9), then per membership its fiber and previous fiber (6).
constexpr std::size_t kParticleValues = 9, kMemberValues = 6;
}  // namespace

DistributedStep::DistributedStep(const Communicator& comm, ShellModel& shell, const Ownership& own,
                                 DistributedForces& forces)
    : comm_(comm), shell_(shell), own_(own), forces_(forces) {
  const std::size_t r = static_cast<std::size_t>(comm.rank());
  const std::vector<int>& mo = shell.model.memberOffset;
  p0_ = own.particleStart[r];
  p1_ = own.particleStart[r + 1];
  k0_ = static_cast<std::size_t>(mo[p0_]);
  k1_ = static_cast<std::size_t>(mo[p1_]);
  halo_ = buildHalo(own, comm.rank(), shell.stressTable, shell.particleTable);
  const std::size_t peers = halo_.peers.size();
  send_.resize(peers);
  recv_.resize(peers);
  recvSize_.resize(peers);
  auto values = [&](const std::vector<int>& ps) {
    std::size_t n = 0;
    for (const int p : ps) n += kParticleValues + kMemberValues * (mo[p + 1] - mo[p]);
    return n;
  };
  for (std::size_t k = 0; k < peers; ++k) {
    send_[k].resize(values(halo_.sendTo[k]));
    recv_[k].resize(values(halo_.recvFrom[k]));
  }
  const std::size_t n = shell.model.numParticles();
  const IndexOwnership particles = IndexOwnership::contiguous(own.particleStart);
  particles_.emplace(comm, ChunkGrid::evenSplit(n, kKineticEnergyChunks), particles, 1);
  particles4_.emplace(comm, ChunkGrid::evenSplit(n, kKineticEnergyChunks), particles, 4);
  cellLoads_ = shell.loads->cellLoads();
  loadSlots_.resize(3 * cellLoads_ * forces.ownSlots());
  // The constraint entries by rank (the order the gather concatenates them in), then by entry.
  const EssentialConstraints& c = *shell.constraints;
  for (int q = 0; q < comm.size(); ++q)
    for (std::size_t k = 0; k < c.entries(); ++k)
      if (own.particleOwner(static_cast<std::size_t>(c.entryParticle(k))) == q)
        termEntry_.push_back(k);
  terms_.resize(c.entries());
}

void DistributedStep::beginStep() {
  atBegin_ = forces_.times();
  stepBegin_ = omp_get_wtime();
  stepBeginCpu_ = processCpuSeconds();
}

void DistributedStep::endStep() {
  const StepTimes& now = forces_.times();
  inSteps_.step += omp_get_wtime() - stepBegin_;
  inSteps_.exchange += now.exchange - atBegin_.exchange;
  inSteps_.wait += now.wait - atBegin_.wait;
  inSteps_.stepCpu += processCpuSeconds() - stepBeginCpu_;
  inSteps_.waitCpu += now.waitCpu - atBegin_.waitCpu;
  ++inSteps_.steps;
}

void DistributedStep::exchangeGhosts(ShellState& state) {
  Stopwatch clock;
  const std::vector<int>& mo = shell_.model.memberOffset;
  for (std::size_t k = 0; k < halo_.peers.size(); ++k) {
    double* out = send_[k].data();
    for (const int p : halo_.sendTo[k]) {
      for (const std::vector<double>* a : {&state.x, &state.v, &state.omega})
        out = std::copy(a->begin() + 3 * p, a->begin() + 3 * p + 3, out);
      for (int m = mo[p]; m < mo[p + 1]; ++m) {
        out = std::copy(state.fiber.begin() + 3 * m, state.fiber.begin() + 3 * m + 3, out);
        out = std::copy(state.fiberPrev.begin() + 3 * m, state.fiberPrev.begin() + 3 * m + 3, out);
      }
    }
  }
  clock.lap(forces_.times().exchange);
  if (!halo_.peers.empty()) comm_.exchange(halo_.peers, send_, recv_, kGhostTag);
  clock.lap(forces_.times().wait, forces_.times().waitCpu);
  for (std::size_t k = 0; k < halo_.peers.size(); ++k) {
    const double* in = recv_[k].data();
    for (const int p : halo_.recvFrom[k]) {
      for (std::vector<double>* a : {&state.x, &state.v, &state.omega}) {
        std::copy(in, in + 3, a->begin() + 3 * p);
        in += 3;
      }
      for (int m = mo[p]; m < mo[p + 1]; ++m) {
        std::copy(in, in + 3, state.fiber.begin() + 3 * m);
        std::copy(in + 3, in + 6, state.fiberPrev.begin() + 3 * m);
        in += 6;
      }
    }
  }
  clock.lap(forces_.times().exchange);
}

void DistributedStep::evaluateLoads(double t, const ShellState& state, std::vector<double>& force,
                                    std::vector<double>& moment) {
  Stopwatch clock;
  const std::size_t width = 3 * cellLoads_;
  if (cellLoads_ > 0) {
    // −0.0 where a load adds nothing: added to any value it leaves it unchanged.
    std::fill(loadSlots_.begin(), loadSlots_.end(), -0.0);
    const std::size_t r = static_cast<std::size_t>(comm_.rank());
    shell_.loads->cellContributions(t, state, own_.pointStart[r], own_.pointStart[r + 1],
                                    loadSlots_.data(), width);
    clock.skip();
    forces_.exchangeSlots(loadSlots_.data(), width, loadRecv_);
    clock.skip();  // exchangeSlots counted its own time
  }
  shell_.loads->evaluateOwned(
      t, state, p0_, p1_,
      [&](std::size_t c, std::vector<double>& f) {
        forces_.addSlotSums(loadSlots_.data(), width, 3 * c, loadRecv_, f);
      },
      force, moment);
}

void DistributedStep::sumParticles(int width, const std::function<void(std::size_t, double*)>& term,
                                   double* out) {
  if (width != 1 && width != 4) throw Error("DistributedStep::sumParticles: width 1 or 4");
  Stopwatch clock;
  const std::vector<double> s = (width == 1 ? *particles_ : *particles4_).sum(term);
  std::copy(s.begin(), s.end(), out);
  clock.lap(forces_.times().wait, forces_.times().waitCpu);
}

void DistributedStep::project(ShellState& state, double t) {
  EssentialConstraints& c = *shell_.constraints;
  if (c.size() == 0) return;
  Stopwatch clock;
  shell_.prescribedVelocities(t, prescribed_);
  c.physicalTerms(state.v, state.omega, p0_, p1_, termsOwn_);
  clock.lap(forces_.times().exchange);
  const std::vector<double> all = comm_.allGather(termsOwn_);
  clock.lap(forces_.times().wait, forces_.times().waitCpu);
  for (std::size_t i = 0; i < all.size(); ++i) terms_[termEntry_[i]] = all[i];
  c.projectFromTerms(state.v, state.omega, terms_, prescribed_, p0_, p1_);
  clock.lap(forces_.times().exchange);
}

void DistributedStep::gatherState(ShellState& state, std::vector<double>& vOld,
                                  std::vector<double>& wOld) {
  // Contiguous ranges in rank order: the gathered arrays are the whole ones.
  auto gather = [&](std::vector<double>& a, std::size_t b, std::size_t e) {
    if (a.empty()) return;
    const std::vector<double> mine(a.begin() + static_cast<std::ptrdiff_t>(3 * b),
                                   a.begin() + static_cast<std::ptrdiff_t>(3 * e));
    const std::vector<double> all = comm_.allGather(mine);
    std::copy(all.begin(), all.end(), a.begin());
  };
  for (std::vector<double>* a : {&state.x, &state.v, &state.omega, &vOld, &wOld})
    gather(*a, p0_, p1_);
  gather(state.fiber, k0_, k1_);
  gather(state.fiberPrev, k0_, k1_);
  gatherPointStates(comm_, own_, state);
}

void DistributedStep::gatherParticles(std::vector<double>& a) {
  if (a.empty()) return;
  const std::vector<double> mine(a.begin() + static_cast<std::ptrdiff_t>(3 * p0_),
                                 a.begin() + static_cast<std::ptrdiff_t>(3 * p1_));
  const std::vector<double> all = comm_.allGather(mine);
  std::copy(all.begin(), all.end(), a.begin());
}

}  // namespace shiprk::parallel
