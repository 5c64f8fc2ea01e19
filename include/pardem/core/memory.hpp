#pragma once
// The bytes a container holds (its capacity: what the allocator gave it, not its size), for the
// run's memory account by structure (Engine::memory, the final report; docs/performance.md
// "Memory").
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pardem {

template <class T>
size_t bytes_of(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

template <class T>
size_t bytes_of(const std::vector<std::vector<T>>& v) {
  size_t n = v.capacity() * sizeof(std::vector<T>);
  for (const auto& x : v) n += bytes_of(x);
  return n;
}

// Resizes v to n elements; when n exceeds its capacity it reserves 1/16 more instead of letting
// the standard library double it. The particle arrays and the force loop's scratch grow by a few
// ghosts or arrivals at a rebuild: doubled, they held twice their bytes for the rest of the run
// (N = 1e7 on 2 ranks: store 584 and force scratch 391 bytes per particle for 292 and 192).
// With PARDEM_MEMORY_TRACE set in the environment, logs this process's resident memory and its
// peak since the previous mark (VmRSS, VmHWM of /proc/self/status, which each mark resets) at
// `where`: the points of a run where the peak can grow (the start, rebuilds, output steps,
// checkpoints), to find what sets it. Nothing without the variable. (src/core/memory.cpp)
void memory_mark(const char* where);
// The largest peak the marks saw (0 without the variable): getrusage's maxrss forgets what came
// before the last reset, so the final report takes the larger of the two.
std::int64_t memory_traced_peak_bytes();

template <class T>
void resize_sparingly(std::vector<T>& v, size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 16);
  v.resize(n);
}

}  // namespace pardem
