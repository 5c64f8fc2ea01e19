// Rows in and out of the engine: the start from rows (any rank) and their contacts, owned rows
// and contacts for a checkpoint (by window of ids), exact contact sums, and the owned-coordinate
// seams of a minimiser.
#include <algorithm>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <utility>

#include "pardem/core/error.hpp"
#include "pardem/engine/engine.hpp"
#include "pardem/integrate/verlet.hpp"
#include "pardem/parallel/blocks.hpp"
#include "pardem/parallel/redistribute.hpp"

namespace pardem {

namespace {
// Rows and records travel to their owners in rounds of at most this many per rank
// (PARDEM_TEST_RECORD_ROUND=K: rounds of K, so that small tests take many, uneven rounds).
std::int64_t start_round() {
  const char* test_round = std::getenv("PARDEM_TEST_RECORD_ROUND");
  return test_round && std::atoll(test_round) > 0 ? std::atoll(test_round) : 1 << 18;
}
}  // namespace

// The store is sized once for what will arrive (counted first), then each round's received rows
// go straight into it: a start holds its input, the store and one round's copies, not the
// input's grouped and received copies beside the store (at N = 1e7 on 2 ranks that was a
// restart's peak: 3.85 GB per rank against 2.9 GB between steps). The store's order is then the
// rounds', not one exchange's: the first rebuild sorts the owned particles by key either way.
void Engine::fill_store(std::vector<ParticleRow>&& rows) {
  auto owner = [&](const ParticleRow& r) { return dec_->owner(r.pos); };
  std::vector<std::int64_t> count(static_cast<size_t>(comm_.size()), 0);
  for (const ParticleRow& r : rows) ++count[static_cast<size_t>(owner(r))];
  std::int64_t total = 0;
  for (std::int64_t c : comm_.alltoall_counts(count)) total += c;
  store_.resize(static_cast<Index>(total));
  store_.n_owned = static_cast<Index>(total);
  const std::int64_t n = static_cast<std::int64_t>(rows.size()), R = start_round();
  const std::int64_t rounds = comm_.max((n + R - 1) / R);
  Index at = 0;
  for (std::int64_t q = 0; q < rounds; ++q) {
    const auto first = rows.begin() + std::min(n, q * R), last = rows.begin() + std::min(n, (q + 1) * R);
    const std::vector<ParticleRow> mine = send_rows(comm_, std::vector<ParticleRow>(first, last), owner);
    for (const ParticleRow& r : mine) store_row(store_, at++, r);
  }
  if (at != store_.n_owned) throw Error("internal: the rows that arrived are not the rows counted");
  std::vector<ParticleRow>().swap(rows);
}

// Contacts read with the rows go to the owners of both their particles. Owners are found
// through a directory distributed by id blocks (no rank holds a global table). The records
// travel in rounds of at most kRound per rank (tagged twice, to the directory, then to the
// owners: five copies of a round in flight), so what a start holds besides its input and its
// result is bounded (~100 MB per rank): all at once, they were the peak memory of a restart at
// N = 1e7 (11.3 GB per rank against 3.3 GB in the step loop). A record whose ends a rank both
// owns reaches it twice: the copy for end b is dropped there.
template <class R>
std::vector<R> Engine::records_to_owners(const std::vector<HistoryRecord>& records) const {
  const int P = comm_.size();
  const std::int64_t N = total_particles_;
  struct Owner {
    GlobalId id;
    int rank;
  };
  std::vector<Owner> owned;
  for (Index i = 0; i < store_.n_owned; ++i) owned.push_back({store_.gid[i], comm_.rank()});
  const auto dir_in = send_rows(comm_, owned, [&](const Owner& o) { return block_of(o.id, N, P); });
  std::vector<Owner>().swap(owned);
  const std::int64_t begin = block_begin(N, P, comm_.rank());
  std::vector<int> owner_of(static_cast<size_t>(block_begin(N, P, comm_.rank() + 1) - begin), -1);
  for (const Owner& o : dir_in) owner_of[static_cast<size_t>(o.id - begin)] = o.rank;
  std::vector<GlobalId> mine(store_.gid.begin(), store_.gid.begin() + store_.n_owned);
  std::sort(mine.begin(), mine.end());
  auto own = [&](GlobalId id) { return std::binary_search(mine.begin(), mine.end(), id); };
  struct Tagged {
    HistoryRecord r;
    int end;
    int pad;
  };
  const std::int64_t kRound = start_round();
  const std::int64_t n = static_cast<std::int64_t>(records.size());
  const std::int64_t rounds = comm_.max((n + kRound - 1) / kRound);
  std::vector<R> here;
  here.reserve(static_cast<size_t>(n + n / 8));  // (about as many as came in: not regrown)
  for (std::int64_t round = 0; round < rounds; ++round) {
    std::vector<Tagged> tagged;  // each record to the directory blocks of a and of b
    for (std::int64_t q = round * kRound; q < std::min(n, (round + 1) * kRound); ++q) {
      tagged.push_back({records[static_cast<size_t>(q)], 0, 0});
      tagged.push_back({records[static_cast<size_t>(q)], 1, 0});
    }
    auto at_dir = send_rows(comm_, tagged, [&](const Tagged& t) { return block_of(t.end ? t.r.b : t.r.a, N, P); });
    std::vector<Tagged>().swap(tagged);
    // ... and on to the owner of that end.
    const auto got = send_rows(
        comm_, at_dir, [&](const Tagged& t) { return owner_of[static_cast<size_t>((t.end ? t.r.b : t.r.a) - begin)]; });
    std::vector<Tagged>().swap(at_dir);
    for (const Tagged& t : got) {
      if (t.end != 0 && own(t.r.a)) continue;
      if constexpr (R::kRolling)
        here.push_back(t.r);
      else
        here.push_back({t.r.a, t.r.b, t.r.xi, t.r.state});
    }
  }
  sort_unique(here);
  return here;
}
template std::vector<HistoryRecord> Engine::records_to_owners(const std::vector<HistoryRecord>&) const;
template std::vector<SpringRecord> Engine::records_to_owners(const std::vector<HistoryRecord>&) const;

namespace {

// Of the candidates 0..n-1 with keep(i): grouped by window key(i) / w, in key order within each
// (a counting sort, then a sort per window); start[k] is where window k begins. 4 bytes each.
template <class Key, class Keep>
void by_window(size_t n, std::int64_t w, Key key, Keep keep, std::vector<std::uint32_t>& index,
               std::vector<std::int64_t>& start) {
  std::int64_t windows = 0;
  for (size_t i = 0; i < n; ++i)
    if (keep(i)) windows = std::max<std::int64_t>(windows, key(i) / w + 1);
  start.assign(static_cast<size_t>(windows + 1), 0);
  for (size_t i = 0; i < n; ++i)
    if (keep(i)) ++start[static_cast<size_t>(key(i) / w + 1)];
  for (size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  std::vector<std::uint32_t>(static_cast<size_t>(start.back())).swap(index);  // (exactly)
  std::vector<std::int64_t> at(start.begin(), start.end() - 1);
  for (size_t i = 0; i < n; ++i)
    if (keep(i)) index[static_cast<size_t>(at[static_cast<size_t>(key(i) / w)]++)] = static_cast<std::uint32_t>(i);
  for (size_t k = 0; k + 1 < start.size(); ++k)
    std::sort(index.begin() + start[k], index.begin() + start[k + 1],
              [&](std::uint32_t x, std::uint32_t y) { return key(x) < key(y); });
}

// The engine's owned rows and touching contacts for a checkpoint, by window of ids: a window's
// rows (its contacts) are a range of the owned indices (the list entries that count) grouped by
// window and in id order (by writer: send_rows need not copy them), made once per checkpoint.
// Valid while the engine does not step.
class EngineRows final : public RowSource {
 public:
  EngineRows(const ParticleStore& store, const PairList& list) : store_(store), list_(list) {
    for (Index i = 0; i < store.n_owned; ++i) max_id_ = std::max<std::int64_t>(max_id_, store.gid[i]);
    for (size_t k = 0; k < list.size(); ++k) {
      if (!counts(k)) continue;
      ++contacts_;
      rolling_ = rolling_ || (list.rolling && (list.xr[k] != Vec3::Zero() || list.xo[k] != 0.0));
    }
  }
  std::int64_t particles() const override { return store_.n_owned; }
  std::int64_t max_id() const override { return max_id_; }
  std::int64_t contacts() const override { return contacts_; }
  bool rolling() const override { return rolling_; }
  void set_window(std::int64_t w) override {
    w_ = w;
    by_window(
        static_cast<size_t>(store_.n_owned), w, [&](size_t i) { return static_cast<std::int64_t>(store_.gid[i]); },
        [](size_t) { return true; }, rows_, row_start_);
    by_window(
        list_.size(), w, [&](size_t k) { return static_cast<std::int64_t>(lower_id(k)); },
        [&](size_t k) { return counts(k); }, pairs_, pair_start_);
  }
  void rows(std::int64_t lo, std::int64_t, std::vector<ParticleRow>& out) const override {
    const auto [b, e] = range(row_start_, lo);
    std::vector<ParticleRow> r;
    r.reserve(static_cast<size_t>(e - b));
    for (std::int64_t q = b; q < e; ++q)
      r.push_back(row_of_store(store_, static_cast<Index>(rows_[static_cast<size_t>(q)])));
    out.swap(r);
  }
  void contacts(std::int64_t lo, std::int64_t, std::vector<HistoryRecord>& out) const override {
    const auto [b, e] = range(pair_start_, lo);
    std::vector<HistoryRecord> r;
    r.reserve(static_cast<size_t>(e - b));
    for (std::int64_t q = b; q < e; ++q) r.push_back(history_of(list_, store_, pairs_[static_cast<size_t>(q)]));
    out.swap(r);
  }

 private:
  GlobalId lower_id(size_t k) const { return std::min(store_.gid[list_.lo[k]], store_.gid[list_.hi[k]]); }
  // Each touching contact once over all ranks: by the owner of its lower-id particle.
  bool counts(size_t k) const {
    const Index lo = list_.lo[k], hi = list_.hi[k];
    return (list_.state[k] & kTouching) && store_.owned(store_.gid[lo] < store_.gid[hi] ? lo : hi);
  }
  std::pair<std::int64_t, std::int64_t> range(const std::vector<std::int64_t>& start, std::int64_t lo) const {
    const size_t k = static_cast<size_t>(lo / w_);
    if (k + 1 >= start.size()) return {0, 0};
    return {start[k], start[k + 1]};
  }
  const ParticleStore& store_;
  const PairList& list_;
  std::int64_t max_id_ = -1, contacts_ = 0, w_ = 1;
  bool rolling_ = false;
  std::vector<std::uint32_t> rows_, pairs_;  // owned indices, list entries: by window, in id order
  std::vector<std::int64_t> row_start_, pair_start_;
};

}  // namespace

std::unique_ptr<RowSource> Engine::row_source() const { return std::make_unique<EngineRows>(store_, list_); }

ContactSums Engine::contact_sums() const {
  if (!tally_current_) throw Error("internal: contact_sums() needs a recorded force evaluation");
  std::vector<ExactAccumulator> acc(10);
  acc[0] = tally_.sums()[ContactTally::kElasticNormal];
  for (int k = 0; k < 9; ++k) acc[1 + k] = tally_.sums()[ContactTally::kStress + k];
  comm_.sum_inplace(acc);
  ContactSums s;
  s.elastic_normal = acc[0].value();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) s.virial(a, b) = acc[1 + 3 * a + b].value();
  s.contacts = comm_.sum(tally_.contacts());
  return s;
}

std::vector<GlobalId> Engine::owned_ids() const {
  return std::vector<GlobalId>(store_.gid.begin(), store_.gid.begin() + store_.n_owned);
}

std::vector<double> Engine::owned_positions() const {
  std::vector<double> x(3 * static_cast<size_t>(store_.n_owned));
  for (Index i = 0; i < store_.n_owned; ++i) {
    const Vec3 p = box_.position(store_.pos[i]);
    for (int a = 0; a < 3; ++a) x[3 * static_cast<size_t>(i) + a] = p[a];
  }
  return x;
}

std::vector<double> Engine::owned_forces() const {
  std::vector<double> f(3 * static_cast<size_t>(store_.n_owned));
  for (Index i = 0; i < store_.n_owned; ++i)
    for (int a = 0; a < 3; ++a) f[3 * static_cast<size_t>(i) + a] = store_.force(i)[a];
  return f;
}

void Engine::set_owned_positions(const std::vector<double>& x) {
  if (x.size() != 3 * static_cast<size_t>(store_.n_owned))
    throw Error("internal: set_owned_positions: not n_owned x 3 values");
  for (Index i = 0; i < store_.n_owned; ++i) {
    const size_t k = 3 * static_cast<size_t>(i);
    store_.pos[i] = box_.fixed(Vec3(x[k], x[k + 1], x[k + 2]));
  }
}

void Engine::displace_owned(const std::vector<double>& dx) {
  if (dx.size() != 3 * static_cast<size_t>(store_.n_owned))
    throw Error("internal: displace_owned: not n_owned x 3 values");
  for (Index i = 0; i < store_.n_owned; ++i)
    for (int a = 0; a < 3; ++a)
      store_.pos[i].c[a] = fixed_advance(store_.pos[i].c[a], dx[3 * static_cast<size_t>(i) + a], box_.to_fixed(a));
}

void Engine::refresh() {
  if (rebuild_due(comm_.max(max_displacement(store_, box_)))) rebuild(true, false);
}

}  // namespace pardem
