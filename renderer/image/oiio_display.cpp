// displayImage (oiio_display.h): the same mapping as the PNG writer (png_file.cpp), code
// floor(encode(v) · 255 + 0.5) with the curve of srgb_curve.h.
#include "image/oiio_display.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "image/srgb_curve.h"

namespace spindle {

bool holdsSrgb(const OIIO::ImageBuf& buf) {
  const std::string cs = buf.spec().get_string_attribute("oiio:ColorSpace");
  return cs == "sRGB" || cs == "srgb_rec709_scene";
}

OIIO::ImageBuf displayImage(const OIIO::ImageBuf& src, bool keepAlpha) {
  const OIIO::ImageSpec& s = src.spec();
  const int r = s.channelindex("R"), g = s.channelindex("G"), b = s.channelindex("B");
  const int rgb[3] = {r >= 0 ? r : 0, g >= 0 ? g : 0, b >= 0 ? b : 0};
  const bool grey = r < 0 || g < 0 || b < 0;
  const int a = s.channelindex("A") >= 0 ? s.channelindex("A") : s.alpha_channel;
  const bool encoded = holdsSrgb(src);
  const int nc = keepAlpha && a >= 0 ? 4 : 3;
  OIIO::ImageSpec out(s.width, s.height, nc, OIIO::TypeDesc::UINT8);
  std::vector<std::uint8_t> pixels(static_cast<size_t>(s.width) * static_cast<size_t>(s.height) * static_cast<size_t>(nc));
  std::vector<float> px(static_cast<size_t>(s.nchannels));
  auto code = [](float v) { return static_cast<std::uint8_t>(std::floor(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f)); };
  size_t o = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      src.getpixel(s.x + x, s.y + y, px.data(), s.nchannels);
      const float alpha = a >= 0 ? std::clamp(px[static_cast<size_t>(a)], 0.0f, 1.0f) : 1.0f;
      for (int c = 0; c < 3; ++c) {
        float v = px[static_cast<size_t>(grey ? 0 : rgb[c])];
        if (!std::isfinite(v)) v = 0;
        if (encoded) {
          // Straight sRGB colour: over black it is linear · alpha, encoded again.
          pixels[o++] = nc == 4 || alpha == 1 ? code(v) : code(srgb::encode(srgb::decode(std::clamp(v, 0.0f, 1.0f)) * alpha));
        } else {
          // Premultiplied linear colour: straight for RGBA, as it is over black.
          const float straight = nc == 4 && alpha > 0 && alpha < 1 ? v * (1 / alpha) : v;
          pixels[o++] = code(srgb::encode(straight));
        }
      }
      if (nc == 4) pixels[o++] = code(alpha);
    }
  OIIO::ImageBuf buf(out);
  buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT8, pixels.data());
  return buf;
}

}  // namespace spindle
