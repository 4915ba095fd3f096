// The sparse direct solver of the static analyses (newton_system.hpp, linear_static.cpp): one
// interface over Eigen's SparseLU and SuiteSparse's UMFPACK (when the build found it), chosen
// by `solver.linear_solver` (docs/solver.md, "Linear solvers").
#pragma once

#include <Eigen/Sparse>
#include <memory>
#include <string>

namespace shiprk {

class SparseDirectSolver {
 public:
  /// `kind`: "auto" (UMFPACK where it is built in and its BLAS is OpenBLAS, else SparseLU),
  /// "umfpack" or "sparse_lu". Throws RunError for "umfpack" in a build without it.
  explicit SparseDirectSolver(const std::string& kind = "auto");
  ~SparseDirectSolver();
  SparseDirectSolver(const SparseDirectSolver&) = delete;
  SparseDirectSolver& operator=(const SparseDirectSolver&) = delete;

  /// Factorises A (compressed, square); the symbolic analysis is redone only when the pattern's
  /// size changes. False if A is singular.
  bool factorise(const Eigen::SparseMatrix<double>& A);
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// "UMFPACK" or "SparseLU (COLAMD)".
  const char* name() const;
  /// The solver's own words on a failed factorisation.
  std::string lastError() const;
  /// Whether this build has UMFPACK, and whether its BLAS is OpenBLAS (what `auto` asks).
  static bool haveUmfpack();
  static bool blasIsOpenBlas();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shiprk
