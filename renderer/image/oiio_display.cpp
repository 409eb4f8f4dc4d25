// displayImage (oiio_display.h): the same mapping as the PNG writer (png_file.cpp), code
// floor(encode(v) · 255 + 0.5) with the curve of srgb_curve.h.
#include "image/oiio_display.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <OpenImageIO/color.h>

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
  // An iterator in scan order: getpixel per pixel took longer than the mapping itself.
  std::vector<float> px(static_cast<size_t>(s.nchannels));
  auto code = [](float v) { return static_cast<std::uint8_t>(std::floor(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f)); };
  size_t o = 0;
  for (OIIO::ImageBuf::ConstIterator<float> it(src); !it.done(); ++it) {
    for (int c = 0; c < s.nchannels; ++c) px[static_cast<size_t>(c)] = it[c];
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

namespace {

struct OcioDisplay final : DisplayTransform {
  OIIO::ColorProcessorHandle look, processor;  // the look (none: null), then the display's view
  void apply(float* rgb, int pixels) const override {
    constexpr OIIO::stride_t px = 3 * sizeof(float);
    if (look) look->apply(rgb, pixels, 1, 3, sizeof(float), px, px * pixels);
    processor->apply(rgb, pixels, 1, 3, sizeof(float), px, px * pixels);
  }
};

/// The names as a list for a message: "a, b, c".
std::string listed(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

bool has(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

std::shared_ptr<const DisplayTransform> makeOcioDisplay(const ColorSettings& color, ColorProblem& problem) {
  using Key = ColorProblem::Key;
  auto fail = [&](Key key, std::string message) {
    problem.key = key, problem.message = std::move(message);
    return nullptr;
  };
  if (!OIIO::ColorConfig::supportsOpenColorIO())
    return fail(Key::Config, "this OpenImageIO was built without OpenColorIO: no config can be read");
  OIIO::ColorConfig config(color.configPath);
  if (config.has_error()) return fail(Key::Config, "cannot read the OpenColorIO config '" + color.configPath + "': " + config.geterror());
  const std::vector<std::string> spaces = config.getColorSpaceNames();
  const char* sceneLinear = config.getColorSpaceNameByRole("scene_linear");
  problem.workingSpace = !color.workingSpace.empty() ? color.workingSpace : sceneLinear ? sceneLinear : "";
  if (problem.workingSpace.empty())
    return fail(Key::WorkingSpace, "'" + color.configPath + "' has no scene_linear role: name the working space (render color working_space)");
  if (!has(spaces, problem.workingSpace))
    return fail(Key::WorkingSpace, "'" + problem.workingSpace + "' is not a colour space of '" + color.configPath + "' (it has " + listed(spaces) + ")");
  const std::vector<std::string> displays = config.getDisplayNames();
  const char* defaultDisplay = config.getDefaultDisplayName();
  const std::string display = !color.display.empty() ? color.display : defaultDisplay ? defaultDisplay : "";
  if (!has(displays, display))
    return fail(Key::Display, "'" + display + "' is not a display of '" + color.configPath + "' (it has " + listed(displays) + ")");
  const std::vector<std::string> views = config.getViewNames(display);
  const char* defaultView = config.getDefaultViewName(display);
  const std::string view = !color.view.empty() ? color.view : defaultView ? defaultView : "";
  if (!has(views, view))
    return fail(Key::View, "'" + view + "' is not a view of display '" + display + "' (it has " + listed(views) + ")");
  if (!color.look.empty() && !has(config.getLookNames(), color.look))
    return fail(Key::Look, "'" + color.look + "' is not a look of '" + color.configPath + "' (it has " + listed(config.getLookNames()) + ")");
  auto made = std::make_shared<OcioDisplay>();
  // The look on its own, working space to working space: OpenImageIO 2.4's display
  // transform leaves a look it is given out.
  if (!color.look.empty()) {
    made->look = config.createLookTransform(color.look, problem.workingSpace, problem.workingSpace);
    if (!made->look) return fail(Key::Look, "OpenColorIO cannot make the look '" + color.look + "': " + config.geterror());
  }
  made->processor = config.createDisplayTransform(display, view, problem.workingSpace);
  if (!made->processor) {
    const std::string why = config.geterror();
    return fail(Key::View, "OpenColorIO cannot make the transform from '" + problem.workingSpace + "' to '" + display + "' / '" + view + "'" +
                               (why.empty() ? "" : ": " + why));
  }
  return made;
}

}  // namespace spindle
