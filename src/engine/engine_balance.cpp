// Load balance: the force-loop work per rank measured at each rebuild, the switch to a new
// decomposition (every particle and its contacts to its new owner, wherever that is), and the
// rebalancing of a graph partition when the work is too uneven.
#include <algorithm>

#include "pardem/core/error.hpp"
#include "pardem/engine/engine.hpp"
#include "pardem/parallel/redistribute.hpp"

namespace pardem {

void Engine::switch_decomposition(std::unique_ptr<Decomposition> next) {
  move_to(std::move(next));
  rebuild(true, true);
}

// Every owned particle (its whole state, keys and references included) and the contacts it
// takes part in go to its owner under `next`. Ghosts and the pair list are left for a rebuild.
void Engine::move_to(std::unique_ptr<Decomposition> next) {
  records_.clear();
  extract_history(list_, store_, records_);
  store_.drop_ghosts();
  const size_t P = static_cast<size_t>(comm_.size());
  std::vector<int> dest(static_cast<size_t>(store_.n_owned));
  std::vector<std::int64_t> send_bytes(P, 0);
  const size_t bytes = store_.packed_size(kExchange);
  for (Index i = 0; i < store_.n_owned; ++i) {
    dest[static_cast<size_t>(i)] = next->owner(store_.pos[i]);
    send_bytes[static_cast<size_t>(dest[static_cast<size_t>(i)])] += static_cast<std::int64_t>(bytes);
    if (dest[static_cast<size_t>(i)] != comm_.rank()) ++moved_;
  }
  std::vector<Index> order(dest.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<Index>(k);
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return dest[a] < dest[b]; });
  std::vector<char> out;
  out.reserve(order.size() * bytes);
  for (Index i : order) store_.pack(i, kExchange, out);
  // A record goes with each of its particles that this rank owns.
  std::vector<std::pair<GlobalId, int>> to;
  for (Index i = 0; i < store_.n_owned; ++i) to.push_back({store_.gid[i], dest[static_cast<size_t>(i)]});
  std::sort(to.begin(), to.end());
  auto dest_of = [&](GlobalId id) {
    const auto it = std::lower_bound(to.begin(), to.end(), std::make_pair(id, -1));
    return it != to.end() && it->first == id ? it->second : -1;
  };
  struct Tagged {
    HistoryRecord r;
    int dest;
    int pad;
  };
  std::vector<Tagged> tagged;
  for (const HistoryRecord& r : records_) {
    const int da = dest_of(r.a), db = dest_of(r.b);
    if (da >= 0) tagged.push_back({r, da, 0});
    if (db >= 0 && db != da) tagged.push_back({r, db, 0});
  }
  const std::vector<std::int64_t> recv_bytes = comm_.alltoall_counts(send_bytes);
  std::int64_t total = 0;
  for (std::int64_t b : recv_bytes) total += b;
  std::vector<char> in(static_cast<size_t>(total));
  comm_.alltoallv_bytes(out.data(), send_bytes, in.data(), recv_bytes);
  const Index n = static_cast<Index>(static_cast<size_t>(total) / bytes);
  store_.resize(n);
  store_.n_owned = n;
  for (Index i = 0; i < n; ++i) store_.unpack(i, kExchange, in.data() + static_cast<size_t>(i) * bytes);
  records_.clear();
  for (const Tagged& t : send_rows(comm_, tagged, [](const Tagged& t) { return t.dest; })) records_.push_back(t.r);
  records_pending_ = true;
  const HaloStats kept = halo_->stats();
  halo_.reset();
  dec_ = std::move(next);
  halo_ = std::make_unique<Halo>(comm_, *dec_);
  halo_->carry_stats(kept);
}

// Collective, at the end of every rebuild: the largest and the mean pair-list size over ranks
// (the force loop's work until the next rebuild).
void Engine::measure_work() {
  const std::int64_t mine = work();
  work_max_now_ = static_cast<double>(comm_.max(mine));
  work_mean_now_ = static_cast<double>(comm_.sum(mine)) / comm_.size();
}

double Engine::work_imbalance() const { return work_mean_sum_ > 0 ? work_max_sum_ / work_mean_sum_ : 1.0; }

double Engine::work_imbalance_now() const { return work_mean_now_ > 0 ? work_max_now_ / work_mean_now_ : 1.0; }

// At a rebuild of the step loop: when max/mean work exceeds the threshold, a decomposition that
// can rebalance (a graph partition) is recomputed with each particle's pair-list entries as its
// work, and the particles move to it. The state is that of the rebuild just made (keys and
// references included), so the rebuild after the move gives the same list: same bits.
void Engine::maybe_rebalance() {
  const double threshold = config_.rebalance_threshold;
  if (!(threshold > 0) || work_imbalance_now() <= threshold) return;
  const double t0 = wall_seconds();
  std::vector<std::int64_t> w(static_cast<size_t>(store_.n_owned), 0);
  for (size_t k = 0; k < list_.size(); ++k) {
    if (list_.lo[k] < store_.n_owned) ++w[static_cast<size_t>(list_.lo[k])];
    if (list_.hi[k] < store_.n_owned) ++w[static_cast<size_t>(list_.hi[k])];
  }
  std::unique_ptr<Decomposition> next = dec_->rebalanced(comm_, store_.pos.data(), w.data(), store_.n_owned);
  if (!next) return;
  move_to(std::move(next));
  rebuild(false, true);
  --rebuilds_;  // the same rebuild again, on the new decomposition: counted once
  ++rebalances_;
  rebalance_seconds_ += comm_.max(wall_seconds() - t0);
}

std::int64_t Engine::particles_moved() const { return comm_.sum(moved_); }

}  // namespace pardem
