// Rows in and out of the engine: the start from rows (any rank) and their contacts, owned rows
// and contacts for a checkpoint, exact contact sums, and the owned-coordinate seams of a minimiser.
#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "pardem/core/error.hpp"
#include "pardem/engine/engine.hpp"
#include "pardem/integrate/verlet.hpp"
#include "pardem/parallel/blocks.hpp"
#include "pardem/parallel/redistribute.hpp"

namespace pardem {

// The rows are freed once grouped for sending (moved in): the caller's, the grouped and the received
// copies beside the store were a restart's peak memory (4.1 GB per rank at N = 1e7 on 2 ranks).
void Engine::fill_store(std::vector<ParticleRow>&& rows) {
  const auto mine = send_rows(comm_, std::move(rows), [&](const ParticleRow& r) { return dec_->owner(r.pos); });
  store_.resize(static_cast<Index>(mine.size()));
  store_.n_owned = static_cast<Index>(mine.size());
  for (size_t k = 0; k < mine.size(); ++k) store_row(store_, static_cast<Index>(k), mine[k]);
}

// Contacts read with the rows go to the owners of both their particles. Owners are found
// through a directory distributed by id blocks (no rank holds a global table). The records
// travel in rounds of at most kRound per rank (tagged twice, to the directory, then to the
// owners: five copies of a round in flight), so what a start holds besides its input and its
// result is bounded (~100 MB per rank): all at once, they were the peak memory of a restart at
// N = 1e7 (11.3 GB per rank against 3.3 GB in the step loop). A record whose ends a rank both
// owns reaches it twice: the copy for end b is dropped there.
std::vector<HistoryRecord> Engine::records_to_owners(const std::vector<HistoryRecord>& records) const {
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
  // (PARDEM_TEST_RECORD_ROUND=K: rounds of K, so that small tests take many, uneven rounds)
  const char* test_round = std::getenv("PARDEM_TEST_RECORD_ROUND");
  const std::int64_t kRound = test_round && std::atoll(test_round) > 0 ? std::atoll(test_round) : 1 << 18;
  const std::int64_t n = static_cast<std::int64_t>(records.size());
  const std::int64_t rounds = comm_.max((n + kRound - 1) / kRound);
  std::vector<HistoryRecord> here;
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
    for (const Tagged& t : got)
      if (t.end == 0 || !own(t.r.a)) here.push_back(t.r);
  }
  sort_unique(here);
  return here;
}

std::vector<ParticleRow> Engine::owned_rows() const {
  std::vector<ParticleRow> rows(static_cast<size_t>(store_.n_owned));
  for (Index i = 0; i < store_.n_owned; ++i) rows[static_cast<size_t>(i)] = row_of_store(store_, i);
  return rows;
}

std::vector<HistoryRecord> Engine::owned_contacts() const {
  std::vector<HistoryRecord> records;
  for (size_t k = 0; k < list_.size(); ++k) {
    if (!(list_.state[k] & kTouching)) continue;
    const Index lo = list_.lo[k], hi = list_.hi[k];
    if (!store_.owned(store_.gid[lo] < store_.gid[hi] ? lo : hi)) continue;
    records.push_back(history_of(list_, store_, k));
  }
  return records;
}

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
