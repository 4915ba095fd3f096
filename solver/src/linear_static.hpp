// Linear static analysis: the shell's linear operator assembled by probing, constraints as
// Lagrange multipliers, one sparse LU solve (linear_static.cpp, docs/solver.md).
#pragma once

#include <Eigen/SparseCore>
#include <functional>
#include <vector>

#include "constraints.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"

namespace shiprk {

/// Particles that share a stress point (`coupled`, CSR, each row sorted and including the
/// particle itself) and a colouring in which no particle is coupled to two particles of one
/// colour (distance 2 in that graph): one probe per colour and unknown direction.
struct ParticleColouring {
  std::vector<int> offset, coupled;
  std::vector<int> colour;
  int numColours = 0;
};
ParticleColouring colourCoupledParticles(const ShapeFunctionTable& stressTable,
                                         std::size_t numParticles);

/// (force, moment) ← A (du, dθ) for a linear (or linearised) operator A, all 3N.
using ProbeOperator =
    std::function<void(const std::vector<double>& du, const std::vector<double>& dtheta,
                       std::vector<double>& force, std::vector<double>& moment)>;

/// The 6N × 6N matrix of `apply`, one call per colour of c and unknown direction (6 c.numColours
/// calls). Only couplings of c are kept (an operator coupling farther is assembled wrongly);
/// keepZeros keeps every coupled entry, so that the pattern does not depend on the values.
Eigen::SparseMatrix<double> assembleByProbing(const ParticleColouring& c, std::size_t numParticles,
                                              const ProbeOperator& apply, bool keepZeros);

/// The linear operator K of forces.applyStiffness as a sparse 6N × 6N matrix, unknowns
/// (u_x, u_y, u_z, θ_x, θ_y, θ_z) per particle (generalised values, global axes).
Eigen::SparseMatrix<double> assembleLinearStiffness(ShellForces& forces,
                                                    const ShapeFunctionTable& stressTable,
                                                    std::size_t numParticles,
                                                    int* numColours = nullptr);

/// The constraint rows G of bc (G_rj = N_j(X_i) d_r on the particle's translations or rotations)
/// as rows firstRow… of a saddle-point matrix, with their transposes: both blocks.
void appendConstraintRows(const EssentialConstraints& bc, const ShapeFunctionTable& particleTable,
                          std::size_t firstRow, std::vector<Eigen::Triplet<double>>& trip);

/// stiffness · y yᵀ on each particle's rotations, y its first membership's fiber (3 per
/// membership): the rotation about a smooth component's own fiber does no work, and this makes
/// the matrix regular without changing any other unknown.
void appendDrillingStiffness(const ParticleModel& model, const std::vector<double>& fiber,
                             double stiffness, std::vector<Eigen::Triplet<double>>& trip);

}  // namespace shiprk
