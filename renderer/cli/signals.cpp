#include "cli/signals.h"

#include <signal.h>
#include <unistd.h>

namespace spindle::cli {

namespace {
std::atomic<bool> gStop{false};
std::atomic<int> gStopSignal{0};
std::atomic<bool> gFinish{false};

extern "C" void onStop(int sig) {
  // A second signal while we wind down: give up at once (the temp file of an
  // unfinished frame is never renamed, so no partial frame appears).
  if (gStop.exchange(true)) _exit(128 + sig);
  gStopSignal = sig;
}
extern "C" void onFinish(int) { gFinish = true; }
}  // namespace

void installSignalHandlers() {
  struct sigaction sa = {};
  sa.sa_handler = onStop;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  struct sigaction su = {};
  su.sa_handler = onFinish;
  sigemptyset(&su.sa_mask);
  sigaction(SIGUSR1, &su, nullptr);
}

const std::atomic<bool>& stopRequested() { return gStop; }
int stopSignal() { return gStopSignal; }
const std::atomic<bool>& finishRequested() { return gFinish; }

int stopExitCode() { return stopSignal() == SIGINT ? kExitInterrupted : kExitTerminated; }

StopRequests signalRequests(bool finish) {
  StopRequests requests;
  requests.stop = &stopRequested();
  if (finish) requests.finish = &finishRequested();
  requests.stopExitCode = [] { return stopExitCode(); };
  requests.stopName = [] { return std::string(stopSignal() == SIGINT ? "SIGINT" : "SIGTERM"); };
  return requests;
}

}  // namespace spindle::cli
