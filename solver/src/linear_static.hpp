// Linear static analysis: the shell's linear operator assembled by probing, constraints as
// Lagrange multipliers, one sparse LU solve (linear_static.cpp, docs/solver.md).
#pragma once

#include <Eigen/SparseCore>
#include <vector>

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

/// The linear operator K of forces.applyStiffness as a sparse 6N × 6N matrix, unknowns
/// (u_x, u_y, u_z, θ_x, θ_y, θ_z) per particle (generalised values, global axes).
Eigen::SparseMatrix<double> assembleLinearStiffness(ShellForces& forces,
                                                    const ShapeFunctionTable& stressTable,
                                                    std::size_t numParticles,
                                                    int* numColours = nullptr);

}  // namespace shiprk
