#pragma once
#include <cstdint>

// SIGTERM and SIGUSR1 (a batch system's warning before the wall-time limit) set a flag; the step
// loop folds it into its per-step reduction, so every rank stops after the same step.
namespace pardem {
void install_stop_signals();
bool signal_pending();
int pending_signal_number();

// Test hook, PARDEM_TEST_HOLD=STEP[:FILE]: after step STEP (and its checkpoint, if one is due)
// the run holds until a stop signal is pending or FILE exists (at most 600 s, then it fails), so
// that a test can act on a running job at a known step, on a machine of any speed. A signal
// received while held stops the run after the next step, STEP + 1. `root` prints what it waits for.
void hold_for_test(std::int64_t step, bool root);
}  // namespace pardem
