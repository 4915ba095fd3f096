// The GoogleTest main of the MPI tests: MPI for the process's lifetime; only rank 0 prints (the
// tests check global answers, the same on every rank); the exit status is nonzero on every rank
// if a test failed on any rank, so mpirun (and ctest) see it.
#include <gtest/gtest.h>
#include <mpi.h>

#include "parallel/communicator.hpp"

int main(int argc, char** argv) {
  shiprk::parallel::Environment env(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) {
    ::testing::TestEventListeners& l = ::testing::UnitTest::GetInstance()->listeners();
    l.Release(l.default_result_printer());  // leaks the printer on purpose: GoogleTest owned it
  }
  const int local = RUN_ALL_TESTS();
  int any = 0;
  MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return any;
}
