#include "image/frame_attributes.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <ctime>
#include <numeric>
#include <cstdio>

namespace spindle {

namespace {
std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

FrameAttribute text(const char* name, std::string value) {
  FrameAttribute a{FrameAttribute::Kind::String, name};
  a.text = std::move(value);
  return a;
}
}  // namespace

std::vector<FrameAttribute> frameAttributes(const FrameMetadata& meta) {
  std::vector<FrameAttribute> attrs;
  attrs.push_back(text("Software", std::string("Spindle ") + SPINDLE_VERSION));
  attrs.push_back(text("spindle:version", SPINDLE_VERSION));
  FrameAttribute frame{FrameAttribute::Kind::Int, "spindle:frame", meta.frame};
  frame.text = std::to_string(meta.frame);
  attrs.push_back(frame);
  // The EXR attribute is a float (as OpenImageIO wrote it); the text is its shortest form.
  FrameAttribute time{FrameAttribute::Kind::Float, "spindle:time"};
  time.floatValue = static_cast<float>(meta.time);
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, time.floatValue).ptr;
  time.text.assign(buf, end);
  attrs.push_back(time);
  FrameAttribute samples{FrameAttribute::Kind::Int, "spindle:samples", meta.samples};
  samples.text = std::to_string(meta.samples);
  attrs.push_back(samples);
  attrs.push_back(text("spindle:seed", std::to_string(meta.seed)));
  attrs.push_back(text("spindle:scene_hash", hex64(meta.sceneHash)));
  return attrs;
}

namespace {

FrameAttribute number(const char* name, float value) {
  FrameAttribute a{FrameAttribute::Kind::Float, name};
  a.floatValue = value;
  return a;
}

/// `fps` as OpenEXR's rational: the NTSC rates as n·1000/1001 (23.976 as typed is
/// 24000/1001), others over 1000 at most (24 → 24/1, 12.5 → 25/2), reduced.
FrameAttribute framesPerSecond(double fps) {
  FrameAttribute a{FrameAttribute::Kind::Rational, "framesPerSecond"};
  const double ntsc = fps * 1001.0 / 1000.0;
  long long num = 0, den = 1;
  if (std::abs(ntsc - std::round(ntsc)) < 1e-3 && std::abs(fps - std::round(fps)) > 1e-3) num = std::llround(ntsc) * 1000, den = 1001;
  else num = std::llround(fps * 1000), den = 1000;
  const long long g = std::gcd(num, den);
  a.intValue = static_cast<int>(num / g);
  a.denominator = static_cast<unsigned>(den / g);
  return a;
}

}  // namespace

std::vector<FrameAttribute> exrAttributes(const FrameMetadata& meta) {
  std::vector<FrameAttribute> attrs;
  if (meta.writtenAt == 0) {
    attrs.push_back(text("capDate", kFixedDateTime));
  } else {
    // Local time, and OpenEXR's utcOffset: UTC minus local time, in seconds.
    const std::time_t t = static_cast<std::time_t>(meta.writtenAt);
    std::tm local{};
    localtime_r(&t, &local);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &local);
    attrs.push_back(text("capDate", buf));
    attrs.push_back(number("utcOffset", static_cast<float>(-local.tm_gmtoff)));
  }
  for (FrameAttribute& a : frameAttributes(meta)) attrs.push_back(std::move(a));
  // The working space's primaries and white where its name says them (the Color Interop
  // Forum's ids, and the ACES names of OpenColorIO's configs); a config's own name is
  // only named.
  struct Known {
    const char* names[4];
    std::array<float, 8> primaries;
  };
  static const Known kKnown[] = {
      {{"lin_rec709_scene", "Linear Rec.709 (sRGB)", "Utility - Linear - sRGB", "lin_srgb"}, {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f}},
      {{"lin_ap1_scene", "ACEScg", "ACES - ACEScg", "acescg"}, {0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f}},
      {{"lin_ap0_scene", "ACES2065-1", "ACES - ACES2065-1", "aces2065-1"}, {0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.077f, 0.32168f, 0.33767f}},
      {{"lin_p3d65_scene", "Linear P3-D65", "Utility - Linear - P3-D65", "lin_p3d65"}, {0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.3127f, 0.3290f}},
  };
  for (const Known& k : kKnown)
    if (std::find_if(std::begin(k.names), std::end(k.names), [&](const char* n) { return meta.workingSpace == n; }) != std::end(k.names)) {
      FrameAttribute primaries{FrameAttribute::Kind::Chromaticities, "chromaticities"};
      std::copy(k.primaries.begin(), k.primaries.end(), primaries.floats.begin());
      attrs.push_back(primaries);
    }
  if (meta.workingSpace.rfind("lin_", 0) == 0 && meta.workingSpace.size() > 10 &&
      meta.workingSpace.compare(meta.workingSpace.size() - 6, 6, "_scene") == 0)
    attrs.push_back(text("colorInteropID", meta.workingSpace));
  attrs.push_back(text("oiio:ColorSpace", meta.workingSpace));
  if (meta.hasCamera) {
    FrameAttribute toCamera{FrameAttribute::Kind::M44f, "worldToCamera"}, toNdc{FrameAttribute::Kind::M44f, "worldToNDC"};
    toCamera.floats = meta.worldToCamera, toNdc.floats = meta.worldToNDC;
    FrameAttribute shutter{FrameAttribute::Kind::V2f, "spindle:shutter"};
    shutter.floats[0] = meta.shutterOpen, shutter.floats[1] = meta.shutterClose;
    attrs.push_back(toCamera), attrs.push_back(toNdc), attrs.push_back(shutter);
  }
  if (meta.fps > 0) attrs.push_back(framesPerSecond(meta.fps));
  if (meta.hasLens) {
    attrs.push_back(number("focus", meta.focus));
    if (meta.hasAperture) attrs.push_back(number("aperture", meta.fStop));
    attrs.push_back(number("spindle:focalLength", meta.focalLength));
    FrameAttribute filmback{FrameAttribute::Kind::V2f, "spindle:filmback"};
    filmback.floats[0] = meta.filmback[0], filmback.floats[1] = meta.filmback[1];
    attrs.push_back(filmback);
  }
  for (const CryptomatteLayerMeta& layer : meta.cryptomatte) {
    const std::string prefix = "cryptomatte/" + layer.key + "/";
    attrs.push_back(text((prefix + "name").c_str(), layer.name));
    attrs.push_back(text((prefix + "hash").c_str(), "MurmurHash3_32"));
    attrs.push_back(text((prefix + "conversion").c_str(), "uint32_to_float32"));
    attrs.push_back(text((prefix + "manifest").c_str(), layer.manifest));
  }
  for (const ExrUserAttribute& u : meta.userAttributes) {
    FrameAttribute a{FrameAttribute::Kind::String, u.name};
    if (u.kind == ExrUserAttribute::Kind::Int) a.kind = FrameAttribute::Kind::Int, a.intValue = static_cast<int>(u.number);
    else if (u.kind == ExrUserAttribute::Kind::Float) a.kind = FrameAttribute::Kind::Float, a.floatValue = static_cast<float>(u.number);
    else a.text = u.text;
    attrs.push_back(std::move(a));
  }
  return attrs;
}

}  // namespace spindle
