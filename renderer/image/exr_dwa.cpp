// The DWA module (spindle-exr-dwa.so; see exr_dwa_module.h): DWAA/DWAB frames through
// OpenEXR's C++ library (Imf), with the channels and attributes exr_file.cpp writes.
#include <vector>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>

#include "image/exr_dwa_module.h"
#include "image/frame_attributes.h"
#include "image/module_entry.h"

namespace spindle {

namespace {

/// Imf's writer takes each channel in the file's own type: half channels are converted
/// first, with Imath's rounding (as the Core path's); float ones are read in place.
void writeDwa(const std::string& path, const Framebuffer& fb, const exr_dwa_module::Channel* channels, int count, bool dwab,
              const FrameMetadata& meta) {
  Imf::Header header(fb.width, fb.height);
  header.compression() = dwab ? Imf::DWAB_COMPRESSION : Imf::DWAA_COMPRESSION;
  header.dwaCompressionLevel() = 45.0f;
  header.insert("dwaCompressionLevel", Imf::FloatAttribute(45.0f));  // as OpenImageIO wrote it
  header.insert("capDate", Imf::StringAttribute(kFixedDateTime));
  for (const FrameAttribute& a : frameAttributes(meta)) {
    if (a.kind == FrameAttribute::Kind::Int) header.insert(a.name, Imf::IntAttribute(a.intValue));
    else if (a.kind == FrameAttribute::Kind::Float) header.insert(a.name, Imf::FloatAttribute(a.floatValue));
    else header.insert(a.name, Imf::StringAttribute(a.text));
  }
  Imf::FrameBuffer slices;
  std::vector<std::vector<half>> halves;
  halves.reserve(static_cast<size_t>(count));
  const size_t n = fb.pixelCount(), w = static_cast<size_t>(fb.width);
  for (int k = 0; k < count; ++k) {
    const exr_dwa_module::Channel& c = channels[k];
    const auto components = static_cast<size_t>(c.components);
    if (c.half) {
      header.channels().insert(c.name, Imf::Channel(Imf::HALF));
      std::vector<half>& h = halves.emplace_back(n);
      for (size_t i = 0; i < n; ++i) h[i] = half(c.buffer[i * components + static_cast<size_t>(c.offset)]);
      slices.insert(c.name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(h.data()), sizeof(half), sizeof(half) * w));
    } else {
      header.channels().insert(c.name, Imf::Channel(Imf::FLOAT));
      const size_t xStride = sizeof(float) * components;
      slices.insert(c.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(c.buffer + c.offset)), xStride,
                                       xStride * w));
    }
  }
  Imf::OutputFile out(path.c_str(), header, 1);
  out.setFrameBuffer(slices);
  out.writePixels(fb.height);
}

modules::ModuleStatus writeEntry(const std::string& path, const Framebuffer& fb, const exr_dwa_module::Channel* channels, int count,
                                 bool dwab, const FrameMetadata& meta) {
  return modules::guarded([&] { writeDwa(path, fb, channels, count, dwab, meta); });
}

const exr_dwa_module::Api kApi = {modules::headerFor<exr_dwa_module::Api>(exr_dwa_module::kAbiVersion), sizeof(Framebuffer),
                                  sizeof(FrameMetadata), &writeEntry};

}  // namespace

}  // namespace spindle

SPINDLE_MODULE_ENTRY const spindle::modules::ModuleHeader* spindle_exr_dwa_module() { return &spindle::kApi.header; }
