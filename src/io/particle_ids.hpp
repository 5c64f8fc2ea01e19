#pragma once
// The ids of a particle file and the lines they are on, for the readers of particle_file.cpp and
// lammps_data.cpp: a repeated id is found by sorting them (8 bytes per particle, where a set
// would take 40), and a share (particle_file.hpp) is read in two passes, the second keeping the
// particles whose place in increasing id order is the rank's. Private to io/.
#include <algorithm>
#include <functional>
#include <utility>
#include <vector>

#include "pardem/core/error.hpp"
#include "pardem/core/types.hpp"
#include "pardem/io/particle_file.hpp"

namespace pardem::io {

class IdLines {
 public:
  void add(GlobalId id, int line) { rows_.emplace_back(id, line); }
  std::size_t size() const { return rows_.size(); }

  void sort() { std::sort(rows_.begin(), rows_.end()); }
  // After sort(): f(id, line of its first appearance, line of its second or 0) for each id.
  template <class F>
  void each_id(F f) const {
    for (std::size_t k = 0; k < rows_.size();) {
      std::size_t next = k + 1;
      while (next < rows_.size() && rows_[next].first == rows_[k].first) ++next;
      f(rows_[k].first, rows_[k].second, next > k + 1 ? rows_[k + 1].second : 0);
      k = next;
    }
  }

  struct Repeat {
    GlobalId id = 0;
    int line = 0, first = 0;  // the repetition, and the line the id first appears on
  };
  // Sorts. False if no id appears twice; else the repetition that comes first in the file
  // (where a reader going line by line would have stopped).
  bool sort_and_find_repeat(Repeat& r) {
    sort();
    bool found = false;
    each_id([&](GlobalId id, int first, int second) {
      if (second == 0 || (found && second >= r.line)) return;
      r = {id, second, first};
      found = true;
    });
    return found;
  }
  // After sort(): is `id` among them?
  bool contains(GlobalId id) const {
    const auto it = std::lower_bound(rows_.begin(), rows_.end(), std::make_pair(id, 0));
    return it != rows_.end() && it->first == id;
  }
  // After sort(): the ids in increasing order (the table is freed).
  std::vector<GlobalId> take_ids() {
    std::vector<GlobalId> ids(rows_.size());
    for (std::size_t k = 0; k < ids.size(); ++k) ids[k] = rows_[k].first;
    std::vector<std::pair<GlobalId, int>>().swap(rows_);
    return ids;
  }

 private:
  std::vector<std::pair<GlobalId, int>> rows_;
};

using Keep = std::function<bool(GlobalId)>;

// `pass(keep, ids)` reads the whole file, keeps the particles `keep` says, and with `ids` notes
// every id and refuses a repeated one. A share of 1 is one pass keeping everything; a share of
// more ranks a checking pass, then a pass that keeps the ids whose place is the rank's.
template <class Pass>
ParticleSet read_share(const std::string& path, const Share& share, Pass pass) {
  IdLines ids;
  if (share.size <= 1) return pass([](GlobalId) { return true; }, &ids);
  const std::int64_t total = pass([](GlobalId) { return false; }, &ids).total;
  const std::vector<GlobalId> sorted = ids.take_ids();
  ParticleSet set = pass(
      [&](GlobalId id) {
        const auto place = std::lower_bound(sorted.begin(), sorted.end(), id) - sorted.begin();
        return place % share.size == share.rank;
      },
      nullptr);
  if (set.total != total) throw Error(path + ": the file changed while it was read", kExitCheckpoint);
  return set;
}

}  // namespace pardem::io
