// Frames on disk: EXR channels and metadata, PNG's sRGB curve, whole-or-absent files.
#include <unistd.h>

#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <Imath/half.h>

#include "image/half_float.h"
#include "spindle/support/atomic_file.h"
#include "spindle/error.h"
#include "spindle/image/image_io.h"
#include "spindle/sequence/output_path.h"
#include "image/srgb8.h"
#include "test_support.h"
#include "writer_reference.h"

using namespace spindle;
using test::bytesOf;
using test::TempDir;
namespace fs = std::filesystem;

namespace {
Framebuffer gradient(int w, int h, bool passes) {
  Framebuffer fb;
  fb.width = w;
  fb.height = h;
  const size_t n = fb.pixelCount();
  fb.rgba.resize(4 * n);
  for (size_t i = 0; i < n; ++i) {
    fb.rgba[4 * i + 0] = static_cast<float>(i) / static_cast<float>(n);
    fb.rgba[4 * i + 1] = 0.5f;
    fb.rgba[4 * i + 2] = 0.25f;
    fb.rgba[4 * i + 3] = 1.0f;
  }
  if (passes) {
    fb.pass(Pass::Depth).assign(n, 12345.5f);
    fb.pass(Pass::Normal).assign(3 * n, 0.5f);
    fb.pass(Pass::Albedo).assign(3 * n, 0.25f);
    fb.pass(Pass::Id).assign(n, 3.0f);
  }
  return fb;
}

size_t entries(const fs::path& dir) { return static_cast<size_t>(std::distance(fs::directory_iterator(dir), {})); }
}  // namespace

TEST(ImageIo, ExrChannelsAndMetadata) {
  TempDir dir;
  const std::string path = (dir.path / "f_0012.exr").string();
  FrameMetadata meta{12, 11.0 / 24, 16, 42, 0xabcdef0123456789ull};
  writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Exr, gradient(8, 4, true), RenderSettings{}, meta); });
  const ImageData img = readImage(path);
  EXPECT_EQ(img.width, 8);
  EXPECT_EQ(img.height, 4);
  for (const char* c : {"R", "G", "B", "A", "Z", "N.x", "N.y", "N.z", "albedo.R", "albedo.G", "albedo.B", "id"})
    EXPECT_GE(img.channel(c), 0) << c;
  EXPECT_EQ(img.attributes.at("spindle:frame"), "12");
  EXPECT_EQ(img.attributes.at("spindle:samples"), "16");
  EXPECT_EQ(img.attributes.at("spindle:seed"), "42");
  EXPECT_EQ(img.attributes.at("spindle:scene_hash"), "abcdef0123456789");
  EXPECT_EQ(img.attributes.at("spindle:version"), SPINDLE_VERSION);
  EXPECT_EQ(img.attributes.at("DateTime"), "2000:01:01 00:00:00");
  // Z and id are float even when colour is half: 12345.5 is not a half value.
  EXPECT_EQ(img.at(0, 0, img.channel("Z")), 12345.5f);
  EXPECT_EQ(img.at(0, 0, img.channel("id")), 3.0f);
  EXPECT_EQ(img.at(0, 0, img.channel("G")), 0.5f);
  EXPECT_EQ(entries(dir.path), 1u);  // no temporary file left
}

TEST(ImageIo, SameFrameSameBytes) {
  TempDir dir;
  const Framebuffer fb = gradient(16, 8, true);
  for (const char* name : {"a.exr", "b.exr", "a.png", "b.png"}) {
    const auto format = *formatForPath(name);
    writeAtomically((dir.path / name).string(), [&](const std::string& tmp) { writeImage(tmp, format, fb, RenderSettings{}, {}); });
    sleep(0);
  }
  EXPECT_EQ(bytesOf(dir.path / "a.exr"), bytesOf(dir.path / "b.exr"));
  EXPECT_EQ(bytesOf(dir.path / "a.png"), bytesOf(dir.path / "b.png"));
}

// render.exr.zip_level reaches zlib: level 1 writes a larger file than 9, both hold the
// same pixels, and level 4 is the default's bytes.
TEST(ImageIo, ExrZipLevel) {
  TempDir dir;
  Framebuffer fb = gradient(64, 64, false);
  for (size_t i = 0; i < fb.pixelCount(); ++i)  // texture zlib's levels tell apart
    fb.rgba[4 * i + 1] = static_cast<float>((i * 2654435761u >> 7) % 97) / 97.0f * static_cast<float>(i % 64) / 64.0f;
  auto write = [&](const char* name, int level) {
    RenderSettings s;
    s.exrZipLevel = level;
    const std::string path = (dir.path / name).string();
    writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Exr, fb, s, {}); });
    return path;
  };
  const std::string fast = write("1.exr", 1), small = write("9.exr", 9), four = write("4.exr", 4), def = write("0.exr", 0);
  EXPECT_GT(fs::file_size(fast), fs::file_size(small));
  EXPECT_EQ(bytesOf(four), bytesOf(def));
  const ImageData a = readImage(fast), b = readImage(small);
  for (int y = 0; y < 64; y += 7)
    for (int x = 0; x < 64; x += 5) EXPECT_EQ(a.at(x, y, 1), b.at(x, y, 1));
}

// PNG holds sRGB-encoded values by the IEC 61966-2-1 curve, 8 bit by default.
TEST(ImageIo, PngSrgbValues) {
  TempDir dir;
  Framebuffer fb;
  fb.width = 4;
  fb.height = 1;
  fb.rgba = {0, 0, 0, 1, 0.0031308f, 0.0031308f, 0.0031308f, 0.5f, 0.5f, 0.5f, 0.5f, 1, 1, 1, 1, 0};
  const std::string path = (dir.path / "p.png").string();
  writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Png, fb, RenderSettings{}, {}); });
  const ImageData img = readImage(path);
  ASSERT_EQ(img.channels.size(), 4u);
  EXPECT_EQ(std::lround(img.at(0, 0, 0) * 255), 0);
  // Straight alpha: a half-covered pixel's (premultiplied) colour is divided by 0.5.
  EXPECT_EQ(std::lround(img.at(1, 0, 0) * 255), 18);  // 1.055 · 0.0062616^(1/2.4) − 0.055 = 0.0700
  EXPECT_EQ(std::lround(img.at(2, 0, 0) * 255), 188);  // 1.055 · 0.5^(1/2.4) − 0.055 = 0.7354
  EXPECT_EQ(std::lround(img.at(3, 0, 0) * 255), 255);
  EXPECT_EQ(std::lround(img.at(1, 0, 3) * 255), 128);  // alpha is linear coverage
  EXPECT_EQ(std::lround(img.at(3, 0, 3) * 255), 0);
  RenderSettings wide;
  wide.pngBitDepth = 16;
  writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Png, fb, wide, {}); });
  EXPECT_EQ(std::lround(readImage(path).at(2, 0, 0) * 65535), std::lround(65535 * (1.055 * std::pow(0.5, 1 / 2.4) - 0.055)));
  // render.png.alpha: false writes RGB only: the colour as it is (over black).
  RenderSettings opaque;
  opaque.pngAlpha = false;
  writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Png, fb, opaque, {}); });
  const ImageData rgb = readImage(path);
  ASSERT_EQ(rgb.channels.size(), 3u);
  EXPECT_EQ(std::lround(rgb.at(1, 0, 0) * 255), std::lround(12.92 * 0.0031308 * 255));  // 10
  EXPECT_EQ(std::lround(rgb.at(2, 0, 0) * 255), 188);
  EXPECT_EQ(std::lround(rgb.at(3, 0, 0) * 255), 255);
}

// An output folder that cannot be made (a file is in the way) is a RenderError that
// names the path and leaves nothing behind. Permission bits do not stop root, so the
// read-only and full-disk cases are in tests/cli/render_test.sh.
TEST(ImageIo, UnwritableFolderLeavesNothing) {
  TempDir dir;
  std::ofstream(dir.path / "blocker") << "not a folder";
  const std::string path = (dir.path / "blocker" / "f.png").string();
  try {
    writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Png, gradient(8, 8, false), RenderSettings{}, {}); });
    FAIL() << "expected RenderError";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("blocker"), std::string::npos) << e.what();
  }
  EXPECT_EQ(entries(dir.path), 1u);
  EXPECT_EQ(bytesOf(dir.path / "blocker"), "not a folder");
}

// A writer that fails half-way leaves no temporary file and no final file.
TEST(ImageIo, FailedWriteLeavesNoTemporary) {
  TempDir dir;
  const std::string path = (dir.path / "f.exr").string();
  EXPECT_THROW(writeAtomically(path, [&](const std::string& tmp) {
                 std::ofstream(tmp) << "partial";
                 throw RenderError("disk full");
               }),
               RenderError);
  EXPECT_EQ(entries(dir.path), 0u);
}

// The writers (OpenEXR and libpng, no OpenImageIO) against the files Spindle 0.1 wrote
// through OpenImageIO (tests/golden/writers/, from writer_reference.h): read back by
// OpenImageIO, every variant has the same channels, the same values bit for bit (lossy
// compressions included: the same codecs), and the same header attributes. Bytes may
// differ (libdeflate, not zlib; PNGs gained spindle:frame, :time and :samples).
namespace spindle::test {
void PrintTo(const WriterVariant& v, std::ostream* os) { *os << v.name; }
}  // namespace spindle::test

class WriterReference : public ::testing::TestWithParam<test::WriterVariant> {};

TEST_P(WriterReference, SameChannelsValuesAndAttributesAsOpenImageIOWrote) {
  const test::WriterVariant& v = GetParam();
  TempDir dir;
  const std::string path = (dir.path / v.name).string();
  writeAtomically(path, [&](const std::string& tmp) {
    writeImage(tmp, v.format, test::writerReferenceFrameFor(v), v.settings, test::writerReferenceMetadata());
  });
  const ImageData ours = readImage(path);
  const ImageData theirs = readImage(std::string(SPINDLE_SOURCE_DIR) + "/tests/golden/writers/" + v.name);
  ASSERT_EQ(ours.width, theirs.width);
  ASSERT_EQ(ours.height, theirs.height);
  ASSERT_EQ(ours.channels, theirs.channels);
  ASSERT_EQ(ours.pixels.size(), theirs.pixels.size());
  // Premultiplied and divided again (writerReferenceFrameFor), a PNG's colour may land a
  // code value off where it sat on a rounding boundary; everything else is exact.
  const bool straightColour = v.format == ImageFormat::Png && v.settings.pngAlpha;
  const double code = 1.0 / (v.settings.pngBitDepth == 16 ? 65535 : 255);
  size_t differing = 0;
  for (size_t i = 0; i < ours.pixels.size(); ++i) {
    if (straightColour && i % 4 != 3) differing += std::abs(ours.pixels[i] - theirs.pixels[i]) > 1.01 * code;
    else differing += std::memcmp(&ours.pixels[i], &theirs.pixels[i], sizeof(float)) != 0;
  }
  EXPECT_EQ(differing, 0u) << "values that differ from OpenImageIO's file";
  for (const auto& [name, value] : theirs.attributes) {
    const auto it = ours.attributes.find(name);
    ASSERT_NE(it, ours.attributes.end()) << "attribute " << name << " is missing";
    // OpenImageIO called every EXR's space "Linear"; Spindle names its working space.
    if (name == "oiio:ColorSpace" && v.format == ImageFormat::Exr) {
      EXPECT_EQ(it->second, "lin_rec709_scene");
      continue;
    }
    EXPECT_EQ(it->second, value) << name;
  }
  EXPECT_EQ(ours.attributes.at("spindle:frame"), "12");
  EXPECT_EQ(ours.attributes.at("spindle:samples"), "16");
  EXPECT_EQ(ours.attributes.at("DateTime"), "2000:01:01 00:00:00");
}

INSTANTIATE_TEST_SUITE_P(Variants, WriterReference, ::testing::ValuesIn(test::writerVariants()),
                         [](const ::testing::TestParamInfo<test::WriterVariant>& info) {
                           std::string n = info.param.name;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });
