// output_path: frame patterns, formats, and paths of another platform.
#include <gtest/gtest.h>

#include "spindle/error.h"
#include "spindle/sequence/output_path.h"

using namespace spindle;

TEST(OutputPath, Patterns) {
  EXPECT_EQ(expandOutputPattern("out/spin_####.exr", 12), "out/spin_0012.exr");
  EXPECT_EQ(expandOutputPattern("out/spin_#.exr", 1234), "out/spin_1234.exr");
  EXPECT_EQ(expandOutputPattern("out/spin_####.exr", -3), "out/spin_-003.exr");
  EXPECT_EQ(expandOutputPattern("s##/f_###.png", 7), "s07/f_007.png");
  EXPECT_EQ(patternForFormat("out/a.b/spin_####.exr", ImageFormat::Png), "out/a.b/spin_####.png");
  EXPECT_EQ(parseFormatList("exr,png").size(), 2u);
  EXPECT_THROW(parseFormatList("tiff"), UsageError);
  EXPECT_EQ(formatForPath("x/y.EXR"), ImageFormat::Exr);
  EXPECT_FALSE(formatForPath("x.y/z"));
}

TEST(OutputPath, AnotherPlatformsPathIsRefused) {
  EXPECT_THROW(checkNativePath("C:\\shots\\b_####.png"), UsageError);
  EXPECT_THROW(checkNativePath("z:/shots/b_####.png"), UsageError);
  EXPECT_THROW(checkNativePath("\\\\server\\share\\b_####.png"), UsageError);
  EXPECT_NO_THROW(checkNativePath("/mnt/shots/b_####.png"));
  EXPECT_NO_THROW(checkNativePath("out/C:x_####.png"));
  EXPECT_NO_THROW(checkNativePath("b\\####.png"));  // odd, but a POSIX file name
}

TEST(OutputPath, PrintfTokens) {
  EXPECT_EQ(expandOutputPattern("shot.%04d.exr", 12), "shot.0012.exr");
  EXPECT_EQ(expandOutputPattern("shot.%04d.exr", -3), "shot.-003.exr");
  EXPECT_EQ(expandOutputPattern("shot.%d.exr", 7), "shot.7.exr");
  EXPECT_EQ(expandOutputPattern("s%02d/f_%03d.png", 7), "s07/f_007.png");
  EXPECT_EQ(expandOutputPattern("shot.%012d.exr", 5), "shot.000000000005.exr");
  // A '%' that starts no frame token stays as it is.
  EXPECT_EQ(expandOutputPattern("100%_%4d_%x_%0d_%.exr", 5), "100%_%4d_%x_%0d_%.exr");
  EXPECT_FALSE(hasFramePlaceholder("100%_%4d_%x_%0d_%.exr"));
  EXPECT_TRUE(hasFramePlaceholder("a%da"));
  EXPECT_EQ(expandOutputPattern("a%%04d", 3), "a%0003");
  EXPECT_EQ(firstFrameToken("ab%03d#"), 2u);
  EXPECT_EQ(firstFrameToken("abc.exr"), std::string::npos);
  EXPECT_TRUE(framePatternProblem("f_%04d.exr").empty());
  EXPECT_FALSE(framePatternProblem("s##/f_%04d.exr").empty());
  EXPECT_THROW(checkFramesFit("s##/f_%04d.exr", 1), UsageError);
  EXPECT_NO_THROW(checkFramesFit("f_%04d.exr", 10));
  EXPECT_NO_THROW(checkFramesFit("f.exr", 1));
  EXPECT_THROW(checkFramesFit("f.exr", 2), UsageError);
}
