// The MPI communicator of a distributed run (docs/parallel.md), and its serial stand-in.
//
// Every build has this class: without SHIPRK_MPI (or when MPI was not initialised) it is the
// serial communicator, rank 0 of 1, whose collectives copy. The header does not include mpi.h:
// the communicator is kept as its Fortran handle (MPI_Comm_c2f), so the solver's other files
// compile the same with and without MPI.
#pragma once

#include <cstdint>
#include <vector>

namespace shiprk::parallel {

/// Whether this build has MPI (cmake -DSHIPRK_MPI=ON).
bool haveMpi();

/// MPI_Init_thread (MPI_THREAD_FUNNELED: OpenMP threads inside a rank, MPI calls from the main
/// thread) for its lifetime, and MPI_Finalize at its end, where MPI is there and was not
/// initialised before; otherwise nothing.
class Environment {
 public:
  Environment(int* argc, char*** argv);
  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;

 private:
  bool finalize_ = false;
};

class Communicator {
 public:
  /// The serial communicator (rank 0 of 1), in every build.
  Communicator() = default;
  /// MPI_COMM_WORLD where MPI is initialised, else the serial one.
  static Communicator world();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }
  /// The MPI communicator as MPI_Comm_c2f gives it (for parallel HDF5); −1: the serial one.
  int handle() const { return handle_; }

  /// The first n ranks (1 ≤ n ≤ size) as a communicator of their own, in the same order
  /// (MPI_Comm_split; kept until MPI_Finalize): the tests run a distributed run at fewer
  /// ranks than the world. Collective; ranks ≥ n get the serial communicator, not to be used
  /// for the run.
  Communicator firstRanks(int n) const;

  void barrier() const;
  /// Every rank's `mine` concatenated in rank order, on every rank (MPI_Allgatherv).
  std::vector<double> allGather(const std::vector<double>& mine) const;
  std::vector<std::int64_t> allGather(const std::vector<std::int64_t>& mine) const;
  /// Largest and smallest value over the ranks (exact in any order); sum of integers (exact).
  double max(double v) const;
  double min(double v) const;
  std::int64_t sum(std::int64_t v) const;

  /// A neighbourhood exchange: send[k] to peers[k], recv[k] (sized by the caller) from
  /// peers[k], all at once (nonblocking sends and receives, then wait for all). A peer may
  /// appear once. The serial communicator accepts only itself as peer (a copy).
  void exchange(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
                std::vector<std::vector<double>>& recv, int tag) const;
  /// The same with different peers to send to and to receive from.
  void exchange(const std::vector<int>& sendPeers, const std::vector<std::vector<double>>& send,
                const std::vector<int>& recvPeers, std::vector<std::vector<double>>& recv,
                int tag) const;

 private:
  int handle_ = -1;  ///< MPI_Comm_c2f of the communicator; −1: serial
  int rank_ = 0, size_ = 1;
};

}  // namespace shiprk::parallel
