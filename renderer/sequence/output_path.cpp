#include "spindle/sequence/output_path.h"

#include <cctype>
#include <filesystem>
#include <set>

#include "spindle/error.h"

namespace spindle {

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
  if (const std::string problem = framePatternProblem(pattern); !problem.empty()) throw UsageError("output " + problem);
  if (!hasFramePlaceholder(pattern) && frameCount > 1)
    throw UsageError("output '" + pattern + "' has no '#' (or %04d) for the frame number, and " + std::to_string(frameCount) +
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

std::vector<int> framesOnDisk(const std::string& pattern) {
  const std::filesystem::path p(pattern);
  const std::string name = p.filename().string();
  if (!hasFramePlaceholder(name)) throw UsageError("'" + pattern + "': the frame number's '#' run (or %04d) must be in the file name");
  if (const std::string problem = framePatternProblem(name); !problem.empty()) throw UsageError(problem);
  const size_t first = firstFrameToken(name);
  const std::string prefix = name.substr(0, first);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  std::set<int> found;
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec)) return {};
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.compare(0, prefix.size(), prefix) != 0) continue;
    size_t i = prefix.size(), j = i + (i < n.size() && n[i] == '-');
    while (j < n.size() && std::isdigit(static_cast<unsigned char>(n[j]))) ++j;
    if (j == i || j - i > 9) continue;
    const int frame = std::stoi(n.substr(i, j - i));
    if (expandOutputPattern(name, frame) == n && it->is_regular_file(ec)) found.insert(frame);
  }
  if (ec) throw InputError("cannot list '" + dir.string() + "': " + ec.message());
  return {found.begin(), found.end()};
}


}  // namespace spindle
