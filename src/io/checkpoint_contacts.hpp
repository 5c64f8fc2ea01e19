#pragma once
// The contact columns of a checkpoint (/contacts: pair, spring, state, and the rolling and torsion
// springs when a contact has one), written and read in blocks of the id-sorted contacts
// (src/io/checkpoint_contacts.cpp; docs/checkpoints.md).
#include <hdf5.h>

#include <cstdint>
#include <vector>

#include "pardem/parallel/comm.hpp"
#include "pardem/particles/history_record.hpp"
#include "pardem/particles/row_source.hpp"

namespace pardem::io {

// What the rounds of the contact columns go over: windows of W ids of the lower id a, among the
// N particles; M contacts in all, with rolling and torsion columns if `roll`.
struct ContactRounds {
  std::int64_t N = 0, W = 1, M = 0;
  bool roll = false;
};

// Collective: the columns of the source's contacts in group g, round by round. A round's contacts
// go to the rank of their block of the window (by a), are sorted there, and follow the earlier
// rounds' in the file: in global order, as in one round.
void write_contacts(const Comm& comm, hid_t g, const RowSource& source, const ContactRounds& rounds);

// Collective: this rank's block of the M contacts of group g (the rolling and torsion springs zero
// when the file has none). False if a row is not a valid id pair a < b < N.
bool read_contact_records(const Comm& comm, hid_t g, std::int64_t M, std::int64_t N,
                          std::vector<HistoryRecord>& records);

}  // namespace pardem::io
