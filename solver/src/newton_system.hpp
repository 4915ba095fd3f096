// The saddle-point system of a Newton step of the static analysis (static_newton.cpp,
// arc_length.cpp): the tangent, the drilling and translation regularisation, the scene's
// constraint rows by Lagrange multipliers, a sparse LU (sparse_direct.hpp).
#pragma once

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis.hpp"
#include "linear_static.hpp"
#include "sparse_direct.hpp"

namespace shiprk {

/// A particle on one component only (one fiber): its drilling rotation moves nothing.
inline bool isOneComponent(const ParticleModel& m, std::size_t i) {
  return m.memberOffset[i + 1] - m.memberOffset[i] == 1;
}

/// The saddle-point matrix [K + drilling, Gᵀ; G, 0] of a Newton step.
class NewtonSystem {
 public:
  /// Drilling stiffness: this fraction of the largest rotational diagonal on each fiber.
  static constexpr double kDrill = 1e-6;

  NewtonSystem(const ShellModel& shell, const std::string& linearSolver)
      : shell_(shell), lu_(linearSolver) {
    const std::size_t n = shell.model.numParticles();
    nd_ = 6 * n;
    rows_ = shell.constraints->size();
    appendConstraintRows(*shell.constraints, shell.particleTable, nd_, constraintTrip_);
    Eigen::SparseMatrix<double> G(rows_ + nd_, nd_);
    std::vector<Eigen::Triplet<double>> g;
    for (const auto& t : constraintTrip_)
      if (t.row() >= static_cast<Eigen::Index>(nd_))
        g.emplace_back(t.row() - nd_, t.col(), t.value());
    G_.resize(rows_, nd_);
    G_.setFromTriplets(g.begin(), g.end());
  }

  /// Removes from v (6N, moments in the rotation slots) the moment about each particle's own
  /// fiber, for the particles on one component only (also those a rotation row reaches: their
  /// drilling moment left in was a residual floor of 8 % of the load on the clamped thin twisted
  /// strip, 5e-5 without it). That rotation leaves the
  /// fiber where it is, so no configuration can answer such a moment; the force routine still makes
  /// a small one (the bending hourglass resultants see the spin in the stress point's frame, which
  /// is not the particle's fiber on a curved or deformed stencil), and Newton would chase it with
  /// a stiffness that is no stiffness of the shell. A junction particle keeps all three: a
  /// rotation about one of its fibers turns the others.
  void projectDrilling(const ShellState& state, Eigen::VectorXd& v) const {
    const ParticleModel& m = shell_.model;
    for (std::size_t i = 0; i < m.numParticles(); ++i) {
      if (!isOneComponent(m, i)) continue;
      const double* y = &state.fiber[3 * m.memberOffset[i]];
      double* w = &v[6 * i + 3];
      const double c = y[0] * w[0] + y[1] * w[1] + y[2] * w[2];
      for (int d = 0; d < 3; ++d) w[d] -= c * y[d];
    }
  }

  /// Factorises the system of tangent K with the fibers of `state` (K projected as the
  /// residual is: PᵀKP, projectDrilling); `unbalanced`, r − Gᵀμ before the projection (6N),
  /// adds the projection's own derivative (below). False if singular.
  bool factorise(const Eigen::SparseMatrix<double>& Kfull, const ShellState& state,
                 const Eigen::VectorXd* unbalanced = nullptr) {
    {
      const ParticleModel& m = shell_.model;
      std::vector<Eigen::Triplet<double>> pt;
      pt.reserve(12 * m.numParticles());
      for (std::size_t i = 0; i < m.numParticles(); ++i) {
        const int b = static_cast<int>(6 * i);
        for (int d = 0; d < 3; ++d) pt.emplace_back(b + d, b + d, 1.0);
        if (!isOneComponent(m, i)) {
          for (int d = 3; d < 6; ++d) pt.emplace_back(b + d, b + d, 1.0);
          continue;
        }
        const double* y = &state.fiber[3 * m.memberOffset[i]];
        for (int a = 0; a < 3; ++a)
          for (int c = 0; c < 3; ++c)
            pt.emplace_back(b + 3 + a, b + 3 + c, (a == c ? 1.0 : 0.0) - y[a] * y[c]);
      }
      P_.resize(nd_, nd_);
      P_.setFromTriplets(pt.begin(), pt.end());
    }
    const Eigen::SparseMatrix<double> K = P_ * Kfull * P_;
    double rotDiag = 0.0;
    for (std::size_t i = 0; i < nd_ / 6; ++i)
      for (int d = 3; d < 6; ++d)
        rotDiag = std::max(rotDiag, std::abs(K.coeff(6 * i + d, 6 * i + d)));
    trip_.clear();
    trip_.reserve(K.nonZeros() + 9 * nd_ / 6 + constraintTrip_.size());
    for (int k = 0; k < K.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(K, k); it; ++it)
        trip_.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
    appendDrillingStiffness(shell_.model, state.fiber, kDrill * (rotDiag > 0.0 ? rotDiag : 1.0),
                            trip_);
    // The residual is P(y) v with v = r − Gᵀμ, and P turns with the fiber y: a rotation s moves y
    // by s × y, so d(P v) holds −(y·v)(s × y) = (y·v) [y]× s besides P dv. y·v, the drilling part
    // of the unbalanced moment, is small where nothing holds the rotation but is the reactions'
    // drilling part where a rotation row reaches (a symmetry plane's reaction moment is not
    // about the fibers of the row's stencil): left out, the §4.4 hemisphere's increments
    // converged by a factor 0.5 per iteration at best.
    if (unbalanced) {
      const ParticleModel& m = shell_.model;
      for (std::size_t i = 0; i < m.numParticles(); ++i) {
        if (!isOneComponent(m, i)) continue;
        const double* y = &state.fiber[3 * m.memberOffset[i]];
        const double* v = &(*unbalanced)[6 * i + 3];
        const double c = y[0] * v[0] + y[1] * v[1] + y[2] * v[2];
        if (c == 0.0) continue;
        const int b = static_cast<int>(6 * i + 3);
        // A = −d(P v)/dδ: −c [y]×.
        trip_.emplace_back(b + 0, b + 1, c * y[2]);
        trip_.emplace_back(b + 0, b + 2, -c * y[1]);
        trip_.emplace_back(b + 1, b + 0, -c * y[2]);
        trip_.emplace_back(b + 1, b + 2, c * y[0]);
        trip_.emplace_back(b + 2, b + 0, c * y[1]);
        trip_.emplace_back(b + 2, b + 1, -c * y[0]);
      }
    }
    // A translation the constraints leave free (the in-plane rigid motions of a plate held only
    // against deflection) has no stiffness either: 1e-14 of the largest translational diagonal
    // on every translation keeps the factorisation from breaking down on it. It is in the
    // matrix only, not in the residual, and far below the softest physical mode (a cantilevered
    // strip with t/L = 2.7e-4 has about 1e-10 of the largest diagonal: a regularisation of 1e-10
    // slowed its Newton iterations to a fall of 0.8 per iteration).
    double transDiag = 0.0;
    for (std::size_t i = 0; i < nd_ / 6; ++i)
      for (int d = 0; d < 3; ++d)
        transDiag = std::max(transDiag, std::abs(K.coeff(6 * i + d, 6 * i + d)));
    for (std::size_t i = 0; i < nd_; i += 6)
      for (int d = 0; d < 3; ++d)
        trip_.emplace_back(static_cast<int>(i) + d, static_cast<int>(i) + d,
                           1e-14 * (transDiag > 0.0 ? transDiag : 1.0));
    trip_.insert(trip_.end(), constraintTrip_.begin(), constraintTrip_.end());
    A_.resize(nd_ + rows_, nd_ + rows_);
    A_.setFromTriplets(trip_.begin(), trip_.end());
    A_.makeCompressed();
    return lu_.factorise(A_);
  }

  /// [δ; δμ] for the right-hand side [r; c], with up to 3 steps of iterative refinement (thin
  /// shells are ill-conditioned: membrane against bending stiffness).
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) {
    Eigen::VectorXd x = lu_.solve(rhs);
    for (int k = 0; k < 3; ++k) {
      const Eigen::VectorXd res = rhs - A_ * x;
      if (res.norm() <= 1e-12 * rhs.norm()) break;
      x += lu_.solve(res);
    }
    lastSolveResidual_ = (A_ * x - rhs).norm() / std::max(rhs.norm(), 1e-300);
    return x;
  }

  /// Gᵀμ (nd entries).
  Eigen::VectorXd reaction(const Eigen::VectorXd& mu) const { return G_.transpose() * mu; }
  Eigen::VectorXd constraintValues(const Eigen::VectorXd& delta) const { return G_ * delta; }
  std::size_t rows() const { return rows_; }
  double lastSolveResidual() const { return lastSolveResidual_; }
  std::size_t unknowns() const { return nd_; }
  const char* solverName() const { return lu_.name(); }

 private:
  const ShellModel& shell_;
  std::size_t nd_ = 0, rows_ = 0;
  std::vector<Eigen::Triplet<double>> constraintTrip_, trip_;
  Eigen::SparseMatrix<double> G_, A_, P_;
  SparseDirectSolver lu_;
  double lastSolveResidual_ = 0.0;
};

}  // namespace shiprk
