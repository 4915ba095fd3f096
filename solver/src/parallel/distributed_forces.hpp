// The internal forces of a distributed explicit step (docs/parallel.md, "The distributed step"):
// each rank evaluates its own stress points (ShellForces::setPointRange) with the per-slot
// assembly (ForceAssembly::kSlotBuffer, the same bits as the serial runs' direct one), sends the
// per-slot force contributions of the slots that name another rank's particles to that owner, and
// every owner sums its particles' slots in global slot order, as the serial gather does: the same
// bits for any rank count. The owned forces and the per-point works are then gathered so that
// every rank holds the whole step's forces and energy increments.
//
// This version keeps the rest of the state replicated: every rank advances every particle and
// evaluates the loads, the constraint projection and the energies over the whole model (the same
// arithmetic as the serial run, hence the same bits), so the per-step traffic is the gather of
// the forces (6 per particle) and the works (3 per stress point) besides the slot exchange
// (6 per boundary slot), and the state of each stress point the step eroded. What moves to
// ghost-only exchanges next is in docs/parallel.md.
#pragma once

#include <vector>

#include "parallel/communicator.hpp"
#include "parallel/partition.hpp"
#include "shell_kinematics.hpp"
#include "stepper.hpp"

namespace shiprk::parallel {

/// Every rank's own stress points' states (material, hourglass and strain-gradient resultants)
/// to every rank, so that the output can read all points. Collective; contiguous ranges gather
/// in order.
void gatherPointStates(const Communicator& comm, const Ownership& own, ShellState& state);

class DistributedForces : public InternalForces {
 public:
  /// `forces` evaluates the points of `own` this rank owns from now on, into its per-slot
  /// buffer (ForceAssembly::kSlotBuffer; until destroyed: then all again, with the assembly it
  /// had before); `table` is the stress-point table `forces` was built with.
  DistributedForces(const Communicator& comm, ShellForces& forces, const ShapeFunctionTable& table,
                    const Ownership& own);
  ~DistributedForces() override;
  DistributedForces(const DistributedForces&) = delete;
  DistributedForces& operator=(const DistributedForces&) = delete;

  /// Collective. A stress update that fails on any rank throws shiprk::Error on every rank
  /// (the message of the lowest failing rank).
  ShellEnergyIncrement update(ShellState& state, double dt, std::vector<double>& force,
                              std::vector<double>& moment) override;

  /// Slots this rank sends per step (contributions of its points to other ranks' particles).
  std::size_t sentSlots() const;

 private:
  Communicator comm_;
  ShellForces& forces_;
  Ownership own_;
  ForceAssembly previousAssembly_ = ForceAssembly::kDirect;  ///< restored by the destructor
  std::size_t p0_ = 0, p1_ = 0, s0_ = 0, s1_ = 0;            ///< owned particles, stress points
  std::vector<int> gatherOffset_, gatherSlot_;               ///< particle → its slots, ascending
  std::vector<int> sendPeers_, recvPeers_;
  std::vector<std::vector<int>> sendSlots_;  ///< per send peer: slots in (particle, slot) order
  std::vector<std::size_t> recvCount_;       ///< per receive peer: slots
  /// Per slot of an owned particle computed elsewhere: its receive peer index and position.
  std::vector<int> slotPeer_, slotPos_;
  /// Stress points known eroded on every rank. The loads skip eroded cells (loads.cpp) and read
  /// that from the material state, which a rank updates for its own points only: a point that
  /// erodes sends its state to all (it no longer changes, erosion.hpp), a point that has not
  /// eroded reads "not eroded" from any earlier state of it.
  std::vector<char> erodedEverywhere_;
  bool canFail_ = false;
};

}  // namespace shiprk::parallel
