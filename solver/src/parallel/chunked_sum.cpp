// The distributed chunked sum: its set-up (who sums which chunk, who sends which terms) and the
// gather of the partials.
#include "parallel/chunked_sum.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

namespace shiprk::parallel {

ChunkGrid ChunkGrid::fixedSize(std::size_t n, std::size_t chunk) {
  if (chunk == 0) throw std::invalid_argument("ChunkGrid::fixedSize: chunk must be positive");
  const std::size_t nc = (n + chunk - 1) / chunk;
  std::vector<std::size_t> b(nc + 1);
  for (std::size_t c = 0; c <= nc; ++c) b[c] = std::min(n, c * chunk);
  ChunkGrid g;
  g.bounds_ = std::move(b);
  return g;
}

ChunkGrid ChunkGrid::evenSplit(std::size_t n, std::size_t k) {
  if (k == 0) throw std::invalid_argument("ChunkGrid::evenSplit: k must be positive");
  std::vector<std::size_t> b(k + 1);
  for (std::size_t c = 0; c <= k; ++c) b[c] = n * c / k;
  ChunkGrid g;
  g.bounds_ = std::move(b);
  return g;
}

void addInChunkOrder(std::size_t chunks, int width, const double* partial, double* out) {
  const std::size_t w = static_cast<std::size_t>(width);
  for (std::size_t k = 0; k < w; ++k) out[k] = 0.0;
  for (std::size_t c = 0; c < chunks; ++c)
    for (std::size_t k = 0; k < w; ++k) out[k] += partial[c * w + k];
}

IndexOwnership IndexOwnership::contiguous(const std::vector<std::size_t>& start) {
  if (start.size() < 2) throw std::invalid_argument("IndexOwnership: at least one rank");
  std::vector<std::vector<Interval>> per(start.size() - 1);
  for (std::size_t r = 0; r + 1 < start.size(); ++r)
    if (start[r + 1] > start[r]) per[r].push_back({start[r], start[r + 1]});
  return IndexOwnership(std::move(per));
}

IndexOwnership::IndexOwnership(std::vector<std::vector<Interval>> perRank)
    : perRank_(std::move(perRank)) {
  for (std::size_t r = 0; r < perRank_.size(); ++r)
    for (const Interval& iv : perRank_[r]) {
      if (!(iv.end > iv.begin)) throw std::invalid_argument("IndexOwnership: an empty interval");
      flat_.push_back(iv);
      flatRank_.push_back(static_cast<int>(r));
    }
  std::vector<std::size_t> order(flat_.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return flat_[a].begin < flat_[b].begin; });
  std::vector<Interval> f;
  std::vector<int> fr;
  for (const std::size_t k : order) f.push_back(flat_[k]), fr.push_back(flatRank_[k]);
  flat_.swap(f);
  flatRank_.swap(fr);
  std::size_t at = 0;
  for (const Interval& iv : flat_) {
    if (iv.begin != at)
      throw std::invalid_argument("IndexOwnership: the intervals do not cover [0, n) once (at " +
                                  std::to_string(at) + ")");
    at = iv.end;
  }
  extent_ = at;
}

int IndexOwnership::owner(std::size_t i) const {
  const auto it = std::upper_bound(flat_.begin(), flat_.end(), i,
                                   [](std::size_t v, const Interval& iv) { return v < iv.begin; });
  if (it == flat_.begin() || i >= extent_)
    throw std::out_of_range("IndexOwnership::owner: index outside [0, n)");
  return flatRank_[static_cast<std::size_t>(it - flat_.begin()) - 1];
}

ChunkedSum::ChunkedSum(const Communicator& comm, const ChunkGrid& grid,
                       const IndexOwnership& owners, int width)
    : comm_(comm), grid_(grid), width_(width) {
  if (width < 1 || width > kMaxWidth)
    throw std::invalid_argument("ChunkedSum: width must be 1 … 8");
  if (owners.extent() != grid.extent() || owners.ranks() != comm.size())
    throw std::invalid_argument(
        "ChunkedSum: the ownership must cover the grid's indices over the communicator's ranks");
  const int me = comm.rank();
  const std::size_t nc = grid.chunks(), w = static_cast<std::size_t>(width);
  const std::vector<Interval>& flat = owners.sortedIntervals();
  const std::vector<int>& flatRank = owners.sortedRanks();
  homeOf_.assign(nc, -1);
  std::map<int, std::size_t> recvCount;
  pieceStart_.push_back(0);
  std::size_t j = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t b = grid.begin(c), e = grid.end(c);
    if (b == e) continue;
    while (flat[j].end <= b) ++j;
    std::vector<Piece> here;
    for (std::size_t q = j; q < flat.size() && flat[q].begin < e; ++q)
      here.push_back({c, std::max(b, flat[q].begin), std::min(e, flat[q].end), flatRank[q]});
    const int home = here.front().rank;
    homeOf_[c] = home;
    bool cut = false;
    for (const Piece& p : here) cut = cut || p.rank != home;
    cut_ += cut;
    if (home == me) {
      homed_.push_back(c);
      for (const Piece& p : here) {
        pieces_.push_back(p);
        if (p.rank != me) recvCount[p.rank] += (p.end - p.begin) * w;
      }
      pieceStart_.push_back(pieces_.size());
    } else {
      for (Piece p : here)
        if (p.rank == me) {
          p.rank = home;
          sends_.push_back(p);
        }
    }
  }
  // Sends grouped by destination, each group in (chunk, index) order: the order the home reads
  // them in.
  std::stable_sort(sends_.begin(), sends_.end(),
                   [](const Piece& a, const Piece& b) { return a.rank < b.rank; });
  sendOffset_.push_back(0);
  for (const Piece& p : sends_) {
    if (sendPeers_.empty() || sendPeers_.back() != p.rank) {
      sendPeers_.push_back(p.rank);
      sendOffset_.push_back(sendOffset_.back());
    }
    sendOffset_.back() += (p.end - p.begin) * w;
  }
  for (const auto& [rank, count] : recvCount) {
    recvPeers_.push_back(rank);
    recvCount_.push_back(count);
  }
  for (int r = 0; r < comm.size(); ++r)
    for (std::size_t c = 0; c < nc; ++c)
      if (homeOf_[c] == r) gatherOrder_.push_back(c);
}

std::size_t ChunkedSum::recvIndex(int rank) const {
  const auto it = std::lower_bound(recvPeers_.begin(), recvPeers_.end(), rank);
  return static_cast<std::size_t>(it - recvPeers_.begin());
}

std::vector<double> ChunkedSum::gatherAndAdd(const std::vector<double>& mine) const {
  const std::size_t nc = grid_.chunks(), w = static_cast<std::size_t>(width_);
  const std::vector<double> all = comm_.allGather(mine);
  std::vector<double> partial(nc * w, 0.0);  // empty chunks add 0.0, as in the serial sum
  for (std::size_t q = 0; q < gatherOrder_.size(); ++q)
    for (std::size_t k = 0; k < w; ++k) partial[gatherOrder_[q] * w + k] = all[q * w + k];
  std::vector<double> out(w);
  addInChunkOrder(nc, width_, partial.data(), out.data());
  return out;
}

}  // namespace shiprk::parallel
