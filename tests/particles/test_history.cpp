// sort_unique (particles/history_record.hpp): every rebuild sorts the contact histories by their
// pair of ids and drops the duplicates that two ranks both sent. Above a size it is a radix sort;
// both paths must give exactly what std::sort with history_less and std::unique give, on ids that
// use all 32 bits and with identical duplicates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "pardem/particles/history_record.hpp"

using namespace pardem;

namespace {

std::vector<HistoryRecord> random_records(size_t n, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::vector<HistoryRecord> r;
  for (size_t q = 0; q < n; ++q) {
    HistoryRecord h;
    // Mostly small ids (a real run's), some near 2^32 (the high digits of the key), few values
    // of a so that many records share it and the low digits decide.
    const std::uint32_t big = (g() % 8 == 0) ? 0xFFFF0000u : 0u;
    std::uint32_t x = big + static_cast<std::uint32_t>(g() % 5000), y = big + static_cast<std::uint32_t>(g() % 70000);
    if (x == y) ++y;
    h.a = std::min(x, y);
    h.b = std::max(x, y);
    h.xi = Vec3(static_cast<double>(g() % 1000), 1e-3 * static_cast<double>(h.a), -static_cast<double>(h.b));
    h.state = static_cast<std::uint8_t>(g() % 4);
    r.push_back(h);
    if (g() % 10 == 0) r.push_back(h);  // a copy from a second rank
  }
  std::shuffle(r.begin(), r.end(), g);
  // Identical duplicates only: a pair's record is the same wherever it comes from.
  std::vector<HistoryRecord> ref = r;
  std::stable_sort(ref.begin(), ref.end(), history_less);
  for (size_t q = 1; q < ref.size(); ++q)
    if (ref[q].a == ref[q - 1].a && ref[q].b == ref[q - 1].b) ref[q] = ref[q - 1];
  for (HistoryRecord& h : r) h = *std::lower_bound(ref.begin(), ref.end(), h, history_less);
  return r;
}

bool same(const HistoryRecord& x, const HistoryRecord& y) {
  return x.a == y.a && x.b == y.b && std::memcmp(x.xi.data(), y.xi.data(), sizeof(double) * 3) == 0 &&
         x.state == y.state;
}

}  // namespace

TEST(SortUnique, SmallAndRadixPathsGiveTheStdSortResult) {
  for (size_t n : {0ul, 1ul, 100ul, 4095ul, 4096ul, 60000ul}) {
    std::vector<HistoryRecord> r = random_records(n, 7 + n), ref = r;
    std::sort(ref.begin(), ref.end(), history_less);
    ref.erase(std::unique(ref.begin(), ref.end(),
                          [](const HistoryRecord& x, const HistoryRecord& y) { return x.a == y.a && x.b == y.b; }),
              ref.end());
    sort_unique(r);
    ASSERT_EQ(r.size(), ref.size()) << "n = " << n;
    for (size_t q = 0; q < r.size(); ++q) ASSERT_TRUE(same(r[q], ref[q])) << "n = " << n << ", record " << q;
    for (size_t q = 1; q < r.size(); ++q) ASSERT_TRUE(history_less(r[q - 1], r[q])) << "sorted and unique";
  }
}

// The compact records of a rebuild without rolling resistance sort to the same sequence as the
// full records they came from (spring_records: the same ids, springs and states).
TEST(SortUnique, SpringRecordsSortAsTheirHistoryRecords) {
  for (size_t n : {100ul, 4096ul, 60000ul}) {
    std::vector<HistoryRecord> full = random_records(n, 11 + n);
    std::vector<SpringRecord> compact = spring_records(full);
    ASSERT_EQ(compact.size(), full.size());
    sort_unique(full);
    sort_unique(compact);
    ASSERT_EQ(compact.size(), full.size()) << "n = " << n;
    for (size_t q = 0; q < full.size(); ++q) {
      ASSERT_EQ(compact[q].a, full[q].a);
      ASSERT_EQ(compact[q].b, full[q].b);
      ASSERT_EQ(std::memcmp(compact[q].xi.data(), full[q].xi.data(), sizeof(double) * 3), 0);
      ASSERT_EQ(compact[q].state, full[q].state);
    }
  }
  static_assert(sizeof(SpringRecord) == 40 && sizeof(HistoryRecord) == 72, "the sizes docs/performance.md quotes");
}
