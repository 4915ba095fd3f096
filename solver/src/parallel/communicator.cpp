// MPI behind the Communicator; the serial stand-in where the build has no MPI.
#include "parallel/communicator.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

#ifdef SHIPRK_HAVE_MPI
#include <mpi.h>
#endif

#include "shiprk/solver.hpp"

namespace shiprk::parallel {

namespace {

/// The serial exchange: a copy to oneself (rank 0).
void serialExchange(const std::vector<int>& sendPeers, const std::vector<std::vector<double>>& send,
                    const std::vector<int>& recvPeers, std::vector<std::vector<double>>& recv) {
  for (std::size_t k = 0; k < recvPeers.size(); ++k) {
    const auto it = std::find(sendPeers.begin(), sendPeers.end(), recvPeers[k]);
    if (recvPeers[k] != 0 || it == sendPeers.end())
      throw std::logic_error("Communicator::exchange: the serial communicator has one rank");
    recv[k] = send[static_cast<std::size_t>(it - sendPeers.begin())];
  }
}

}  // namespace

#ifdef SHIPRK_HAVE_MPI

namespace {

MPI_Comm comm(int handle) { return MPI_Comm_f2c(handle); }

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

template <class T>
std::vector<T> gatherv(int handle, int size, const std::vector<T>& mine, MPI_Datatype type) {
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(size), displs(size);
  check(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm(handle)), "MPI_Allgather");
  int total = 0;
  for (int r = 0; r < size; ++r) displs[r] = total, total += counts[r];
  std::vector<T> out(static_cast<std::size_t>(total));
  check(MPI_Allgatherv(mine.data(), n, type, out.data(), counts.data(), displs.data(), type,
                       comm(handle)),
        "MPI_Allgatherv");
  return out;
}

}  // namespace

bool haveMpi() { return true; }

Environment::Environment(int* argc, char*** argv) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised) return;
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  finalize_ = true;
}

Environment::~Environment() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (finalize_ && !finalised) MPI_Finalize();
}

Communicator Communicator::world() {
  Communicator c;
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (!initialised || finalised) return c;
  c.handle_ = static_cast<int>(MPI_Comm_c2f(MPI_COMM_WORLD));
  MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
  return c;
}

Communicator Communicator::firstRanks(int n) const {
  if (n < 1 || n > size_) throw std::invalid_argument("Communicator::firstRanks: no such ranks");
  if (n == size_) return *this;
  MPI_Comm sub = MPI_COMM_NULL;
  check(MPI_Comm_split(comm(handle_), rank_ < n ? 0 : MPI_UNDEFINED, rank_, &sub),
        "MPI_Comm_split");
  Communicator c;
  if (sub == MPI_COMM_NULL) return c;
  c.handle_ = static_cast<int>(MPI_Comm_c2f(sub));
  MPI_Comm_rank(sub, &c.rank_);
  MPI_Comm_size(sub, &c.size_);
  return c;
}

void Communicator::barrier() const {
  if (handle_ >= 0) check(MPI_Barrier(comm(handle_)), "MPI_Barrier");
}

std::vector<double> Communicator::allGather(const std::vector<double>& mine) const {
  if (handle_ < 0) return mine;
  return gatherv(handle_, size_, mine, MPI_DOUBLE);
}

std::vector<std::int64_t> Communicator::allGather(const std::vector<std::int64_t>& mine) const {
  if (handle_ < 0) return mine;
  return gatherv(handle_, size_, mine, MPI_INT64_T);
}

double Communicator::max(double v) const {
  if (handle_ < 0) return v;
  double out = v;
  check(MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, comm(handle_)), "MPI_Allreduce");
  return out;
}

double Communicator::min(double v) const {
  if (handle_ < 0) return v;
  double out = v;
  check(MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MIN, comm(handle_)), "MPI_Allreduce");
  return out;
}

std::int64_t Communicator::sum(std::int64_t v) const {
  if (handle_ < 0) return v;
  std::int64_t out = v;
  check(MPI_Allreduce(&v, &out, 1, MPI_INT64_T, MPI_SUM, comm(handle_)), "MPI_Allreduce");
  return out;
}

void Communicator::exchange(const std::vector<int>& sendPeers,
                            const std::vector<std::vector<double>>& send,
                            const std::vector<int>& recvPeers,
                            std::vector<std::vector<double>>& recv, int tag) const {
  if (handle_ < 0) return serialExchange(sendPeers, send, recvPeers, recv);
  std::vector<MPI_Request> req(sendPeers.size() + recvPeers.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < recvPeers.size(); ++i)
    check(MPI_Irecv(recv[i].data(), static_cast<int>(recv[i].size()), MPI_DOUBLE, recvPeers[i], tag,
                    comm(handle_), &req[k++]),
          "MPI_Irecv");
  for (std::size_t i = 0; i < sendPeers.size(); ++i)
    check(MPI_Isend(send[i].data(), static_cast<int>(send[i].size()), MPI_DOUBLE, sendPeers[i], tag,
                    comm(handle_), &req[k++]),
          "MPI_Isend");
  check(MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
}

#else  // no MPI: the serial communicator only

bool haveMpi() { return false; }

Environment::Environment(int*, char***) {}
Environment::~Environment() {}

Communicator Communicator::world() { return Communicator(); }
Communicator Communicator::firstRanks(int n) const {
  if (n != 1) throw std::invalid_argument("Communicator::firstRanks: the serial one has one rank");
  return *this;
}
void Communicator::barrier() const {}
std::vector<double> Communicator::allGather(const std::vector<double>& mine) const { return mine; }
std::vector<std::int64_t> Communicator::allGather(const std::vector<std::int64_t>& mine) const {
  return mine;
}
double Communicator::max(double v) const { return v; }
double Communicator::min(double v) const { return v; }
std::int64_t Communicator::sum(std::int64_t v) const { return v; }

void Communicator::exchange(const std::vector<int>& sendPeers,
                            const std::vector<std::vector<double>>& send,
                            const std::vector<int>& recvPeers,
                            std::vector<std::vector<double>>& recv, int) const {
  serialExchange(sendPeers, send, recvPeers, recv);
}

#endif

void Communicator::exchange(const std::vector<int>& peers,
                            const std::vector<std::vector<double>>& send,
                            std::vector<std::vector<double>>& recv, int tag) const {
  exchange(peers, send, peers, recv, tag);
}

}  // namespace shiprk::parallel

namespace shiprk {

#ifdef SHIPRK_HAVE_MPI
MpiSession::MpiSession(int* argc, char*** argv) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised) return;
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) == MPI_SUCCESS) finalize_ = true;
}
MpiSession::~MpiSession() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (finalize_ && !finalised) MPI_Finalize();
}
void mpiAbort(int code) {
  if (mpiSize() > 1) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}
#else
MpiSession::MpiSession(int*, char***) {}
MpiSession::~MpiSession() {}
void mpiAbort(int code) { std::exit(code); }
#endif

int mpiRank() { return parallel::Communicator::world().rank(); }
int mpiSize() { return parallel::Communicator::world().size(); }
void mpiBarrier() { parallel::Communicator::world().barrier(); }

}  // namespace shiprk
