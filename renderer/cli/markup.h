#pragma once
// Text for HTML and XML (the diff report, JUnit XML): the five markup characters as
// entities, and the control characters XML 1.0 has no place for as spaces.
#include <string>
#include <string_view>

namespace spindle::cli {

inline std::string escapeMarkup(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t' ? ' ' : c;
    }
  }
  return out;
}

}  // namespace spindle::cli
