#pragma once
// SIGINT/SIGTERM: stop soon (the render checks between tiles), exit 130/143.
// SIGUSR1: finish the frame in progress, then exit kExitRequeue so a scheduler requeues.
#include <atomic>

#include "spindle/error.h"
#include "spindle/sequence/sequence.h"

namespace spindle::cli {

void installSignalHandlers();
/// Set when SIGINT or SIGTERM arrived; the render loop polls it.
const std::atomic<bool>& stopRequested();
/// The signal that asked to stop (SIGINT or SIGTERM), 0 if none.
int stopSignal();
/// Set when SIGUSR1 arrived.
const std::atomic<bool>& finishRequested();
/// The exit code of a stop: 130 for SIGINT, 143 for SIGTERM.
int stopExitCode();
/// What a run polls: the stop signals, and SIGUSR1's finish request when `finish`.
StopRequests signalRequests(bool finish);

}  // namespace spindle::cli
