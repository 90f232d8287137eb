// Interrupts (SIGINT, SIGTERM, SIGHUP) that leave no staging folder or
// temporary file of output_dir.h behind.
#pragma once

namespace hrad {

/// Interrupts: after this call SIGINT, SIGTERM and SIGHUP are taken by a
/// watcher thread (sigwait, so no code runs in a signal handler). It removes
/// every staging folder and temporary file still registered (OutputDir,
/// writeTextFile), lets a commit() in progress finish first, and exits with
/// 128 + the signal number (130 for SIGINT, 143 for SIGTERM). Call it once at
/// the start of main, before any other thread exists: threads inherit the
/// blocked signal mask, so only the watcher receives these signals.
void installInterruptCleanup();

/// True once an interrupt was received; the watcher is about to end the
/// process. main() calls waitIfInterrupted() before it returns, so that an
/// error caused by the removal of the staging folder does not race the exit.
bool interruptReceived();
void waitIfInterrupted();

}  // namespace hrad
