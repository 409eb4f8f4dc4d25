// OpenImageIO behind Spindle's image interface. Two traps handled here: OIIO stamps the
// current time into headers unless DateTime is set, and its colour conversion goes
// through OpenColorIO ($OCIO), so the sRGB curve is applied by hand before writing PNG.
#include "spindle/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>

#include "spindle/error.h"

namespace spindle {

namespace {
constexpr const char* kFixedDateTime = "2000:01:01 00:00:00";

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

void stampMetadata(OIIO::ImageSpec& spec, const FrameMetadata& meta) {
  spec.attribute("DateTime", kFixedDateTime);
  spec.attribute("Software", std::string("Spindle ") + SPINDLE_VERSION);
  spec.attribute("spindle:version", SPINDLE_VERSION);
  spec.attribute("spindle:frame", meta.frame);
  spec.attribute("spindle:time", static_cast<float>(meta.time));
  spec.attribute("spindle:samples", meta.samples);
  spec.attribute("spindle:seed", std::to_string(meta.seed));
  spec.attribute("spindle:scene_hash", hex64(meta.sceneHash));
}

void writeWith(const std::string& path, const char* formatName, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
               const void* data) {
  // Messages leave out the path: writeAtomically names the final one.
  auto out = OIIO::ImageOutput::create(formatName);
  if (!out) throw RenderError(std::string("no ") + formatName + " writer (" + OIIO::geterror() + ")");
  if (!out->open(path, spec)) throw RenderError(out->geterror());
  const bool wrote = out->write_image(type, data);
  std::string error = wrote ? "" : out->geterror();
  if (!out->close() && error.empty()) error = out->geterror();
  if (!wrote || !error.empty()) throw RenderError(error.empty() ? "write failed" : error);
}
}  // namespace

std::optional<ImageFormat> formatForPath(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return std::nullopt;
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "exr") return ImageFormat::Exr;
  if (ext == "png") return ImageFormat::Png;
  return std::nullopt;
}

float linearToSrgb(float v) {
  if (!(v > 0)) return 0;  // also maps NaN to 0
  if (v >= 1) return 1;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
}

void writeImage(const std::string& path, ImageFormat format, const Framebuffer& fb, const RenderSettings& settings,
                const FrameMetadata& meta) {
  const size_t n = fb.pixelCount();
  if (format == ImageFormat::Png) {
    const bool wide = settings.pngBitDepth == 16;
    const int nc = settings.pngAlpha ? 4 : 3;
    const float scale = wide ? 65535.0f : 255.0f;
    OIIO::ImageSpec spec(fb.width, fb.height, nc, wide ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8);
    if (settings.pngAlpha) {
      spec.alpha_channel = 3;
      spec.attribute("oiio:UnassociatedAlpha", 1);  // our RGB is not to be divided by alpha
    }
    spec.attribute("oiio:ColorSpace", "sRGB");
    stampMetadata(spec, meta);
    std::vector<std::uint16_t> wideData;
    std::vector<std::uint8_t> narrowData;
    (wide ? wideData.resize(static_cast<size_t>(nc) * n) : narrowData.resize(static_cast<size_t>(nc) * n));
    for (size_t p = 0; p < n; ++p)
      for (int c = 0; c < nc; ++c) {
        const float linear = fb.rgba[4 * p + static_cast<size_t>(c)];
        const float v = c == 3 ? std::clamp(linear, 0.0f, 1.0f) : linearToSrgb(linear);
        const float q = std::floor(v * scale + 0.5f);
        const size_t i = p * static_cast<size_t>(nc) + static_cast<size_t>(c);
        if (wide) wideData[i] = static_cast<std::uint16_t>(q);
        else narrowData[i] = static_cast<std::uint8_t>(q);
      }
    writeWith(path, "png", spec, wide ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8,
              wide ? static_cast<const void*>(wideData.data()) : narrowData.data());
    return;
  }

  // EXR: R G B A, then the passes the scene asked for. Colour in half (or float);
  // Z and id always float (half cannot hold large depths or ids exactly).
  const OIIO::TypeDesc colourType = settings.exrPixelType == ExrPixelType::Float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF;
  std::vector<std::string> names = {"R", "G", "B", "A"};
  std::vector<OIIO::TypeDesc> formats(4, colourType);
  if (!fb.depth.empty()) names.push_back("Z"), formats.push_back(OIIO::TypeDesc::FLOAT);
  if (!fb.normal.empty())
    for (const char* c : {"N.x", "N.y", "N.z"}) names.push_back(c), formats.push_back(colourType);
  if (!fb.albedo.empty())
    for (const char* c : {"albedo.R", "albedo.G", "albedo.B"}) names.push_back(c), formats.push_back(colourType);
  if (!fb.id.empty()) names.push_back("id"), formats.push_back(OIIO::TypeDesc::FLOAT);
  const size_t nc = names.size();
  OIIO::ImageSpec spec(fb.width, fb.height, static_cast<int>(nc), colourType);
  spec.channelnames = names;
  spec.channelformats = formats;
  spec.alpha_channel = 3;
  spec.z_channel = fb.depth.empty() ? -1 : 4;
  // OIIO's "zip:N" names the zlib level; without one it uses OpenEXR's default, 4.
  spec.attribute("compression", settings.exrZipLevel > 0 ? settings.exrCompression + ":" + std::to_string(settings.exrZipLevel)
                                                         : settings.exrCompression);
  spec.attribute("oiio:ColorSpace", "Linear");
  stampMetadata(spec, meta);
  if (nc == 4 && colourType == OIIO::TypeDesc::FLOAT) {  // the framebuffer is the interleaved image
    writeWith(path, "openexr", spec, OIIO::TypeDesc::FLOAT, fb.rgba.data());
    return;
  }
  if (nc == 4) {
    // Half RGBA: converted here, in one pass with Imath's own rounding, rather than by
    // OIIO's generic converter through a scratch copy (a third of the write's time).
    std::vector<std::uint16_t> half(4 * n);
    for (size_t i = 0; i < 4 * n; ++i) half[i] = imath_float_to_half(fb.rgba[i]);
    writeWith(path, "openexr", spec, OIIO::TypeDesc::HALF, half.data());
    return;
  }
  std::vector<float> data(n * nc);
  for (size_t p = 0; p < n; ++p) {
    float* px = &data[p * nc];
    size_t c = 0;
    for (int k = 0; k < 4; ++k) px[c++] = fb.rgba[4 * p + k];
    if (!fb.depth.empty()) px[c++] = fb.depth[p];
    if (!fb.normal.empty())
      for (int k = 0; k < 3; ++k) px[c++] = fb.normal[3 * p + k];
    if (!fb.albedo.empty())
      for (int k = 0; k < 3; ++k) px[c++] = fb.albedo[3 * p + k];
    if (!fb.id.empty()) px[c++] = fb.id[p];
  }
  writeWith(path, "openexr", spec, OIIO::TypeDesc::FLOAT, data.data());
}

ImageData readImage(const std::string& path) {
  // Read the stored values as they are: no premultiplication of PNG colour by alpha.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) throw InputError("cannot read image '" + path + "': " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  ImageData img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.channelnames;
  img.pixels.resize(static_cast<size_t>(spec.width) * static_cast<size_t>(spec.height) * static_cast<size_t>(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    throw InputError("cannot read image '" + path + "': " + in->geterror());
  for (const auto& attr : spec.extra_attribs) img.attributes[attr.name().string()] = attr.get_string();
  in->close();
  return img;
}

}  // namespace spindle
