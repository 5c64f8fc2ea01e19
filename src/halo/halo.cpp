#include "pardem/halo/halo.hpp"

#include <algorithm>
#include <unordered_map>

#include "pardem/core/error.hpp"
#include "pardem/core/memory.hpp"
#include "pardem/core/log.hpp"

namespace pardem {

size_t Halo::bytes() const {
  return bytes_of(nbr_) + bytes_of(send_list_) + bytes_of(recv_begin_) + bytes_of(recv_count_) + bytes_of(sbuf_) +
         bytes_of(rbuf_) + bytes_of(requests_);
}

namespace {
enum Tag { kTagSize = 100, kTagMigrate = 200, kTagRecords = 300, kTagBorder = 400, kTagForward = 500 };
}

Halo::Halo(const Comm& comm, const Decomposition& dec) : comm_(comm), dec_(dec), nbr_(dec.neighbor_ranks()) {
  send_list_.resize(nbr_.size());
  recv_begin_.assign(nbr_.size(), 0);
  recv_count_.assign(nbr_.size(), 0);
  sbuf_.resize(nbr_.size());
  rbuf_.resize(nbr_.size());
}

void Halo::exchange(std::vector<std::vector<char>>& send, std::vector<std::vector<char>>& recv, int tag) {
  const size_t n = nbr_.size();
  std::vector<std::uint64_t> ssize(n), rsize(n);
  std::vector<MPI_Request> req;
  req.reserve(2 * n);
  for (size_t k = 0; k < n; ++k) {
    ssize[k] = send[k].size();
    req.emplace_back();
    MPI_Irecv(&rsize[k], 1, MPI_UINT64_T, nbr_[k], kTagSize + tag, comm_.raw(), &req.back());
    req.emplace_back();
    MPI_Isend(&ssize[k], 1, MPI_UINT64_T, nbr_[k], kTagSize + tag, comm_.raw(), &req.back());
  }
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
  req.clear();
  for (size_t k = 0; k < n; ++k) {
    recv[k].resize(rsize[k]);
    req.emplace_back();
    MPI_Irecv(recv[k].data(), static_cast<int>(rsize[k]), MPI_BYTE, nbr_[k], tag, comm_.raw(), &req.back());
    req.emplace_back();
    MPI_Isend(send[k].data(), static_cast<int>(ssize[k]), MPI_BYTE, nbr_[k], tag, comm_.raw(), &req.back());
  }
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
  stats_.messages += static_cast<std::int64_t>(2 * n);
}

template <class R>
void Halo::migrate(ParticleStore& s, std::vector<R>& records) {
  const size_t n = nbr_.size();
  const int me = comm_.rank();
  std::vector<std::vector<char>> out(n), in(n), rout(n), rin(n);
  std::unordered_map<GlobalId, int> leaving;  // gid -> neighbor slot
  std::vector<Index> keep;
  keep.reserve(static_cast<size_t>(s.n_owned));
  for (Index i = 0; i < s.n_owned; ++i) {
    const int o = dec_.owner(s.pos[i]);
    if (o == me) {
      keep.push_back(i);
      continue;
    }
    auto it = std::find(nbr_.begin(), nbr_.end(), o);
    if (it == nbr_.end()) {
      throw NumericalError(
          format("particle %u moved from rank %d's region past the neighboring "
                 "regions (now owned by rank %d) between two neighbor-list "
                 "rebuilds: it is far too fast for the time step",
                 s.gid[i], me, o));
    }
    const int slot = static_cast<int>(it - nbr_.begin());
    leaving[s.gid[i]] = slot;
    s.pack(i, kExchange, out[slot]);
  }
  // A record goes wherever one of its particles goes (possibly two places).
  for (const R& r : records) {
    int sa = -1, sb = -1;
    if (auto it = leaving.find(r.a); it != leaving.end()) sa = it->second;
    if (auto it = leaving.find(r.b); it != leaving.end()) sb = it->second;
    if (sa >= 0) {
      const char* p = reinterpret_cast<const char*>(&r);
      rout[sa].insert(rout[sa].end(), p, p + sizeof(R));
    }
    if (sb >= 0 && sb != sa) {
      const char* p = reinterpret_cast<const char*>(&r);
      rout[sb].insert(rout[sb].end(), p, p + sizeof(R));
    }
  }
  exchange(out, in, kTagMigrate);
  exchange(rout, rin, kTagRecords);

  stats_.migrated += static_cast<std::int64_t>(s.n_owned) - static_cast<std::int64_t>(keep.size());
  if (keep.size() != static_cast<size_t>(s.n_owned)) s.permute_owned(keep);
  const size_t bytes = s.packed_size(kExchange);
  for (size_t k = 0; k < n; ++k) {
    const size_t count = in[k].size() / bytes;
    Index at = s.n_owned;
    s.resize(at + static_cast<Index>(count));
    s.n_owned = at + static_cast<Index>(count);
    for (size_t q = 0; q < count; ++q) s.unpack(at + static_cast<Index>(q), kExchange, in[k].data() + q * bytes);
    const size_t nrec = rin[k].size() / sizeof(R);
    const R* rp = reinterpret_cast<const R*>(rin[k].data());
    records.insert(records.end(), rp, rp + nrec);
  }
}
template void Halo::migrate(ParticleStore& s, std::vector<HistoryRecord>& records);
template void Halo::migrate(ParticleStore& s, std::vector<SpringRecord>& records);

void Halo::build_ghosts(ParticleStore& s, const std::array<double, 3>& halo) {
  dec_.check_halo(halo);
  const size_t n = nbr_.size();
  std::vector<std::vector<char>> out(n), in(n);
  for (auto& l : send_list_) l.clear();
  std::vector<int> targets;
  for (Index i = 0; i < s.n_owned; ++i) {
    targets.clear();
    dec_.halo_ranks(s.pos[i], halo, targets);
    for (int r : targets) {
      const size_t slot = static_cast<size_t>(std::find(nbr_.begin(), nbr_.end(), r) - nbr_.begin());
      send_list_[slot].push_back(i);
      s.pack(i, kBorder, out[slot]);
    }
  }
  exchange(out, in, kTagBorder);
  const size_t bytes = s.packed_size(kBorder);
  Index at = s.n_owned;
  for (size_t k = 0; k < n; ++k) {
    const Index count = static_cast<Index>(in[k].size() / bytes);
    recv_begin_[k] = at;
    recv_count_[k] = count;
    s.resize(at + count);
    for (Index q = 0; q < count; ++q) s.unpack(at + q, kBorder, in[k].data() + static_cast<size_t>(q) * bytes);
    at += count;
  }
  stats_.ghosts = s.n_ghost();
}

void Halo::forward(ParticleStore& s, bool friction) {
  const unsigned groups = kForward | (friction ? kForwardFriction : 0u);
  const size_t bytes = s.packed_size(groups);
  const size_t n = nbr_.size();
  std::vector<MPI_Request>& req = requests_;  // kept between steps: no allocation per step
  req.clear();
  for (size_t k = 0; k < n; ++k) {
    rbuf_[k].resize(static_cast<size_t>(recv_count_[k]) * bytes);
    req.emplace_back();
    MPI_Irecv(rbuf_[k].data(), static_cast<int>(rbuf_[k].size()), MPI_BYTE, nbr_[k], kTagForward, comm_.raw(),
              &req.back());
  }
  for (size_t k = 0; k < n; ++k) {
    s.pack_list(send_list_[k], groups, sbuf_[k]);
    req.emplace_back();
    MPI_Isend(sbuf_[k].data(), static_cast<int>(sbuf_[k].size()), MPI_BYTE, nbr_[k], kTagForward, comm_.raw(),
              &req.back());
    stats_.bytes_forward += static_cast<std::int64_t>(sbuf_[k].size());
  }
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
  for (size_t k = 0; k < n; ++k) s.unpack_range(recv_begin_[k], recv_count_[k], groups, rbuf_[k].data());
  stats_.messages += static_cast<std::int64_t>(2 * n);
}

}  // namespace pardem
