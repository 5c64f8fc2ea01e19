#pragma once
// SIGTERM and SIGUSR1 (a batch system's warning before the wall-time limit) set a flag; the step
// loop folds it into its per-step reduction, so every rank stops after the same step.
namespace pardem {
void install_stop_signals();
bool signal_pending();
int pending_signal_number();
}  // namespace pardem
