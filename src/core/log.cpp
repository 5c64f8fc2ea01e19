#include "pardem/core/log.hpp"

#include <cstdarg>
#include <cstdio>
#include <vector>

namespace pardem {
namespace {
int g_rank = 0;
}

void log_set_rank(int rank) { g_rank = rank; }
bool log_is_root() { return g_rank == 0; }

void log_info(const std::string& line) {
  if (g_rank != 0) return;
  std::fputs(line.c_str(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

void log_warn(const std::string& line) {
  std::fprintf(stderr, "warning: %s\n", line.c_str());
  std::fflush(stderr);
}

std::string format(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  va_list ap2;
  va_copy(ap2, ap);
  const int n = std::vsnprintf(nullptr, 0, fmt, ap);
  va_end(ap);
  std::vector<char> buf(static_cast<size_t>(n) + 1);
  std::vsnprintf(buf.data(), buf.size(), fmt, ap2);
  va_end(ap2);
  return std::string(buf.data(), static_cast<size_t>(n));
}

}  // namespace pardem
