// The MPI helpers: every reduction does what its name says, and exact sums of values spread
// over any number of ranks give the bits of the one-rank sum.
#include <gtest/gtest.h>

#include <cstring>

#include "pardem/core/random.hpp"
#include "pardem/parallel/comm.hpp"

using namespace pardem;

TEST(Comm, ReductionsDoWhatTheirNamesSay) {
  Comm c;
  const double x = 10.0 + c.rank();
  EXPECT_EQ(c.max(x), 10.0 + c.size() - 1);
  EXPECT_EQ(c.min(x), 10.0);
  EXPECT_EQ(c.sum(std::int64_t(c.rank() + 1)), std::int64_t(c.size()) * (c.size() + 1) / 2);
  EXPECT_EQ(c.max(std::int64_t(-c.rank())), 0);
  std::vector<double> v{double(c.rank()), -double(c.rank())};
  c.max_inplace(v);
  EXPECT_EQ(v[0], c.size() - 1.0);
  EXPECT_EQ(v[1], 0.0);
  EXPECT_EQ(c.any(c.rank() == c.size() - 1), true);
  EXPECT_EQ(c.any(false), false);
  const auto all = c.gather_bytes(std::vector<char>(static_cast<size_t>(c.rank() + 1), char('a' + c.rank())));
  if (c.root()) {
    EXPECT_EQ(all.size(), static_cast<size_t>(c.size() * (c.size() + 1) / 2));
    EXPECT_EQ(all.back(), char('a' + c.size() - 1));
  }
}

TEST(Comm, ExactSumsIndependentOfRankCount) {
  Comm c;
  Random rng(77);
  std::vector<double> x(30001);
  for (auto& v : x) v = (rng.uniform() - 0.3) * std::pow(10.0, 8 * rng.uniform() - 4);
  ExactAccumulator serial;
  for (double v : x) serial.add(v);
  std::vector<ExactAccumulator> part(2);
  for (size_t i = static_cast<size_t>(c.rank()); i < x.size(); i += static_cast<size_t>(c.size())) {
    part[0].add(x[i]);
    part[1].add(-2.0 * x[i]);
  }
  c.sum_inplace(part);
  const double a = part[0].value(), b = serial.value();
  EXPECT_EQ(0, std::memcmp(&a, &b, sizeof(double)));
  EXPECT_EQ(part[1].value(), -2.0 * b);
}
