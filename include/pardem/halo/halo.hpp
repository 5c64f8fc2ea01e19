#pragma once
// Ghost particles and migration between ranks.
// At a neighbor-list rebuild: owned particles that left this rank's region move to their new
// owner together with the history of their contacts (migrate), then every owned particle within
// the halo width of another rank's region is copied there as a ghost (build_ghosts), and the
// send lists are kept. Every other step, forward() replays the lists to refresh the ghosts'
// positions and velocities. Ghosts carry their owner's coordinates unchanged: with fixed-point
// positions the periodic image is implicit, so the same code serves a rank that is its own
// periodic neighbor and a single rank.
#include <array>
#include <cstdint>
#include <vector>

#include "pardem/decomposition/decomposition.hpp"
#include "pardem/parallel/comm.hpp"
#include "pardem/particles/history_record.hpp"
#include "pardem/particles/particle_store.hpp"

namespace pardem {

struct HaloStats {
  std::int64_t ghosts = 0, migrated = 0, bytes_forward = 0, messages = 0;
};

class Halo {
 public:
  Halo(const Comm& comm, const Decomposition& dec);

  // Ghosts must have been dropped. `records` holds this rank's contact histories; the records of
  // leaving particles are sent along, the arriving ones appended (duplicates are possible).
  template <class R>  // HistoryRecord or SpringRecord
  void migrate(ParticleStore& s, std::vector<R>& records);
  // `halo`: ghost layer width per axis as a fraction of the box.
  void build_ghosts(ParticleStore& s, const std::array<double, 3>& halo);
  void forward(ParticleStore& s, bool friction);

  const HaloStats& stats() const { return stats_; }
  size_t bytes() const;  // the send lists and the message buffers
  // The counters of a halo this one replaces (a new decomposition): they count over the run.
  void carry_stats(const HaloStats& from) { stats_ = from; }

 private:
  // Sends send[k] to neighbor k and receives recv[k] from it (sizes exchanged first).
  void exchange(std::vector<std::vector<char>>& send, std::vector<std::vector<char>>& recv, int tag);

  const Comm& comm_;
  const Decomposition& dec_;
  std::vector<int> nbr_;                       // neighbor ranks
  std::vector<std::vector<Index>> send_list_;  // per neighbor: owned indices sent as ghosts
  std::vector<Index> recv_begin_, recv_count_;
  std::vector<std::vector<char>> sbuf_, rbuf_;
  std::vector<MPI_Request> requests_;
  HaloStats stats_;
};

}  // namespace pardem
