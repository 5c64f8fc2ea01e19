#pragma once
// Logging: informational lines come from rank 0 only; warnings and errors from any rank.
#include <string>

namespace pardem {

void log_set_rank(int rank);
bool log_is_root();
void log_info(const std::string& line);  // rank 0, stdout
void log_warn(const std::string& line);  // any rank, stderr, prefixed "warning: "
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace pardem
