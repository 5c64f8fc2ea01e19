#include "pardem/core/memory.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "pardem/core/log.hpp"

namespace pardem {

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
  log_info(
      format("memory trace: %s: resident %.1f MB, peak so far %.1f MB (rank 0)", where, rss / 1024.0, hwm / 1024.0));
}

}  // namespace pardem
