#include "spindle/support/frame_pattern.h"

#include <cctype>
#include <cstdio>
#include <optional>
#include <vector>

namespace spindle {

namespace {

/// A frame token at pattern[pos, pos + length): the number is padded to `width` digits.
struct FrameToken {
  size_t pos = 0, length = 0;
  int width = 0;
  bool printf = false;  ///< %0Nd / %d, else a '#' run
};

/// The token that starts at pattern[i], if one does.
std::optional<FrameToken> tokenAt(const std::string& pattern, size_t i) {
  if (pattern[i] == '#') {
    size_t run = 0;
    while (i + run < pattern.size() && pattern[i + run] == '#') ++run;
    return FrameToken{i, run, static_cast<int>(run), false};
  }
  if (pattern[i] != '%') return std::nullopt;
  // %d, or %0 followed by 1 or 2 digits and d (a width past 99 is nobody's frame number).
  size_t j = i + 1;
  int width = 0;
  if (j < pattern.size() && pattern[j] == '0') {
    size_t digits = 0;
    for (++j; j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && digits < 3; ++j, ++digits)
      width = width * 10 + (pattern[j] - '0');
    if (digits == 0 || digits > 2) return std::nullopt;
  }
  if (j >= pattern.size() || pattern[j] != 'd') return std::nullopt;
  return FrameToken{i, j + 1 - i, width, true};
}

std::vector<FrameToken> frameTokens(const std::string& pattern) {
  std::vector<FrameToken> tokens;
  for (size_t i = 0; i < pattern.size();) {
    const auto t = tokenAt(pattern, i);
    if (!t) {
      ++i;
      continue;
    }
    tokens.push_back(*t);
    i += t->length;
  }
  return tokens;
}

}  // namespace

bool hasFramePlaceholder(const std::string& pattern) { return !frameTokens(pattern).empty(); }

size_t firstFrameToken(const std::string& pattern) {
  const std::vector<FrameToken> tokens = frameTokens(pattern);
  return tokens.empty() ? std::string::npos : tokens.front().pos;
}

std::string framePatternProblem(const std::string& pattern) {
  bool hash = false, printf = false;
  for (const FrameToken& t : frameTokens(pattern)) (t.printf ? printf : hash) = true;
  if (hash && printf)
    return "'" + pattern + "' mixes '#' and %d frame tokens: use one kind (e.g. name_####.exr or name_%04d.exr)";
  return {};
}

std::string expandOutputPattern(const std::string& pattern, int frame) {
  std::string out;
  size_t at = 0;
  for (const FrameToken& t : frameTokens(pattern)) {
    out.append(pattern, at, t.pos - at);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%0*d", t.width, frame);
    out += buf;
    at = t.pos + t.length;
  }
  out.append(pattern, at, std::string::npos);
  return out;
}

}  // namespace spindle
