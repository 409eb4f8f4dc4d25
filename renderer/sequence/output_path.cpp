#include "spindle/sequence/output_path.h"

#include <cctype>
#include <cstdio>

#include "spindle/error.h"

namespace spindle {

bool hasFramePlaceholder(const std::string& pattern) { return pattern.find('#') != std::string::npos; }

std::string expandOutputPattern(const std::string& pattern, int frame) {
  std::string out;
  for (size_t i = 0; i < pattern.size();) {
    if (pattern[i] != '#') {
      out += pattern[i++];
      continue;
    }
    size_t run = 0;
    while (i + run < pattern.size() && pattern[i + run] == '#') ++run;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%0*d", static_cast<int>(run), frame);
    out += buf;
    i += run;
  }
  return out;
}

std::string patternForFormat(const std::string& pattern, ImageFormat format) {
  const size_t dot = pattern.find_last_of('.');
  const size_t slash = pattern.find_last_of('/');
  const std::string stem = (dot == std::string::npos || (slash != std::string::npos && dot < slash)) ? pattern : pattern.substr(0, dot);
  return stem + (format == ImageFormat::Exr ? ".exr" : ".png");
}

std::vector<ImageFormat> parseFormatList(const std::string& list) {
  std::vector<ImageFormat> formats;
  size_t start = 0;
  while (start <= list.size()) {
    size_t comma = list.find(',', start);
    if (comma == std::string::npos) comma = list.size();
    const std::string item = list.substr(start, comma - start);
    ImageFormat f;
    if (item == "exr") f = ImageFormat::Exr;
    else if (item == "png") f = ImageFormat::Png;
    else throw UsageError("--format: unknown format '" + item + "' (expected exr, png or exr,png)");
    for (ImageFormat g : formats)
      if (g == f) throw UsageError("--format: '" + item + "' is listed twice (expected exr, png or exr,png)");
    formats.push_back(f);
    start = comma + 1;
  }
  return formats;
}

std::vector<ImageFormat> outputFormats(const std::string& pattern, const std::string& formatList) {
  if (!formatList.empty()) return parseFormatList(formatList);
  const auto f = formatForPath(pattern);
  if (!f) throw UsageError("output '" + pattern + "': the extension must be .exr or .png (or give --format)");
  return {*f};
}

void checkFramesFit(const std::string& pattern, size_t frameCount) {
  if (!hasFramePlaceholder(pattern) && frameCount > 1)
    throw UsageError("output '" + pattern + "' has no '#' for the frame number, and " + std::to_string(frameCount) +
                     " frames would overwrite each other (e.g. use out/name_####.exr)");
}

void checkNativePath(const std::string& pattern) {
  const bool drive = pattern.size() >= 3 && std::isalpha(static_cast<unsigned char>(pattern[0])) && pattern[1] == ':' &&
                     (pattern[2] == '\\' || pattern[2] == '/');
  const bool unc = pattern.rfind("\\\\", 0) == 0;
  if (drive || unc)
    throw UsageError("output '" + pattern + "' is a Windows path, which would name a file in the working folder here: give " +
                     "--path-map rules that map it (README.md, \"Path mapping\")");
}

}  // namespace spindle
