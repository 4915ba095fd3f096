// The distributed internal forces: the slot exchange set up once, then per step the owner's
// gather in global slot order and the gathers of the forces and works.
#include "parallel/distributed_forces.hpp"

#include <algorithm>
#include <string>

#include "shiprk/error.hpp"

namespace shiprk::parallel {

DistributedForces::DistributedForces(const Communicator& comm, ShellForces& forces,
                                     const ShapeFunctionTable& table, const Ownership& own)
    : comm_(comm), forces_(forces), own_(own) {
  if (own.ranks() != comm.size())
    throw Error("DistributedForces: the ownership has " + std::to_string(own.ranks()) +
                " ranks, the communicator " + std::to_string(comm.size()));
  const int me = comm.rank();
  const std::size_t r = static_cast<std::size_t>(me);
  p0_ = own.particleStart[r], p1_ = own.particleStart[r + 1];
  s0_ = own.pointStart[r], s1_ = own.pointStart[r + 1];
  const std::size_t n = own.particleStart.back(), ns = table.numPoints();
  const std::size_t nslots = table.particle.size();
  // The serial gather's order: each particle's slots ascending (ShellForces' constructor).
  gatherOffset_.assign(n + 1, 0);
  for (std::size_t j = 0; j < nslots; ++j) ++gatherOffset_[table.particle[j] + 1];
  for (std::size_t i = 0; i < n; ++i) gatherOffset_[i + 1] += gatherOffset_[i];
  gatherSlot_.resize(nslots);
  std::vector<int> fill(gatherOffset_.begin(), gatherOffset_.end() - 1);
  for (std::size_t j = 0; j < nslots; ++j) gatherSlot_[fill[table.particle[j]]++] = j;
  std::vector<int> slotOwner(nslots);  // rank evaluating each slot's stress point
  for (std::size_t s = 0; s < ns; ++s) {
    const int o = own.pointOwner(s);
    for (int j = table.offset[s]; j < table.offset[s + 1]; ++j) slotOwner[j] = o;
  }
  // Sends: my slots naming another rank's particles, per rank in (particle, slot) order.
  for (int q = 0; q < comm.size(); ++q) {
    if (q == me) continue;
    std::vector<int> slots;
    for (std::size_t i = own.particleStart[q]; i < own.particleStart[q + 1]; ++i)
      for (int p = gatherOffset_[i]; p < gatherOffset_[i + 1]; ++p)
        if (slotOwner[gatherSlot_[p]] == me) slots.push_back(gatherSlot_[p]);
    if (slots.empty()) continue;
    sendPeers_.push_back(q);
    sendSlots_.push_back(std::move(slots));
  }
  // Receives: the other ranks' slots naming my particles, read in the same order.
  slotPeer_.assign(nslots, -1);
  slotPos_.assign(nslots, -1);
  std::vector<std::size_t> count(static_cast<std::size_t>(comm.size()), 0);
  for (std::size_t i = p0_; i < p1_; ++i)
    for (int p = gatherOffset_[i]; p < gatherOffset_[i + 1]; ++p) {
      const int j = gatherSlot_[p], o = slotOwner[j];
      if (o == me) continue;
      slotPos_[j] = static_cast<int>(count[static_cast<std::size_t>(o)]++);
      slotPeer_[j] = o;  // a rank here; turned into its receive index below
    }
  std::vector<int> peerIndex(static_cast<std::size_t>(comm.size()), -1);
  for (int q = 0; q < comm.size(); ++q)
    if (count[static_cast<std::size_t>(q)] > 0) {
      peerIndex[static_cast<std::size_t>(q)] = static_cast<int>(recvPeers_.size());
      recvPeers_.push_back(q);
      recvCount_.push_back(count[static_cast<std::size_t>(q)]);
    }
  for (int& q : slotPeer_)
    if (q >= 0) q = peerIndex[static_cast<std::size_t>(q)];
  // The exchange sends slot contributions: the per-slot assembly (the direct one adds straight
  // into the particles). Both give the serial bits.
  previousAssembly_ = forces_.assembly();
  forces_.setAssembly(ForceAssembly::kSlotBuffer);
  forces_.setPointRange(s0_, s1_);
  erodedEverywhere_.assign(ns, 0);
  canFail_ = forces.canFail();
}

DistributedForces::~DistributedForces() {
  forces_.setPointRange(0, own_.pointStart.back());
  forces_.setAssembly(previousAssembly_);
}

void gatherPointStates(const Communicator& comm, const Ownership& own, ShellState& state) {
  const std::size_t r = static_cast<std::size_t>(comm.rank());
  const std::size_t s0 = own.pointStart[r], s1 = own.pointStart[r + 1], ns = own.pointStart.back();
  // The material points of stress point s are s·nz … s·nz + nz − 1, contiguous.
  const std::size_t perPoint = ns > 0 ? state.material.size() / ns : 0;
  const std::size_t stride = static_cast<std::size_t>(state.material.stride()) * perPoint;
  if (stride > 0) {
    const double* m = state.material.point(0);
    const std::vector<double> mine(m + s0 * stride, m + s1 * stride);
    const std::vector<double> all = comm.allGather(mine);
    std::copy(all.begin(), all.end(), state.material.point(0));
  }
  if (ns > 0 && state.hourglass.size() % ns == 0 && !state.hourglass.empty()) {
    const std::size_t h = state.hourglass.size() / ns;
    const std::vector<double> mine(state.hourglass.begin() + static_cast<std::ptrdiff_t>(s0 * h),
                                   state.hourglass.begin() + static_cast<std::ptrdiff_t>(s1 * h));
    const std::vector<double> all = comm.allGather(mine);
    std::copy(all.begin(), all.end(), state.hourglass.begin());
  }
  // The strain-gradient resultants (solver.stabilisation: strain_gradient), contiguous per point.
  if (ns > 0 && state.strainGradient.size() % ns == 0 && !state.strainGradient.empty()) {
    const std::size_t g = state.strainGradient.size() / ns;
    const auto at = [&](std::size_t s) {
      return state.strainGradient.begin() + static_cast<std::ptrdiff_t>(s * g);
    };
    const std::vector<double> mine(at(s0), at(s1));
    const std::vector<double> all = comm.allGather(mine);
    std::copy(all.begin(), all.end(), state.strainGradient.begin());
  }
}

std::size_t DistributedForces::sentSlots() const {
  std::size_t n = 0;
  for (const auto& s : sendSlots_) n += s.size();
  return n;
}

ShellEnergyIncrement DistributedForces::update(ShellState& state, double dt,
                                               std::vector<double>& force,
                                               std::vector<double>& moment) {
  // This rank's stress points; a failure anywhere stops every rank.
  std::string failure;
  try {
    forces_.update(state, dt, force, moment);
  } catch (const Error& e) {
    failure = e.what();
  }
  const double failedRank =
      comm_.min(failure.empty() ? static_cast<double>(comm_.size()) : comm_.rank());
  if (failedRank < comm_.size())
    throw Error(!failure.empty() && failedRank == comm_.rank()
                    ? failure
                    : "the stress update failed on rank " +
                          std::to_string(static_cast<int>(failedRank)));
  // Slot contributions to their particles' owners.
  const std::vector<double>& buf = forces_.slotContributions();
  std::vector<std::vector<double>> send(sendPeers_.size()), recv(recvPeers_.size());
  for (std::size_t k = 0; k < sendPeers_.size(); ++k) {
    send[k].reserve(6 * sendSlots_[k].size());
    for (const int j : sendSlots_[k]) send[k].insert(send[k].end(), &buf[6 * j], &buf[6 * j + 6]);
  }
  for (std::size_t k = 0; k < recvPeers_.size(); ++k) recv[k].resize(6 * recvCount_[k]);
  if (!sendPeers_.empty() || !recvPeers_.empty())
    comm_.exchange(sendPeers_, send, recvPeers_, recv, 4201);
  // The owner's gather, each particle's slots in ascending order (the serial order).
  const std::size_t mine = p1_ - p0_;
  std::vector<double> owned(6 * mine);
#pragma omp parallel for schedule(static)
  for (std::size_t i = p0_; i < p1_; ++i) {
    double f[6] = {0, 0, 0, 0, 0, 0};
    for (int p = gatherOffset_[i]; p < gatherOffset_[i + 1]; ++p) {
      const int j = gatherSlot_[p];
      const double* in = slotPeer_[j] < 0 ? &buf[6 * j]
                                          : &recv[static_cast<std::size_t>(slotPeer_[j])]
                                                 [6 * static_cast<std::size_t>(slotPos_[j])];
      for (int r = 0; r < 6; ++r) f[r] += in[r];
    }
    for (int r = 0; r < 6; ++r) owned[6 * (i - p0_) + r] = f[r];
  }
  // Every rank gets every particle's force (ranks own contiguous ranges in order).
  const std::vector<double> all = comm_.allGather(owned);
  const std::size_t n = own_.particleStart.back();
  force.resize(3 * n);
  moment.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int r = 0; r < 3; ++r) {
      force[3 * i + r] = all[6 * i + r];
      moment[3 * i + r] = all[6 * i + 3 + r];
    }
  // The works per stress point, summed in point order as ShellForces::update does.
  std::vector<double> works(3 * (s1_ - s0_));
  for (std::size_t s = s0_; s < s1_; ++s) {
    works[3 * (s - s0_)] = forces_.pointInternalWork()[s];
    works[3 * (s - s0_) + 1] = forces_.pointPlasticWork()[s];
    works[3 * (s - s0_) + 2] = forces_.pointHourglassWork()[s];
  }
  const std::vector<double> w = comm_.allGather(works);
  ShellEnergyIncrement e;
  for (std::size_t s = 0; 3 * s < w.size(); ++s) {
    e.internalWork += w[3 * s];
    e.plasticWork += w[3 * s + 1];
    e.hourglassWork += w[3 * s + 2];
  }
  e.internalWork += e.hourglassWork;
  if (canFail_) {
    // The points this step eroded, with their (now final) states, to every rank.
    const std::size_t perPoint =
        static_cast<std::size_t>(forces_.thicknessPoints() * state.material.stride());
    std::vector<double> fresh;
    for (std::size_t s = s0_; s < s1_; ++s)
      if (!erodedEverywhere_[s] && forces_.isEroded(state, s)) {
        const double* m = state.material.point(s * forces_.thicknessPoints());
        fresh.push_back(static_cast<double>(s));
        fresh.insert(fresh.end(), m, m + perPoint);
      }
    const std::vector<double> torn = comm_.allGather(fresh);
    for (std::size_t k = 0; k + perPoint < torn.size(); k += perPoint + 1) {
      const std::size_t s = static_cast<std::size_t>(torn[k]);
      erodedEverywhere_[s] = 1;
      std::copy(torn.begin() + static_cast<std::ptrdiff_t>(k + 1),
                torn.begin() + static_cast<std::ptrdiff_t>(k + 1 + perPoint),
                state.material.point(s * forces_.thicknessPoints()));
    }
  }
  return e;
}

}  // namespace shiprk::parallel
