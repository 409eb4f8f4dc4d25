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
