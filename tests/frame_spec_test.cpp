#include <gtest/gtest.h>

#include "spindle/error.h"
#include "spindle/scene/frame_spec.h"

using namespace spindle;

TEST(FrameSpec, Forms) {
  EXPECT_EQ(parseFrameSpec("12"), (std::vector<int>{12}));
  EXPECT_EQ(parseFrameSpec("1-5"), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(parseFrameSpec("1-9:3"), (std::vector<int>{1, 4, 7}));
  EXPECT_EQ(parseFrameSpec("1-9x4"), (std::vector<int>{1, 5, 9}));
  EXPECT_EQ(parseFrameSpec("1-3,20,30-40:5"), (std::vector<int>{1, 2, 3, 20, 30, 35, 40}));
  EXPECT_EQ(parseFrameSpec("5-3"), (std::vector<int>{5, 4, 3}));
  EXPECT_EQ(parseFrameSpec("-2-1"), (std::vector<int>{-2, -1, 0, 1}));
}

TEST(FrameSpec, Errors) {
  for (const char* bad : {"", "a", "1-", "1-x", "1,,2", "1-5:0", "1-5:-1", "3:2", "1.5", "1-2-3", ",", "99999999999"})
    EXPECT_THROW(parseFrameSpec(bad), UsageError) << bad;
  EXPECT_THROW(parseFrameSpec("1-2000000000"), UsageError);
}

TEST(FrameSpec, Chunks) {
  const auto frames = parseFrameSpec("1-10");
  EXPECT_EQ(chunkOfFrames(frames, 4, 1, 1), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(chunkOfFrames(frames, 4, 3, 1), (std::vector<int>{9, 10}));
  EXPECT_EQ(chunkOfFrames(frames, 4, 0, 0), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_THROW(chunkOfFrames(frames, 4, 4, 1), UsageError);
  EXPECT_THROW(chunkOfFrames(frames, 0, 1, 1), UsageError);
}

// Fractional frames (spindle transforms): ranges by a fractional step, descending,
// lists; whole specs give exactly the whole frames; duplicates and bad steps refused.
TEST(FrameSpec, FractionalFrames) {
  EXPECT_EQ(parseFractionalFrameSpec("1-2:0.25"), (std::vector<double>{1, 1.25, 1.5, 1.75, 2}));
  EXPECT_EQ(parseFractionalFrameSpec("12.25"), (std::vector<double>{12.25}));
  EXPECT_EQ(parseFractionalFrameSpec("3-1x0.5"), (std::vector<double>{3, 2.5, 2, 1.5, 1}));
  EXPECT_EQ(parseFractionalFrameSpec("0-1:0.1").size(), 11u);  // 0.1 steps reach 1 despite rounding
  EXPECT_EQ(parseFractionalFrameSpec("1-1.9:0.5"), (std::vector<double>{1, 1.5}));
  EXPECT_EQ(parseFractionalFrameSpec("-3--1,5"), (std::vector<double>{-3, -2, -1, 5}));
  EXPECT_THROW(parseFractionalFrameSpec("1-2:0.5,1.5"), UsageError);
  EXPECT_THROW(parseFractionalFrameSpec("1-2:0"), UsageError);
  EXPECT_THROW(parseFractionalFrameSpec("1.5.2"), UsageError);
  EXPECT_THROW(parseFrameSpec("1.5"), UsageError);  // render takes whole frames
}
