#include "image/frame_attributes.h"

#include <charconv>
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

std::vector<FrameAttribute> exrAttributes(const FrameMetadata& meta) {
  std::vector<FrameAttribute> attrs;
  attrs.push_back(text("capDate", kFixedDateTime));
  for (FrameAttribute& a : frameAttributes(meta)) attrs.push_back(std::move(a));
  if (meta.hasCamera) {
    FrameAttribute toCamera{FrameAttribute::Kind::M44f, "worldToCamera"}, toNdc{FrameAttribute::Kind::M44f, "worldToNDC"};
    toCamera.floats = meta.worldToCamera, toNdc.floats = meta.worldToNDC;
    FrameAttribute shutter{FrameAttribute::Kind::V2f, "spindle:shutter"};
    shutter.floats[0] = meta.shutterOpen, shutter.floats[1] = meta.shutterClose;
    attrs.push_back(toCamera), attrs.push_back(toNdc), attrs.push_back(shutter);
  }
  for (const CryptomatteLayerMeta& layer : meta.cryptomatte) {
    const std::string prefix = "cryptomatte/" + layer.key + "/";
    attrs.push_back(text((prefix + "name").c_str(), layer.name));
    attrs.push_back(text((prefix + "hash").c_str(), "MurmurHash3_32"));
    attrs.push_back(text((prefix + "conversion").c_str(), "uint32_to_float32"));
    attrs.push_back(text((prefix + "manifest").c_str(), layer.manifest));
  }
  return attrs;
}

}  // namespace spindle
