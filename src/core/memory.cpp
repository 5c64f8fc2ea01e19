#include "pardem/core/memory.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "pardem/core/log.hpp"

namespace pardem {

namespace {
long traced_peak_kb = 0;  // the largest VmHWM of all marks (each mark resets VmHWM)
}

void memory_mark(const char* where) {
  static const bool on = std::getenv("PARDEM_MEMORY_TRACE") != nullptr;
  if (!on) return;
  long rss = -1, hwm = -1;  // kB
  if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
      if (std::strncmp(line, "VmRSS:", 6) == 0) rss = std::atol(line + 6);
      if (std::strncmp(line, "VmHWM:", 6) == 0) hwm = std::atol(line + 6);
    }
    std::fclose(f);
  }
  traced_peak_kb = std::max(traced_peak_kb, hwm);
  log_info(format("memory trace: %s: resident %.1f MB, peak since the last mark %.1f MB, peak so far %.1f MB (rank 0)",
                  where, rss * 1.024e-3, hwm * 1.024e-3, traced_peak_kb * 1.024e-3));  // (MB: 1e6 bytes)
  // The next mark's peak is the peak of what runs in between (Linux: "5" resets VmHWM to VmRSS).
  if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
}

std::int64_t memory_traced_peak_bytes() { return static_cast<std::int64_t>(traced_peak_kb) * 1024; }

}  // namespace pardem
