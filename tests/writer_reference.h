#pragma once
// The frame and the file variants of the writer-reference test (image_io_test.cpp,
// WriterReference.*): tests/golden/writers/ holds each variant as Spindle 0.1 wrote it
// through OpenImageIO, and the test writes the same frame with today's writers.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "spindle/image/framebuffer.h"
#include "spindle/image/image_io.h"
#include "spindle/scene/scene.h"

namespace spindle::test {

/// 24x20: a ZIP chunk of 16 lines and a partial one of 4. Colour covers what half
/// rounding meets: [0, 1], above 1 up to 4e4, negatives, values below half's normal
/// range; depth up to 1e5 and +inf (no hit); integer ids.
inline Framebuffer writerReferenceFrame() {
  Framebuffer fb;
  fb.width = 24;
  fb.height = 20;
  const size_t n = fb.pixelCount();
  auto value = [](std::uint32_t i) {  // a fixed hash: the same floats on every machine
    i ^= i >> 16;
    i *= 0x7feb352dU;
    i ^= i >> 15;
    i *= 0x846ca68bU;
    i ^= i >> 16;
    return static_cast<float>(i >> 8) / 16777216.0f;
  };
  fb.rgba.resize(4 * n);
  fb.pass(Pass::Depth).resize(n);
  fb.pass(Pass::Normal).resize(3 * n);
  fb.pass(Pass::Albedo).resize(3 * n);
  fb.pass(Pass::Id).resize(n);
  for (size_t p = 0; p < n; ++p) {
    const auto i = static_cast<std::uint32_t>(p);
    for (int c = 0; c < 4; ++c) {
      float v = value(4 * i + static_cast<std::uint32_t>(c));
      switch (p % 5) {
        case 1: v *= 4e4f; break;      // bright
        case 2: v = -v; break;         // negative (a filter's ringing)
        case 3: v *= 1e-5f; break;     // below half's normal range
        default: break;
      }
      fb.rgba[4 * p + static_cast<size_t>(c)] = c == 3 ? value(i * 7) : v;
    }
    fb.pass(Pass::Depth)[p] = p % 7 == 0 ? std::numeric_limits<float>::infinity() : 1e5f * value(i + 99);
    for (int c = 0; c < 3; ++c) {
      fb.pass(Pass::Normal)[3 * p + static_cast<size_t>(c)] = 2 * value(i * 3 + static_cast<std::uint32_t>(c) + 7) - 1;
      fb.pass(Pass::Albedo)[3 * p + static_cast<size_t>(c)] = value(i * 5 + static_cast<std::uint32_t>(c) + 11);
    }
    fb.pass(Pass::Id)[p] = static_cast<float>(p % 4);
  }
  return fb;
}

inline FrameMetadata writerReferenceMetadata() { return {12, 11.0 / 24, 16, 42, 0xabcdef0123456789ull}; }

struct WriterVariant {
  std::string name;  ///< file name in tests/golden/writers/
  ImageFormat format;
  RenderSettings settings;
};

inline std::vector<WriterVariant> writerVariants() {
  std::vector<WriterVariant> v;
  for (const char* c : {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"}) {
    RenderSettings s;
    s.exrCompression = c;
    s.exrParts = ExrParts::Single;  // as the references were written (a lossy one now defaults to two parts)
    v.push_back({std::string("half_") + c + ".exr", ImageFormat::Exr, s});
  }
  RenderSettings f;
  f.exrPixelType = ExrPixelType::Float;
  v.push_back({"float_zip.exr", ImageFormat::Exr, f});
  f.exrCompression = "piz";
  v.push_back({"float_piz.exr", ImageFormat::Exr, f});
  for (int bits : {8, 16})
    for (bool alpha : {true, false}) {
      RenderSettings s;
      s.pngBitDepth = bits;
      s.pngAlpha = alpha;
      v.push_back({"png" + std::to_string(bits) + (alpha ? "_rgba" : "_rgb") + ".png", ImageFormat::Png, s});
    }
  return v;
}

/// The frame as a variant writes it: EXR variants carry every pass. The PNG references
/// hold straight colour beside alpha, as OpenImageIO wrote the frame's RGB; Spindle's PNG
/// writer divides premultiplied colour by alpha, so RGBA variants get the colour
/// premultiplied here (v·a/a is within an ulp of v: the same code value or, at a rounding boundary, the next;
/// where a = 0 the writer keeps the colour as it is).
inline Framebuffer writerReferenceFrameFor(const WriterVariant& v) {
  Framebuffer fb = writerReferenceFrame();
  if (v.format == ImageFormat::Png) fb.pass(Pass::Depth).clear(), fb.pass(Pass::Normal).clear(), fb.pass(Pass::Albedo).clear(), fb.pass(Pass::Id).clear();
  if (v.format == ImageFormat::Png && v.settings.pngAlpha)
    for (size_t p = 0; p < fb.pixelCount(); ++p)
      for (int c = 0; c < 3 && fb.rgba[4 * p + 3] > 0; ++c) fb.rgba[4 * p + static_cast<size_t>(c)] *= fb.rgba[4 * p + 3];
  return fb;
}

}  // namespace spindle::test
