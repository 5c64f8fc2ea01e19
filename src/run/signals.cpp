#include "signals.hpp"

#include <sys/stat.h>

#include <csignal>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "pardem/core/error.hpp"
#include "pardem/core/log.hpp"

namespace pardem {

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int s) { g_signal = s; }
}  // namespace

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGUSR1, &sa, nullptr);
}

bool signal_pending() { return g_signal != 0; }
int pending_signal_number() { return g_signal; }

void hold_for_test(std::int64_t step, bool root) {
  static const char* spec = std::getenv("PARDEM_TEST_HOLD");
  if (!spec || std::strtoll(spec, nullptr, 10) != step) return;
  const char* colon = std::strchr(spec, ':');
  const std::string file = colon ? colon + 1 : "";
  if (root) {
    std::fprintf(stderr, "test hold: holding after step %lld until a signal%s\n", static_cast<long long>(step),
                 file.empty() ? "" : (" or the file " + file).c_str());
    std::fflush(stderr);
  }
  struct stat st {};
  const timespec tick{0, 10'000'000};
  for (int k = 0; k < 60'000; ++k) {  // 10 ms ticks, 600 s in all
    if (signal_pending() || (!file.empty() && stat(file.c_str(), &st) == 0)) return;
    nanosleep(&tick, nullptr);
  }
  throw Error(format("test hold (PARDEM_TEST_HOLD=%s): nothing released the run within 600 s", spec));
}

}  // namespace pardem
