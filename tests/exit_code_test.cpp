// exitCodeFor (spindle/error.h): what an error that ends a command tells a farm manager.
#include "spindle/error.h"

#include <gtest/gtest.h>

#include <new>
#include <stdexcept>
#include <system_error>

namespace spindle {
namespace {

TEST(ExitCode, AThreadThatCannotStartAsksToRunAgain) {
  // TBB's words when pthread_create fails (a process, memory or address-space limit).
  EXPECT_EQ(exitCodeFor(std::runtime_error("pthread_create has failed: Resource temporarily unavailable")), kExitRetry);
  // The standard library's (std::thread, std::async).
  EXPECT_EQ(exitCodeFor(std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again))), kExitRetry);
  EXPECT_EQ(exitCodeFor(std::system_error(std::make_error_code(std::errc::not_enough_memory))), kExitRetry);
}

// A limit too small for the frames is the task's size, 78, which no requeue fixes; a
// folder that vanished under the run is one that a rerun makes again, 75.
TEST(ExitCode, ResourcesTooSmallIs78AndAVanishedFolderAsksToRunAgain) {
  EXPECT_EQ(exitCodeFor(ResourcesTooSmall("the task's resources are too small")), kExitResourcesTooSmall);
  EXPECT_EQ(kExitResourcesTooSmall, 78);
  EXPECT_EQ(failureKindOf(ENOENT), FailureKind::Retry);
}

TEST(ExitCode, MemoryAsksToRunAgainAndOtherFailuresDoNot) {
  EXPECT_EQ(exitCodeFor(std::bad_alloc()), kExitRetry);
  EXPECT_EQ(exitCodeFor(ResourceError("cannot allocate the buffers")), kExitRetry);
  EXPECT_EQ(exitCodeFor(std::runtime_error("Embree: build mesh: error 2")), kExitFrameFailed);
  EXPECT_EQ(exitCodeFor(std::runtime_error("the thread pthread_create has failed")), kExitFrameFailed);  // not TBB's prefix
  EXPECT_EQ(exitCodeFor(std::system_error(std::make_error_code(std::errc::invalid_argument))), kExitFrameFailed);
}

}  // namespace
}  // namespace spindle
