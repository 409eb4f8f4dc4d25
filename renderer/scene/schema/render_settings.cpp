// render: resolution, samples, seed, depth, passes and the file formats' options.
#include "scene/schema/scene_reader.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>

namespace spindle {

namespace {

/// The header attributes a frame's EXR has without the user's (frame_attributes.cpp),
/// and those OpenEXR requires or reserves.
bool isSpindleExrAttribute(const std::string& name) {
  if (name.rfind("spindle:", 0) == 0 || name.rfind("cryptomatte/", 0) == 0) return true;
  static const char* const kNames[] = {"capDate", "utcOffset", "Software", "worldToCamera", "worldToNDC", "chromaticities",
                                       "framesPerSecond", "focus", "aperture", "oiio:ColorSpace", "colorInteropID",
                                       "dwaCompressionLevel", "channels", "compression", "dataWindow", "displayWindow", "lineOrder",
                                       "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth", "name", "type", "chunkCount",
                                       "version", "tiles", "view", "multiView"};
  for (const char* n : kNames)
    if (name == n) return true;
  return false;
}

}  // namespace

void SceneReader::renderSettings(const YamlNode& n, RenderSettings& r) const {
  map(n, "render", {"resolution", "samples", "seed", "max_depth", "integrator", "light_sampling", "clamp", "noise_threshold",
                    "min_samples", "passes", "cryptomatte", "depth", "color", "motion_blur",
                    "film", "exr", "png"});
  if (const YamlNode* i = find(n, "integrator"))
    r.integrator = choice<Integrator>(*i, "render integrator", {{"direct", Integrator::Direct}, {"path", Integrator::Path}});
  const bool path = r.integrator == Integrator::Path;
  // Keys that only the path integrator reads: refused under `direct`, where they would do nothing.
  auto pathOnly = [&](const YamlNode& key, const char* what, const char* why) {
    if (!path) fail(key, std::string("render ") + what + ": only with integrator: path (" + why + ")");
  };
  if (const YamlNode* l = find(n, "light_sampling")) {
    pathOnly(*l, "light_sampling", "the direct integrator samples every light, and mirrors only");
    r.lightSampling = choice<LightSampling>(*l, "render light_sampling",
                                            {{"mis", LightSampling::Mis}, {"light", LightSampling::Light}, {"bsdf", LightSampling::Bsdf}});
  }
  if (const YamlNode* c = find(n, "clamp")) {
    pathOnly(*c, "clamp", "the direct integrator has no bounced light to clamp");
    r.clamp = number(*c, "render clamp (0: off)", 0, 1e9);
  }
  r.maxDepth = path ? 8 : 4;  // (direct: a glass with walls is four surfaces deep)
  if (const YamlNode* res = find(n, "resolution")) {
    if (!res->isSequence() || res->items.size() != 2) fail(*res, "render resolution: expected [width, height]");
    r.width = static_cast<int>(integer(*res->items[0], "render resolution width", 1, 16384));
    r.height = static_cast<int>(integer(*res->items[1], "render resolution height", 1, 16384));
  }
  if (const YamlNode* s = find(n, "samples")) r.samples = static_cast<int>(integer(*s, "render samples", 1, 65536));
  if (const YamlNode* s = find(n, "seed")) r.seed = static_cast<std::uint64_t>(integer(*s, "render seed", 0, INT64_MAX));
  if (const YamlNode* d = find(n, "max_depth"))
    r.maxDepth = static_cast<int>(integer(*d, path ? "render max_depth (integrator path)" : "render max_depth (integrator direct; path allows 64)", 0,
                                          path ? 64 : 16));
  if (const YamlNode* t = find(n, "noise_threshold")) r.noiseThreshold = number(*t, "render noise_threshold (0: off)", 0, 1);
  if (const YamlNode* m = find(n, "min_samples")) {
    if (!(r.noiseThreshold > 0)) fail(*m, "render min_samples: only with noise_threshold (adaptive sampling)");
    r.minSamples = static_cast<int>(integer(*m, "render min_samples", 1, 65536));
    if (r.minSamples > r.samples) fail(*m, "render min_samples: " + std::to_string(r.minSamples) + " is more than samples (" + std::to_string(r.samples) + ")");
  }
  if (const YamlNode* p = find(n, "passes")) {
    std::vector<std::pair<std::string_view, Pass>> names;
    std::string list;
    for (const PassInfo& info : kPasses) {
      names.emplace_back(info.key, info.pass);
      list += (list.empty() ? "" : ", ") + std::string(info.key);
    }
    if (!p->isSequence()) fail(*p, "render passes: expected a list of " + list);
    for (const auto& item : p->items) {
      const Pass pass = choice<Pass>(*item, "render passes", names);
      if (r.passes.has(pass)) fail(*item, "render passes: '" + item->text + "' is listed twice");
      r.passes.add(pass);
    }
  }
  if (const YamlNode* c = find(n, "cryptomatte")) {
    CryptomatteSettings& crypto = r.cryptomatte;
    // `cryptomatte: {}`, `cryptomatte:` or `true`: both layers; `false`: none.
    crypto.object = crypto.material = c->isScalar() ? boolean(*c, "render cryptomatte (true, false or {layers, levels})") : true;
    if (c->isSequence()) fail(*c, "render cryptomatte: expected a map {layers: [object, material], levels: 6}");
    if (c->isMap()) {
      map(*c, "render cryptomatte", {"layers", "levels"});
      if (const YamlNode* l = find(*c, "layers")) {
        if (!l->isSequence() || l->items.empty()) fail(*l, "render cryptomatte layers: expected a list of object, material");
        crypto.object = crypto.material = false;
        for (const auto& item : l->items) {
          const auto kind = choice<CryptomatteKind>(*item, "render cryptomatte layers",
                                                    {{"object", CryptomatteKind::Object}, {"material", CryptomatteKind::Material}});
          bool& on = kind == CryptomatteKind::Object ? crypto.object : crypto.material;
          if (on) fail(*item, "render cryptomatte layers: '" + item->text + "' is listed twice");
          on = true;
        }
      }
      if (const YamlNode* v = find(*c, "levels")) {
        crypto.levels = static_cast<int>(integer(*v, "render cryptomatte levels (ranks per pixel, even)", 2, 16));
        if (crypto.levels % 2 != 0)
          fail(*v, "render cryptomatte levels: " + std::to_string(crypto.levels) + " is odd (each RGBA channel set holds two ranks: 2, 4, ... 16)");
      }
    }
  }
  if (const YamlNode* c = find(n, "color")) {
    map(*c, "render color", {"config", "working_space", "display", "view", "look"});
    ColorSettings& color = r.color;
    auto text = [&](const char* key, std::string& to, int& line, int& col) {
      if (const YamlNode* v = find(*c, key)) {
        to = string(*v, std::string("render color ") + key);
        if (to.empty()) fail(*v, std::string("render color ") + key + ": empty");
        line = v->line, col = v->col;
      }
    };
    text("config", color.config, color.configLine, color.configCol);
    if (!color.config.empty()) color.workingSpace.clear();  // unless given: the config's scene_linear role
    text("working_space", color.workingSpace, color.spaceLine, color.spaceCol);
    text("display", color.display, color.displayLine, color.displayCol);
    text("view", color.view, color.viewLine, color.viewCol);
    text("look", color.look, color.lookLine, color.lookCol);
    if (color.config.empty()) {
      // Without a config only the built-in space is known, and PNG takes the sRGB curve.
      for (const char* key : {"display", "view", "look"})
        if (const YamlNode* v = find(*c, key)) fail(*v, std::string("render color ") + key + ": needs an OpenColorIO config (render color config: FILE.ocio)");
      if (color.workingSpace != "lin_rec709_scene")
        fail(*find(*c, "working_space"), "render color working_space: '" + color.workingSpace +
                                             "' needs an OpenColorIO config that defines it (render color config: FILE.ocio); without one "
                                             "the working space is lin_rec709_scene");
    }
  }
  if (const YamlNode* d = find(n, "depth")) {
    map(*d, "render depth", {"sky"});
    if (const YamlNode* sky = find(*d, "sky")) {
      const std::string& t = sky->text;
      if (sky->isScalar() && !sky->quoted && (t == "inf" || t == ".inf" || t == ".Inf" || t == "infinity" || t == "Infinity")) r.depthSky = std::numeric_limits<double>::infinity();
      else r.depthSky = number(*sky, "render depth sky (inf, or the depth where no surface is, e.g. 1e6)", 0, 3.0e38, true);
    }
  }
  if (const YamlNode* m = find(n, "motion_blur")) {
    map(*m, "render motion_blur", {"shutter", "position"});
    MotionBlurSettings blur;
    blur.loc = loc(*m);
    if (const YamlNode* s = find(*m, "shutter")) blur.shutter = number(*s, "render motion_blur shutter (frames)", 0, 2, true);
    if (const YamlNode* p = find(*m, "position"))
      blur.position = choice<ShutterPosition>(*p, "render motion_blur position",
                                              {{"center", ShutterPosition::Center}, {"start", ShutterPosition::Start}, {"end", ShutterPosition::End}});
    r.motionBlur = blur;
  }
  if (const YamlNode* f = find(n, "film")) {
    map(*f, "render film", {"transparent"});
    if (const YamlNode* t = find(*f, "transparent")) r.filmTransparent = boolean(*t, "render film transparent");
  }
  if (const YamlNode* e = find(n, "exr")) {
    map(*e, "render exr", {"pixel_type", "compression", "zip_level", "parts", "attributes"});
    if (const YamlNode* t = find(*e, "pixel_type"))
      r.exrPixelType = choice<ExrPixelType>(*t, "render exr pixel_type", {{"half", ExrPixelType::Half}, {"float", ExrPixelType::Float}});
    if (const YamlNode* c = find(*e, "compression"))
      r.exrCompression = choice<std::string>(
          *c, "render exr compression",
          {{"none", "none"}, {"zip", "zip"}, {"zips", "zips"}, {"piz", "piz"}, {"rle", "rle"},
           {"pxr24", "pxr24"}, {"b44", "b44"}, {"b44a", "b44a"}, {"dwaa", "dwaa"}, {"dwab", "dwab"}});
    if (const YamlNode* z = find(*e, "zip_level")) r.exrZipLevel = static_cast<int>(integer(*z, "render exr zip_level", 1, 9));
    if (const YamlNode* a = find(*e, "attributes")) {
      if (!a->isMap()) fail(*a, "render exr attributes: expected a map of names to strings or numbers ({shot: sq010_0040, take: 3})");
      for (size_t k = 0; k < a->keys.size(); ++k) {
        const YamlNode& key = *a->keys[k];
        const YamlNode& value = *a->items[k];
        if (key.text.empty()) fail(key, "render exr attributes: an attribute needs a name");
        if (key.text.size() > 31)
          fail(key, "render exr attributes: '" + key.text + "' is " + std::to_string(key.text.size()) +
                        " characters long; OpenEXR's names (without long-name support, which older readers lack) are at most 31");
        if (isSpindleExrAttribute(key.text))
          fail(key, "render exr attributes: '" + key.text + "' is an attribute Spindle writes itself (or OpenEXR requires): name yours otherwise");
        if (!value.isScalar()) fail(value, "render exr attributes '" + key.text + "': expected a string or a number");
        ExrUserAttribute attr;
        attr.name = key.text;
        attr.text = value.text;
        if (!value.quoted) {
          std::string lower = value.text;
          for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
          for (const char* bad : {".nan", "nan", ".inf", "-.inf", "+.inf", "inf", "-inf", "infinity", "-infinity"})
            if (lower == bad) fail(value, "render exr attributes '" + key.text + "': " + value.text + " is not a finite number (quote it to write it as a string)");
        }
        if (!value.quoted && !value.text.empty()) {
          // A plain scalar that reads whole as a number is one: an integer that fits int
          // an int attribute, else a float.
          const char* b = value.text.data();
          const char* end = b + value.text.size();
          long long i = 0;
          double d = 0;
          const auto [ptr, ec] = std::from_chars(b, end, i);
          const bool integer = ptr == end && (ec == std::errc() || ec == std::errc::result_out_of_range);
          if (integer && (ec != std::errc() || i < INT32_MIN || i > INT32_MAX))
            fail(value, "render exr attributes '" + key.text + "': " + value.text +
                            " does not fit a 32-bit int attribute; quote it to write it as a string");
          if (integer)
            attr.kind = ExrUserAttribute::Kind::Int, attr.number = static_cast<double>(i);
          else if (auto [ptr2, ec2] = std::from_chars(b, end, d); ec2 == std::errc() && ptr2 == end && std::isfinite(d))
            attr.kind = ExrUserAttribute::Kind::Float, attr.number = d;
        }
        r.exrAttributes.push_back(std::move(attr));
      }
    }
    if (const YamlNode* p = find(*e, "parts"))
      r.exrParts = choice<ExrParts>(*p, "render exr parts", {{"single", ExrParts::Single}, {"multi", ExrParts::Multi}});
    // zip_level sets ZIP's level: the frame's under zip or zips, else the data part's
    // (always ZIP) of a multi-part file; not under DWA, whose files OpenEXR's C++ library
    // writes whole, at its own level.
    if (const YamlNode* z = find(*e, "zip_level")) {
      if (r.exrCompression == "dwaa" || r.exrCompression == "dwab")
        fail(*z, "render exr zip_level: not for " + r.exrCompression + " (OpenEXR's library writes its data part at its own level)");
      if (r.exrCompression != "zip" && r.exrCompression != "zips" && !r.exrMultiPart())
        fail(*z, "render exr zip_level: for compression zip or zips, or the data part of parts: multi (here compression " + r.exrCompression +
                     " in one part)");
    }
  }
  if (const YamlNode* p = find(n, "png")) {
    map(*p, "render png", {"bit_depth", "alpha"});
    if (const YamlNode* b = find(*p, "bit_depth")) r.pngBitDepth = choice<int>(*b, "render png bit_depth", {{"8", 8}, {"16", 16}});
    if (const YamlNode* a = find(*p, "alpha")) r.pngAlpha = boolean(*a, "render png alpha");
  }
}

}  // namespace spindle
