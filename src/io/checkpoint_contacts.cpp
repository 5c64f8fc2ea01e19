// The contact columns of a checkpoint (checkpoint_contacts.hpp).
#include "checkpoint_contacts.hpp"

#include <algorithm>

#include "hdf5_util.hpp"
#include "pardem/parallel/blocks.hpp"
#include "pardem/parallel/redistribute.hpp"

namespace pardem::io {

ContactColumns contact_columns(const Comm& comm, std::vector<HistoryRecord> records, std::int64_t N) {
  const int P = comm.size();
  std::vector<HistoryRecord> rec =
      send_rows(comm, std::move(records), [&](const HistoryRecord& r) { return block_of(r.a, N, P); });
  std::sort(rec.begin(), rec.end(), history_less);
  ContactColumns c;
  c.total = comm.sum(static_cast<std::int64_t>(rec.size()));
  c.offset = comm.exscan(static_cast<std::int64_t>(rec.size()));
  c.count = static_cast<std::int64_t>(rec.size());
  c.pair.resize(2 * rec.size());
  c.spring.resize(3 * rec.size());
  c.state.resize(rec.size());
  for (size_t k = 0; k < rec.size(); ++k) {
    c.pair[2 * k] = rec[k].a;
    c.pair[2 * k + 1] = rec[k].b;
    for (int a = 0; a < 3; ++a) c.spring[3 * k + a] = rec[k].xi[a];
    c.state[k] = rec[k].state;
  }
  // Rolling and torsion springs (contact/rolling_torsion.hpp): written when any is non-zero, read
  // as zeros when absent, so jobs without them keep their files.
  bool any = false;
  for (const HistoryRecord& r : rec) any |= r.xr != Vec3::Zero() || r.xo != 0.0;
  c.roll = comm.any(any);
  if (c.roll) {
    c.rolling.resize(3 * rec.size());
    c.torsion.resize(rec.size());
    for (size_t k = 0; k < rec.size(); ++k) {
      for (int a = 0; a < 3; ++a) c.rolling[3 * k + a] = rec[k].xr[a];
      c.torsion[k] = rec[k].xo;
    }
  }
  return c;
}

void write_contact_columns(const Comm& comm, hid_t g, std::int64_t M, const ContactColumns& cc) {
  const hid_t d = H5T_NATIVE_DOUBLE;
  h5::write_rows(comm, g, "pair", H5T_NATIVE_UINT32, 4, M, 2, cc.offset, cc.count, cc.pair.data(),
                 "particle ids a < b of each touching contact");
  h5::write_rows(comm, g, "spring", d, 8, M, 3, cc.offset, cc.count, cc.spring.data(),
                 "tangential spring xi, oriented from a to b");
  h5::write_rows(comm, g, "state", H5T_NATIVE_UINT8, 1, M, 1, cc.offset, cc.count, cc.state.data(),
                 "contact state bits: 1 touching, 2 sliding");
  if (!cc.roll) return;
  h5::write_rows(comm, g, "rolling_spring", d, 8, M, 3, cc.offset, cc.count, cc.rolling.data(),
                 "rolling spring xi_r (the same for a and b)");
  h5::write_rows(comm, g, "torsion_spring", d, 8, M, 1, cc.offset, cc.count, cc.torsion.data(),
                 "torsion spring xi_o along n (the same for a and b)");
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
