#include "signals.hpp"

#include <csignal>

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

}  // namespace pardem
