#include "spindle/image/image_size.h"

#include <cstdint>
#include <fstream>
#include <sstream>

namespace spindle {

namespace {

std::uint32_t bigEndian32(const unsigned char* b) {
  return (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) | (std::uint32_t{b[2]} << 8) | b[3];
}
std::int32_t littleEndian32(const unsigned char* b) {
  return static_cast<std::int32_t>(std::uint32_t{b[0]} | (std::uint32_t{b[1]} << 8) | (std::uint32_t{b[2]} << 16) | (std::uint32_t{b[3]} << 24));
}

}  // namespace

bool readImageSize(const std::string& path, ImageSize& size) {
  std::ifstream in(path, std::ios::binary);
  std::string head(65536, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const auto* b = reinterpret_cast<const unsigned char*>(head.data());
  const size_t n = head.size();
  if (n >= 26 && head.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) {  // IHDR: width, height, depth, colour type
    static const int kChannels[7] = {1, 0, 3, 1, 2, 0, 4};
    size.width = static_cast<int>(bigEndian32(b + 16)), size.height = static_cast<int>(bigEndian32(b + 20));
    size.channels = b[25] < 7 ? kChannels[b[25]] : 0;
    return size.width > 0 && size.height > 0 && size.channels > 0;
  }
  if (n >= 8 && bigEndian32(b) == 0x762f3101u) {  // OpenEXR: attributes name\0 type\0 size value, until an empty name
    size_t at = 8;
    while (at < n && head[at] != '\0') {
      const size_t nameEnd = head.find('\0', at), typeEnd = nameEnd == std::string::npos ? nameEnd : head.find('\0', nameEnd + 1);
      if (typeEnd == std::string::npos || typeEnd + 5 > n) return false;
      const std::string name = head.substr(at, nameEnd - at);
      const std::int32_t length = littleEndian32(b + typeEnd + 1);
      const size_t value = typeEnd + 5;
      if (length < 0 || value + static_cast<size_t>(length) > n) return false;
      if (name == "dataWindow" && length == 16) {
        size.width = littleEndian32(b + value + 8) - littleEndian32(b + value) + 1;
        size.height = littleEndian32(b + value + 12) - littleEndian32(b + value + 4) + 1;
      } else if (name == "channels") {
        size.channels = 0;
        for (size_t c = value; c < value + static_cast<size_t>(length) && head[c] != '\0'; c = head.find('\0', c) + 17) ++size.channels;
      }
      at = value + static_cast<size_t>(length);
    }
    return size.width > 0 && size.height > 0 && size.channels > 0;
  }
  if (n >= 2 && head[0] == 'P' && std::string("56fF").find(head[1]) != std::string::npos) {  // PGM, PPM, PFM: "P6 w h ..."
    std::istringstream text(head.substr(2));
    text >> size.width >> size.height;
    size.channels = head[1] == '5' || head[1] == 'f' ? 1 : 3;
    return text && size.width > 0 && size.height > 0;
  }
  if (head.rfind("#?", 0) == 0) {  // Radiance: a header, a blank line, "-Y h +X w"
    const size_t blank = head.find("\n\n");
    if (blank == std::string::npos) return false;
    std::istringstream line(head.substr(blank + 2));
    std::string y, x;
    line >> y >> size.height >> x >> size.width;
    size.channels = 3;
    return line && size.width > 0 && size.height > 0;
  }
  return false;
}

}  // namespace spindle
