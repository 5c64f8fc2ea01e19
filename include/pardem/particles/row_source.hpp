#pragma once
// One rank's share of a run's particles and touching contacts, handed out by windows of ids: a
// writer (a checkpoint, io/checkpoint.hpp) holds one window's rows at a time, not every row of
// the rank (184 bytes a particle, beside the run's own arrays, was the peak memory of a run).
#include <cstdint>
#include <vector>

#include "pardem/particles/history_record.hpp"
#include "pardem/particles/particle_row.hpp"

namespace pardem {

class RowSource {
 public:
  virtual ~RowSource() = default;
  virtual std::int64_t particles() const = 0;  // rows on this rank (ids 0..N-1 over all ranks)
  virtual std::int64_t max_id() const = 0;     // the largest of their ids (-1: none)
  virtual std::int64_t contacts() const = 0;   // records on this rank (each contact once over all)
  virtual bool rolling() const = 0;            // some record has a non-zero rolling or torsion spring
  // The windows [k w, (k + 1) w) of ids that rows() and contacts() will be asked for (any order;
  // the last one may end at N): the source may index itself by window once.
  virtual void set_window(std::int64_t w) = 0;
  // Replace `out` by the rows with lo <= id < hi / the records with lo <= a < hi, in any order
  // (reserved exactly: the caller frees them between windows).
  virtual void rows(std::int64_t lo, std::int64_t hi, std::vector<ParticleRow>& out) const = 0;
  virtual void contacts(std::int64_t lo, std::int64_t hi, std::vector<HistoryRecord>& out) const = 0;
};

}  // namespace pardem
