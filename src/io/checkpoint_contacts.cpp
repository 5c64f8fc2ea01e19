// The contact columns of a checkpoint (checkpoint_contacts.hpp).
#include "checkpoint_contacts.hpp"

#include <algorithm>
#include <stdexcept>

#include "hdf5_util.hpp"
#include "pardem/parallel/blocks.hpp"
#include "pardem/parallel/redistribute.hpp"

namespace pardem::io {

namespace {

// One column of a round's records: `width` elements of type E per record, from get(record, out).
template <class E, class Get>
std::string write_field(h5::RowsDataset& d, std::int64_t offset, const std::vector<HistoryRecord>& rec, int width,
                        Get get) {
  std::vector<E> col(static_cast<size_t>(width) * rec.size());
  for (size_t k = 0; k < rec.size(); ++k) get(rec[k], col.data() + static_cast<size_t>(width) * k);
  return d.write_own(offset, static_cast<std::int64_t>(rec.size()), col.data());
}

}  // namespace

void write_contacts(const Comm& comm, hid_t g, const RowSource& source, const ContactRounds& rounds) {
  const hid_t d = H5T_NATIVE_DOUBLE;
  const int P = comm.size();
  const std::int64_t N = rounds.N, M = rounds.M;
  std::vector<h5::RowsDataset> cols;
  cols.reserve(5);
  cols.emplace_back(g, "pair", H5T_NATIVE_UINT32, 4, M, 2, "particle ids a < b of each touching contact");
  cols.emplace_back(g, "spring", d, 8, M, 3, "tangential spring xi, oriented from a to b");
  cols.emplace_back(g, "state", H5T_NATIVE_UINT8, 1, M, 1, "contact state bits: 1 touching, 2 sliding");
  if (rounds.roll) {
    cols.emplace_back(g, "rolling_spring", d, 8, M, 3, "rolling spring xi_r (the same for a and b)");
    cols.emplace_back(g, "torsion_spring", d, 8, M, 1, "torsion spring xi_o along n (the same for a and b)");
  }
  std::int64_t done = 0;  // contacts of the earlier rounds
  for (std::int64_t lo = 0; lo < N; lo += rounds.W) {
    const std::int64_t n = std::min(N, lo + rounds.W) - lo;
    std::vector<HistoryRecord> rec;
    {
      std::vector<HistoryRecord> mine;
      source.contacts(lo, lo + n, mine);
      rec = send_rows(comm, std::move(mine), [&](const HistoryRecord& r) {
        return block_of(std::clamp<std::int64_t>(static_cast<std::int64_t>(r.a) - lo, 0, n - 1), n, P);
      });
    }
    std::sort(rec.begin(), rec.end(), history_less);
    const std::int64_t count = static_cast<std::int64_t>(rec.size()), offset = done + comm.exscan(count);
    done += comm.sum(count);
    if (done > M) throw std::runtime_error("internal: the rounds hold more contacts than were counted");
    std::vector<std::string> why(cols.size());
    why[0] = write_field<std::uint32_t>(cols[0], offset, rec, 2, [](const HistoryRecord& r, std::uint32_t* o) {
      o[0] = r.a;
      o[1] = r.b;
    });
    why[1] = write_field<double>(cols[1], offset, rec, 3, [](const HistoryRecord& r, double* o) {
      for (int a = 0; a < 3; ++a) o[a] = r.xi[a];
    });
    why[2] = write_field<std::uint8_t>(cols[2], offset, rec, 1,
                                       [](const HistoryRecord& r, std::uint8_t* o) { o[0] = r.state; });
    if (rounds.roll) {
      why[3] = write_field<double>(cols[3], offset, rec, 3, [](const HistoryRecord& r, double* o) {
        for (int a = 0; a < 3; ++a) o[a] = r.xr[a];
      });
      why[4] = write_field<double>(cols[4], offset, rec, 1, [](const HistoryRecord& r, double* o) { o[0] = r.xo; });
    }
    h5::agree_written(comm, cols, why);  // (once a round: a full disk may fail one rank only)
  }
  if (done != M) throw std::runtime_error("internal: the rounds hold fewer contacts than were counted");
  for (h5::RowsDataset& c : cols) c.finish(comm);
}

bool read_contact_records(const Comm& comm, hid_t g, std::int64_t M, std::int64_t N,
                          std::vector<HistoryRecord>& records) {
  const hid_t d = H5T_NATIVE_DOUBLE;
  const int P = comm.size(), me = comm.rank();
  const std::int64_t rbegin = block_begin(M, P, me), rcount = block_begin(M, P, me + 1) - rbegin;
  std::vector<std::uint32_t> pair(2 * static_cast<size_t>(rcount));
  std::vector<double> spring(3 * static_cast<size_t>(rcount));
  std::vector<std::uint8_t> cstate(static_cast<size_t>(rcount));
  h5::read_rows(comm, g, "pair", H5T_NATIVE_UINT32, 4, M, 2, rbegin, rcount, pair.data());
  h5::read_rows(comm, g, "spring", d, 8, M, 3, rbegin, rcount, spring.data());
  h5::read_rows(comm, g, "state", H5T_NATIVE_UINT8, 1, M, 1, rbegin, rcount, cstate.data());
  std::vector<double> rolling(3 * static_cast<size_t>(rcount), 0.0), torsion(static_cast<size_t>(rcount), 0.0);
  if (H5Lexists(g, "rolling_spring", H5P_DEFAULT) > 0) {
    h5::read_rows(comm, g, "rolling_spring", d, 8, M, 3, rbegin, rcount, rolling.data());
    h5::read_rows(comm, g, "torsion_spring", d, 8, M, 1, rbegin, rcount, torsion.data());
  }
  records.resize(static_cast<size_t>(rcount));
  bool pairs_ok = true;
  for (size_t k = 0; k < records.size(); ++k) {
    HistoryRecord& r = records[k];
    r.a = pair[2 * k];
    r.b = pair[2 * k + 1];
    r.xi = Vec3(spring[3 * k], spring[3 * k + 1], spring[3 * k + 2]);
    r.xr = Vec3(rolling[3 * k], rolling[3 * k + 1], rolling[3 * k + 2]);
    r.xo = torsion[k];
    r.state = cstate[k];
    pairs_ok &= r.a < r.b && static_cast<std::int64_t>(r.b) < N;
  }
  return pairs_ok;
}

}  // namespace pardem::io
