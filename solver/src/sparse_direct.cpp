#include "sparse_direct.hpp"

#include <dlfcn.h>

#include <Eigen/SparseLU>

#include "shiprk/error.hpp"
#ifdef SHIPRK_HAVE_UMFPACK
#include <Eigen/UmfPackSupport>
#endif

namespace shiprk {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

// OpenBLAS is found in the process (the Debian alternative behind libblas.so.3), not at build
// time. Its threads are held at one: the factors must be the same bits at any OpenMP thread
// count, and a BLAS splitting its work by its own thread count does not promise that.
bool openBlasSingleThreaded() {
  using SetThreads = void (*)(int);
  static const bool found = [] {
    void* set = dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
    if (set) reinterpret_cast<SetThreads>(set)(1);
    return set != nullptr;
  }();
  return found;
}

}  // namespace

struct SparseDirectSolver::Impl {
  bool umfpack = false;
  Eigen::Index analysedNonZeros = -1;
  Eigen::SparseLU<SpMat> lu;
#ifdef SHIPRK_HAVE_UMFPACK
  Eigen::UmfPackLU<SpMat> umf;
#endif
};

bool SparseDirectSolver::haveUmfpack() {
#ifdef SHIPRK_HAVE_UMFPACK
  return true;
#else
  return false;
#endif
}

bool SparseDirectSolver::blasIsOpenBlas() { return openBlasSingleThreaded(); }

SparseDirectSolver::SparseDirectSolver(const std::string& kind) : impl_(std::make_unique<Impl>()) {
  if (kind == "umfpack") {
    if (!haveUmfpack())
      throw RunError(
          "solver.linear_solver: umfpack: this build has no UMFPACK (install libsuitesparse-dev "
          "and rebuild), or use auto or sparse_lu");
    openBlasSingleThreaded();
    impl_->umfpack = true;
  } else if (kind == "auto") {
    // With the reference BLAS UMFPACK is slower than SparseLU on these matrices (the pinched
    // cylinder's: 12.5 s against 7.7 s; with OpenBLAS 1.25 s against 3.8 s; docs/solver.md).
    impl_->umfpack = haveUmfpack() && openBlasSingleThreaded();
  }
}

SparseDirectSolver::~SparseDirectSolver() = default;

bool SparseDirectSolver::factorise(const SpMat& A) {
  Impl& s = *impl_;
#ifdef SHIPRK_HAVE_UMFPACK
  if (s.umfpack) {
    if (A.nonZeros() != s.analysedNonZeros) {
      s.umf.analyzePattern(A);
      s.analysedNonZeros = A.nonZeros();
    }
    s.umf.factorize(A);
    return s.umf.info() == Eigen::Success;
  }
#endif
  if (A.nonZeros() != s.analysedNonZeros) {
    s.lu.analyzePattern(A);
    s.analysedNonZeros = A.nonZeros();
  }
  s.lu.factorize(A);
  return s.lu.info() == Eigen::Success;
}

Eigen::VectorXd SparseDirectSolver::solve(const Eigen::VectorXd& b) const {
#ifdef SHIPRK_HAVE_UMFPACK
  if (impl_->umfpack) return impl_->umf.solve(b);
#endif
  return impl_->lu.solve(b);
}

const char* SparseDirectSolver::name() const {
  return impl_->umfpack ? "UMFPACK" : "SparseLU (COLAMD)";
}

std::string SparseDirectSolver::lastError() const {
  if (impl_->umfpack) return "UMFPACK: the matrix is singular";
  return impl_->lu.lastErrorMessage();
}

}  // namespace shiprk
