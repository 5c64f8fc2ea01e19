#pragma once
// The contact columns of a checkpoint (/contacts: pair, spring, state, and the rolling and torsion
// springs when a contact has one), written and read in blocks of the id-sorted contacts
// (src/io/checkpoint_contacts.cpp; docs/checkpoints.md).
#include <hdf5.h>

#include <cstdint>
#include <vector>

#include "pardem/parallel/comm.hpp"
#include "pardem/particles/history_record.hpp"

namespace pardem::io {

// This rank's block of the contact columns: contacts go to the rank of the block of their lower
// id; sorted there, they are in global order.
struct ContactColumns {
  std::vector<std::uint32_t> pair;
  std::vector<double> spring;
  bool roll = false;                     // some contact has a rolling or torsion spring:
  std::vector<double> rolling, torsion;  // then their columns
  std::vector<std::uint8_t> state;
  std::int64_t offset = 0, count = 0, total = 0;
};
ContactColumns contact_columns(const Comm& comm, std::vector<HistoryRecord> records, std::int64_t N);

// Collective: the columns of M contacts in group g.
void write_contact_columns(const Comm& comm, hid_t g, std::int64_t M, const ContactColumns& cc);

// Collective: this rank's block of the M contacts of group g (the rolling and torsion springs zero
// when the file has none). False if a row is not a valid id pair a < b < N.
bool read_contact_records(const Comm& comm, hid_t g, std::int64_t M, std::int64_t N, std::vector<HistoryRecord>& records);

}  // namespace pardem::io
