// row_progress: rows of a frame made final top-down, for a writer that encodes them as
// they come.
#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "spindle/image/row_progress.h"

using namespace spindle;

TEST(RowProgress, AdvancesOnlyForwardAndWakesWaiters) {
  RowProgress rows(100);
  EXPECT_EQ(rows.ready(), 0);
  rows.advance(32);
  rows.advance(16);  // late news of fewer rows changes nothing
  EXPECT_EQ(rows.ready(), 32);
  EXPECT_TRUE(rows.waitFor(20));
  std::atomic<bool> woke{false};
  std::thread waiter([&] {
    EXPECT_TRUE(rows.waitFor(100));
    woke = true;
  });
  rows.advance(64);
  EXPECT_FALSE(woke);
  rows.advance(500);  // clamped to the height
  waiter.join();
  EXPECT_TRUE(woke);
  EXPECT_EQ(rows.ready(), 100);
}

TEST(RowProgress, AbandonedFrameReleasesWaiters) {
  RowProgress rows(100);
  rows.advance(40);
  std::thread waiter([&] { EXPECT_FALSE(rows.waitFor(41)); });
  rows.abandon();
  waiter.join();
  EXPECT_TRUE(rows.waitFor(40));  // rows that were final stay final
  EXPECT_THROW(waitForRows(&rows, 100), FrameAbandoned);
}
