#include "id_sort.hpp"

#include <climits>

#include "pardem/core/error.hpp"

namespace pardem::io {

namespace {

// Samples a rank sends: enough for splitters within a small fraction of a share when P is small,
// at most kAllSamples in all (every rank holds them all).
constexpr std::int64_t kAllSamples = std::int64_t{1} << 18;

struct Sample {
  GlobalId id;
  std::int64_t weight;  // the rows of the rank that drew it: each stands for weight / S rows
};

}  // namespace

IdSplit IdSplit::of(const Comm& comm, const std::vector<AtomRow>& rows) {
  IdSplit split;
  const std::int64_t p = comm.size();
  if (p == 1) return split;
  const std::int64_t s = std::max<std::int64_t>(1, std::min<std::int64_t>(64 * p, kAllSamples / p));
  const std::int64_t n = static_cast<std::int64_t>(rows.size());
  std::vector<Sample> mine;
  for (std::int64_t j = 0; n > 0 && j < s; ++j)
    mine.push_back({rows[static_cast<size_t>((2 * j + 1) * n / (2 * s))].id, n});
  const int bytes = static_cast<int>(mine.size() * sizeof(Sample));
  std::vector<int> counts(static_cast<size_t>(p)), displs(counts.size());
  MPI_Allgather(&bytes, 1, MPI_INT, counts.data(), 1, MPI_INT, comm.raw());
  int total = 0;
  for (size_t r = 0; r < counts.size(); ++r) {
    displs[r] = total;
    total += counts[r];
  }
  std::vector<Sample> all(static_cast<size_t>(total) / sizeof(Sample));
  MPI_Allgatherv(mine.data(), bytes, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, comm.raw());
  std::sort(all.begin(), all.end(), [](const Sample& a, const Sample& b) { return a.id < b.id; });
  std::int64_t weight = 0;  // in rows times s
  for (const Sample& x : all) weight += x.weight;
  // Splitter k: the first sample at which the samples so far stand for k/P of the rows.
  std::int64_t so_far = 0;
  size_t at = 0;
  for (std::int64_t k = 1; k < p && !all.empty(); ++k) {
    const std::int64_t target = weight / p * k + weight % p * k / p;
    while (at + 1 < all.size() && so_far + all[at].weight < target) so_far += all[at++].weight;
    split.splitters_.push_back(all[at].id);
  }
  return split;
}

std::vector<int> exchange_counts(const Comm& comm, const std::vector<int>& send) {
  std::vector<int> recv(send.size());
  MPI_Alltoall(send.data(), 1, MPI_INT, recv.data(), 1, MPI_INT, comm.raw());
  return recv;
}

void exchange(const Comm& comm, const void* out, const std::vector<int>& send, void* in, const std::vector<int>& recv,
              std::size_t bytes) {
  MPI_Datatype row;
  MPI_Type_contiguous(static_cast<int>(bytes), MPI_BYTE, &row);
  MPI_Type_commit(&row);
  std::vector<int> sd(send.size()), rd(recv.size());
  std::int64_t s = 0, r = 0;
  for (size_t k = 0; k < send.size(); ++k) {
    sd[k] = static_cast<int>(s);
    rd[k] = static_cast<int>(r);
    s += send[k];
    r += recv[k];
  }
  if (comm.any(s > INT_MAX || r > INT_MAX)) {
    MPI_Type_free(&row);
    throw Error("more than 2^31 particles on one rank while a particle file is read", kExitCheckpoint);
  }
  MPI_Alltoallv(out, send.data(), sd.data(), row, in, recv.data(), rd.data(), row, comm.raw());
  MPI_Type_free(&row);
}

bool first_repeat(const std::vector<AtomRow>& rows, Repeat& r) {
  bool found = false;
  for (size_t k = 0; k < rows.size();) {
    size_t next = k + 1;
    while (next < rows.size() && rows[next].id == rows[k].id) ++next;
    if (next > k + 1 && (!found || rows[k + 1].line < r.line)) {
      r = {rows[k].id, rows[k + 1].line, rows[k].line};
      found = true;
    }
    k = next;
  }
  return found;
}

ParticleSet block_of(const Comm& comm, std::vector<AtomRow>& rows, Held& held, ParticleSet& set) {
  set.first = comm.exscan(static_cast<std::int64_t>(rows.size()));
  sort_by_line(rows);
  held.add(static_cast<std::int64_t>(rows.size()));  // (the rows and the records, while one is copied)
  set.particles.resize(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const AtomRow& a = rows[k];
    ParticleRecord& r = set.particles[k];
    r.id = a.id;
    r.radius = a.radius;
    r.density = a.density;
    r.x = Vec3(a.x[0], a.x[1], a.x[2]);
    r.v = Vec3(a.v[0], a.v[1], a.v[2]);
    r.w = Vec3(a.w[0], a.w[1], a.w[2]);
  }
  std::vector<AtomRow>().swap(rows);
  set.held = held.most;
  return std::move(set);
}

}  // namespace pardem::io
