// A distributed explicit step with owned and ghost state (docs/parallel.md, "The distributed
// step"): each rank advances its own particles only (positions, fibers, velocities, the
// constraint projection of their rows, the loads on them), receives its ghosts' positions,
// velocities and fibers from their owners before the force evaluation (the Halo), and sums the
// step's energies on the model's chunk grids (ChunkedSum). The internal forces and the pressure
// loads are per-slot contributions of the own stress points summed at the particles' owners in
// slot order (DistributedForces). Every rank still holds arrays of the whole model (memory is
// replicated), but only its own and ghost entries are current between outputs;
// gatherState completes them for the output.
#pragma once

#include <optional>
#include <vector>

#include "analysis.hpp"
#include "parallel/chunked_sum.hpp"
#include "parallel/communicator.hpp"
#include "parallel/distributed_forces.hpp"
#include "parallel/partition.hpp"
#include "stepper.hpp"

namespace shiprk::parallel {

class DistributedStep : public StepDistribution {
 public:
  /// `forces` must be built on the same communicator and ownership and outlive this.
  DistributedStep(const Communicator& comm, ShellModel& shell, const Ownership& own,
                  DistributedForces& forces);

  std::size_t particleBegin() const override { return p0_; }
  std::size_t particleEnd() const override { return p1_; }
  std::size_t memberBegin() const override { return k0_; }
  std::size_t memberEnd() const override { return k1_; }
  void exchangeGhosts(ShellState& state) override;
  void evaluateLoads(double t, const ShellState& state, std::vector<double>& force,
                     std::vector<double>& moment) override;
  void sumParticles(int width, const std::function<void(std::size_t, double*)>& term,
                    double* out) override;
  void project(ShellState& state, double t) override;
  void gatherState(ShellState& state, std::vector<double>& vOld,
                   std::vector<double>& wOld) override;
  void gatherParticles(std::vector<double>& a) override;
  void beginStep() override;
  void endStep() override;

  const Halo& halo() const { return halo_; }
  /// This rank's time in the steps (with the forces' exchanges and waits; the set-up, the
  /// first half step and the output's gathers not counted).
  const StepTimes& times() const { return inSteps_; }

 private:
  Communicator comm_;
  ShellModel& shell_;
  Ownership own_;
  DistributedForces& forces_;
  std::size_t p0_ = 0, p1_ = 0, k0_ = 0, k1_ = 0;
  Halo halo_;
  std::vector<std::size_t> recvSize_;  ///< per peer: doubles received
  std::vector<std::vector<double>> send_, recv_;
  std::optional<ChunkedSum> particles_;  ///< the kinetic energy's grid, width 1 and 4
  std::optional<ChunkedSum> particles4_;
  // The pressure loads: 3 per cell load per own slot, the received slots.
  std::size_t cellLoads_ = 0;
  std::vector<double> loadSlots_;
  std::vector<std::vector<double>> loadRecv_;
  // The constraint rows: where each rank's terms go in entry order.
  std::vector<std::size_t> termEntry_;
  std::vector<double> termsOwn_, terms_, prescribed_;
  StepTimes inSteps_, atBegin_;
  double stepBegin_ = 0.0, stepBeginCpu_ = 0.0;
};

}  // namespace shiprk::parallel
